// The sections of a Fluent mesh file that hold the mesh (see FluentSections.hpp).
//
// The two big sections, nodes and faces, are parsed in parallel chunks that start at line starts;
// each chunk must end where the next one starts, and on any doubt (a record straddling a chunk
// border, an error, a wrong count) the section is parsed again from its start on one thread, so
// errors name the exact place. Totals declared in the file are checked against its size before
// anything is allocated from them.
#include "FluentSections.hpp"

#include "ByteOrder.hpp"
#include "NumberText.hpp"
#include "tsfsl/converters/ImportError.hpp"

#include <algorithm>
#include <cstring>
#include <exception>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace tsfsl::detail::fluent {

namespace {

// What a face-record parser needs to know (shared by all chunks of a section).
struct FaceCtx {
    const Src* s = nullptr;
    const FaceZone* zone = nullptr;
    int fixedN = 0; // vertices per face, 0 for mixed/polygonal records
    int dim = 3;
    std::uint64_t nodeLimit = 0, cellLimit = 0; // largest valid 1-based labels
    std::int64_t firstIndex = 0;                // file index of the chunk's first face, if known
    bool exactIndex = false;
};

std::string faceName(const FaceCtx& c, std::int64_t i) {
    if (!c.exactIndex) return "a face of zone " + str(c.zone->id);
    return "face " + idx(c.firstIndex + i) + " (zone " + str(c.zone->id) + ")";
}

[[noreturn]] void faceNumberFail(const FaceCtx& c, const char* p, std::int64_t i,
                                 const std::string& item) {
    const Src& s = *c.s;
    if (p < s.e && hexDigit(*p) >= 0)
        s.fail(p, "bad hexadecimal number " + s.describe(p) + " for " + item + " of " +
                      faceName(c, i));
    if (p >= s.e)
        s.fail(p, "the file ends inside " + faceName(c, i) + ": expected " + item +
                      ", found the end of the file (is it truncated?)");
    if (*p == ')')
        s.fail(p, "the face section of zone " + str(c.zone->id) + " ends inside " + faceName(c, i) +
                      ": expected " + item + ", found ')'" +
                      (c.exactIndex ? " (the section should list faces " + idx(c.zone->first) +
                                          " to " + idx(c.zone->last) + ")"
                                    : std::string()));
    s.fail(p,
           "expected " + item + " of " + faceName(c, i) + " (hexadecimal), found " + s.describe(p));
}

// Where a stretch of records ends: after its last record, or at the ')' closing the data.
struct StretchEnd {
    const char* at = nullptr; // nullptr: the stretch failed
    bool closed = false;      // `at` is the ')' that closes the data
};

// Parses ASCII face records from p while they start before `stop` (the last may run past it)
// and until the ')' closing the data, at most maxRecords.
StretchEnd parseFaceRecords(const FaceCtx& c, const char* p, const char* stop,
                            std::int64_t maxRecords, FaceChunk& out) {
    const Src& s = *c.s;
    const char* e = s.e;
    std::int64_t i = 0;
    auto hex = [&](const char*& q, std::uint64_t& v, const char* item) {
        q = skipBlanks(q, e);
        const char* r = scanHex(q, e, v);
        if (!r) [[unlikely]]
            faceNumberFail(c, q, i, item);
        q = r;
    };
    for (;;) {
        const char* q = skipBlanks(p, e);
        if (q >= stop) return {p, false};
        if (*q == ')') return {q, true};
        if (i == maxRecords) [[unlikely]]
            s.fail(q, "the face section of zone " + str(c.zone->id) + " has more than the " +
                          str(maxRecords) + " faces its header gives (" + idx(c.zone->first) +
                          " to " + idx(c.zone->last) + "): expected ')', found " + s.describe(q));
        const char* recordAt = q;
        std::uint64_t n = static_cast<std::uint64_t>(c.fixedN);
        if (n == 0) {
            hex(q, n, "the vertex count");
            if (c.dim == 2 ? n != 2 : (n < 3 || n > static_cast<std::uint64_t>(e - q) / 2))
                [[unlikely]]
                s.fail(recordAt, faceName(c, i) + " has " + str(static_cast<std::int64_t>(n)) +
                                     " vertices; expected " +
                                     (c.dim == 2 ? std::string("2 in a 2D mesh")
                                                 : "3 or more, each written in the file"));
        }
        for (std::uint64_t j = 0; j < n; ++j) {
            std::uint64_t v;
            hex(q, v, "vertex");
            if (v - 1 >= c.nodeLimit) [[unlikely]]
                s.fail(q, faceName(c, i) + " names node " + idx(static_cast<std::int64_t>(v)) +
                              ", out of range: expected 1 to " +
                              idx(static_cast<std::int64_t>(c.nodeLimit)));
            if (v > out.maxNode) out.maxNode = v, out.maxNodeAt = q;
            out.verts.push_back(static_cast<Label>(v - 1));
        }
        std::uint64_t a, b;
        hex(q, a, "cell c0");
        const char* aAt = q;
        hex(q, b, "cell c1");
        if (a > c.cellLimit || b > c.cellLimit) [[unlikely]]
            s.fail(a > c.cellLimit ? aAt : q, faceName(c, i) + " names cell " +
                                                  idx(static_cast<std::int64_t>(std::max(a, b))) +
                                                  ", out of range: expected 0 (none) to " +
                                                  idx(static_cast<std::int64_t>(c.cellLimit)));
        if (a == b) [[unlikely]]
            s.fail(recordAt, faceName(c, i) +
                                 (a == 0 ? std::string(" has no cell on either side (c0 = c1 = 0)")
                                         : " has cell " + idx(static_cast<std::int64_t>(a)) +
                                               " on both sides"));
        const std::uint64_t m = std::max(a, b);
        if (m > out.maxCell) out.maxCell = m, out.maxCellAt = q;
        out.sizes.push_back(static_cast<std::int32_t>(n));
        out.c0.push_back(static_cast<Label>(a));
        out.c1.push_back(static_cast<Label>(b));
        out.nBoundary += (a == 0 || b == 0) ? 1 : 0;
        ++i;
        p = q;
    }
}

// Binary face records of `width`-byte integers at p (count records). Returns the end.
const char* parseBinaryFaces(const FaceCtx& c, const char* p, std::int64_t count, int width,
                             bool swap, FaceChunk& out) {
    const Src& s = *c.s;
    const char* e = s.e;
    const auto w = static_cast<std::size_t>(width);
    auto need = [&](std::uint64_t ints, std::int64_t i) {
        if (ints > static_cast<std::uint64_t>(e - p) / w) [[unlikely]]
            s.failByte(p, "binary data of " + faceName(c, i) + " (" +
                              str(static_cast<std::int64_t>(ints)) + " integers of " + str(width) +
                              " bytes) runs past the end of the file");
    };
    for (std::int64_t i = 0; i < count; ++i) {
        std::uint64_t n = static_cast<std::uint64_t>(c.fixedN);
        if (n == 0) {
            need(1, i);
            const std::int64_t v = loadInt(p, w, swap);
            if (c.dim == 2 ? v != 2
                           : (v < 3 || static_cast<std::uint64_t>(v) >
                                           static_cast<std::uint64_t>(e - p) / w))
                s.failByte(p, faceName(c, i) + " has " + str(v) + " vertices; expected " +
                                  (c.dim == 2 ? std::string("2 in a 2D mesh")
                                              : "3 or more, each written in the file"));
            n = static_cast<std::uint64_t>(v);
            p += w;
        }
        need(n + 2, i);
        for (std::uint64_t j = 0; j < n; ++j, p += w) {
            const std::int64_t v = loadInt(p, w, swap);
            if (v < 1 || static_cast<std::uint64_t>(v) > c.nodeLimit) [[unlikely]]
                s.failByte(p, faceName(c, i) + " names node " + str(v) +
                                  ", out of range: expected 1 to " +
                                  str(static_cast<std::int64_t>(c.nodeLimit)));
            if (static_cast<std::uint64_t>(v) > out.maxNode)
                out.maxNode = static_cast<std::uint64_t>(v), out.maxNodeAt = p;
            out.verts.push_back(static_cast<Label>(v - 1));
        }
        const std::int64_t a = loadInt(p, w, swap), b = loadInt(p + w, w, swap);
        for (int k = 0; k < 2; ++k) {
            const std::int64_t v = k == 0 ? a : b;
            if (v < 0 || static_cast<std::uint64_t>(v) > c.cellLimit) [[unlikely]]
                s.failByte(p + k * w, faceName(c, i) + " names cell " + str(v) +
                                          ", out of range: expected 0 (none) to " +
                                          str(static_cast<std::int64_t>(c.cellLimit)));
        }
        if (a == b) [[unlikely]]
            s.failByte(p, faceName(c, i) +
                              (a == 0 ? std::string(" has no cell on either side (c0 = c1 = 0)")
                                      : " has cell " + str(a) + " on both sides"));
        const auto m = static_cast<std::uint64_t>(std::max(a, b));
        if (m > out.maxCell) out.maxCell = m, out.maxCellAt = p;
        p += 2 * w;
        out.sizes.push_back(static_cast<std::int32_t>(n));
        out.c0.push_back(static_cast<Label>(a));
        out.c1.push_back(static_cast<Label>(b));
        out.nBoundary += (a == 0 || b == 0) ? 1 : 0;
    }
    return p;
}

// Big ASCII sections are parsed in parallel chunks of 1 to 8 MiB, in waves of a few chunks per
// thread whose buffers are reused: fresh memory is costly (the kernel zeroes every page), so the
// output goes from warm buffers straight into the final arrays. Sections expected to hold less
// than two of the smallest chunks are parsed on one thread.
constexpr std::size_t kMinChunkBytes = std::size_t{1} << 20;
constexpr std::size_t kChunkBytes = std::size_t{8} << 20;
constexpr std::size_t kParallelBytes = 2 * kMinChunkBytes;

std::size_t waveWidth() {
    return 2 *
           static_cast<std::size_t>(std::max(1, oneapi::tbb::this_task_arena::max_concurrency()));
}

// Chunks of about a wave's share of a section of `estimate` bytes.
std::size_t chunkBytes(std::size_t estimate) {
    return std::clamp(estimate / waveWidth(), kMinChunkBytes, kChunkBytes);
}

// Parses the records from p to the ')' closing a section's data, in waves of parallel chunks that
// start at line starts (the end is not known beforehand: a chunk stops at that ')'; the chunks
// after it read other sections and are dropped). parse(from, stop, part) reads the records that
// start before `stop` into `part` (the last may run past it); take(part) consumes the chunks in
// file order (false: give up). Returns the closing ')', or nullptr when a chunk failed or a record
// straddled a chunk border (chunks then do not start at records): the caller then parses the data
// on one thread, which also words any error exactly.
template <class Part, class Parse, class Take>
const char* parseInWaves(const char* p, const char* e, std::size_t chunk, std::vector<Part>& pool,
                         Parse&& parse, Take&& take) {
    const std::size_t w = pool.size();
    std::vector<const char*> cuts;
    std::vector<StretchEnd> ends(w);
    const char* cursor = p;
    while (cursor < e) {
        cuts.assign(1, cursor);
        while (cuts.size() <= w && cuts.back() < e) {
            const char* t =
                cuts.back() + std::min(chunk, static_cast<std::size_t>(e - cuts.back()));
            const void* nl =
                t < e ? std::memchr(t, '\n', static_cast<std::size_t>(e - t)) : nullptr;
            cuts.push_back(nl ? static_cast<const char*>(nl) + 1 : e);
        }
        const std::size_t k = cuts.size() - 1;
        oneapi::tbb::parallel_for(std::size_t{0}, k, [&](std::size_t c) {
            pool[c].clear();
            try {
                ends[c] = parse(cuts[c], cuts[c + 1], pool[c]);
            } catch (const ImportError&) {
                ends[c] = {};
            }
        });
        for (std::size_t c = 0; c < k; ++c) {
            if (!ends[c].at) return nullptr;
            if (!ends[c].closed && ends[c].at > skipBlanks(cuts[c + 1], e)) return nullptr;
            if (!take(pool[c])) return nullptr;
            if (ends[c].closed) return ends[c].at;
        }
        cursor = cuts[k];
    }
    return nullptr;
}

} // namespace

