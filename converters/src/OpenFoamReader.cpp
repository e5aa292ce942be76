// OpenFOAM polyMesh importer (see OpenFoamReader.hpp).
//
// Plan: open every mesh file (mapped, or inflated from .gz), parse its header and first list size,
// and cross-check those sizes and the boundary patches before anything big is allocated. Then
// points, faces, owner and neighbour are parsed concurrently (one task per file), each checking
// its labels as it goes, and finally the fields of the chosen time directory (one task each).
#include "tsfsl/converters/OpenFoamReader.hpp"

#include "ByteOrder.hpp"
#include "FileBuffer.hpp"
#include "FoamTokenizer.hpp"
#include "NumberText.hpp"
#include "tsfsl/converters/FoamDimensions.hpp"
#include "tsfsl/converters/ImportError.hpp"
#include "tsfsl/mesh/HugePages.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstring>
#include <exception>
#include <functional>
#include <memory>
#include <oneapi/tbb/task_group.h>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace tsfsl {

namespace fs = std::filesystem;
using detail::FileBuffer;
using detail::FoamHeader;
using detail::FoamTokenizer;
using detail::loadFloat;
using detail::loadInt;
using detail::loadRaw;

namespace {

constexpr std::size_t kReleaseEvery = 1 << 16; // items between FileBuffer::release() calls

using detail::str;

// One input file: its bytes, a tokenizer over them and its parsed header.
struct Source {
    explicit Source(FileBuffer b)
        : buf(std::move(b)), tok(buf.data(), buf.size(), buf.path()), hdr(tok.readHeader()) {}

    FileBuffer buf;
    FoamTokenizer tok;
    FoamHeader hdr;

