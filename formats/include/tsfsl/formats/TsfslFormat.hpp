// The .tsfsl format: constants, the in-memory form of a file, and (FaceRecord.hpp) the encoding of
// a brick's TSFSL word array. Standard library only: a renderer embeds formats/ and nothing else.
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

#include "tsfsl/formats/FaceRecord.hpp"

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

// The words of the TSFSL array (face headers, geometry records, terminators): FaceRecord.hpp.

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

} // namespace tsfsl::format