SectionReader::Header SectionReader::readHeader(const char*& p, const Section& sec,
                                                const char* layout) {
    Header h;
    p = skipBlanks(p, s_.e);
    if (p == s_.e || *p != '(')
        s_.fail(p, "expected '(' opening the header " + std::string(layout) + " of the " +
                       sectionName(s_, sec) + ", found " + s_.describe(p));
    ++p;
    for (;;) {
        p = skipBlanks(p, s_.e);
        if (p != s_.e && *p == ')') {
            ++p;
            return h;
        }
        if (h.n == static_cast<int>(h.v.size()))
            s_.fail(p, "expected ')' closing the header " + std::string(layout) + " of the " +
                           sectionName(s_, sec) + ", found " + s_.describe(p));
        h.v[static_cast<std::size_t>(h.n)] =
            readHex(s_, p, "a number of the header " + std::string(layout));
        ++h.n;
    }
}

// Checks the trailer after `expectBytes` of binary data at dataAt; on a mismatch reports how
// long the data really is.
const char* SectionReader::endBinary(const char* p, const Section& sec, std::size_t expectBytes,
                                     const char* dataAt, const std::string& what) {
    if (const char* q = binaryTrailer(p, s_.e, sec.index)) return q;
    const char* m = findBinaryEnd(dataAt, s_.e);
    std::string found;
    if (m) {
        const char* close = m;
        while (close > dataAt && isIn(kBlank, close[-1]))
            --close;
        if (close > dataAt && close[-1] == ')') --close;
        found = "; the section's data run " + str(close - dataAt) + " bytes up to its '" +
                std::string(kBinaryEnd) + "'";
    } else {
        found = "; no '" + std::string(kBinaryEnd) + "' follows";
    }
    s_.failByte(dataAt, "binary " + sectionName(s_, sec) + " has the wrong length: " + what +
                            " take " + str(static_cast<std::int64_t>(expectBytes)) +
                            " bytes, expected to be followed by ')' and '" +
                            std::string(kBinaryEnd) + " " + str(sec.index) + ")'" + found);
}

