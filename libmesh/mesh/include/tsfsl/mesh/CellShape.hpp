// Cell shapes as checkMesh counts them ("Overall number of cells of each type"): a cell is matched
// against OpenFOAM's cell models by topology alone (its faces' sizes, its distinct vertices, and
// that its faces close up into a genus-0 surface); anything else is a polyhedron.
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <array>
#include <cstdint>
#include <string_view>

namespace tsfsl {

enum class CellShape : std::uint8_t {
    Hexahedron,  // 6 quads, 8 vertices
    Prism,       // 2 triangles + 3 quads, 6 vertices
    Wedge,       // OpenFOAM's degenerate hex: 2 triangles + 4 quads, 7 vertices
    Pyramid,     // 1 quad + 4 triangles, 5 vertices
    TetWedge,    // 2 triangles + 2 quads, 5 vertices
    Tetrahedron, // 4 triangles, 4 vertices
    Polyhedron,  // anything else
};
inline constexpr int kCellShapeCount = 7;

// checkMesh's plural names, in checkMesh's order: "hexahedra", "prisms", "wedges", "pyramids",
// "tet wedges", "tetrahedra", "polyhedra".
std::string_view cellShapeName(CellShape shape);

CellShape classifyCell(const PolyMesh& mesh, const CellFaces& cellFaces, Label cell);

// Counts per shape, indexed by CellShape (parallel).
std::array<std::int64_t, kCellShapeCount> countCellShapes(const PolyMesh& mesh,
                                                          const CellFaces& cellFaces);

} // namespace tsfsl
