#include "tsfsl/assets/BoundarySurface.hpp"

#include <algorithm>
#include <stdexcept>

namespace tsfsl {

namespace {

const Patch& findPatch(const PolyMesh& mesh, const std::string& name) {
    for (const Patch& p : mesh.patches)
        if (p.name == name) return p;
    std::string known;
    for (const Patch& p : mesh.patches)
        known += (known.empty() ? "" : ", ") + p.name;
    throw std::invalid_argument("no boundary patch '" + name +
                                "'; the mesh has: " + (known.empty() ? "none" : known));
}

SurfacePatch surfaceOf(const PolyMesh& mesh, const FaceTriangulation& tri, const Patch& patch,
                       std::vector<std::uint32_t>& local) {
    constexpr std::uint32_t kUnset = ~std::uint32_t{0};
    SurfacePatch s;
    s.name = patch.name;
    const Label centroid = mesh.nPoints(); // the id appendFaceTriangles gives a fan's centroid
    std::vector<std::array<Label, 3>> faceTriangles;
    for (Label f = patch.start; f < patch.start + patch.size; ++f) {
        faceTriangles.clear();
        appendFaceTriangles(mesh, tri, f, centroid, faceTriangles);
        std::uint32_t centroidLocal = kUnset;
        auto localOf = [&](Label v) {
            if (v == centroid) {
                if (centroidLocal == kUnset) {
                    centroidLocal = static_cast<std::uint32_t>(s.points.size());
                    s.points.push_back(faceFan(mesh.points, mesh.face(f)).centroid);
                    s.meshPoints.push_back(SurfacePatch::kNoPoint);
                }
                return centroidLocal;
            }
            std::uint32_t& l = local[static_cast<std::size_t>(v)];
            if (l == kUnset) {
                l = static_cast<std::uint32_t>(s.points.size());
                s.points.push_back(mesh.points[static_cast<std::size_t>(v)]);
                s.meshPoints.push_back(v);
            }
            return l;
        };
        for (const std::array<Label, 3>& t : faceTriangles)
            s.triangles.push_back({localOf(t[0]), localOf(t[1]), localOf(t[2])});
    }
    for (const Label v : s.meshPoints) // (only the entries this patch set)
        if (v != SurfacePatch::kNoPoint) local[static_cast<std::size_t>(v)] = kUnset;
    return s;
}

} // namespace

std::vector<SurfacePatch> boundarySurfaces(const PolyMesh& mesh, const FaceTriangulation& tri,
                                           std::span<const std::string> names) {
    std::vector<const Patch*> chosen;
    if (names.empty())
        for (const Patch& p : mesh.patches)
            chosen.push_back(&p);
    for (const std::string& n : names) {
        const Patch* p = &findPatch(mesh, n);
        if (std::find(chosen.begin(), chosen.end(), p) == chosen.end()) chosen.push_back(p);
    }
    std::vector<std::uint32_t> local(static_cast<std::size_t>(mesh.nPoints()), ~std::uint32_t{0});
    std::vector<SurfacePatch> out;
    for (const Patch* p : chosen)
        out.push_back(surfaceOf(mesh, tri, *p, local));
    return out;
}

} // namespace tsfsl