    [[nodiscard]] std::size_t offsetOf(const char* p) const {
        return static_cast<std::size_t>(p - buf.data());
    }
};

std::unique_ptr<Source> openSource(const fs::path& path) {
    return std::make_unique<Source>(FileBuffer::require(path));
}

void expectClass(const Source& s, std::initializer_list<std::string_view> classes) {
    for (std::string_view c : classes)
        if (s.hdr.foamClass == c) return;
    std::string want;
    for (std::string_view c : classes)
        want += (want.empty() ? "" : " or ") + std::string(c);
    throw ImportError::atLine(s.buf.path(), 1,
                              "expected a FoamFile of class " + want + ", found class '" +
                                  s.hdr.foamClass + "'");
}

// --- binary helpers ---------------------------------------------------------------------------

std::int64_t loadLabel(const char* p, const FoamHeader& h) {
    return loadInt(p, h.labelBytes(), h.swapBytes);
}
double loadScalar(const char* p, const FoamHeader& h) {
    return loadFloat(p, h.scalarBytes(), h.swapBytes);
}

// Rounds to the nearest float, as a single-precision build would hold the value. Out of line on
// purpose: GCC 12's SLP vectorizer was seen to drop this double -> float -> double round trip
// when inlined into the vector loop below (both -O2 and -O3).
[[gnu::noinline]] double roundToFloat(double v) {
    return static_cast<double>(static_cast<float>(v));
}

std::string labelArch(int bits) {
    return "label=" + std::to_string(bits);
}
std::string scalarArch(int bits) {
    return "scalar=" + std::to_string(bits);
}

// --- list framing -----------------------------------------------------------------------------

struct ListStart {
    std::int64_t count = 0;
    std::size_t countPos = 0;
    bool uniform = false; // ASCII `N{value}` form
};

// What one item of a binary list is made of: `labels` labels and `scalars` scalars, or (for
// lists of lists such as faceList) at least `minBytes` bytes.
struct BinaryItem {
    std::size_t labels = 0, scalars = 0, minBytes = 0;
};

// Reads a list size and checks it against the tsfsl label width and the bytes left in the file
// (each item needs at least `minBytesAscii` bytes in ASCII, its binary size in binary), so no
// caller ever sizes an allocation from an impossible count.
ListStart readListStart(Source& s, std::string_view noun, std::size_t minBytesAscii,
                        BinaryItem item, std::int64_t maxCount = kMaxLabel) {
    FoamTokenizer& tok = s.tok;
    ListStart ls;
    tok.skipSpace();
    ls.countPos = tok.pos();
    if (!tok.tryLabel(ls.count)) tok.failExpected("the size of the list of " + std::string(noun));
    if (ls.count < 0) tok.fail(ls.countPos, "negative list size " + str(ls.count));
    if (ls.count > maxCount)
        tok.fail(ls.countPos, "a list of " + str(ls.count) + " " + std::string(noun) +
                                  " is beyond tsfsl's 32-bit label width (at most " +
                                  str(maxCount) + ")");
    if (!s.hdr.binary && tok.peek() == '{') {
        ls.uniform = true;
        return ls;
    }
    const FoamHeader& h = s.hdr;
    if (!h.binary) {
        tok.checkCountFits(ls.count, minBytesAscii, noun, ls.countPos);
    } else if (item.minBytes != 0) {
        tok.checkCountFits(ls.count, item.minBytes, noun, ls.countPos);
    } else {
        const std::size_t bytes = item.labels * h.labelBytes() + item.scalars * h.scalarBytes();
        const std::size_t alt =
            item.labels * (12 - h.labelBytes()) + item.scalars * (12 - h.scalarBytes());
        const std::string arch = item.labels ? labelArch(h.labelBits) : scalarArch(h.scalarBits);
        const std::string altArch =
            item.labels ? labelArch(96 - h.labelBits) : scalarArch(96 - h.scalarBits);
        tok.checkBinaryFits(ls.count, bytes, noun, arch, item.labels && item.scalars ? 0 : alt,
                            altArch, ls.countPos);
    }
    return ls;
}

[[noreturn]] void missingItem(FoamTokenizer& tok, std::int64_t i, const ListStart& ls,
                              std::string_view noun, std::string_view item) {
    if (tok.peek() == ')')
        tok.failHere("the list of " + str(ls.count) + " " + std::string(noun) + " ends after " +
                     str(i) + " entries (its size says " + str(ls.count) + ")");
    tok.failExpected(std::string(item) + " " + str(i) + " of " + str(ls.count));
}

void closeList(FoamTokenizer& tok, const ListStart& ls, std::string_view noun) {
    if (!tok.tryChar(')'))
        tok.failExpected("')' closing the list of " + str(ls.count) + " " + std::string(noun));
}

void openList(FoamTokenizer& tok, const ListStart& ls, std::string_view noun) {
    if (!tok.tryChar('('))
        tok.failExpected("'(' opening the list of " + str(ls.count) + " " + std::string(noun));
}

// A uniform list `N{value}` (OpenFOAM's form for N equal items): its length is checked against
// what the mesh allows before anything is filled, since it costs the file no bytes.
void openUniformList(FoamTokenizer& tok, const ListStart& ls, std::string_view noun,
                     std::int64_t maxUniform) {
    if (ls.count > maxUniform)
        tok.fail(ls.countPos, "uniform list of " + str(ls.count) + " " + std::string(noun) +
                                  " is longer than the mesh allows (at most " + str(maxUniform) +
                                  ")");
    tok.expectChar('{', "'{'");
}

void closeUniformList(FoamTokenizer& tok, std::string_view noun) {
    tok.expectChar('}', "'}' closing the uniform list of " + std::string(noun));
}

// Reads the `count` labels of a list whose size was just read into out[0, count). `valid(v)`
// accepts a value; `describe(i, v)` words the problem with one it rejects.
template <class T, class Valid, class Describe>
void readLabels(Source& s, const ListStart& ls, std::string_view noun, std::string_view item,
                std::int64_t maxUniform, T* out, Valid&& valid, Describe&& describe,
                std::int64_t maxValue = kMaxLabel) {
    FoamTokenizer& tok = s.tok;
    const FoamHeader& h = s.hdr;
    auto check = [&](std::int64_t v, std::int64_t i, std::size_t at) {
        if (v > maxValue) [[unlikely]]
            tok.fail(at, std::string(item) + " " + str(i) + " is " + str(v) +
                             ", beyond tsfsl's 32-bit label width (at most " + str(maxValue) + ")");
        if (!valid(v)) [[unlikely]]
            tok.fail(at, describe(i, v));
    };
    const auto n = static_cast<std::size_t>(ls.count);
    if (ls.uniform) {
        openUniformList(tok, ls, noun, maxUniform);
        tok.skipSpace();
        const std::size_t at = tok.pos();
        std::int64_t v = 0;
        if (!tok.tryLabel(v))
            tok.failExpected("the value of the uniform list of " + std::string(noun));
        check(v, 0, at);
        std::fill(out, out + n, static_cast<T>(v));
        closeUniformList(tok, noun);
        return;
    }
    if (!h.binary) {
        openList(tok, ls, noun);
        const char* e = tok.dataEnd();
        for (std::size_t i = 0; i < n; ++i) {
            // Fast path: a plain non-negative label; anything else goes through the tokenizer.
            const char* p = detail::skipBlanks(tok.cursor(), e);
            std::uint64_t u;
            if (const char* q = detail::scanUnsigned(p, e, u, detail::kFoamDelim)) [[likely]] {
                check(static_cast<std::int64_t>(u), static_cast<std::int64_t>(i), s.offsetOf(p));
                out[i] = static_cast<T>(u);
                tok.setCursor(q);
            } else {
                tok.setCursor(p);
                tok.skipSpace();
                const std::size_t at = tok.pos();
                std::int64_t v;
                if (!tok.tryLabel(v)) [[unlikely]]
                    missingItem(tok, static_cast<std::int64_t>(i), ls, noun, item);
                check(v, static_cast<std::int64_t>(i), at);
                out[i] = static_cast<T>(v);
            }
            if (i % kReleaseEvery == 0) s.buf.release(tok.pos());
        }
        closeList(tok, ls, noun);
        return;
    }
    const std::size_t lb = h.labelBytes();
    const char* block = tok.readBinaryBlock(ls.count, lb, noun, labelArch(h.labelBits),
                                            lb == 4 ? 8 : 4, labelArch(lb == 4 ? 64 : 32));
    const std::size_t base = s.offsetOf(block);
    // In slices, so the mapped pages behind can be released as we go.
    for (std::size_t b = 0; b < n; b += kReleaseEvery) {
        const std::size_t e = std::min(n, b + kReleaseEvery);
        if (lb == 4) {
            for (std::size_t i = b; i < e; ++i) {
                const std::int64_t v = loadRaw<std::int32_t>(block + 4 * i, h.swapBytes);
                check(v, static_cast<std::int64_t>(i), base + 4 * i);
                out[i] = static_cast<T>(v);
            }
        } else {
            for (std::size_t i = b; i < e; ++i) {
                const std::int64_t v = loadRaw<std::int64_t>(block + 8 * i, h.swapBytes);
                check(v, static_cast<std::int64_t>(i), base + 8 * i);
                out[i] = static_cast<T>(v);
            }
        }
        s.buf.release(base + e * lb);
    }
}

// Reads `count` vectors (3 scalars in brackets in ASCII) and hands each to store(i, x, y, z).
template <class Store>
void readVectors(Source& s, const ListStart& ls, std::string_view noun, std::string_view item,
                 std::int64_t maxUniform, Store&& store) {
    FoamTokenizer& tok = s.tok;
    const FoamHeader& h = s.hdr;
    const bool single = h.scalarBits == 32;
    const auto n = static_cast<std::size_t>(ls.count);
    auto component = [&](double& v, std::size_t i, const char* name) {
        if (!tok.tryScalar(v)) [[unlikely]]
            tok.failExpected("the " + std::string(name) + " component of " + std::string(item) +
                             " " + str(static_cast<std::int64_t>(i)) + " of " + str(ls.count));
        // An ASCII file of a single-precision build holds floats; keep exactly those.
        if (single) v = roundToFloat(v);
    };
    auto one = [&](std::size_t i) {
        double x, y, z;
        if (!tok.tryChar('(')) [[unlikely]]
            missingItem(tok, static_cast<std::int64_t>(i), ls, noun,
                        "'(' opening " + std::string(item));
        component(x, i, "x");
        component(y, i, "y");
        component(z, i, "z");
        if (!tok.tryChar(')')) [[unlikely]]
            tok.failExpected("')' closing " + std::string(item) + " " +
                             str(static_cast<std::int64_t>(i)) + " (3 components)");
        return std::array<double, 3>{x, y, z};
    };
    if (ls.uniform) {
        openUniformList(tok, ls, noun, maxUniform);
        const auto v = one(0);
        for (std::size_t i = 0; i < n; ++i)
            store(i, v[0], v[1], v[2]);
        closeUniformList(tok, noun);
        return;
    }
    if (!h.binary) {
        openList(tok, ls, noun);
        const char* e = tok.dataEnd();
        for (std::size_t i = 0; i < n; ++i) {
            // Fast path: "(x y z)" with plain numbers; anything else goes through the tokenizer.
            const char* p = detail::skipBlanks(tok.cursor(), e);
            double c[3];
            const char* q = p != e && *p == '(' ? p + 1 : nullptr;
            for (int k = 0; k < 3 && q; ++k)
                q = detail::scanDouble(detail::skipBlanks(q, e), e, c[k], detail::kFoamDelim);
            if (q) q = detail::skipBlanks(q, e);
            if (q && q != e && *q == ')') [[likely]] {
                if (single) {
                    c[0] = roundToFloat(c[0]);
                    c[1] = roundToFloat(c[1]);
                    c[2] = roundToFloat(c[2]);
                }
                store(i, c[0], c[1], c[2]);
                tok.setCursor(q + 1);
            } else {
                tok.setCursor(p);
                const auto v = one(i);
                store(i, v[0], v[1], v[2]);
            }
            if (i % kReleaseEvery == 0) s.buf.release(tok.pos());
        }
        closeList(tok, ls, noun);
        return;
    }
    const std::size_t sb = h.scalarBytes();
    const char* block = tok.readBinaryBlock(ls.count, 3 * sb, noun, scalarArch(h.scalarBits),
                                            3 * (sb == 8 ? 4 : 8), scalarArch(sb == 8 ? 32 : 64));
    for (std::size_t i = 0; i < n; ++i) {
        const char* p = block + 3 * sb * i;
        store(i, loadScalar(p, h), loadScalar(p + sb, h), loadScalar(p + 2 * sb, h));
        if (i % kReleaseEvery == 0) s.buf.release(s.offsetOf(p));
    }
    s.buf.release(s.offsetOf(block) + n * 3 * sb);
}

// Reads `count` scalars into out[0, count).
void readScalars(Source& s, const ListStart& ls, std::string_view noun, std::string_view item,
                 std::int64_t maxUniform, double* out) {
    FoamTokenizer& tok = s.tok;
    const FoamHeader& h = s.hdr;
    const bool single = h.scalarBits == 32;
    const auto n = static_cast<std::size_t>(ls.count);
    if (ls.uniform) {
        openUniformList(tok, ls, noun, maxUniform);
        double v = 0;
        if (!tok.tryScalar(v))
            tok.failExpected("the value of the uniform list of " + std::string(noun));
        if (single) v = roundToFloat(v);
        std::fill(out, out + n, v);
        closeUniformList(tok, noun);
        return;
    }
    if (!h.binary) {
        openList(tok, ls, noun);
        const char* e = tok.dataEnd();
        for (std::size_t i = 0; i < n; ++i) {
            double v;
            const char* p = detail::skipBlanks(tok.cursor(), e);
            if (const char* q = detail::scanDouble(p, e, v, detail::kFoamDelim)) [[likely]] {
                tok.setCursor(q);
            } else {
                tok.setCursor(p);
                if (!tok.tryScalar(v)) [[unlikely]]
                    missingItem(tok, static_cast<std::int64_t>(i), ls, noun, item);
            }
            out[i] = single ? roundToFloat(v) : v;
        }
        closeList(tok, ls, noun);
        return;
    }
    const std::size_t sb = h.scalarBytes();
    const char* block = tok.readBinaryBlock(ls.count, sb, noun, scalarArch(h.scalarBits),
                                            sb == 8 ? 4 : 8, scalarArch(sb == 8 ? 32 : 64));
    for (std::size_t i = 0; i < n; ++i)
        out[i] = loadScalar(block + sb * i, h);
}

// --- mesh files -------------------------------------------------------------------------------

// The number after `key:` in an owner note such as "nPoints:882  nCells:400 ...", if any.
std::optional<std::int64_t> noteValue(std::string_view note, std::string_view key) {
    std::size_t at = 0;
    while ((at = note.find(key, at)) != std::string_view::npos) {
        const bool startsWord = at == 0 || note[at - 1] == ' ' || note[at - 1] == '\t';
        at += key.size();
        if (!startsWord || at >= note.size() || note[at] != ':') continue;
        ++at;
        while (at < note.size() && note[at] == ' ')
            ++at;
        std::int64_t v = 0;
        const auto r = std::from_chars(note.data() + at, note.data() + note.size(), v);
        if (r.ec == std::errc()) return v;
        return std::nullopt;
    }
    return std::nullopt;
}

// Estimates the vertex references of an ASCII face list from its size in bytes, so the flat
// vertex array is allocated about once. Labels below nPoints have at most `digits` digits; most
// have that many, so (digits + separator - 1) bytes per label slightly over-estimates the count.
std::size_t estimateFaceVertices(std::size_t bytes, std::int64_t nFaces, std::int64_t nPoints) {
    int digits = 1;
    for (std::int64_t v = std::max<std::int64_t>(nPoints - 1, 0); v >= 10; v /= 10)
        ++digits;
    const std::size_t framing = static_cast<std::size_t>(nFaces) * 4; // "n(" ")" "\n"
    const std::size_t body = bytes > framing ? bytes - framing : 0;
    return std::min(body / static_cast<std::size_t>(std::max(digits, 2)), bytes / 2);
}

struct Faces {
    std::vector<Offset> offsets;
    std::vector<Label> vertices;
};

// faceList: ASCII `N( n(v0 v1 ...) ... )`, or binary `N( n(<raw>) ... )`.
void readFaceList(Source& s, const ListStart& ls, std::int64_t nPoints, Faces& f) {
    FoamTokenizer& tok = s.tok;
    const FoamHeader& h = s.hdr;
    const auto n = static_cast<std::size_t>(ls.count);
    const std::string noun = "faces";
    reserveHugePages(f.offsets, n + 1);
    f.offsets.push_back(0);
    // Binary: each face is its size as text plus at least "()" around its raw labels.
    reserveHugePages(
        f.vertices, h.binary ? (tok.remaining() - std::min(tok.remaining(), n * 4)) / h.labelBytes()
                             : estimateFaceVertices(tok.remaining(), ls.count, nPoints));
    if (ls.uniform) tok.failExpected("'(' opening the list of " + str(ls.count) + " faces");
    openList(tok, ls, noun);
    const std::size_t lb = h.labelBytes();
    const char* e = tok.dataEnd();
    const auto np = static_cast<std::uint64_t>(nPoints);
    for (std::size_t i = 0; i < n; ++i) {
        if (!h.binary) {
            // Fast path: "n(v0 v1 ...)" with plain labels in range, any whitespace between.
            const char* p = detail::skipBlanks(tok.cursor(), e);
            std::uint64_t nv;
            const char* q = detail::scanUnsigned(p, e, nv, detail::kFoamDelim);
            if (q && q != e && *q == '(' && nv <= static_cast<std::uint64_t>(e - q) / 2)
                [[likely]] {
                ++q;
                const std::size_t base = f.vertices.size();
                for (std::uint64_t j = 0; j < nv && q; ++j) {
                    std::uint64_t v;
                    q = detail::scanUnsigned(detail::skipBlanks(q, e), e, v, detail::kFoamDelim);
                    if (q && v < np)
                        f.vertices.push_back(static_cast<Label>(v));
                    else
                        q = nullptr;
                }
                if (q) q = detail::skipBlanks(q, e);
                if (q && q != e && *q == ')') [[likely]] {
                    tok.setCursor(q + 1);
                    f.offsets.push_back(static_cast<Offset>(f.vertices.size()));
                    if (i % kReleaseEvery == 0) s.buf.release(s.offsetOf(p));
                    continue;
                }
                f.vertices.resize(base);
            }
            tok.setCursor(p);
        }
        tok.skipSpace();
        const std::size_t sizeAt = tok.pos();
        std::int64_t nv;
        if (!tok.tryLabel(nv)) [[unlikely]]
            missingItem(tok, static_cast<std::int64_t>(i), ls, noun, "the vertex count of face");
        const std::size_t perVertex = h.binary ? lb : 2;
        if (nv < 0 || static_cast<std::uint64_t>(nv) > tok.remaining() / perVertex) [[unlikely]]
            tok.fail(sizeAt, "face " + str(static_cast<std::int64_t>(i)) + " claims " + str(nv) +
                                 " vertices, more than the " +
                                 str(static_cast<std::int64_t>(tok.remaining())) +
                                 " bytes left in the file can hold");
        auto vertexCheck = [&](std::int64_t v, std::int64_t j, std::size_t at) {
            if (v < 0 || v >= nPoints) [[unlikely]]
                tok.fail(at, "vertex " + str(j) + " of face " + str(static_cast<std::int64_t>(i)) +
                                 " is " + str(v) +
                                 ", out of range: expected a point label in [0, " + str(nPoints) +
                                 ")");
        };
        if (h.binary) {
            const char* block = tok.tryBinaryBlock(nv, lb);
            if (!block) [[unlikely]]
                block = tok.readBinaryBlock(
                    nv, lb, "vertex labels of face " + str(static_cast<std::int64_t>(i)),
                    labelArch(h.labelBits), lb == 4 ? 8 : 4, labelArch(lb == 4 ? 64 : 32));
            const std::size_t base = s.offsetOf(block);
            for (std::int64_t j = 0; j < nv; ++j) {
                const std::int64_t v = loadLabel(block + lb * static_cast<std::size_t>(j), h);
                vertexCheck(v, j, base + lb * static_cast<std::size_t>(j));
                f.vertices.push_back(static_cast<Label>(v));
            }
        } else if (tok.tryChar('(')) {
            for (std::int64_t j = 0; j < nv; ++j) {
                tok.skipSpace();
                const std::size_t at = tok.pos();
                std::int64_t v;
                if (!tok.tryLabel(v)) [[unlikely]] {
                    if (tok.peek() == ')')
                        tok.failHere("face " + str(static_cast<std::int64_t>(i)) + " ends after " +
                                     str(j) + " vertices (its size says " + str(nv) + ")");
                    tok.failExpected("vertex " + str(j) + " of face " +
                                     str(static_cast<std::int64_t>(i)) + " (" + str(nv) +
                                     " vertices)");
                }
                vertexCheck(v, j, at);
                f.vertices.push_back(static_cast<Label>(v));
            }
            if (!tok.tryChar(')')) [[unlikely]]
                tok.failExpected("')' closing face " + str(static_cast<std::int64_t>(i)) + " (" +
                                 str(nv) + " vertices)");
        } else if (tok.tryChar('{')) {
            // `n{v}`: OpenFOAM's form for a list whose entries are all equal.
            tok.skipSpace();
            const std::size_t at = tok.pos();
            std::int64_t v;
            if (!tok.tryLabel(v))
                tok.failExpected("the vertex label of uniform face " +
                                 str(static_cast<std::int64_t>(i)));
            vertexCheck(v, 0, at);
            f.vertices.insert(f.vertices.end(), static_cast<std::size_t>(nv),
                              static_cast<Label>(v));
            tok.expectChar('}', "'}' closing face " + str(static_cast<std::int64_t>(i)));
        } else {
            tok.failExpected("'(' opening face " + str(static_cast<std::int64_t>(i)) + " (" +
                             str(nv) + " vertices)");
        }
        f.offsets.push_back(static_cast<Offset>(f.vertices.size()));
        if (i % kReleaseEvery == 0) s.buf.release(sizeAt);
    }
    closeList(tok, ls, noun);
    tok.expectEnd("the list of faces");
}

// faceCompactList: the offsets list (nFaces + 1 labels) then the flat vertex list.
void readFaceCompactList(Source& s, const ListStart& ls, std::int64_t nPoints, Faces& f) {
    FoamTokenizer& tok = s.tok;
    const auto n = static_cast<std::size_t>(ls.count);
    reserveHugePages(f.offsets, std::max<std::size_t>(n, 1));
    f.offsets.assign(std::max<std::size_t>(n, 1), 0);
    std::int64_t prev = 0;
    bool first = true;
    // Offsets index the flat vertex list, which PolyMesh addresses with 64 bits.
    readLabels(
        s, ls, "face offsets", "face offset", 1, f.offsets.data(),
        [&](std::int64_t v) {
            const bool ok = first ? v == 0 : v >= prev;
            first = false;
            prev = v;
            return ok;
        },
        [&](std::int64_t i, std::int64_t v) {
            return "face offset " + str(i) + " is " + str(v) +
                   (i == 0 ? ", expected 0 (offsets start at 0)"
                           : ", expected offsets that do not decrease (the previous one is " +
                                 str(f.offsets[static_cast<std::size_t>(i - 1)]) + ")");
        },
        INT64_MAX);
    const Offset total = f.offsets[std::max<std::size_t>(n, 1) - 1];
    const ListStart flat = readListStart(s, "face vertex labels", 2, {.labels = 1}, INT64_MAX);
    if (flat.count != total)
        tok.fail(flat.countPos, "the face offsets end at " + str(total) +
                                    " but the face vertex list has " + str(flat.count) +
                                    " labels (expected equal sizes)");
    reserveHugePages(f.vertices, static_cast<std::size_t>(flat.count));
    f.vertices.resize(static_cast<std::size_t>(flat.count));
    readLabels(
        s, flat, "face vertex labels", "face vertex label", nPoints, f.vertices.data(),
        [&](std::int64_t v) { return v >= 0 && v < nPoints; },
        [&](std::int64_t i, std::int64_t v) {
            // Name the face: the first whose end offset lies beyond the flat index.
            const auto it = std::upper_bound(f.offsets.begin(), f.offsets.end(), i);
            const auto face = std::max<std::ptrdiff_t>(it - f.offsets.begin() - 1, 0);
            return "vertex label " + str(i) + " (of face " + str(face) + ") is " + str(v) +
                   ", out of range: expected a point label in [0, " + str(nPoints) + ")";
        });
    tok.expectEnd("the face vertex list");
    if (n == 0) f.offsets.assign(1, 0);
}

// The text of the entry value that starts at byte `from` and that the tokenizer has just passed
// (skipEntryValue or a read and its ';'): a `{ ... }` block with its braces, anything else
// without the ';' that ended it and without the blanks around it.
std::string entryText(const Source& s, std::size_t from) {
    std::string_view v(s.buf.data() + from, s.tok.pos() - from);
    if (!v.empty() && v.back() == ';') v.remove_suffix(1);
    while (!v.empty() && detail::isIn(detail::kBlank, v.back()))
        v.remove_suffix(1);
    return std::string(v);
}

struct PatchEntry {
    Patch patch;
    std::size_t pos = 0; // of its name in the boundary file
};

std::vector<PatchEntry> readBoundary(Source& s, std::size_t& countPos) {
    FoamTokenizer& tok = s.tok;
    const ListStart ls = readListStart(s, "patches", 3, {.minBytes = 3});
    countPos = ls.countPos;
    if (ls.uniform) tok.failExpected("'(' opening the list of " + str(ls.count) + " patches");
    openList(tok, ls, "patches");
    std::vector<PatchEntry> patches;
    patches.reserve(static_cast<std::size_t>(ls.count));
    for (std::int64_t i = 0; i < ls.count; ++i) {
        tok.skipSpace();
        PatchEntry e;
        e.pos = tok.pos();
        const std::string_view name = tok.tryWord();
        if (name.empty()) missingItem(tok, i, ls, "patches", "the name of patch");
        e.patch.name = std::string(name);
        const std::string what = "patch '" + e.patch.name + "'";
        tok.expectChar('{', "'{' opening the dictionary of " + what);
        bool haveType = false, haveSize = false, haveStart = false;
        for (;;) {
            if (tok.tryChar('}')) break;
            tok.skipSpace();
            if (tok.atEnd()) tok.fail(e.pos, "the dictionary of " + what + " has no closing '}'");
            const std::string_view key = tok.tryWord();
            if (key.empty()) tok.failExpected("a keyword or '}' in the dictionary of " + what);
            if (key == "type") {
                e.patch.type = std::string(tok.readWord("the type of " + what));
                e.patch.entries.push_back({"type", e.patch.type});
                haveType = true;
            } else if (key == "nFaces" || key == "startFace") {
                tok.skipSpace();
                const std::size_t at = tok.pos();
                const std::int64_t v =
                    tok.readLabel("a face count for " + std::string(key) + " of " + what);
                if (v < 0 || v > kMaxLabel)
                    tok.fail(at, std::string(key) + " of " + what + " is " + str(v) +
                                     ", expected a label in [0, " + str(kMaxLabel) + "]");
                (key == "nFaces" ? e.patch.size : e.patch.start) = static_cast<Label>(v);
                (key == "nFaces" ? haveSize : haveStart) = true;
            } else {
                // Kept verbatim (neighbourPatch, transform, inGroups, ...): a writer gives
                // the patch back as it was.
                std::string keyword(key);
                tok.skipSpace();
                const std::size_t from = tok.pos();
                tok.skipEntryValue(s.hdr);
                e.patch.entries.push_back({std::move(keyword), entryText(s, from)});
                continue;
            }
            tok.expectChar(';', "';' after " + std::string(key) + " of " + what);
        }
        if (!haveType || !haveSize || !haveStart)
            tok.fail(e.pos, what + " lacks its " +
                                (!haveType ? "type" : (!haveSize ? "nFaces" : "startFace")) +
                                " entry");
        patches.push_back(std::move(e));
    }
    closeList(tok, ls, "patches");
    tok.expectEnd("the list of patches");
    return patches;
}

// --- time directories and fields --------------------------------------------------------------

std::optional<double> timeValue(const std::string& name) {
    // Time names are plain numbers ("0", "0.5", "1e-05"); "inf" or "nan" are not times.
    const std::size_t d = !name.empty() && name[0] == '-' ? 1 : 0;
    if (name.size() <= d || static_cast<unsigned>(name[d] - '0') >= 10u) return std::nullopt;
    double v = 0;
    const char* b = name.data();
    const char* e = b + name.size();
    const auto r = fast_float::from_chars(b, e, v);
    if (r.ec != std::errc() || r.ptr != e || name.empty()) return std::nullopt;
    return v;
}

bool isFile(const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec);
}
bool isDir(const fs::path& p) {
    std::error_code ec;
    return fs::is_directory(p, ec);
}
bool fileOrGz(const fs::path& p) {
    fs::path gz = p;
    gz += ".gz";
    return isFile(p) || isFile(gz);
}