void SectionReader::skipEmpty(const char*& p, const Section& sec) {
    if (sec.index >= 2000) {
        markBinary(p);
        const char* q = skipBlanks(p, s_.e);
        // A binary section without data may end with its header: "(2013 (5 1 0 3 0))".
        p = (q != s_.e && *q == ')') ? q + 1 : skipBinarySection(s_, p, sec);
        return;
    }
    p = skipBalanced(s_, p, 1, sec);
}

void SectionReader::setDimension(int d, const char* at) {
    if (d == 2 && !opt_.extrudeDepth)
        s_.fail(at,
                "this is a 2D mesh (dimension 2), not a volume mesh: tsfsl needs volume "
                "cells; use FluentReadOptions::extrudeDepth to extrude it one cell thick in z (as "
                "fluentMeshToFoam -2D DEPTH does)");
    dim = d;
    dimAt_ = at;
}

void SectionReader::dimensionSection(const char*& p, const Section& sec) {
    p = skipBlanks(p, s_.e);
    const char* at = p;
    const std::uint64_t d = readDecimal(s_, p, "the dimension (2 or 3)");
    if (d != 2 && d != 3)
        s_.fail(at, "the dimension is " + str(static_cast<std::int64_t>(d)) + ", expected 2 or 3");
    if (dim != 0 && static_cast<int>(d) != dim)
        s_.fail(at, "the dimension section says " + str(static_cast<std::int64_t>(d)) +
                        " but the mesh was already read as " + str(dim) + "D (from " +
                        s_.where(dimAt_) + ")");
    if (dim == 0) setDimension(static_cast<int>(d), at);
    expectChar(s_, p, ')', "')' closing the dimension", &sec);
}

void SectionReader::machineSection(const char*& p, const Section& sec) {
    // (4 (byte-order ...)): 60 is little-endian.
    const char* q = skipBlanks(p, s_.e);
    if (q != s_.e && *q == '(') {
        ++q;
        std::uint64_t order = 0;
        if (const char* r = scanDecimal(skipBlanks(q, s_.e), s_.e, order)) {
            swap_ = order != 60;
            p = r;
            p = skipBalanced(s_, p, 2, sec);
            return;
        }
    }
    p = skipBalanced(s_, p, 1, sec);
}

