// The papers' scheme for equivalent tetrahedra (TSFSL paper §5.2): every face split exactly as the
// .tsfsl splits it (FaceTriangulation: triangles, quads on their stored diagonal, centroid fans,
// constrained triangulations of the faces that are not star-shaped), and each of a cell's face
// triangles joined to the cell's centre (OpenFOAM's, as mesh/Geometry computes it). Neighbours
// split their shared face alike, so the result conforms. It is exact for cells that are
// star-shaped from their centre; checkTetMesh (TetMeshCheck.hpp) finds those that are not.
#pragma once

#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"
#include "tsfsl/tetra/TetMesh.hpp"

namespace tsfsl {

// Points: the mesh's, then one per fan face (its vertex mean, FaceTriangulation's faceFan), then
// one per cell (its centre). Requires a mesh with valid labels (checkMesh's index checks clean).
[[nodiscard]] TetMesh centroidTetrahedralization(const PolyMesh& mesh,
                                                 const FaceTriangulation& triangulation);

} // namespace tsfsl
