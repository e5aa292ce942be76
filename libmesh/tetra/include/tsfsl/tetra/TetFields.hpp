// The mesh's fields on its tetrahedralisation: what a .vtu of the tets carries, and what the tet
// ray caster samples. A cell field gives each tet its cell's value. A point field keeps the mesh's
// values at the mesh's points; an added point gets
//  * a face centroid: the mean of its face's vertex values, as the .tsfsl's fan centroids do
//    (BrickBuilder), so that TSFSL and the tets interpolate alike on fan triangles;
//  * a cell centre or a point TetGen put inside a cell: the mean value interpolation (Ju, Schaefer
//    and Warren 2005, math/MeanValueCoordinates.hpp; TSFSL paper §4.3.3) of the values on the
//    cell's triangulated boundary, which reproduces linear fields exactly (where its weights
//    cannot be formed, the mean of the boundary values).
#pragma once

#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"
#include "tsfsl/tetra/TetMesh.hpp"

#include <span>

namespace tsfsl {

// `field` (cell- or point-centred, any number of components) on `tets`, made from `mesh` with its
// faces split as `triangulation` says and the fan centroids at `fanCentroid` (fanCentroidIds).
// The result has the field's name, units and components; a cell field becomes one value per tet
// (centring Cell), a point field one per tet point. Throws std::invalid_argument for a field whose
// size does not fit the mesh.
[[nodiscard]] Field tetField(const PolyMesh& mesh, const FaceTriangulation& triangulation,
                             std::span<const Label> fanCentroid, const TetMesh& tets,
                             const Field& field);

} // namespace tsfsl