void SectionReader::nodeSection(const char*& p, const Section& sec) {
    const bool bin = sec.index != 10;
    const Header h = readHeader(p, sec, "(zone-id first-index last-index type [ND])");
    if (h.n < 4 || h.n > 5)
        s_.fail(sec.at, "the header of the node " + sectionName(s_, sec) + " has " + str(h.n) +
                            " numbers; expected (zone-id first-index last-index type [ND])");
    const auto zone = static_cast<std::int64_t>(h.v[0]);
    const auto first = static_cast<std::int64_t>(h.v[1]);
    const auto last = static_cast<std::int64_t>(h.v[2]);
    const int nd =
        h.n == 5 ? static_cast<int>(std::min<std::uint64_t>(h.v[4], 99)) : (dim != 0 ? dim : 3);
    if (h.v[0] > kMaxLabel || h.v[1] > kMaxLabel || h.v[2] > kMaxLabel)
        s_.fail(sec.at,
                "node indices beyond tsfsl's 32-bit label width (at most " + str(kMaxLabel) + ")");
    if (zone == 0) {
        if (nodesDecl_)
            s_.fail(sec.at,
                    "the node total is declared twice (first at " + s_.where(nodesDecl_->at) + ")");
        if (first != 1 && !(first == 0 && last == 0))
            s_.fail(sec.at, "the node total declaration (10 (0 first last ...)) starts at " +
                                idx(first) + "; expected 1");
        // Every node takes at least ND numbers of two bytes (digit and blank) in the file.
        const std::int64_t maxNodes = (s_.e - s_.b) / (2 * std::max(nd, 2));
        if (last > maxNodes)
            s_.fail(sec.at, "the file declares " + str(last) + " nodes, more than its " +
                                str(s_.e - s_.b) + " bytes can hold (at most " + str(maxNodes) +
                                ")");
        nodesDecl_ = Declaration{last, sec.at};
        expectChar(s_, p, ')', "')' closing the node total declaration");
        return;
    }
    if (nd != 2 && nd != 3)
        s_.fail(sec.at, "the node " + sectionName(s_, sec) + " has ND = " + str(nd) +
                            "; expected 2 or 3 coordinates per node");
    if (dim == 0) setDimension(nd, sec.at);
    if (nd != dim)
        s_.fail(sec.at, "the node " + sectionName(s_, sec) + " has " + str(nd) +
                            " coordinates per node but the mesh is " + str(dim) + "D (from " +
                            s_.where(dimAt_) + ")");
    if (first >= 1 && last == first - 1) { // an empty zone: nothing to read
        skipEmpty(p, sec);
        return;
    }
    if (first < 1 || last < first)
        s_.fail(sec.at, "the node " + sectionName(s_, sec) + " covers nodes " + idx(first) +
                            " to " + idx(last) + "; expected 1 <= first <= last");
    if (nodesDecl_ && last > nodesDecl_->total)
        s_.fail(sec.at, "the node " + sectionName(s_, sec) + " covers nodes " + idx(first) +
                            " to " + idx(last) + " but the file declares " +
                            str(nodesDecl_->total) + " nodes (at " + s_.where(nodesDecl_->at) +
                            ")");
    const std::int64_t count = last - first + 1;
    const int width = sec.index == 2010 ? 4 : 8;
    const std::int64_t minBytes = bin ? nd * width : 2 * nd;
    if (count > (s_.e - p) / minBytes)
        s_.fail(sec.at, "the node " + sectionName(s_, sec) + " claims " + str(count) +
                            " nodes, more than the " + str(s_.e - p) +
                            " bytes left in the file can hold (is it truncated?)");
    // Undeclared, the nodes up to `last` must all be in the file somewhere.
    if (!nodesDecl_ && last > (s_.e - s_.b) / (2 * nd))
        s_.fail(sec.at, "the node " + sectionName(s_, sec) + " ends at node " + idx(last) +
                            ", more nodes than the file's " + str(s_.e - s_.b) + " bytes can hold");
    nodeRanges_.push_back({first, last, sec.at});
    p = skipBlanks(p, s_.e);
    if (p == s_.e || *p != '(')
        s_.fail(p, "expected '(' opening the data of the node " + sectionName(s_, sec) +
                       ", found " + s_.describe(p));
    ++p;
    const auto n = static_cast<std::size_t>(count);
    const auto ndz = static_cast<std::size_t>(nd);
    if (points_.empty() && nodesDecl_)
        reserveHugePages(points_, static_cast<std::size_t>(nodesDecl_->total));
    // Room for nodes first..last; a section continuing the ones before is appended instead.
    const bool append = points_.size() == static_cast<std::size_t>(first - 1);
    auto place = [&]() {
        if (points_.size() < static_cast<std::size_t>(last))
            points_.resize(static_cast<std::size_t>(last));
        return points_.data() + (first - 1);
    };
    if (bin) {
        markBinary(p);
        const std::size_t bytes = n * ndz * static_cast<std::size_t>(width);
        if (bytes > static_cast<std::size_t>(s_.e - p))
            s_.failByte(
                p, "binary data of " + str(count) + " nodes (" + str(nd) + " x " + str(width) +
                       " bytes each, " + str(static_cast<std::int64_t>(bytes)) +
                       " bytes) run past the end of the file (" + str(s_.e - p) + " bytes left)");
        const char* data = p;
        const bool swap = swap_;
        Vec3* out = place();
        auto decode = [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                const char* q = data + i * ndz * static_cast<std::size_t>(width);
                double c[3] = {0, 0, 0};
                for (std::size_t k = 0; k < ndz; ++k)
                    c[k] = loadFloat(q + k * static_cast<std::size_t>(width),
                                     static_cast<std::size_t>(width), swap);
                out[i] = Vec3{c[0], c[1], c[2]};
            }
        };
        if (bytes >= kChunkBytes)
            oneapi::tbb::parallel_for(oneapi::tbb::blocked_range<std::size_t>(0, n),
                                      [&](const auto& r) { decode(r.begin(), r.end()); });
        else
            decode(0, n);
        p = endBinary(p + bytes, sec, bytes, data,
                      str(count) + " nodes of " + str(nd) + " x " + str(width) + " bytes");
        return;
    }

    // ASCII: numbers up to the ')' closing the data. Whole nodes starting before `stop` (the
    // last may run past it), at most maxNodes.
    const char* e = s_.e;
    auto readNodes = [&](const char* q, const char* stop, std::vector<Vec3>& out,
                         std::size_t maxNodes, bool exact) -> StretchEnd {
        for (;;) {
            const char* r0 = skipBlanks(q, e);
            if (r0 >= stop) return {q, false};
            if (*r0 == ')') return {r0, true};
            q = r0;
            if (out.size() == maxNodes) [[unlikely]]
                s_.fail(q, "the node " + sectionName(s_, sec) + " holds more than its " +
                               str(count) + " nodes (" + idx(first) + " to " + idx(last) +
                               "): expected ')', found " + s_.describe(q));
            double c[3] = {0, 0, 0};
            for (std::size_t k = 0; k < ndz; ++k) {
                q = skipBlanks(q, e);
                const char* r = scanDouble(q, e, c[k]);
                if (!r) [[unlikely]] {
                    const std::string node =
                        exact ? "node " + idx(first + static_cast<std::int64_t>(out.size()))
                              : std::string("a node");
                    const std::string coordinate =
                        "coordinate " + str(static_cast<std::int64_t>(k) + 1) + " of " + str(nd);
                    if (q != e && *q == ')')
                        s_.fail(q, "the node " + sectionName(s_, sec) + " ends inside " + node +
                                       ": expected " + coordinate + ", found ')'");
                    s_.fail(q, "expected " + coordinate + " of " + node + " (a number), found " +
                                   s_.describe(q));
                }
                q = r;
            }
            out.push_back(Vec3{c[0], c[1], c[2]});
        }
    };
    // Parallel chunks go in file order to the end of points_ (or into place); on doubt the
    // section is read again on one thread.
    std::size_t stored = 0;
    auto takeNodes = [&](const std::vector<Vec3>& part) {
        if (stored + part.size() > n) return false;
        if (append)
            points_.insert(points_.end(), part.begin(), part.end());
        else
            std::copy(part.begin(), part.end(), place() + stored);
        stored += part.size();
        return true;
    };
    const char* dataEnd = nullptr;
    // A node takes some 8 bytes per coordinate or more.
    const std::size_t estimate = n * ndz * 8;
    if (estimate > kParallelBytes) {
        nodePool_.resize(waveWidth());
        const std::size_t chunk = chunkBytes(estimate);
        dataEnd = parseInWaves(
            p, e, chunk, nodePool_,
            [&](const char* from, const char* stop, std::vector<Vec3>& part) {
                part.reserve(chunk / 24 + 16);
                return readNodes(from, stop, part, n, false);
            },
            takeNodes);
        if (!dataEnd || stored != n) {
            dataEnd = nullptr;
            if (append) points_.resize(static_cast<std::size_t>(first - 1));
            stored = 0;
        }
    }
    if (!dataEnd) {
        std::vector<Vec3> all;
        all.reserve(std::min(n, static_cast<std::size_t>(e - p) / 4));
        const StretchEnd r = readNodes(p, e, all, n, true);
        if (all.size() < n) {
            const char* q = skipBlanks(r.at, e);
            s_.fail(q, "the node " + sectionName(s_, sec) + " ends after " +
                           str(static_cast<std::int64_t>(all.size())) + " nodes (found " +
                           s_.describe(q) + "); its header gives " + str(count) + " (nodes " +
                           idx(first) + " to " + idx(last) + ")");
        }
        takeNodes(all);
        dataEnd = r.at;
    }
    p = dataEnd;
    expectChar(s_, p, ')', "')' closing the data of the node", &sec);
    expectChar(s_, p, ')', "')' closing the node", &sec);
}

