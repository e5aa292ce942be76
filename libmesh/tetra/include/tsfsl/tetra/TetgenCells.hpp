// TetGen (Si, "TetGen, a Delaunay-based quality tetrahedral mesh generator", ACM TOMS 2015;
// Debian's libtet1.5-dev) as the robust scheme for the cells the centroid scheme cannot take
// (not star-shaped from their centre): each such cell's triangulated boundary, split exactly as
// the .tsfsl splits its faces, is tetrahedralised as a piecewise linear complex with the boundary
// kept as it is (switches "pYQ": no Steiner point on a face, so the neighbours still conform;
// Steiner points inside the cell where needed).
#pragma once

#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"
#include "tsfsl/tetra/TetMesh.hpp"

#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace tsfsl {

// TetGen gave back what it must not (a changed boundary, a bad point id): a bug, named by cell.
struct TetrahedralizationError : std::runtime_error {
    Label cell;
    TetrahedralizationError(Label c, const std::string& what) : std::runtime_error(what), cell(c) {}
};

// Replaces the tets of `cells` (ascending) in `tets` with TetGen's tetrahedralisation of each
// cell's boundary; fanCentroid as fanCentroidIds gives it (the fan faces' centroid point ids in
// `tets`). New interior points are appended to tets.points. Returns the cells TetGen could not
// take (its boundary triangles intersect each other, as in cells checkMesh fails for "face
// pyramids"): their tets stay as they were. TetGen runs in a child process for each cell
// (TetgenCells.cpp says why).
[[nodiscard]] std::vector<Label> retetrahedralizeCells(const PolyMesh& mesh,
                                                       const FaceTriangulation& triangulation,
                                                       std::span<const Label> fanCentroid,
                                                       std::span<const Label> cells, TetMesh& tets);

} // namespace tsfsl
