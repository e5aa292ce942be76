#include "tsfsl/assets/SurfaceFile.hpp"

#include "AtomicWrite.hpp"
#include "GltfFile.hpp"
#include "OpenMeshSurface.hpp"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <array>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace tsfsl {

namespace fs = std::filesystem;

namespace {

constexpr std::array<const char*, 6> kExtensions{".obj", ".ply", ".stl", ".off", ".glb", ".gltf"};

} // namespace

detail::TriMesh detail::toTriMesh(std::span<const SurfacePatch> patches, bool normals,
                                  std::vector<VertexOrigin>* origin) {
    TriMesh mesh;
    std::uint32_t patch = 0;
    const auto standsFor = [&](std::size_t i) {
        if (origin != nullptr) origin->push_back({patch, static_cast<std::uint32_t>(i)});
    };
    // (add_face reports each triangle it refuses on omerr; they are added on copies below)
    struct Quiet {
        Quiet() { omerr().disable(); }
        ~Quiet() { omerr().enable(); }
    } quiet;
    std::unordered_map<Label, TriMesh::VertexHandle> shared; // mesh point -> vertex
    for (const SurfacePatch& s : patches) {
        std::vector<TriMesh::VertexHandle> v(s.points.size());
        for (std::size_t i = 0; i < s.points.size(); ++i) {
            const Vec3& p = s.points[i];
            const Label m = s.meshPoints[i];
            if (m != SurfacePatch::kNoPoint) {
                const auto [it, added] = shared.try_emplace(m);
                if (added) it->second = mesh.add_vertex({p.x, p.y, p.z}), standsFor(i);
                v[i] = it->second;
            } else {
                v[i] = mesh.add_vertex({p.x, p.y, p.z});
                standsFor(i);
            }
        }
        for (const std::array<std::uint32_t, 3>& t : s.triangles) {
            if (mesh.add_face(v[t[0]], v[t[1]], v[t[2]]).is_valid()) continue;
            std::array<TriMesh::VertexHandle, 3> copy;
            for (int k = 0; k < 3; ++k)
                copy[k] = mesh.add_vertex(mesh.point(v[t[k]])), standsFor(t[k]);
            mesh.add_face(copy[0], copy[1], copy[2]);
        }
        ++patch;
    }
    if (normals) {
        mesh.request_face_normals();
        mesh.request_vertex_normals();
        mesh.update_normals();
    }
    return mesh;
}

bool isSurfaceFile(const fs::path& file) {
    const std::string ext = file.extension().string();
    for (const char* e : kExtensions)
        if (ext == e) return true;
    return false;
}

void writeSurfaceFile(std::span<const SurfacePatch> patches, const fs::path& file,
                      const SurfaceFileOptions& options) {
    if (!isSurfaceFile(file))
        throw std::invalid_argument(file.string() +
                                    ": not a surface file (.obj, .ply, .stl, .off, .glb, .gltf)");
    const fs::path ext = file.extension();
    if (ext == ".glb" || ext == ".gltf") {
        detail::writeGltf(patches, file, options);
        return;
    }
    omlog().disable(); // (OpenMesh's writers log each file to stdout; its errors still go out)
    const bool normals = ext != ".stl"; // (STL has facet normals only: its writer makes them)
    const detail::TriMesh mesh = detail::toTriMesh(patches, normals);
    OpenMesh::IO::Options io;
    if (normals) io += OpenMesh::IO::Options::VertexNormal;
    detail::writeBeside(
        file,
        [&](const fs::path& tmp) { return OpenMesh::IO::write_mesh(mesh, tmp.string(), io, 17); },
        "OpenMesh's writer");
}

} // namespace tsfsl