// The checks a cell or face zone's header must pass: a range 1 <= first <= last within the
// declared total, and a zone id that no other cell or face zone has.
void SectionReader::checkZoneHeader(const Section& sec, const std::string& kind, std::int64_t zone,
                                    std::int64_t first, std::int64_t last,
                                    const std::optional<Declaration>& decl) {
    // (messages are built only on failure: naming a place counts lines from the file's start)
    const auto range = [&] {
        return "the " + kind + " " + sectionName(s_, sec) + " covers " + kind + "s " + idx(first) +
               " to " + idx(last);
    };
    if (first < 1 || last < first) s_.fail(sec.at, range() + "; expected 1 <= first <= last");
    if (decl && last > decl->total)
        s_.fail(sec.at, range() + " but the file declares " + str(decl->total) + " " + kind +
                            "s (at " + s_.where(decl->at) + ")");
    const auto check = [&](const auto& zones, const std::string& zonesKind) {
        for (const auto& z : zones) {
            if (z.id != zone) continue;
            if (zonesKind == kind)
                s_.fail(sec.at, kind + " zone " + str(zone) + " is defined twice (first at " +
                                    s_.where(z.at) + ")");
            s_.fail(sec.at, "zone id " + str(zone) + " names both a " + zonesKind + " zone (at " +
                                s_.where(z.at) + ") and this " + kind + " zone");
        }
    };
    check(cellZones_, std::string("cell"));
    check(faceZones_, std::string("face"));
}

