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

// `field`'s values at mesh point `v` (or, v == kNoPoint, the mean over face f's vertices)
// appended to `out`.
void appendValues(const PolyMesh& mesh, const Field& field, Label v, Label f,
                  std::vector<double>& out) {
    const auto c = static_cast<std::size_t>(field.components);
    if (v != SurfacePatch::kNoPoint) {
        const auto* p = field.values.data() + c * static_cast<std::size_t>(v);
        out.insert(out.end(), p, p + c);
        return;
    }
    const std::span<const Label> face = mesh.face(f);
    for (std::size_t k = 0; k < c; ++k) {
        double sum = 0;
        for (const Label u : face)
            sum += field.values[c * static_cast<std::size_t>(u) + k];
        out.push_back(sum / static_cast<double>(face.size()));
    }
}

SurfacePatch surfaceOf(const PolyMesh& mesh, const FaceTriangulation& tri, const Patch& patch,
                       std::span<const Field> pointFields, std::vector<std::uint32_t>& local) {
    constexpr std::uint32_t kUnset = ~std::uint32_t{0};
    SurfacePatch s;
    s.name = patch.name;
    for (const Field& f : pointFields)
        s.fields.push_back({f.name, f.components, {}, f.units, mesh.findField(f.name)->centring});
    const auto addPoint = [&](const Vec3& p, Label v, Label f) {
        s.points.push_back(p);
        s.meshPoints.push_back(v);
        for (std::size_t k = 0; k < pointFields.size(); ++k)
            appendValues(mesh, pointFields[k], v, f, s.fields[k].values);
        return static_cast<std::uint32_t>(s.points.size() - 1);
    };
    const Label centroid = mesh.nPoints(); // the id appendFaceTriangles gives a fan's centroid
    std::vector<std::array<Label, 3>> faceTriangles;
    for (Label f = patch.start; f < patch.start + patch.size; ++f) {
        faceTriangles.clear();
        appendFaceTriangles(mesh, tri, f, centroid, faceTriangles);
        std::uint32_t centroidLocal = kUnset;
        auto localOf = [&](Label v) {
            if (v == centroid) {
                if (centroidLocal == kUnset)
                    centroidLocal = addPoint(faceFan(mesh.points, mesh.face(f)).centroid,
                                             SurfacePatch::kNoPoint, f);
                return centroidLocal;
            }
            std::uint32_t& l = local[static_cast<std::size_t>(v)];
            if (l == kUnset) l = addPoint(mesh.points[static_cast<std::size_t>(v)], v, f);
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
                                           std::span<const std::string> names,
                                           std::span<const Field> pointFields) {
    for (const Field& f : pointFields)
        if (f.centring != FieldCentring::Point || mesh.findField(f.name) == nullptr ||
            f.values.size() != static_cast<std::size_t>(f.components) * mesh.points.size())
            throw std::invalid_argument("field '" + f.name +
                                        "' is not one of the mesh's fields at its points");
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
        out.push_back(surfaceOf(mesh, tri, *p, pointFields, local));
    return out;
}

} // namespace tsfsl