// The class of a file in a time directory from its header, or "" if it is not an OpenFOAM file
// (no FoamFile header at its start: notes, scripts, backups). A file that starts a FoamFile
// header but breaks off is an error, so a damaged field is not silently left out.
std::string sniffClass(const fs::path& file) {
    std::optional<FileBuffer> b = FileBuffer::open(file, 64 * 1024);
    if (!b) return {};
    FoamTokenizer tok(b->data(), b->size(), b->path());
    try {
        tok.skipSpace();
        if (tok.tryWord() != "FoamFile") return {};
    } catch (const ImportError&) {
        return {}; // e.g. an unterminated comment: not something OpenFOAM wrote
    }
    try {
        FoamTokenizer header(b->data(), b->size(), b->path());
        return header.readHeader().foamClass;
    } catch (const ImportError&) {
        if (!b->truncated()) throw;
    }
    // A header longer than the sniffed bytes: look at the whole file.
    b = FileBuffer::open(file);
    if (!b) return {};
    FoamTokenizer header(b->data(), b->size(), b->path());
    return header.readHeader().foamClass;
}

bool isVolField(const std::string& cls) {
    return cls == "volScalarField" || cls == "volVectorField";
}

struct FieldFile {
    std::string name;
    fs::path path; // without .gz
};

