// The checks of one brick (formats/tsfsl-format.md, "What a reader checks", brick part). The TSFSL
// array is checked in four passes, each bounded by the array's length:
//   1. records: walking from word 0, every header parses, its record fits, its shape suits the
//      brick's kind, its indices and r2 are valid, each sequence ends with terminator + cell word;
//   2. links: every back link and terminator link lands on a face header (or, back links only,
//      is outside);
//   3. cycles (paper §3.2.1: a cell is one cycle of face links): from each cell's terminator the
//      back-side chain must return to the cell's first face, each (face, side) used once;
//   4. the boundary face list (paper §4.2, §5.1) is exactly the faces with an outside back link.
#include "BrickCheck.hpp"
#include "NumberText.hpp"
#include "tsfsl/formats/FaceRecord.hpp"
#include "tsfsl/formats/TsfslLayout.hpp"
#include "tsfsl/formats/TsfslReader.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace tsfsl::format {
namespace detail {
namespace {

using detail::hex;
using detail::num;
using detail::real;

constexpr std::uint32_t kNone = 0xFFFFFFFFu;

[[noreturn]] void fault(BrickPlace place, std::uint64_t index, std::string what,
                        std::uint32_t field = 0) {
    throw BrickFault{place, field, index, std::move(what)};
}

std::string shapeName(std::uint32_t shape) {
    if (shape == 3) return "a triangle (shape 3)";
    if (shape == 4) return "a quad (shape 4)";
    if (shape >= 5 && shape <= kMaxShortFan) return "a fan (shape " + num(shape) + ")";
    if (shape == kShapeLongFan) return "a long fan (shape 63)";
    if (shape == kShapeTriangulated) return "a triangulated face (shape 0)";
    return "shape " + num(shape);
}

const char* kindName(GeometryKind kind) {
    switch (kind) {
    case GeometryKind::Triangles:
        return "1 (triangles: shape 3 only)";
    case GeometryKind::TrianglesQuads:
        return "2 (triangles and quads: shapes 3, 4)";
    case GeometryKind::General:
        return "3 (general)";
    }
    return "?";
}

bool shapeAllowed(GeometryKind kind, std::uint32_t shape) {
    switch (kind) {
    case GeometryKind::Triangles:
        return shape == 3;
    case GeometryKind::TrianglesQuads:
        return shape == 3 || shape == 4;
    case GeometryKind::General:
        return true; // decodeRecordChecked refused the non-shapes 1, 2
    }
    return false;
}

struct Face {
    std::uint32_t addr; // header address
    std::uint32_t end;  // the word after its record (the next header, or its cell's terminator)
    std::uint32_t cell; // the cell in front: the cell of its sequence
};

class WordChecker {
public:
    explicit WordChecker(const Brick& b)
        : b_(b), w_(b.words.data()), n_(static_cast<std::uint32_t>(b.words.size())),
          bits16_(b.indexBits == 16) {}