void SectionReader::cellSection(const char*& p, const Section& sec) {
    const bool bin = sec.index != 12;
    const Header h = readHeader(p, sec, "(zone-id first-index last-index type [element-type])");
    if (h.n < 4 || h.n > 5)
        s_.fail(sec.at, "the header of the cell " + sectionName(s_, sec) + " has " + str(h.n) +
                            " numbers; expected (zone-id first-index last-index type "
                            "[element-type])");
    if (h.v[0] > kMaxLabel || h.v[1] > kMaxLabel || h.v[2] > kMaxLabel)
        s_.fail(sec.at,
                "cell indices beyond tsfsl's 32-bit label width (at most " + str(kMaxLabel) + ")");
    const auto zone = static_cast<std::int64_t>(h.v[0]);
    const auto first = static_cast<std::int64_t>(h.v[1]);
    const auto last = static_cast<std::int64_t>(h.v[2]);
    if (zone == 0) {
        if (cellsDecl_)
            s_.fail(sec.at,
                    "the cell total is declared twice (first at " + s_.where(cellsDecl_->at) + ")");
        if (first != 1 && !(first == 0 && last == 0))
            s_.fail(sec.at, "the cell total declaration (12 (0 first last ...)) starts at " +
                                idx(first) + "; expected 1");
        cellsDecl_ = Declaration{last, sec.at}; // checked against the faces at the end
        expectChar(s_, p, ')', "')' closing the cell total declaration");
        return;
    }
    if (first >= 1 && last == first - 1) { // an empty zone: nothing to read
        skipEmpty(p, sec);
        return;
    }
    checkZoneHeader(sec, "cell", zone, first, last, cellsDecl_);
    cellZones_.push_back({zone, first, last, sec.at});
    const std::int64_t count = last - first + 1;
    const bool mixed = h.n == 5 && h.v[4] == 0;
    if (h.n == 5 && h.v[4] > 7)
        s_.fail(sec.at, "cell element type " + str(static_cast<std::int64_t>(h.v[4])) +
                            " is unknown; expected 0 (mixed) or 1 to 7");
    p = skipBlanks(p, s_.e);
    if (bin) {
        // Body: ( [count types if mixed] ) End of Binary Section NNNN) -- the parentheses may
        // be missing when there is no data.
        markBinary(p);
        if (p != s_.e && *p == '(') {
            const char* data = p + 1;
            if (!mixed) {
                p = endBinary(data, sec, 0, data, "the cells of a zone with one element type");
                return;
            }
            for (int width : {4, 8}) {
                const std::size_t bytes =
                    static_cast<std::size_t>(count) * static_cast<std::size_t>(width);
                if (bytes > static_cast<std::size_t>(s_.e - data)) {
                    if (width == 8) break;
                    s_.failByte(data, "binary cell types of " + str(count) + " cells (" +
                                          str(static_cast<std::int64_t>(bytes)) +
                                          " bytes) run past the end of the file");
                }
                if (const char* q = binaryTrailer(data + bytes, s_.e, sec.index)) {
                    for (std::int64_t i = 0; i < count; ++i) {
                        const char* at = data + i * width;
                        const std::int64_t t = loadInt(at, static_cast<std::size_t>(width), swap_);
                        if (t < 1 || t > 7)
                            s_.failByte(at, "cell " + idx(first + i) + " has element type " +
                                                str(t) + "; expected 1 to 7");
                    }
                    p = q;
                    return;
                }
            }
            p = endBinary(data + count * 4, sec, static_cast<std::size_t>(count) * 4, data,
                          str(count) + " cell types of 4 bytes");
            return;
        }
        // No parentheses: "End of Binary Section NNNN)" directly.
        if (mixed)
            s_.fail(p, "expected '(' opening the cell types of the mixed cell " +
                           sectionName(s_, sec) + ", found " + s_.describe(p));
        const std::string want = std::string(kBinaryEnd);
        if (static_cast<std::size_t>(s_.e - p) < want.size() ||
            std::string_view(p, want.size()) != want)
            s_.fail(p, "expected '(' or '" + want + "' in the cell " + sectionName(s_, sec) +
                           ", found " + s_.describe(p));
        std::uint64_t v = 0;
        const char* q = scanDecimal(skipBlanks(p + want.size(), s_.e), s_.e, v);
        if (!q || v != static_cast<std::uint64_t>(sec.index))
            s_.fail(p, "expected '" + want + " " + str(sec.index) + ")'");
        p = q;
        expectChar(s_, p, ')', "')' closing the cell", &sec);
        return;
    }
    if (p != s_.e && *p == '(') {
        ++p;
        if (mixed) {
            // One element type per cell, 1 to 7.
            for (std::int64_t i = 0; i < count; ++i) {
                p = skipBlanks(p, s_.e);
                const char* at = p;
                std::uint64_t t = 0;
                const char* q = scanHex(p, s_.e, t);
                if (!q) {
                    if (p != s_.e && *p == ')')
                        s_.fail(p, "the cell " + sectionName(s_, sec) + " lists " + str(i) +
                                       " element types; expected " + str(count) + " (cells " +
                                       idx(first) + " to " + idx(last) + ")");
                    s_.fail(p, "expected the element type of cell " + idx(first + i) + ", found " +
                                   s_.describe(p));
                }
                if (t < 1 || t > 7)
                    s_.fail(at, "cell " + idx(first + i) + " has element type " +
                                    str(static_cast<std::int64_t>(t)) + "; expected 1 to 7");
                p = q;
            }
            expectChar(s_, p, ')', "')' after the element types", &sec);
        } else {
            p = skipBalanced(s_, p, 1, sec);
        }
    }
    // foamMeshToFluent writes an empty list after the cell types: "(12 (...)( types )())".
    for (;;) {
        p = skipBlanks(p, s_.e);
        if (p == s_.e || *p != '(') break;
        p = skipBalanced(s_, p + 1, 1, sec);
    }
    expectChar(s_, p, ')', "')' closing the cell", &sec);
}

