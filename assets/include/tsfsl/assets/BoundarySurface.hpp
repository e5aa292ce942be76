// Boundary patches as triangle surfaces, for renderers' asset formats (issue 17). Each face is
// split as the .tsfsl splits it (tsfsl/builder/FaceTriangulation.hpp: triangles as they are, quads
// on their valid diagonal, fans about the vertex centroid, faces not star-shaped by their explicit
// triangles), so a surface shows what tsfsl-render's walk crosses. Triangles keep the face's
// orientation: a boundary face's normal points out of its owner cell, out of the domain.
#pragma once

#include "tsfsl/assets/SurfaceFields.hpp"
#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace tsfsl {

struct SurfacePatch {
    std::string name;
    std::vector<Vec3> points;                            // the patch's own points
    std::vector<Label> meshPoints;                       // per point: its mesh point, or kNoPoint
    std::vector<std::array<std::uint32_t, 3>> triangles; // indices into points
    std::vector<SurfaceField> fields;                    // values at the points
    static constexpr Label kNoPoint = -1; // a point the mesh has not: a fan's centroid, ...
};

// The boundary patches `names` (every patch, in mesh order, when empty), each as its faces'
// triangles over its own points. `tri` is triangulateFaces(mesh). Each patch carries
// `pointFields` (fieldsAtPoints) at its points: a mesh point's value, a fan centroid the mean of
// its face's vertex values (as the .tsfsl's centroids, BrickBuilder). Throws
// std::invalid_argument for a name the mesh has no patch of, naming the patches it has.
[[nodiscard]] std::vector<SurfacePatch> boundarySurfaces(const PolyMesh& mesh,
                                                         const FaceTriangulation& tri,
                                                         std::span<const std::string> names = {},
                                                         std::span<const Field> pointFields = {});

} // namespace tsfsl
