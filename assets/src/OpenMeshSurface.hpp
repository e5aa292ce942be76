// The patches as one OpenMesh triangle mesh (double precision), what every surface writer of
// assets/ starts from.
#pragma once

#include "tsfsl/assets/BoundarySurface.hpp"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <cstdint>
#include <span>
#include <vector>

namespace tsfsl::detail {

struct DoubleTraits : OpenMesh::DefaultTraits {
    using Point = OpenMesh::Vec3d;
    using Normal = OpenMesh::Vec3d;
};
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

// Points shared in the mesh are shared here (a closed boundary stays closed). OpenMesh's
// half-edge structure refuses a triangle that would make an edge or a vertex non-manifold (a
// boundary that touches itself); such a triangle is added on copies of its vertices, so that no
// triangle is lost. With `normals`, the vertex normals are computed (OpenMesh's update_normals).
// The faces are the patches' triangles in order, patch by patch. With `origin`, it is given per
// vertex the point it stands for: its patch (the first that holds it) and its index there.
struct VertexOrigin {
    std::uint32_t patch = 0, point = 0;
};
TriMesh toTriMesh(std::span<const SurfacePatch> patches, bool normals,
                  std::vector<VertexOrigin>* origin = nullptr);

} // namespace tsfsl::detail