void SectionReader::faceSection(const char*& p, const Section& sec) {
    const bool bin = sec.index != 13;
    const Header h = readHeader(p, sec, "(zone-id first-index last-index bc-type face-type)");
    if (h.v[0] > kMaxLabel || h.v[1] > kMaxLabel || h.v[2] > kMaxLabel)
        s_.fail(sec.at,
                "face indices beyond tsfsl's 32-bit label width (at most " + str(kMaxLabel) + ")");
    const auto zone = static_cast<std::int64_t>(h.v[0]);
    const auto first = static_cast<std::int64_t>(h.v[1]);
    const auto last = static_cast<std::int64_t>(h.v[2]);
    if (zone == 0) {
        if (h.n < 3 || h.n > 5)
            s_.fail(sec.at, "the face total declaration has " + str(h.n) +
                                " numbers; expected (0 1 total bc-type [face-type])");
        if (facesDecl_)
            s_.fail(sec.at,
                    "the face total is declared twice (first at " + s_.where(facesDecl_->at) + ")");
        if (first != 1 && !(first == 0 && last == 0))
            s_.fail(sec.at, "the face total declaration (13 (0 first last ...)) starts at " +
                                idx(first) + "; expected 1");
        // A face takes at least three numbers (two nodes, a cell) of two bytes each.
        const std::int64_t maxFaces = (s_.e - s_.b) / 6;
        if (last > maxFaces)
            s_.fail(sec.at, "the file declares " + str(last) + " faces, more than its " +
                                str(s_.e - s_.b) + " bytes can hold (at most " + str(maxFaces) +
                                ")");
        facesDecl_ = Declaration{last, sec.at};
        expectChar(s_, p, ')', "')' closing the face total declaration");
        return;
    }
    if (h.n != 5)
        s_.fail(sec.at, "the header of the face " + sectionName(s_, sec) + " has " + str(h.n) +
                            " numbers; expected (zone-id first-index last-index bc-type "
                            "face-type)");
    const auto faceType = static_cast<std::int64_t>(h.v[4]);
    if (faceType != 0 && (faceType < 2 || faceType > 5))
        s_.fail(sec.at, "face type " + str(faceType) + " of the face " + sectionName(s_, sec) +
                            " is unknown; expected 0 (mixed), 2 (linear), 3 (triangular), 4 "
                            "(quadrilateral) or 5 (polygonal)");
    if (dim == 0) setDimension(faceType == 2 ? 2 : 3, sec.at);
    if (dim == 3 && faceType == 2)
        s_.fail(sec.at, "the face " + sectionName(s_, sec) +
                            " holds 2-node (linear) faces, which only 2D meshes have, but the "
                            "mesh is 3D (from " +
                            s_.where(dimAt_) + ")");
    if (dim == 2 && (faceType == 3 || faceType == 4))
        s_.fail(sec.at, "the face " + sectionName(s_, sec) + " holds " + str(faceType) +
                            "-node faces but the mesh is 2D (from " + s_.where(dimAt_) +
                            "); expected 2-node faces");
    if (first >= 1 && last == first - 1) { // an empty zone: nothing to read
        skipEmpty(p, sec);
        return;
    }
    checkZoneHeader(sec, "face", zone, first, last, facesDecl_);
    const std::int64_t count = last - first + 1;
    const int fixedN = (faceType == 0 || faceType == 5) ? 0 : static_cast<int>(faceType);
    // Smallest record: its numbers (count, nodes, two cells) of two bytes, or four in binary.
    const std::int64_t numbers = fixedN ? fixedN + 2 : (dim == 2 ? 5 : 6);
    if (count > (s_.e - p) / (numbers * (bin ? 4 : 2)))
        s_.fail(sec.at, "the face " + sectionName(s_, sec) + " claims " + str(count) +
                            " faces, more than the " + str(s_.e - p) +
                            " bytes left in the file can hold (is it truncated?)");
    FaceZone fz;
    fz.id = zone, fz.first = first, fz.last = last, fz.at = sec.at;
    fz.bc = static_cast<int>(std::min<std::uint64_t>(h.v[3], 1u << 30));
    faceZones_.push_back(fz);
    facesSeen_ = true;

    FaceCtx ctx;
    ctx.s = &s_;
    ctx.zone = &faceZones_.back();
    ctx.fixedN = fixedN;
    ctx.dim = dim;
    ctx.nodeLimit = nodesDecl_ ? static_cast<std::uint64_t>(nodesDecl_->total)
                               : static_cast<std::uint64_t>(kMaxLabel);
    ctx.cellLimit = cellsDecl_ ? static_cast<std::uint64_t>(cellsDecl_->total)
                               : static_cast<std::uint64_t>(kMaxLabel);
    ctx.firstIndex = first;
    ctx.exactIndex = true;

    p = skipBlanks(p, s_.e);
    if (p == s_.e || *p != '(')
        s_.fail(p, "expected '(' opening the data of the face " + sectionName(s_, sec) +
                       ", found " + s_.describe(p));
    ++p;
    FaceZone& z = faceZones_.back();
    z.begin = store_.size();
    z.binary = bin;
    if (bin) {
        markBinary(p);
        const char* data = p;
        std::exception_ptr narrowError;
        FaceChunk chunk;
        for (int width : {4, 8}) {
            chunk.clear();
            if (fixedN) {
                const auto ints =
                    static_cast<std::uint64_t>(count) * static_cast<std::uint64_t>(fixedN + 2);
                if (ints >
                    static_cast<std::uint64_t>(s_.e - data) / static_cast<std::uint64_t>(width)) {
                    if (width == 8) break;
                    s_.failByte(data, "binary data of the " + str(count) + " faces (" +
                                          str(static_cast<std::int64_t>(ints)) +
                                          " integers of 4 bytes) run past the end of the file (" +
                                          str(s_.e - data) + " bytes left)");
                }
                if (!binaryTrailer(data + ints * static_cast<std::uint64_t>(width), s_.e,
                                   sec.index)) {
                    if (width == 8) break;
                    continue;
                }
                chunk.sizes.reserve(static_cast<std::size_t>(count));
                chunk.verts.reserve(static_cast<std::size_t>(count) *
                                    static_cast<std::size_t>(fixedN));
            }
            try {
                const char* q = parseBinaryFaces(ctx, data, count, width, swap_, chunk);
                if (const char* r = binaryTrailer(q, s_.e, sec.index)) {
                    store_.append(chunk, z);
                    z.end = store_.size();
                    p = r;
                    return;
                }
                if (width == 4)
                    narrowError = std::make_exception_ptr(ImportError::atByte(
                        s_.file, s_.offset(data),
                        "binary " + sectionName(s_, sec) + " has the wrong length: its " +
                            str(count) + " faces end at byte " + str(s_.offset(q)) +
                            ", which is not followed by ')' and '" + std::string(kBinaryEnd) + " " +
                            str(sec.index) + ")'"));
            } catch (const ImportError&) {
                if (width == 4) narrowError = std::current_exception();
            }
        }
        if (narrowError) std::rethrow_exception(narrowError);
        const std::size_t bytes =
            static_cast<std::size_t>(count) * static_cast<std::size_t>(fixedN + 2) * 4;
        endBinary(data + bytes, sec, bytes, data,
                  str(count) + " faces of " + str(fixedN + 2) + " integers of 4 bytes");
        return; // not reached: endBinary fails
    }

    // ASCII: records up to the ')' closing the data.
    // A record takes some 4 bytes per number or more.
    const std::size_t estimate =
        static_cast<std::size_t>(count) * static_cast<std::size_t>(fixedN ? fixedN + 2 : 7) * 4;
    // Room for the faces (a vertex takes 2 bytes at least, more than 4 in all but tiny meshes).
    store_.reserveMore(static_cast<std::size_t>(count),
                       fixedN ? static_cast<std::size_t>(count) * static_cast<std::size_t>(fixedN)
                              : std::min(estimate, static_cast<std::size_t>(s_.e - p)) / 4,
                       facesDecl_ ? static_cast<std::size_t>(facesDecl_->total) : 0);
    const char* dataEnd = nullptr;
    if (estimate > kParallelBytes) {
        FaceCtx pctx = ctx;
        pctx.exactIndex = false;
        facePool_.resize(waveWidth());
        dataEnd = parseInWaves(
            p, s_.e, chunkBytes(estimate), facePool_,
            [&](const char* from, const char* stop, FaceChunk& part) {
                return parseFaceRecords(pctx, from, stop, count, part);
            },
            [&](const FaceChunk& part) {
                if (store_.size() - z.begin + part.sizes.size() > static_cast<std::size_t>(count))
                    return false;
                store_.append(part, z);
                return true;
            });
        if (!dataEnd || store_.size() - z.begin != static_cast<std::size_t>(count)) {
            dataEnd = nullptr;
            store_.truncate(z.begin);
            z.resetStats();
        }
    }
    if (!dataEnd) {
        FaceChunk chunk;
        const std::size_t guess =
            std::min(static_cast<std::size_t>(count), static_cast<std::size_t>(s_.e - p) / 8);
        chunk.sizes.reserve(guess);
        chunk.c0.reserve(guess);
        chunk.c1.reserve(guess);
        chunk.verts.reserve(guess * static_cast<std::size_t>(fixedN ? fixedN : 4));
        const StretchEnd r = parseFaceRecords(ctx, p, s_.e, count, chunk);
        const auto got = static_cast<std::int64_t>(chunk.sizes.size());
        if (got < count) {
            const char* q = skipBlanks(r.at, s_.e);
            s_.fail(q, "the face " + sectionName(s_, sec) + " ends after " + str(got) +
                           " faces (found " + s_.describe(q) + "); its header gives " + str(count) +
                           " (faces " + idx(first) + " to " + idx(last) + ")");
        }
        store_.append(chunk, z);
        dataEnd = r.at;
    }
    z.end = store_.size();
    p = dataEnd;
    expectChar(s_, p, ')', "')' closing the data of the face", &sec);
    expectChar(s_, p, ')', "')' closing the face", &sec);
}

void SectionReader::zoneSection(const char*& p, const Section& sec) {
    // (39 (id type name ...) (...)) or (45 (id type name)()): the id is decimal.
    expectChar(s_, p, '(', "'(' opening (zone-id zone-type zone-name)", &sec);
    p = skipBlanks(p, s_.e);
    const char* at = p;
    const std::uint64_t id = readDecimal(s_, p, "the zone id");
    auto word = [&](const char* what) {
        p = skipBlanks(p, s_.e);
        if (p != s_.e && *p == '"') return std::string(readString(s_, p));
        const char* b = p;
        while (p != s_.e && !isDelim(*p))
            ++p;
        if (p == b)
            s_.fail(p, "expected the zone " + std::string(what) + ", found " + s_.describe(p));
        return std::string(b, p);
    };
    ZoneName z;
    z.id = static_cast<std::int64_t>(id);
    z.type = word("type");
    z.name = word("name");
    z.at = at;
    for (const ZoneName& o : names_)
        if (o.id == z.id)
            s_.fail(at, "zone " + str(z.id) + " is named twice (first at " + s_.where(o.at) + ")");
    names_.push_back(std::move(z));
    p = skipBalanced(s_, p, 2, sec);
}

} // namespace tsfsl::detail::fluent