// Vol fields in `dir`, by name (a file and its .gz twin count once).
std::vector<FieldFile> volFieldsIn(const fs::path& dir) {
    std::vector<FieldFile> out;
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
        std::error_code ec2;
        if (!e.is_regular_file(ec2)) continue;
        std::string name = e.path().filename().string();
        if (name.ends_with(".gz")) name.resize(name.size() - 3);
        if (name.empty() || name.front() == '.') continue;
        if (std::any_of(out.begin(), out.end(), [&](const FieldFile& f) { return f.name == name; }))
            continue;
        const fs::path path = dir / name;
        if (isVolField(sniffClass(path))) out.push_back({name, path});
    }
    std::sort(out.begin(), out.end(),
              [](const FieldFile& a, const FieldFile& b) { return a.name < b.name; });
    return out;
}

// For a requested field that is missing: a hint if it lies in constant/, where OpenFOAM keeps
// no time's values (a field there is never read as one).
std::string fieldInConstantHint(const fs::path& caseDir, const std::vector<std::string>& names) {
    for (const std::string& name : names)
        if (fileOrGz(caseDir / "constant" / name))
            return " (constant/" + name +
                   " exists, but fields are read from time directories such as 0/: move or copy "
                   "it there)";
    return {};
}

// The time directory to read fields from, or empty.
fs::path chooseTimeDir(const fs::path& caseDir, const OpenFoamReadOptions& options) {
    if (options.time == "none" || caseDir.empty()) return {};
    if (!options.time.empty()) {
        const fs::path exact = caseDir / options.time;
        if (isDir(exact)) return exact;
        // Allow "0.50" to name directory "0.5".
        if (const auto want = timeValue(options.time)) {
            std::error_code ec;
            for (const fs::directory_entry& e : fs::directory_iterator(caseDir, ec)) {
                const auto t = timeValue(e.path().filename().string());
                std::error_code ec2;
                if (t && *t == *want && e.is_directory(ec2)) return e.path();
            }
        }
        throw ImportError::inFile(exact, "time directory '" + options.time + "' not found");
    }
    std::vector<std::pair<double, fs::path>> times;
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(caseDir, ec)) {
        std::error_code ec2;
        if (!e.is_directory(ec2)) continue;
        if (const auto t = timeValue(e.path().filename().string()))
            times.emplace_back(*t, e.path());
    }
    std::sort(times.begin(), times.end(),
              [](const auto& a, const auto& b) { return a.first > b.first; });
    // The latest time that has fields; with fields named, the latest that has every one.
    auto holdsAll = [&](const fs::path& dir) {
        return std::all_of(options.fields.begin(), options.fields.end(),
                           [&](const std::string& name) { return fileOrGz(dir / name); });
    };
    for (const auto& [t, dir] : times)
        if (options.fields.empty() ? !volFieldsIn(dir).empty() : holdsAll(dir)) return dir;
    if (!options.fields.empty()) {
        std::string names;
        for (const std::string& name : options.fields)
            names += (names.empty() ? "'" : ", '") + name + "'";
        throw ImportError::inFile(caseDir, "no time directory holds the requested field" +
                                               std::string(options.fields.size() > 1 ? "s " : " ") +
                                               names +
                                               fieldInConstantHint(caseDir, options.fields));
    }
    return {};
}