    void run() {
        records();
        links();
        cycles();
        boundary();
    }

private:
    // Pass 1.
    void records() {
        firstFace_.assign(b_.nCells, 0);
        lastFace_.assign(b_.nCells, 0);
        std::uint32_t pos = 0, cell = 0;
        while (pos < n_) {
            if (cell >= b_.nCells)
                fault(BrickPlace::Words, pos,
                      "a sequence starts here after the last of the brick's nCells = " +
                          num(b_.nCells) + " sequences");
            firstFace_[cell] = static_cast<std::uint32_t>(faces_.size());
            for (;;) {
                if (pos >= n_)
                    fault(BrickPlace::Words, n_,
                          "the array ends inside the sequence of cell " + num(cell) +
                              ": its face at word " + num(faces_.back().addr) +
                              " is not marked last and no terminator follows");
                FaceRecord r;
                record(pos, r, faces_.size() > firstFace_[cell] ? faces_.back().addr : kNone);
                faces_.push_back({pos, r.end, cell});
                const bool last = isLast(w_[pos]);
                pos = r.end;
                if (last) break;
            }
            lastFace_[cell] = static_cast<std::uint32_t>(faces_.size() - 1);
            if (static_cast<std::uint64_t>(pos) + 1 >= n_)
                fault(BrickPlace::Words, pos,
                      "the terminator and cell word of cell " + num(cell) +
                          " are missing: the array ends at word " + num(n_));
            const std::uint32_t term = w_[pos];
            if ((term & ~(kLinkMask | kFlagBit)) != 0)
                fault(
                    BrickPlace::Words, pos,
                    "the terminator of cell " + num(cell) + " (" + hex(term) +
                        ") has bits 25..31 set: after a face marked last a terminator must follow");
            if (w_[pos + 1] != cell)
                fault(BrickPlace::Words, pos + 1,
                      "cell word " + num(w_[pos + 1]) + ", expected " + num(cell) +
                          ": the cell word of the i-th sequence is i");
            pos += 2;
            ++cell;
        }
        if (cell != b_.nCells)
            fault(BrickPlace::Words, n_,
                  "the array holds " + num(cell) + " sequences, but nCells = " + num(b_.nCells));
    }

    // previous: the face before this one in its sequence, or kNone
    void record(std::uint32_t h, FaceRecord& r, std::uint32_t previous) {
        const std::uint32_t header = w_[h];
        // A word that does not parse as a header often is a terminator after a face whose last
        // bit is missing: say so.
        auto hint = [&] {
            return previous == kNone ? std::string()
                                     : " (if the face at word " + num(previous) +
                                           " should end its sequence, its last bit is missing)";
        };
        switch (decodeRecordChecked(w_, n_, h, bits16_, r)) {
        case RecordStatus::Ok:
            break;
        case RecordStatus::BadShape:
            fault(BrickPlace::Words, h,
                  "face header " + hex(header) + " has shape " + num(shapeOf(header)) +
                      ", which is no record shape (0, 3, 4, 5.." + num(kMaxShortFan) + ", 63)" +
                      hint());
        case RecordStatus::Truncated:
            fault(BrickPlace::Words, h,
                  "the geometry record of " + shapeName(shapeOf(header)) +
                      " runs past the end of the array (" + num(n_) + " words)" + hint());
        case RecordStatus::BadCount:
            if (shapeOf(header) == kShapeLongFan)
                fault(BrickPlace::Words, h + 1,
                      "a long fan of " + num(r.nPolygon) + " vertices: a long fan has at least " +
                          num(kMaxShortFan + 1) + " (shorter fans have their own shapes)" + hint());
            fault(BrickPlace::Words, h + 1,
                  "a triangulated face of " + num(r.nPolygon) + " vertices and " +
                      num(r.nTriangles) + " triangles: it needs at least 3 and 1" + hint());
        }
        if (!shapeAllowed(b_.kind, r.shape))
            fault(BrickPlace::Words, h,
                  shapeName(r.shape) + " in a brick of kind " + kindName(b_.kind) + hint());
        auto face = [&] { return "the face at word " + num(h); };
        if (hasCentroid(r.shape)) {
            const float r2 = std::bit_cast<float>(w_[r.r2Word]);
            if (!(std::isfinite(r2) && r2 >= 0))
                fault(BrickPlace::Words, r.r2Word,
                      "squared radius r2 = " + real(r2) + " of " + face() +
                          ": must be finite and >= 0");
        }
        std::uint32_t i = 0;
        auto at = [&](std::uint32_t k) { return recordIndex(w_, r.stream, k, bits16_); };
        auto wordOf = [&](std::uint32_t k) { return recordIndexWord(r.stream, k, bits16_); };
        if (hasCentroid(r.shape)) {
            const std::uint32_t c = at(0);
            if (c < b_.nPoints || c >= b_.nVertices)
                fault(BrickPlace::Words, wordOf(0),
                      "centroid index " + num(c) + " of " + face() +
                          ": a centroid is one of the vertices [nPoints, nVertices) = [" +
                          num(b_.nPoints) + ", " + num(b_.nVertices) + ")");
            i = 1;
        }
        for (std::uint32_t k = 0; k < r.nPolygon; ++k) {
            const std::uint32_t v = at(i + k);
            if (v >= b_.nVertices)
                fault(BrickPlace::Words, wordOf(i + k),
                      "vertex index " + num(v) + " of " + face() +
                          " is not below nVertices = " + num(b_.nVertices));
            if (v >= b_.nPoints)
                fault(BrickPlace::Words, wordOf(i + k),
                      "vertex index " + num(v) + " of " + face() +
                          " is a centroid vertex (>= nPoints = " + num(b_.nPoints) +
                          "): a polygon's vertices are mesh points");
        }
        if (r.nTriangles > 0) {
            // each triangle corner must be one of this face's vertices: mark them
            if (stamp_.empty()) stamp_.assign(b_.nPoints, 0);
            ++stampValue_;
            for (std::uint32_t k = 0; k < r.nPolygon; ++k)
                stamp_[at(i + k)] = stampValue_;
            const std::uint32_t t0 = i + r.nPolygon;
            for (std::uint32_t k = 0; k < 3 * r.nTriangles; ++k) {
                const std::uint32_t v = at(t0 + k);
                if (v >= b_.nPoints || stamp_[v] != stampValue_)
                    fault(BrickPlace::Words, wordOf(t0 + k),
                          "corner " + num(k % 3) + " of triangle " + num(k / 3) + " of " + face() +
                              " is vertex " + num(v) + ", which is not one of the face's vertices");
            }
        }
        if (bits16_ && (r.nIndices & 1u) != 0 && (w_[r.end - 1] >> 16) != kIndexPad)
            fault(BrickPlace::Words, r.end - 1,
                  "the unused upper half of the last index word of " + face() + " is " +
                      hex(w_[r.end - 1] >> 16) + ", must be 0xFFFF");
    }

