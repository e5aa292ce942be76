// The words of a brick's TSFSL array, face by face: the face header, the geometry record after it,
// the terminator (formats/tsfsl-format.md, "The TSFSL array": "Layout" and "Geometry records";
// paper §3.3, §4.3.2, §5.1). This header is the one place in code that encodes and decodes them:
// the builder (libmesh/builder), the validator and the walker (formats) and the renderer all use
// it, and the viewer's GLSL decoder (viewer/shaders/FaceRecord.glsl) is its line-by-line copy,
// its constants generated from this header and its results tested against it. Only
// tests/support/ReferenceBrickEncoder.hpp encodes records on its own, on purpose: it is the tests'
// oracle.
//
// Every function is inline, allocation-free and works on plain 32-bit words with unsigned integer
// operations (masks, shifts, additions) and the constants below, so that a GLSL decoder can be a
// line-by-line copy and be tested against this one on the same words. The decoders come in two
// kinds:
//   - checked: decodeRecordChecked, for untrusted words (the validator, BrickWalker's scan);
//   - trusted: everything else; they assume a brick that passed validateBrick (readTsfsl does that
//     for every brick) and read out of bounds on a damaged one.
#pragma once

#include <cstdint>

namespace tsfsl::format {

// ---- face header word (spec "Layout", "Face header") --------------------------------------------
//  bits  0..23  back link: word address of the face header the back side continues with, or
//               kLinkOutsideMesh / kLinkOutsideBrick
//  bit  24      back flag: the cell behind this face lies in front of the linked face
//  bit  25      last: this face ends its sequence; its geometry is followed by the terminator
//  bits 26..31  shape: kShapeTriangulated, 3 (triangle), 4 (quad), 5..62 (fan of that many
//               vertices), kShapeLongFan (fan, vertex count in the first geometry word)
//
// terminator word: bits 0..23 front link, bit 24 front flag, bits 25..31 zero; the cell word (the
// local cell index) follows it.
inline constexpr std::uint32_t kLinkMask = (1u << 24) - 1;
inline constexpr std::uint32_t kLinkOutsideMesh = kLinkMask;      // behind: outside the mesh
inline constexpr std::uint32_t kLinkOutsideBrick = kLinkMask - 1; // behind: a cell of another brick
inline constexpr std::uint32_t kMaxBrickWords = kLinkMask - 1;    // nWords <= this: addresses < it
inline constexpr std::uint32_t kFlagBit = 1u << 24;
inline constexpr std::uint32_t kLastBit = 1u << 25;
inline constexpr unsigned kShapeShift = 26;
inline constexpr std::uint32_t kShapeTriangulated = 0; // non-star face: explicit triangles
inline constexpr std::uint32_t kShapeLongFan = 63;     // fan with >= 63 vertices
inline constexpr std::uint32_t kMaxShortFan = 62;

// ---- geometry records (spec "Geometry records") -------------------------------------------------
// Indices are brick-local vertex indices. 16-bit indices: two per word, the first in the low half;
// an odd count is padded with kIndexPad. 32-bit indices: one per word. Each record's index list is
// one stream, padded once at its end.
//   triangle (3):            indices v0 v1 v2
//   quad (4):                indices v0 v1 v2 v3; intersected as (v0,v1,v2) and (v0,v2,v3)
//   fan (5..62):             word r2 (float32 bits), indices c v0 .. v(n-1);
//                            triangles (c, v_i, v_(i+1 mod n)), c the centroid vertex
//   long fan (63):           word n, word r2, indices c v0 .. v(n-1)
//   triangulated (0):        word n | (t << 16), word r2, indices c v0 .. v(n-1), then 3t
//                            indices: the t triangles (brick vertex indices, each a face vertex)
// r2 is the squared radius of the sphere about c that holds every vertex of the face. Vertices are
// ordered so that the right-hand normal points toward the cell of the face's sequence (the cell
// in front); every triangle above has that orientation.
inline constexpr std::uint32_t kIndexPad = 0xFFFFu;       // the unused half of a 16-bit stream
inline constexpr std::uint32_t kCountMask = 0xFFFFu;      // triangulated count word: n bits
inline constexpr unsigned kTriangleCountShift = 16;       // triangulated count word: t bits
inline constexpr std::uint32_t kMaxTriangulated = 0xFFFF; // the most n and t of a count word hold

// ---- header and terminator --------------------------------------------------------------------
[[nodiscard]] constexpr std::uint32_t linkOf(std::uint32_t word) {
    return word & kLinkMask;
}
[[nodiscard]] constexpr bool flagOf(std::uint32_t word) {
    return (word & kFlagBit) != 0;
}
[[nodiscard]] constexpr bool isLast(std::uint32_t header) {
    return (header & kLastBit) != 0;
}
[[nodiscard]] constexpr std::uint32_t shapeOf(std::uint32_t header) {
    return header >> kShapeShift;
}
// A back link that names no face: the cell behind is outside the mesh or in another brick.
[[nodiscard]] constexpr bool isOutside(std::uint32_t link) {
    return link == kLinkOutsideMesh || link == kLinkOutsideBrick;
}
[[nodiscard]] constexpr std::uint32_t makeHeader(std::uint32_t backLink, bool backFlag, bool last,
                                                 std::uint32_t shape) {
    return (backLink & kLinkMask) | (backFlag ? kFlagBit : 0u) | (last ? kLastBit : 0u) |
           (shape << kShapeShift);
}
[[nodiscard]] constexpr std::uint32_t makeTerminator(std::uint32_t frontLink, bool frontFlag) {
    return (frontLink & kLinkMask) | (frontFlag ? kFlagBit : 0u);
}

// ---- record shapes and sizes ------------------------------------------------------------------
// The shape of a fan of n >= 5 vertices.
[[nodiscard]] constexpr std::uint32_t fanShape(std::uint32_t n) {
    return n <= kMaxShortFan ? n : kShapeLongFan;
}
// Fans and triangulated faces store r2 and start their stream with the centroid c.
[[nodiscard]] constexpr bool hasCentroid(std::uint32_t shape) {
    return shape != 3 && shape != 4;
}
// Long fans and triangulated faces store their counts in the word after the header.
[[nodiscard]] constexpr bool hasCountWord(std::uint32_t shape) {
    return shape == kShapeLongFan || shape == kShapeTriangulated;
}
// The words between the header and the index stream: count word, r2.
[[nodiscard]] constexpr std::uint32_t wordsBeforeStream(std::uint32_t shape) {
    return (hasCountWord(shape) ? 1u : 0u) + (hasCentroid(shape) ? 1u : 0u);
}
// The stream's length: centroid, polygon, triangle corners.
[[nodiscard]] constexpr std::uint32_t indexCount(std::uint32_t shape, std::uint32_t nPolygon,
                                                 std::uint32_t nTriangles) {
    return (hasCentroid(shape) ? 1u : 0u) + nPolygon + 3 * nTriangles;
}
[[nodiscard]] constexpr std::uint32_t streamWords(std::uint32_t nIndices, bool bits16) {
    return bits16 ? (nIndices + 1) / 2 : nIndices;
}
// The words of a face: its header and its record.
[[nodiscard]] constexpr std::uint32_t recordWords(std::uint32_t shape, std::uint32_t nPolygon,
                                                  std::uint32_t nTriangles, bool bits16) {
    return 1 + wordsBeforeStream(shape) +
           streamWords(indexCount(shape, nPolygon, nTriangles), bits16);
}
// The count word of a long fan (n) or a triangulated face (n | t << 16).
[[nodiscard]] constexpr std::uint32_t makeCountWord(std::uint32_t shape, std::uint32_t nPolygon,
                                                    std::uint32_t nTriangles) {
    return shape == kShapeTriangulated ? nPolygon | (nTriangles << kTriangleCountShift) : nPolygon;
}

// Where the parts of one face's record lie (word addresses into the brick's array).
struct FaceRecord {
    std::uint32_t shape = 0;
    std::uint32_t nPolygon = 0;   // polygon vertices
    std::uint32_t nTriangles = 0; // explicit triangles (kShapeTriangulated), else 0
    std::uint32_t r2Word = 0;     // address of r2 (hasCentroid(shape))
    std::uint32_t stream = 0;     // address of the index stream's first word
    std::uint32_t nIndices = 0;   // stream length: centroid + polygon + 3 * triangles
    std::uint32_t end = 0;        // the word after the record: the next header, or the terminator
};

// The record of the face at `face` with this shape and these counts (nothing is read).
[[nodiscard]] constexpr FaceRecord recordLayout(std::uint32_t face, std::uint32_t shape,
                                                std::uint32_t nPolygon, std::uint32_t nTriangles,
                                                bool bits16) {
    FaceRecord r;
    r.shape = shape;
    r.nPolygon = nPolygon;
    r.nTriangles = nTriangles;
    r.stream = face + 1 + wordsBeforeStream(shape);
    r.r2Word = r.stream - 1; // r2 is the word before the stream
    r.nIndices = indexCount(shape, nPolygon, nTriangles);
    r.end = r.stream + streamWords(r.nIndices, bits16);
    return r;
}

// ---- decoding, trusted (a validated brick) ----------------------------------------------------
// One recordLayout call per shape, each with the counts and shape it can know as constants: inlined
// in a hot loop (the renderer's cycle walk, crossFace), each branch then folds to a few additions
// instead of the general arithmetic of wordsBeforeStream and indexCount.
[[nodiscard]] constexpr FaceRecord decodeRecord(const std::uint32_t* w, std::uint32_t face,
                                                bool bits16) {
    const std::uint32_t shape = shapeOf(w[face]);
    switch (shape) {
    case 3:
        return recordLayout(face, 3, 3, 0, bits16);
    case 4:
        return recordLayout(face, 4, 4, 0, bits16);
    case kShapeLongFan:
        return recordLayout(face, kShapeLongFan, w[face + 1], 0, bits16);
    case kShapeTriangulated:
        return recordLayout(face, kShapeTriangulated, w[face + 1] & kCountMask,
                            w[face + 1] >> kTriangleCountShift, bits16);
    default: // short fan (a validated brick has no shape 1 or 2): the shape is the count
        return recordLayout(face, shape, shape, 0, bits16);
    }
}
[[nodiscard]] constexpr std::uint32_t recordEnd(const std::uint32_t* w, std::uint32_t face,
                                                bool bits16) {
    return decodeRecord(w, face, bits16).end;
}
// Index i of a stream.
[[nodiscard]] constexpr std::uint32_t recordIndex(const std::uint32_t* w, std::uint32_t stream,
                                                  std::uint32_t i, bool bits16) {
    return bits16 ? (w[stream + i / 2] >> ((i & 1u) * 16)) & 0xFFFFu : w[stream + i];
}
// The word that holds index i of a stream.
[[nodiscard]] constexpr std::uint32_t recordIndexWord(std::uint32_t stream, std::uint32_t i,
                                                      bool bits16) {
    return stream + (bits16 ? i / 2 : i);
}
// The cell word of the sequence that the face at `last` (marked last) ends: after the terminator.
[[nodiscard]] constexpr std::uint32_t sequenceCell(const std::uint32_t* w, std::uint32_t last,
                                                   bool bits16) {
    return w[recordEnd(w, last, bits16) + 1];
}
// The next face header in array order: the next record, or after a last face's terminator and
// cell word the next sequence's first face.
[[nodiscard]] constexpr std::uint32_t nextHeader(const std::uint32_t* w, std::uint32_t face,
                                                 bool bits16) {
    return recordEnd(w, face, bits16) + (isLast(w[face]) ? 2 : 0);
}

// ---- decoding, checked (untrusted words) ------------------------------------------------------
enum class RecordStatus { Ok, BadShape, Truncated, BadCount };

// The record of the face whose header is w[h], h < n: checks only that the shape is a record
// shape, that the counts are sensible and that the record fits in w[0, n). On BadCount, r holds
// the counts read (for messages).
[[nodiscard]] constexpr RecordStatus decodeRecordChecked(const std::uint32_t* w, std::uint32_t n,
                                                         std::uint32_t h, bool bits16,
                                                         FaceRecord& r) {
    const std::uint32_t shape = shapeOf(w[h]);
    r = FaceRecord{};
    r.shape = shape;
    if (shape == 1 || shape == 2) return RecordStatus::BadShape;
    if (hasCountWord(shape)) {
        if (h + 1 >= n) return RecordStatus::Truncated;
        const std::uint32_t count = w[h + 1];
        if (shape == kShapeLongFan) {
            r.nPolygon = count;
            if (count <= kMaxShortFan) return RecordStatus::BadCount;
            // 16-bit streams hold two indices a word: a longer count cannot fit in any brick, and
            // refusing it here keeps the 32-bit sums of recordLayout from overflowing
            if (count > 2 * kMaxBrickWords) return RecordStatus::Truncated;
        } else {
            r.nPolygon = count & kCountMask;
            r.nTriangles = count >> kTriangleCountShift;
            if (r.nPolygon < 3 || r.nTriangles < 1) return RecordStatus::BadCount;
        }
    } else {
        r.nPolygon = shape;
    }
    const std::uint64_t end =
        std::uint64_t{h} + recordWords(shape, r.nPolygon, r.nTriangles, bits16);
    if (end > n) return RecordStatus::Truncated;
    r = recordLayout(h, shape, r.nPolygon, r.nTriangles, bits16);
    return RecordStatus::Ok;
}

// ---- encoding ---------------------------------------------------------------------------------
// Writes a face's header and record at w[face]: `header` (makeHeader, its shape the record's),
// then the count word, r2 (hasCentroid) and the stream of indexCount(shape, nPolygon, nTriangles)
// `indices` (c v0 .. v(n-1) and the triangle corners; v0 .. v(n-1) for triangles and quads),
// packed and padded. Returns the word after the record. w must hold recordWords(...) words there.
constexpr std::uint32_t encodeRecord(std::uint32_t* w, std::uint32_t face, std::uint32_t header,
                                     std::uint32_t nPolygon, std::uint32_t nTriangles,
                                     std::uint32_t r2Bits, const std::uint32_t* indices,
                                     bool bits16) {
    const std::uint32_t shape = shapeOf(header);
    const FaceRecord r = recordLayout(face, shape, nPolygon, nTriangles, bits16);
    w[face] = header;
    if (hasCountWord(shape)) w[face + 1] = makeCountWord(shape, nPolygon, nTriangles);
    if (hasCentroid(shape)) w[r.r2Word] = r2Bits;
    if (bits16) {
        for (std::uint32_t i = 0; i < r.nIndices; i += 2)
            w[r.stream + i / 2] =
                (indices[i] & 0xFFFFu) | ((i + 1 < r.nIndices ? indices[i + 1] : kIndexPad) << 16);
    } else {
        for (std::uint32_t i = 0; i < r.nIndices; ++i)
            w[r.stream + i] = indices[i];
    }
    return r.end;
}

} // namespace tsfsl::format