Field readField(const FieldFile& ff, Label nCells) {
    Source s(FileBuffer::require(ff.path));
    FoamTokenizer& tok = s.tok;
    if (!isVolField(s.hdr.foamClass))
        throw ImportError::atLine(s.buf.path(), 1,
                                  "expected a FoamFile of class volScalarField or volVectorField, "
                                  "found class '" +
                                      s.hdr.foamClass + "'");
    const bool vector = s.hdr.foamClass == "volVectorField";
    Field field;
    field.name = ff.name;
    field.centring = FieldCentring::Cell;
    field.components = vector ? 3 : 1;
    const auto n = static_cast<std::size_t>(nCells);
    // Raw binary bytes of another byte order could not be written back as they are.
    const bool keepEntries = !(s.hdr.binary && s.hdr.swapBytes);
    field.foamFormat = {s.hdr.binary, s.hdr.labelBits, s.hdr.scalarBits};
    bool haveInternal = false;
    for (;;) {
        if (tok.atEnd()) {
            if (haveInternal) return field;
            tok.failHere("no internalField entry in the field file");
        }
        const std::size_t keyAt = tok.pos();
        const std::string_view key =
            tok.peek() == '"' ? tok.readString("a keyword") : tok.tryWord();
        if (key.empty()) tok.failExpected("a keyword (looking for internalField)");
        if (key.starts_with('#'))
            tok.fail(keyAt, "directive " + std::string(key) +
                                " is not supported (expected plain entries)");
        if (key != "internalField") {
            // dimensions, boundaryField and the rest: kept verbatim for a writer (binary
            // lists as the file's bytes; foamFormat says how to read them)
            std::string keyword(key);
            tok.skipSpace();
            const std::size_t from = tok.pos();
            tok.skipEntryValue(s.hdr);
            std::string text = entryText(s, from);
            if (keyword == "dimensions") field.units = foamDimensionsUnits(text);
            if (keepEntries) field.foamEntries.push_back({std::move(keyword), std::move(text)});
            continue;
        }
        if (haveInternal) tok.fail(keyAt, "a second internalField entry");
        haveInternal = true;
        if (keepEntries) field.foamEntries.push_back({"internalField", {}});
        const std::string_view kind = tok.readWord("uniform or nonuniform after internalField");
        if (kind == "uniform") {
            if (vector) {
                tok.expectChar('(', "'(' opening the uniform vector value");
                double c[3];
                for (double& v : c) {
                    v = tok.readScalar("a vector component");
                    if (s.hdr.scalarBits == 32) v = roundToFloat(v);
                }
                tok.expectChar(')', "')' closing the uniform vector value (3 components)");
                reserveHugePages(field.values, 3 * n);
                field.values.resize(3 * n);
                for (std::size_t i = 0; i < n; ++i)
                    std::copy(c, c + 3, field.values.begin() + static_cast<std::ptrdiff_t>(3 * i));
            } else {
                double v = tok.readScalar("the uniform scalar value");
                if (s.hdr.scalarBits == 32) v = roundToFloat(v);
                reserveHugePages(field.values, n);
                field.values.assign(n, v);
            }
        } else if (kind == "nonuniform") {
            const std::string_view want = vector ? "List<vector>" : "List<scalar>";
            tok.skipSpace();
            const std::size_t typeAt = tok.pos();
            const std::string_view type = tok.tryWord();
            if (type != want)
                tok.fail(typeAt, "expected " + std::string(want) + " after nonuniform (class " +
                                     s.hdr.foamClass + "), found " +
                                     (type.empty() ? tok.describeAt(typeAt)
                                                   : "'" + std::string(type) + "'"));
            const std::string noun = vector ? "cell vectors" : "cell values";
            const ListStart ls =
                readListStart(s, noun, vector ? 7 : 2, {.scalars = vector ? 3u : 1u});
            if (ls.count != nCells)
                tok.fail(ls.countPos, "internalField has " + str(ls.count) +
                                          " values but the mesh has " + str(nCells) +
                                          " cells (expected one value per cell)");
            reserveHugePages(field.values, static_cast<std::size_t>(field.components) * n);
            field.values.resize(static_cast<std::size_t>(field.components) * n);
            if (vector) {
                double* out = field.values.data();
                readVectors(s, ls, noun, "cell vector", nCells,
                            [out](std::size_t i, double x, double y, double z) {
                                out[3 * i] = x, out[3 * i + 1] = y, out[3 * i + 2] = z;
                            });
            } else {
                readScalars(s, ls, noun, "cell value", nCells, field.values.data());
            }
        } else {
            tok.fail(tok.pos() - kind.size(),
                     "expected uniform or nonuniform after internalField, found '" +
                         std::string(kind) + "'");
        }
        tok.expectChar(';', "';' ending the internalField entry");
    }
}