    // What is at a word address that is not a face header (for messages).
    [[nodiscard]] std::string describe(std::uint32_t addr) const {
        if (addr >= n_) return "word " + num(addr) + " is beyond the array (" + num(n_) + " words)";
        auto it = std::upper_bound(faces_.begin(), faces_.end(), addr,
                                   [](std::uint32_t a, const Face& f) { return a < f.addr; });
        const Face& f = *(it - 1); // faces_[0].addr == 0 <= addr
        if (addr < f.end) return "it points into the geometry of the face at word " + num(f.addr);
        if (addr == f.end) return "it points to the terminator of cell " + num(f.cell);
        return "it points to the cell word of cell " + num(f.cell);
    }

    // The face whose header is at `link`, or a fault at `from`.
    [[nodiscard]] std::uint32_t resolve(std::uint32_t from, std::uint32_t link,
                                        const std::string& what) const {
        if (link >= n_ || faceAt_[link] == kNone)
            fault(BrickPlace::Words, from,
                  what + " " + num(link) + " does not land on a face header: " + describe(link));
        return faceAt_[link];
    }

    // Pass 2.
    void links() {
        // The face at each header address (a lookup per link, where a search through faces_
        // was a third of the validation's time).
        faceAt_.assign(n_, kNone);
        for (std::size_t f = 0; f < faces_.size(); ++f)
            faceAt_[faces_[f].addr] = static_cast<std::uint32_t>(f);
        backFace_.assign(faces_.size(), kNone);
        for (std::size_t f = 0; f < faces_.size(); ++f) {
            const std::uint32_t header = w_[faces_[f].addr];
            const std::uint32_t link = linkOf(header);
            if (isOutside(link)) {
                if (flagOf(header))
                    fault(BrickPlace::Words, faces_[f].addr,
                          std::string("the back link is outside the ") +
                              (link == kLinkOutsideMesh ? "mesh" : "brick") +
                              ", but the back flag is set (it must be 0 with an outside link)");
                continue;
            }
            backFace_[f] = resolve(faces_[f].addr, link, "back link");
        }
        termFace_.assign(b_.nCells, kNone);
        for (std::uint32_t c = 0; c < b_.nCells; ++c) {
            const std::uint32_t t = faces_[lastFace_[c]].end;
            const std::uint32_t link = linkOf(w_[t]);
            if (isOutside(link))
                fault(BrickPlace::Words, t,
                      "the terminator of cell " + num(c) + " links outside the " +
                          (link == kLinkOutsideMesh ? "mesh" : "brick") +
                          ": a terminator links to a face of its own cell");
            termFace_[c] = resolve(t, link, "terminator link");
        }
    }

