#include "tsfsl/assets/SurfaceDecimation.hpp"

#include "OpenMeshSurface.hpp"

#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModAspectRatioT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace tsfsl {

using detail::TriMesh;

void decimateSurfaces(std::span<SurfacePatch> patches, double keep) {
    if (!(keep > 0 && keep <= 1))
        throw std::invalid_argument("the fraction of triangles to keep must be in (0, 1], not " +
                                    std::to_string(keep));
    if (keep == 1 || patches.empty()) return;
    // All the patches in one mesh, so that the decimater keeps it manifold where they meet.
    std::vector<detail::VertexOrigin> origin;
    TriMesh mesh = detail::toTriMesh(patches, false, &origin);
    if (mesh.n_faces() == 0) return;
    OpenMesh::VPropHandleT<detail::VertexOrigin> vertexOrigin;
    OpenMesh::FPropHandleT<std::uint32_t> facePatch;
    mesh.add_property(vertexOrigin);
    mesh.add_property(facePatch);
    for (const auto& v : mesh.vertices())
        mesh.property(vertexOrigin, v) = origin[static_cast<std::size_t>(v.idx())];
    std::size_t face = 0; // (toTriMesh adds the patches' triangles in order)
    for (std::uint32_t p = 0; p < patches.size(); ++p)
        for (std::size_t t = 0; t < patches[p].triangles.size(); ++t)
            mesh.property(facePatch, mesh.face_handle(static_cast<int>(face++))) = p;

    mesh.request_vertex_status();
    mesh.request_edge_status();
    mesh.request_face_status();
    mesh.request_face_normals(); // (the normal-flipping module compares them)
    mesh.update_face_normals();
    // Locked: the mesh's border and the points where patches meet.
    for (const auto& v : mesh.vertices()) {
        bool border = mesh.is_boundary(v);
        for (auto f = mesh.cvf_begin(v); !border && f != mesh.cvf_end(v); ++f)
            border = mesh.property(facePatch, *f) != mesh.property(facePatch, *mesh.cvf_begin(v));
        if (border) mesh.status(v).set_locked(true);
    }
    OpenMesh::Decimater::DecimaterT<TriMesh> decimater(mesh);
    OpenMesh::Decimater::ModQuadricT<TriMesh>::Handle quadric;
    OpenMesh::Decimater::ModNormalFlippingT<TriMesh>::Handle noFlip;
    OpenMesh::Decimater::ModAspectRatioT<TriMesh>::Handle noSliver;
    decimater.add(quadric);
    decimater.add(noFlip);
    decimater.add(noSliver);
    if (!decimater.initialize()) throw std::runtime_error("OpenMesh's Decimater cannot start");
    const auto target =
        static_cast<std::size_t>(std::ceil(keep * static_cast<double>(mesh.n_faces())));
    decimater.decimate_to_faces(0, std::max<std::size_t>(target, 1));
    mesh.garbage_collection();

    // The patches again, each over the points its remaining triangles use.
    std::vector<SurfacePatch> out(patches.size());
    std::vector<std::vector<std::uint32_t>> local(patches.size());
    for (std::size_t p = 0; p < patches.size(); ++p) {
        out[p].name = patches[p].name;
        for (const SurfaceField& f : patches[p].fields)
            out[p].fields.push_back({f.name, f.components, {}, f.units, f.centring});
        local[p].assign(mesh.n_vertices(), ~std::uint32_t{0});
    }
    const auto pointIn = [&](std::uint32_t p, TriMesh::VertexHandle v) {
        std::uint32_t& l = local[p][static_cast<std::size_t>(v.idx())];
        if (l != ~std::uint32_t{0}) return l;
        const detail::VertexOrigin o = mesh.property(vertexOrigin, v);
        const SurfacePatch& from = patches[o.patch]; // (a shared point: the same everywhere)
        SurfacePatch& to = out[p];
        l = static_cast<std::uint32_t>(to.points.size());
        to.points.push_back(from.points[o.point]);
        to.meshPoints.push_back(from.meshPoints[o.point]);
        for (std::size_t k = 0; k < to.fields.size(); ++k) {
            const auto c = static_cast<std::size_t>(from.fields[k].components);
            const double* value = from.fields[k].values.data() + c * o.point;
            to.fields[k].values.insert(to.fields[k].values.end(), value, value + c);
        }
        return l;
    };
    for (const auto& f : mesh.faces()) {
        const std::uint32_t p = mesh.property(facePatch, f);
        std::array<std::uint32_t, 3> t{};
        std::size_t k = 0;
        for (const auto& v : f.vertices())
            t[k++] = pointIn(p, v);
        out[p].triangles.push_back(t);
    }
    std::move(out.begin(), out.end(), patches.begin());
}

} // namespace tsfsl
