// Iso-surfaces of a scalar point field, as assets (issue 17): the mesh's polyhedra are split into
// the papers' centroid tetrahedra (tetra/, Tetrahedralize.hpp: fan triangles of the faces coned
// to the cell centre, TetGen for the cells not star-shaped from it), the field taken at the added
// points as TetFields does (a face centroid the mean of its vertices, a cell centre by mean value
// coordinates: both exact for a linear field), and each tetrahedron marched: the surface crosses an
// edge whose ends lie on either side of the value, at the point linear interpolation puts it.
// Points on an edge are shared by the tetrahedra around it, so the surface is closed wherever it
// does not reach the mesh's boundary; a linear field gives the exact plane. Where a vertex holds
// the value itself, the surface passes through it (one point, whichever edges reach it) and
// triangles of no area are left out. Triangles face the way the field increases.
#pragma once

#include "tsfsl/assets/BoundarySurface.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace tsfsl {

struct IsoValue {
    std::string field; // a scalar field of the mesh (a cell field is averaged to the points)
    double value = 0;
};

// The surface's name: "FIELD=VALUE", the value in the shortest form that reads back to it.
[[nodiscard]] std::string isoSurfaceName(const IsoValue& iso);
// "FIELD=VALUE" (split at the last '='), or nothing where the text is not of that form or VALUE
// is not a finite number.
[[nodiscard]] std::optional<IsoValue> parseIsoValue(std::string_view text);

// One surface per entry of `isos`, in order, named by isoSurfaceName, each carrying `pointFields`
// (fieldsAtPoints) interpolated as the surface's points are. A point's meshPoints entry is
// kNoPoint: iso-surfaces share no points with the boundary. Throws std::invalid_argument for an
// unknown field (naming those there are) or one that is not scalar, for a value that is not
// finite, and TetGen's errors where it fails a cell.
[[nodiscard]] std::vector<SurfacePatch> isoSurfaces(const PolyMesh& mesh,
                                                    std::span<const IsoValue> isos,
                                                    std::span<const Field> pointFields = {});

} // namespace tsfsl