    // Pass 3.
    void cycles() {
        std::vector<std::uint32_t> backCell(faces_.size(), kNone); // the cell behind, once seen
        for (std::uint32_t c = 0; c < b_.nCells; ++c) {
            std::uint32_t from = faces_[lastFace_[c]].end; // the word holding the current link
            bool fromTerminator = true;
            auto via = [&] {
                return fromTerminator ? "the terminator of cell " + num(c)
                                      : "the back link (on the cycle of cell " + num(c) + ")";
            };
            std::uint32_t target = termFace_[c];
            bool inFront = flagOf(w_[from]);
            for (std::size_t steps = 0;; ++steps) {
                if (steps > faces_.size()) // cannot happen: every step claims a new back side
                    fault(BrickPlace::Words, from,
                          "the face cycle of cell " + num(c) + " does not close");
                const Face& t = faces_[target];
                if (inFront) {
                    if (target != firstFace_[c])
                        fault(BrickPlace::Words, from,
                              via() + " leads to the front side of the face at word " +
                                  num(t.addr) + " (a face of cell " + num(t.cell) +
                                  "), but the cycle of cell " + num(c) +
                                  " must close at its first face, word " +
                                  num(faces_[firstFace_[c]].addr));
                    break;
                }
                auto side = [&] {
                    return via() + " leads to the back side of the face at word " + num(t.addr) +
                           ", ";
                };
                if (backFace_[target] == kNone)
                    fault(BrickPlace::Words, from,
                          side() + "which has no cell behind it in this brick (its back link is "
                                   "outside)");
                if (t.cell == c)
                    fault(BrickPlace::Words, from,
                          side() + "a face of cell " + num(c) +
                              "'s own sequence: the face would have cell " + num(c) +
                              " on both sides");
                if (backCell[target] != kNone)
                    fault(BrickPlace::Words, from,
                          side() + "which is already on the cycle of cell " +
                              num(backCell[target]) + ": the cycle of cell " + num(c) +
                              " does not close");
                backCell[target] = c;
                from = t.addr;
                fromTerminator = false;
                inFront = flagOf(w_[t.addr]);
                target = backFace_[target];
            }
        }
        for (std::size_t f = 0; f < faces_.size(); ++f)
            if (backFace_[f] != kNone && backCell[f] == kNone)
                fault(BrickPlace::Words, faces_[f].addr,
                      "the back side of this face (back link " + num(linkOf(w_[faces_[f].addr])) +
                          ") is on no cell's cycle: no terminator or back link leads to it");
    }

    // Pass 4.
    void boundary() const {
        const auto& list = b_.boundaryFaces;
        std::size_t k = 0;
        for (const Face& f : faces_) {
            if (!isOutside(linkOf(w_[f.addr]))) continue;
            if (k >= list.size())
                fault(BrickPlace::BoundaryFaces, k,
                      "the list ends after " + num(list.size()) +
                          " entries, but the face at word " + num(f.addr) +
                          " has an outside back link too");
            if (list[k] != f.addr)
                fault(BrickPlace::BoundaryFaces, k,
                      "entry " + num(list[k]) + ", expected " + num(f.addr) +
                          ": the list holds exactly the faces with an outside back link, in "
                          "array order");
            ++k;
        }
        if (k < list.size())
            fault(BrickPlace::BoundaryFaces, k,
                  "entry " + num(list[k]) +
                      " is one too many: no further face has an outside "
                      "back link");
    }