// Below this many input bytes the tasks run one after the other on the calling thread: for small
// meshes starting the thread pool costs more than the parse.
constexpr std::size_t kParallelBytes = std::size_t{4} << 20;

// Runs the tasks (concurrently if `parallel`) and rethrows the first failure in task order, so
// the reported error does not depend on scheduling.
void runAll(std::vector<std::function<void()>>& tasks, bool parallel) {
    std::vector<std::exception_ptr> errors(tasks.size());
    auto run = [&](std::size_t i) {
        try {
            tasks[i]();
        } catch (...) {
            errors[i] = std::current_exception();
        }
    };
    if (parallel) {
        oneapi::tbb::task_group tg;
        for (std::size_t i = 0; i < tasks.size(); ++i)
            tg.run([&run, i] { run(i); });
        tg.wait();
    } else {
        for (std::size_t i = 0; i < tasks.size(); ++i)
            run(i);
    }
    for (const std::exception_ptr& e : errors)
        if (e) std::rethrow_exception(e);
}

struct Paths {
    fs::path polyMesh;
    fs::path caseDir; // empty if the polyMesh directory is not inside CASE/constant/
};

// ParaView opens a case through an empty marker file in it, CASE/case.foam (or .OpenFOAM):
// such a file stands for its directory.
bool isCaseMarker(const fs::path& p) {
    const fs::path ext = p.extension();
    return (ext == ".foam" || ext == ".OpenFOAM") && isFile(p);
}

