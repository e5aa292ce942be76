// FaceOrdering: puts faces into the order PolyMesh (and OpenFOAM) expects.
//
// Importers of face-based formats (Fluent) meet faces in whatever order the file has, with
// internal and boundary faces interleaved and owner > neighbour where the writer chose so. This
// renumbers them into OpenFOAM's upper-triangular order:
//  * internal faces first, owner < neighbour (a face whose owner is the larger cell is flipped:
//    its vertex loop reversed and the two cells swapped, so its normal still points out of the
//    owner), sorted by (owner, neighbour); faces between the same two cells keep their order;
//  * then boundary faces, grouped by patch in patch order, each patch in the faces' input order.
// This is the order checkMesh's upper-triangular check asks for.
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <span>

namespace tsfsl {

struct FaceOrderingReport {
    Label flippedFaces = 0; // internal faces whose owner and neighbour were swapped
    bool changed = false;   // false: the mesh already was in this order
};

// `facePatch[f]` is the patch index of face f for boundary faces (neighbour == kNoCell) and is
// ignored for internal faces; `mesh.patches` give the names and types, their start and size are
// recomputed. Cell and point fields are untouched (cells and points are not renumbered).
// Throws std::invalid_argument if sizes disagree or a boundary face names no existing patch.
FaceOrderingReport orderFacesUpperTriangular(PolyMesh& mesh, std::span<const Label> facePatch);

// The same for a mesh whose boundary faces already are grouped by `mesh.patches`.
FaceOrderingReport orderFacesUpperTriangular(PolyMesh& mesh);

// True if the internal faces are in upper-triangular order (owner < neighbour, sorted by
// (owner, neighbour)) and internal faces precede boundary faces.
bool isUpperTriangular(const PolyMesh& mesh);

} // namespace tsfsl
