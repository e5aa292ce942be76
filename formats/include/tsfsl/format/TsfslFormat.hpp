// The .tsfsl format: constants, the encoding of a brick's TSFSL word array, and the in-memory form
// of a file. Standard library only: a renderer embeds formats/ and nothing else.
// The normative description is formats/tsfsl-format.md; this header and that text must agree.
//
// A brick's mesh is one array of 32-bit words (paper §3.3, §5.1). The faces of the sequence of
// cell c, [a, b, c'], are stored back to back as
//     [header a][geometry a][header b][geometry b][header c'][geometry c'][terminator][cell word]
// where a header carries the face's back link/flag, the terminator the front link/flag of the
// last face (paper §3.3), and the cell word the local index of the cell (paper §5.1, "the
// terminator is followed by a 32-bit int addressing the cell"). Sequences are stored in local cell
// order, so the cell word of the i-th sequence is i. Links are word addresses of face headers.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tsfsl::format {

// ---- file level --------------------------------------------------------------------------------
inline constexpr std::array<unsigned char, 8> kMagic = {0x89, 'T', 'S', 'F', 'S', 'L', '\r', '\n'};
inline constexpr std::uint16_t kVersionMajor = 1; // a reader refuses another major version
inline constexpr std::uint16_t kVersionMinor = 0; // a reader accepts any minor version
inline constexpr std::size_t kAlignment = 64;     // every section starts at a multiple of this

// ---- face header word --------------------------------------------------------------------------
//  bits  0..23  back link: word address of the face header the back side continues with, or
//               kLinkOutsideMesh / kLinkOutsideBrick
//  bit  24      back flag: the cell behind this face lies in front of the linked face
//  bit  25      last: this face ends its sequence; its geometry is followed by the terminator
//  bits 26..31  shape: kShapeTriangulated, 3 (triangle), 4 (quad), 5..62 (fan of that many
//               vertices), kShapeLongFan (fan, vertex count in the first geometry word)
//
// terminator word: bits 0..23 front link, bit 24 front flag, bits 25..31 zero.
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

// ---- face geometry records (the words after a header) ----------------------------------------
// Indices are brick-local vertex indices. indexBits 16: two per word, the first in the low half;
// an odd count is padded with 0xFFFF. indexBits 32: one per word. Each record's index list is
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

// A brick's geometry kind: the cheapest record set its faces need (paper §4.3.2).
enum class GeometryKind : std::uint8_t {
    Triangles = 1,      // triangle records only (tetrahedral bricks)
    TrianglesQuads = 2, // triangle and quad records
    General = 3,        // any record
};

enum class Centring : std::uint8_t { Cell = 0, Point = 1 };

struct FieldInfo {
    std::string name;
    Centring centring = Centring::Cell;
};

// A kD-tree node. Inner nodes split at `split` along `axis` (0, 1, 2): the child `low` holds
// x[axis] <= split, `high` x[axis] >= split. A leaf (axis == kLeaf) names its brick in `low`.
struct KdNode {
    static constexpr std::uint8_t kLeaf = 3;
    std::uint8_t axis = kLeaf;
    double split = 0;
    std::uint32_t low = 0, high = 0;
};

struct FieldRange {
    float min = 0, max = 0;
};

struct Brick {
    std::array<double, 3> lo{}, hi{}; // the brick's box (a kD-tree leaf)
    std::array<double, 3> origin{};   // positions are stored relative to this point
    std::uint8_t indexBits = 16;      // 16 or 32
    GeometryKind kind = GeometryKind::General;
    std::uint32_t nCells = 0;
    std::uint32_t nPoints = 0;        // mesh points; vertices [nPoints, nVertices) are centroids
    std::uint32_t nVertices = 0;      // nPoints + fan centroids
    std::vector<float> positions;     // 3 * nVertices, relative to origin
    std::vector<std::uint32_t> words; // the TSFSL array
    std::vector<std::uint32_t> boundaryFaces; // faces with an outside back link, ascending
    std::vector<std::uint32_t> cellIds;       // global cell id of each local cell
    std::vector<std::vector<float>> fields;   // per FieldInfo: nCells or nVertices values
    std::vector<FieldRange> fieldRanges;      // per FieldInfo
};

struct TsfslFile {
    std::string metadata; // JSON text (UTF-8), see the specification
    std::vector<FieldInfo> fields;
    std::vector<KdNode> nodes; // nodes[0] is the root
    std::vector<Brick> bricks;
};

// ---- decoding helpers (no validation: see TsfslReader for that) -------------------------------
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
[[nodiscard]] constexpr std::uint32_t makeHeader(std::uint32_t backLink, bool backFlag, bool last,
                                                 std::uint32_t shape) {
    return (backLink & kLinkMask) | (backFlag ? kFlagBit : 0u) | (last ? kLastBit : 0u) |
           (shape << kShapeShift);
}
[[nodiscard]] constexpr std::uint32_t makeTerminator(std::uint32_t frontLink, bool frontFlag) {
    return (frontLink & kLinkMask) | (frontFlag ? kFlagBit : 0u);
}

} // namespace tsfsl::format