std::optional<Paths> resolvePaths(fs::path p) {
    if (!p.has_filename() && p.has_parent_path()) p = p.parent_path();
    if (isCaseMarker(p)) p = p.has_parent_path() ? p.parent_path() : fs::path(".");
    if (isDir(p / "constant" / "polyMesh") && fileOrGz(p / "constant" / "polyMesh" / "faces"))
        return Paths{p / "constant" / "polyMesh", p};
    if (isDir(p) && fileOrGz(p / "faces")) {
        Paths r{p, {}};
        auto trimmed = [](fs::path q) {
            q = q.lexically_normal();
            return q.has_filename() || !q.has_parent_path() ? q : q.parent_path();
        };
        fs::path q = trimmed(p);
        if (q.filename() != "polyMesh") {
            std::error_code ec;
            q = trimmed(fs::absolute(p, ec)); // e.g. "." inside a polyMesh directory
        }
        if (q.filename() == "polyMesh" && q.parent_path().filename() == "constant") {
            r.caseDir = q.parent_path().parent_path();
            if (r.caseDir.empty()) r.caseDir = ".";
        }
        return r;
    }
    return std::nullopt;
}

} // namespace

// A directory with constant/ or system/ (a case without a mesh yet, say) is OpenFOAM's too, so
// that its reader, not format detection, says what is missing.
bool looksLikeCase(fs::path p) {
    if (isCaseMarker(p)) p = p.has_parent_path() ? p.parent_path() : fs::path(".");
    return isDir(p / "constant") || isDir(p / "system");
}

bool isOpenFoamPath(const fs::path& path) {
    return resolvePaths(path).has_value() || looksLikeCase(path);
}