    const Brick& b_;
    const std::uint32_t* w_;
    std::uint32_t n_;
    bool bits16_;
    std::vector<Face> faces_;
    std::vector<std::uint32_t> firstFace_, lastFace_; // per cell: face ordinals
    std::vector<std::uint32_t> backFace_;             // per face: the back link's face, or kNone
    std::vector<std::uint32_t> faceAt_;   // per word: the face whose header it is, or kNone
    std::vector<std::uint32_t> termFace_; // per cell: the terminator's face
    std::vector<std::uint32_t> stamp_;    // per point: marks one face's vertices
    std::uint32_t stampValue_ = 0;
};

void checkHeader(const Brick& b) {
    namespace L = layout;
    if (b.indexBits != 16 && b.indexBits != 32)
        fault(BrickPlace::Header, L::kBrickIndexBits,
              "index width " + num(b.indexBits) + " bits: must be 16 or 32");
    const auto kind = static_cast<unsigned>(b.kind);
    if (kind < 1 || kind > 3)
        fault(BrickPlace::Header, L::kBrickKind,
              "geometry kind " + num(kind) +
                  ": must be 1 (triangles), 2 (triangles and quads) or 3 (general)");
    if (b.nPoints > b.nVertices)
        fault(BrickPlace::Header, L::kBrickPoints,
              "nPoints = " + num(b.nPoints) + " exceeds nVertices = " + num(b.nVertices));
    if (b.indexBits == 16 && b.nVertices > 65536)
        fault(BrickPlace::Header, L::kBrickVertices,
              "nVertices = " + num(b.nVertices) + " exceeds 65536, the limit of 16-bit indices");
    if (b.words.size() > kMaxBrickWords)
        fault(BrickPlace::Header, L::kBrickWords,
              "nWords = " + num(b.words.size()) + " exceeds " + num(kMaxBrickWords) +
                  ", the most that 24-bit links can address");
    for (int a = 0; a < 3; ++a) {
        const char ax[] = {'[', static_cast<char>('0' + a), ']', '\0'};
        if (!std::isfinite(b.lo[a]))
            fault(BrickPlace::Header, L::kBrickLo + 8 * a,
                  std::string("box lo") + ax + " is not finite");
        if (!std::isfinite(b.hi[a]))
            fault(BrickPlace::Header, L::kBrickHi + 8 * a,
                  std::string("box hi") + ax + " is not finite");
        if (!std::isfinite(b.origin[a]))
            fault(BrickPlace::Header, L::kBrickOrigin + 8 * a,
                  std::string("origin") + ax + " is not finite");
        if (!(b.lo[a] <= b.hi[a]))
            fault(BrickPlace::Header, L::kBrickLo + 8 * a,
                  std::string("box lo") + ax + " = " + real(b.lo[a]) + " exceeds hi" + ax + " = " +
                      real(b.hi[a]));
    }
}

void checkArrays(const Brick& b, const std::vector<FieldInfo>& fields) {
    if (b.positions.size() != 3 * static_cast<std::uint64_t>(b.nVertices))
        fault(BrickPlace::Positions, 0,
              num(b.positions.size()) + " coordinates for nVertices = " + num(b.nVertices) +
                  " (3 per vertex)");
    if (b.cellIds.size() != b.nCells)
        fault(BrickPlace::CellIds, 0,
              num(b.cellIds.size()) + " cell ids for nCells = " + num(b.nCells));
    if (b.fields.size() != fields.size())
        fault(BrickPlace::FieldValues, 0,
              num(b.fields.size()) + " field arrays for " + num(fields.size()) + " fields");
    if (b.fieldRanges.size() != fields.size())
        fault(BrickPlace::FieldRanges, 0,
              num(b.fieldRanges.size()) + " field ranges for " + num(fields.size()) + " fields");
    for (std::uint32_t f = 0; f < fields.size(); ++f) {
        const bool cell = fields[f].centring == Centring::Cell;
        const std::uint64_t expected = cell ? b.nCells : b.nVertices;
        if (b.fields[f].size() != expected)
            fault(BrickPlace::FieldValues, 0,
                  num(b.fields[f].size()) + " values, expected " + num(expected) + " (one per " +
                      (cell ? "cell" : "vertex") + ")",
                  f);
    }
    for (std::size_t i = 0; i < b.positions.size(); ++i)
        if (!std::isfinite(b.positions[i]))
            fault(BrickPlace::Positions, i / 3,
                  "coordinate " + num(i % 3) + " is not finite (" + real(b.positions[i]) + ")");
    std::vector<std::pair<std::uint32_t, std::uint32_t>> ids(b.nCells);
    for (std::uint32_t c = 0; c < b.nCells; ++c)
        ids[c] = {b.cellIds[c], c};
    std::sort(ids.begin(), ids.end());
    for (std::size_t k = 1; k < ids.size(); ++k)
        if (ids[k].first == ids[k - 1].first)
            fault(BrickPlace::CellIds, ids[k].second,
                  "global cell id " + num(ids[k].first) + " repeats (also local cell " +
                      num(ids[k - 1].second) + ")");
    for (std::uint32_t f = 0; f < fields.size(); ++f) {
        const auto& v = b.fields[f];
        float lo = 0, hi = 0;
        for (std::size_t i = 0; i < v.size(); ++i) {
            if (!std::isfinite(v[i]))
                fault(BrickPlace::FieldValues, i, "value " + real(v[i]) + " is not finite", f);
            if (i == 0 || v[i] < lo) lo = v[i];
            if (i == 0 || v[i] > hi) hi = v[i];
        }
        const FieldRange& r = b.fieldRanges[f];
        if (!(r.min == lo && r.max == hi))
            fault(BrickPlace::FieldRanges, f,
                  "stored range [" + real(r.min) + ", " + real(r.max) + "], but the values span [" +
                      real(lo) + ", " + real(hi) + "]" + (v.empty() ? " (no values: [0, 0])" : ""),
                  f);
    }
}

} // namespace

void checkBrick(const Brick& brick, const std::vector<FieldInfo>& fields) {
    checkHeader(brick);
    checkArrays(brick, fields);
    WordChecker(brick).run();
}

std::string placeText(const BrickFault& f, const std::vector<FieldInfo>& fields) {
    auto fieldName = [&] {
        return f.field < fields.size() ? "field '" + fields[f.field].name + "'"
                                       : "field " + num(f.field);
    };
    switch (f.place) {
    case BrickPlace::Header:
        return "header";
    case BrickPlace::Positions:
        return "vertex " + num(f.index);
    case BrickPlace::Words:
        return "word " + num(f.index);
    case BrickPlace::BoundaryFaces:
        return "boundary face entry " + num(f.index);
    case BrickPlace::CellIds:
        return "cell " + num(f.index);
    case BrickPlace::FieldValues:
        return fieldName() + " value " + num(f.index);
    case BrickPlace::FieldRanges:
        return fieldName() + " range";
    }
    return "?";
}

} // namespace detail

void validateBrick(const Brick& brick, std::size_t nFields, const std::vector<FieldInfo>& fields,
                   const std::string& where) {
    if (nFields != fields.size())
        throw std::invalid_argument("validateBrick: nFields = " + std::to_string(nFields) +
                                    ", but " + std::to_string(fields.size()) + " field infos");
    try {
        detail::checkBrick(brick, fields);
    } catch (const detail::BrickFault& f) {
        const std::string place = detail::placeText(f, fields);
        throw FormatError(where.empty() ? place : where + ": " + place, f.index, f.what);
    }
}

} // namespace tsfsl::format
