// A tetrahedralisation as a mesh model of its own: each tet a cell of four triangles, its faces
// matched (CellFaceMatching.hpp), the source's boundary patches kept (each boundary triangle in
// the patch of the face it splits), its fields carried over (TetFields.hpp). Every writer then
// takes it: a .vtu of VTK_TETRA cells, a tet-only .tsfsl, a .vtm, an OpenFOAM case.
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"
#include "tsfsl/tetra/Tetrahedralize.hpp"

namespace tsfsl {

// Throws std::invalid_argument where the tets do not make a mesh (a triangle in three tets, a
// patch face that is no boundary triangle): a result checkTetMesh would not pass.
[[nodiscard]] PolyMesh tetPolyMesh(const PolyMesh& mesh, const Tetrahedralization& t);

} // namespace tsfsl