PolyMesh readOpenFoam(const fs::path& path, const OpenFoamReadOptions& options,
                      OpenFoamCaseInfo* info) {
    const std::optional<Paths> paths = resolvePaths(path);
    if (!paths) {
        std::error_code ec;
        if (!fs::exists(path, ec)) throw ImportError::inFile(path, "no such file or directory");
        fs::path c = path;
        if (isCaseMarker(c)) c = c.has_parent_path() ? c.parent_path() : fs::path(".");
        if (isDir(c / "constant" / "polyMesh"))
            throw ImportError::inFile(c / "constant" / "polyMesh",
                                      "holds no mesh (no faces file): make one first (blockMesh, "
                                      "snappyHexMesh, or a converter such as fluentMeshToFoam)");
        if (looksLikeCase(c))
            throw ImportError::inFile(c, "an OpenFOAM case without a mesh (no constant/polyMesh): "
                                         "make one first (blockMesh, snappyHexMesh, ...)");
        throw ImportError::inFile(path, "not an OpenFOAM case (no constant/polyMesh/faces) or "
                                        "polyMesh directory (no faces file)");
    }
    const fs::path& dir = paths->polyMesh;

    // Headers and list sizes first: cheap, and they let every size be cross-checked before the
    // big allocations.
    std::unique_ptr<Source> points = openSource(dir / "points");
    std::unique_ptr<Source> faces = openSource(dir / "faces");
    std::unique_ptr<Source> owner = openSource(dir / "owner");
    std::unique_ptr<Source> neighbour = openSource(dir / "neighbour");
    std::unique_ptr<Source> boundary = openSource(dir / "boundary");
    expectClass(*points, {"vectorField"});
    expectClass(*faces, {"faceList", "faceCompactList"});
    expectClass(*owner, {"labelList"});
    expectClass(*neighbour, {"labelList"});
    expectClass(*boundary, {"polyBoundaryMesh"});
    const bool compact = faces->hdr.foamClass == "faceCompactList";
    const bool binaryFaces = faces->hdr.binary;
    const int labelBits = faces->hdr.labelBits, scalarBits = points->hdr.scalarBits;

    const ListStart facesLs = compact ? readListStart(*faces, "face offsets", 2, {.labels = 1})
                                      : readListStart(*faces, "faces", 3, {.minBytes = 2});
    const std::int64_t nFaces =
        compact ? std::max<std::int64_t>(facesLs.count - 1, 0) : facesLs.count;
    // A uniform point list (all points equal) cannot sensibly hold more points than the faces
    // reference.
    const auto maxUniformPoints = static_cast<std::int64_t>(
        std::min<std::size_t>(faces->buf.size(), static_cast<std::size_t>(kMaxLabel)));
    const ListStart pointsLs = readListStart(*points, "points", 7, {.scalars = 3});
    const ListStart ownerLs = readListStart(*owner, "owner labels", 2, {.labels = 1});
    const ListStart neighbourLs = readListStart(*neighbour, "neighbour labels", 2, {.labels = 1});
    if (pointsLs.uniform && pointsLs.count > maxUniformPoints)
        points->tok.fail(pointsLs.countPos,
                         "uniform list of " + str(pointsLs.count) +
                             " points is longer than the faces can use (at most " +
                             str(maxUniformPoints) + ")");
    if (ownerLs.count != nFaces)
        owner->tok.fail(ownerLs.countPos, "owner has " + str(ownerLs.count) +
                                              " labels but there are " + str(nFaces) +
                                              " faces (expected one owner per face)");
    if (neighbourLs.count > nFaces)
        neighbour->tok.fail(neighbourLs.countPos, "neighbour has " + str(neighbourLs.count) +
                                                      " labels but there are only " + str(nFaces) +
                                                      " faces (expected one per internal face)");
    const std::int64_t nPoints = pointsLs.count;
    const std::int64_t nInternal = neighbourLs.count;

    // The owner note, where present, must agree with the files.
    const std::string& note = owner->hdr.note;
    auto noteMismatch = [&](std::string_view key, std::int64_t actual, std::string_view source) {
        const auto v = noteValue(note, key);
        if (v && *v != actual)
            owner->tok.fail(owner->hdr.notePos, "header note says " + std::string(key) + ":" +
                                                    str(*v) + " but " + std::string(source) +
                                                    " gives " + str(actual));
    };

    // Patches must be contiguous and cover the boundary faces [nInternal, nFaces) exactly.
    std::size_t patchCountPos = 0;
    std::vector<PatchEntry> patchEntries = readBoundary(*boundary, patchCountPos);
    {
        std::int64_t next = nInternal;
        for (const PatchEntry& e : patchEntries) {
            if (e.patch.start != next)
                boundary->tok.fail(e.pos, "patch '" + e.patch.name + "' starts at face " +
                                              str(e.patch.start) + ", expected " + str(next) +
                                              " (patches must be contiguous and cover the boundary "
                                              "faces [" +
                                              str(nInternal) + ", " + str(nFaces) + "))");
            next += e.patch.size;
            if (next > nFaces)
                boundary->tok.fail(e.pos, "patch '" + e.patch.name + "' ends at face " + str(next) +
                                              ", beyond the " + str(nFaces) + " faces");
        }
        if (next != nFaces)
            boundary->tok.fail(patchCountPos,
                               "the patches cover the faces [" + str(nInternal) + ", " + str(next) +
                                   ") but the boundary faces are [" + str(nInternal) + ", " +
                                   str(nFaces) +
                                   ") (expected patches covering every boundary face)");
    }
    boundary.reset();

    PolyMesh mesh;
    Faces faceData;
    std::int64_t maxOwner = -1, maxNeighbour = -1;
    const std::size_t meshBytes =
        points->buf.size() + faces->buf.size() + owner->buf.size() + neighbour->buf.size();
    std::vector<std::function<void()>> tasks{
        [&] {
            reserveHugePages(mesh.points, static_cast<std::size_t>(nPoints));
            std::vector<Vec3>& pts = mesh.points;
            readVectors(*points, pointsLs, "points", "point", maxUniformPoints,
                        [&pts](std::size_t, double x, double y, double z) {
                            pts.push_back(Vec3{x, y, z});
                        });
            points->tok.expectEnd("the list of points");
            points.reset();
        },
        [&] {
            if (compact)
                readFaceCompactList(*faces, facesLs, nPoints, faceData);
            else
                readFaceList(*faces, facesLs, nPoints, faceData);
            faces.reset();
        },
        [&] {
            reserveHugePages(mesh.owner, static_cast<std::size_t>(nFaces));
            mesh.owner.resize(static_cast<std::size_t>(nFaces));
            std::int64_t mx = -1;
            readLabels(
                *owner, ownerLs, "owner labels", "owner label", nFaces, mesh.owner.data(),
                [&mx](std::int64_t v) {
                    mx = std::max(mx, v);
                    return v >= 0 && v < kMaxLabel;
                },
                [](std::int64_t i, std::int64_t v) {
                    return "owner of face " + str(i) + " is " + str(v) +
                           ", expected a cell label >= 0" +
                           (v >= 0 ? " and below " + str(kMaxLabel) : std::string());
                });
            owner->tok.expectEnd("the list of owner labels");
            maxOwner = mx;
        },
        [&] {
            reserveHugePages(mesh.neighbour, static_cast<std::size_t>(nFaces));
            mesh.neighbour.assign(static_cast<std::size_t>(nFaces), kNoCell);
            std::int64_t mx = -1;
            readLabels(
                *neighbour, neighbourLs, "neighbour labels", "neighbour label", nFaces,
                mesh.neighbour.data(),
                [&mx](std::int64_t v) {
                    mx = std::max(mx, v);
                    return v >= 0 && v < kMaxLabel;
                },
                [](std::int64_t i, std::int64_t v) {
                    return "neighbour of internal face " + str(i) + " is " + str(v) +
                           ", expected a cell label >= 0 (the neighbour file lists internal faces "
                           "only)";
                });
            neighbour->tok.expectEnd("the list of neighbour labels");
            neighbour.reset();
            maxNeighbour = mx;
        }};
    runAll(tasks, meshBytes >= kParallelBytes);

    // Checked after the files themselves, whose own errors are more specific.
    const std::int64_t nCells = std::max(maxOwner, maxNeighbour) + 1;
    noteMismatch("nPoints", nPoints, "the points file");
    noteMismatch("nFaces", nFaces, "the faces file");
    noteMismatch("nInternalFaces", nInternal, "the neighbour file");
    noteMismatch("nCells", nCells, "the largest owner/neighbour label + 1");
    owner.reset();

    mesh.faceOffsets = std::move(faceData.offsets);
    mesh.faceVertices = std::move(faceData.vertices);
    mesh.nInternalFaces = static_cast<Label>(nInternal);
    mesh.nCells = static_cast<Label>(nCells);
    mesh.patches.reserve(patchEntries.size());
    for (PatchEntry& e : patchEntries)
        mesh.patches.push_back(std::move(e.patch));

    // Fields.
    const fs::path timeDir = chooseTimeDir(paths->caseDir, options);
    if (!timeDir.empty()) {
        std::vector<FieldFile> files;
        if (options.fields.empty()) {
            files = volFieldsIn(timeDir);
        } else {
            for (const std::string& name : options.fields) {
                if (!fileOrGz(timeDir / name))
                    throw ImportError::inFile(timeDir / name,
                                              "requested field '" + name + "' not found" +
                                                  fieldInConstantHint(paths->caseDir, {name}));
                files.push_back({name, timeDir / name});
            }
        }
        std::vector<Field> fields(files.size());
        std::vector<std::function<void()>> fieldTasks;
        for (std::size_t i = 0; i < files.size(); ++i)
            fieldTasks.emplace_back([&, i] { fields[i] = readField(files[i], mesh.nCells); });
        // A field value takes some 16 bytes of text.
        runAll(fieldTasks,
               files.size() > 1 &&
                   static_cast<std::size_t>(mesh.nCells) * files.size() * 16 >= kParallelBytes);
        mesh.fields = std::move(fields);
        mesh.time = timeDir.filename().string();
    }

    if (info) {
        info->polyMeshDir = dir;
        info->caseDir = paths->caseDir;
        info->timeDir = timeDir;
        info->binary = binaryFaces;
        info->labelBits = labelBits;
        info->scalarBits = scalarBits;
    }
    return mesh;
}

} // namespace tsfsl
