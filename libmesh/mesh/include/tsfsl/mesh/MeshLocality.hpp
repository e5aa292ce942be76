// MeshLocality: renumbers a mesh so that what is close in space is close in memory.
//
// Solver-written meshes often number cells and points in no spatial order (polyDualMesh: cells
// in TetGen's point order, points in its tetrahedron order), so every pass that walks a region
// of the mesh (a brick) jumps through all of memory and waits on DRAM for each face and point.
// Renumbering once costs a few sorts; every later pass then reads mostly from cache.
//  * cells in Morton (Z-order) of a point of each cell (its first face's first vertex);
//  * faces in OpenFOAM's order for the new cell numbers: internal faces by (owner, neighbour) with
//    owner < neighbour (a face whose cells swap is reversed, so its normal still points out of
//    its owner), then boundary faces patch by patch, each patch by owner;
//  * points in Morton order of their positions.
// Patches keep their names, types and sizes; cell and point fields are permuted with their
// cells and points.
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <vector>

namespace tsfsl {

struct MeshRenumbering {
    std::vector<Label> oldCell;  // new cell -> old cell
    std::vector<Label> oldPoint; // new point -> old point
};

// The renumbered mesh. The mesh must be valid (labels in range, boundary faces grouped by patch).
PolyMesh renumberForLocality(const PolyMesh& mesh, MeshRenumbering* renumbering = nullptr);
// The same, consuming `mesh`: each of its arrays is freed as soon as the renumbered copy no
// longer needs it, so that the peak is about one and a half meshes instead of two. What is left
// of `mesh` is its sizes, patches and field names, without points, faces or values.
PolyMesh renumberForLocality(PolyMesh&& mesh, MeshRenumbering* renumbering = nullptr);

} // namespace tsfsl
