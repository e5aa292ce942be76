#include "tsfsl/assets/SurfaceFile.hpp"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <array>
#include <stdexcept>
#include <string>
#include <system_error>
#include <unistd.h>
#include <unordered_map>

namespace tsfsl {

namespace {

namespace fs = std::filesystem;

struct DoubleTraits : OpenMesh::DefaultTraits {
    using Point = OpenMesh::Vec3d;
    using Normal = OpenMesh::Vec3d;
};
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

constexpr std::array<const char*, 4> kExtensions{".obj", ".ply", ".stl", ".off"};

TriMesh toTriMesh(std::span<const SurfacePatch> patches) {
    TriMesh mesh;
    std::unordered_map<Label, TriMesh::VertexHandle> shared; // mesh point -> vertex
    for (const SurfacePatch& s : patches) {
        std::vector<TriMesh::VertexHandle> v(s.points.size());
        for (std::size_t i = 0; i < s.points.size(); ++i) {
            const Vec3& p = s.points[i];
            const Label m = s.meshPoints[i];
            if (m != SurfacePatch::kNoPoint) {
                const auto [it, added] = shared.try_emplace(m);
                if (added) it->second = mesh.add_vertex({p.x, p.y, p.z});
                v[i] = it->second;
            } else {
                v[i] = mesh.add_vertex({p.x, p.y, p.z});
            }
        }
        for (const std::array<std::uint32_t, 3>& t : s.triangles) {
            // OpenMesh's half-edge structure refuses a triangle that would make an edge or a
            // vertex non-manifold (a boundary that touches itself); such a triangle is added on
            // copies of its vertices, so that no triangle is lost.
            if (mesh.add_face(v[t[0]], v[t[1]], v[t[2]]).is_valid()) continue;
            std::array<TriMesh::VertexHandle, 3> copy;
            for (int k = 0; k < 3; ++k)
                copy[k] = mesh.add_vertex(mesh.point(v[t[k]]));
            mesh.add_face(copy[0], copy[1], copy[2]);
        }
    }
    return mesh;
}

} // namespace

bool isSurfaceFile(const fs::path& file) {
    const std::string ext = file.extension().string();
    for (const char* e : kExtensions)
        if (ext == e) return true;
    return false;
}

void writeSurfaceFile(std::span<const SurfacePatch> patches, const fs::path& file) {
    if (!isSurfaceFile(file))
        throw std::invalid_argument(file.string() +
                                    ": not a surface file (.obj, .ply, .stl, .off)");
    omlog().disable(); // (OpenMesh's writers log each file to stdout; its errors still go out)
    TriMesh mesh = toTriMesh(patches);
    OpenMesh::IO::Options options;
    if (file.extension() != ".stl") {
        mesh.request_face_normals();
        mesh.request_vertex_normals();
        mesh.update_normals();
        options += OpenMesh::IO::Options::VertexNormal;
    }
    // The temporary keeps the extension: OpenMesh picks its writer by it.
    std::string name = "."; // (appended piecewise: GCC 12 warns falsely on "." + string)
    name += file.stem().string();
    name += ".tmp-" + std::to_string(::getpid());
    name += file.extension().string();
    const fs::path tmp = file.parent_path() / name;
    std::error_code ec;
    if (!OpenMesh::IO::write_mesh(mesh, tmp.string(), options, 17)) {
        fs::remove(tmp, ec);
        throw std::system_error(std::make_error_code(std::errc::io_error),
                                file.string() + ": cannot write it (OpenMesh's writer failed)");
    }
    fs::rename(tmp, file, ec);
    if (ec) {
        std::error_code ignored;
        fs::remove(tmp, ignored);
        throw std::system_error(ec, file.string() + ": cannot write it");
    }
}

} // namespace tsfsl
