#include "tsfsl/assets/IsoSurface.hpp"

#include "tsfsl/tetra/TetFields.hpp"
#include "tsfsl/tetra/Tetrahedralize.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <stdexcept>
#include <unordered_map>

namespace tsfsl {

namespace {

// The fields an iso-surface carries, on the tetrahedralisation's points.
struct TetPointFields {
    std::vector<Field> fields;     // per tet point
    std::vector<FieldCentring> of; // the mesh field's centring, for SurfaceField
};

// Marching tetrahedra for one value: the surface over `tets`, `s` the scalar at the tets' points.
class IsoMarcher {
public:
    IsoMarcher(const TetMesh& tets, const std::vector<double>& s, double value,
               const TetPointFields& carried, SurfacePatch& out)
        : tets_(tets), s_(s), value_(value), carried_(carried), out_(out) {}

    void march() {
        for (const std::array<Label, 4>& t : tets_.tets) {
            std::array<Label, 4> above{}, below{};
            int na = 0, nb = 0;
            for (const Label v : t)
                (above_(v) ? above[na++] : below[nb++]) = v;
            if (na == 0 || nb == 0) continue;
            // The way the field increases in this tet: s is linear in it, so the mean of the
            // vertices above lies up the gradient of the mean of those below.
            Vec3 up{0, 0, 0};
            for (int k = 0; k < na; ++k)
                up += (1.0 / na) * tets_.points[static_cast<std::size_t>(above[k])];
            for (int k = 0; k < nb; ++k)
                up -= (1.0 / nb) * tets_.points[static_cast<std::size_t>(below[k])];
            if (na == 1 || nb == 1) { // one vertex alone: a triangle about it
                const bool alone = na == 1;
                const Label a = alone ? above[0] : below[0];
                const std::array<Label, 4>& others = alone ? below : above;
                triangle({point(a, others[0]), point(a, others[1]), point(a, others[2])}, up);
            } else { // two and two: a quad (its corners in order around it), on a diagonal
                const std::uint32_t p00 = point(above[0], below[0]),
                                    p01 = point(above[0], below[1]),
                                    p11 = point(above[1], below[1]),
                                    p10 = point(above[1], below[0]);
                triangle({p00, p01, p11}, up);
                triangle({p00, p11, p10}, up);
            }
        }
        dropUnusedPoints();
    }

private:
    [[nodiscard]] bool above_(Label v) const { return s_[static_cast<std::size_t>(v)] >= value_; }

    [[nodiscard]] static std::uint64_t key(Label a, Label b) {
        return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
    }

    // The surface point on edge (a, b), one side each of the value; made once per edge, with t
    // from the lower id so that every tetrahedron around the edge finds the same point. An end
    // at the value itself is the point: one surface point for it, whichever edges reach it, so
    // that no triangle of zero area stands where the surface passes through a vertex.
    std::uint32_t point(Label a, Label b) {
        if (a > b) std::swap(a, b);
        const auto ia = static_cast<std::size_t>(a), ib = static_cast<std::size_t>(b);
        if (s_[ia] == value_) return vertexPoint(a);
        if (s_[ib] == value_) return vertexPoint(b);
        const auto [it, added] = edges_.try_emplace(key(a, b), 0u);
        if (!added) return it->second;
        const double t = (value_ - s_[ia]) / (s_[ib] - s_[ia]); // (the ends differ in side)
        it->second = addPoint(ia, ib, t);
        return it->second;
    }

    std::uint32_t vertexPoint(Label v) {
        const auto [it, added] = edges_.try_emplace(key(v, v), 0u); // (an edge has a < b)
        if (added)
            it->second = addPoint(static_cast<std::size_t>(v), static_cast<std::size_t>(v), 0);
        return it->second;
    }

    // The point at t along tet points a to b, with the carried fields there.
    std::uint32_t addPoint(std::size_t ia, std::size_t ib, double t) {
        const Vec3& pa = tets_.points[ia];
        out_.points.push_back(ia == ib ? pa : pa + t * (tets_.points[ib] - pa));
        out_.meshPoints.push_back(SurfacePatch::kNoPoint);
        for (std::size_t k = 0; k < carried_.fields.size(); ++k) {
            const Field& f = carried_.fields[k];
            const auto c = static_cast<std::size_t>(f.components);
            for (std::size_t j = 0; j < c; ++j) {
                const double va = f.values[c * ia + j], vb = f.values[c * ib + j];
                out_.fields[k].values.push_back(ia == ib ? va : va + t * (vb - va));
            }
        }
        return static_cast<std::uint32_t>(out_.points.size() - 1);
    }

    // A triangle facing `up`; none where it has no area (two of its points one, or in a line).
    void triangle(std::array<std::uint32_t, 3> t, const Vec3& up) {
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return;
        const Vec3 n =
            cross(out_.points[t[1]] - out_.points[t[0]], out_.points[t[2]] - out_.points[t[0]]);
        if (n.x == 0 && n.y == 0 && n.z == 0) return;
        if (dot(n, up) < 0) std::swap(t[1], t[2]);
        out_.triangles.push_back(t);
    }

    // Points only degenerate triangles used (where the surface touches a vertex) are removed.
    void dropUnusedPoints() {
        constexpr std::uint32_t kUnused = ~std::uint32_t{0};
        std::vector<std::uint32_t> renumber(out_.points.size(), kUnused);
        for (const auto& t : out_.triangles)
            for (const std::uint32_t i : t)
                renumber[i] = 0;
        std::uint32_t next = 0;
        for (std::uint32_t& r : renumber)
            if (r != kUnused) r = next++;
        if (next == out_.points.size()) return;
        const auto keep = [&](auto& values, std::size_t per) {
            std::size_t at = 0;
            for (std::size_t i = 0; i < renumber.size(); ++i)
                if (renumber[i] != kUnused)
                    for (std::size_t j = 0; j < per; ++j)
                        values[at++] = values[per * i + j];
            values.resize(at);
        };
        keep(out_.points, 1);
        keep(out_.meshPoints, 1);
        for (SurfaceField& f : out_.fields)
            keep(f.values, static_cast<std::size_t>(f.components));
        for (auto& t : out_.triangles)
            for (std::uint32_t& i : t)
                i = renumber[i];
    }

    const TetMesh& tets_;
    const std::vector<double>& s_;
    double value_;
    const TetPointFields& carried_;
    SurfacePatch& out_;
    std::unordered_map<std::uint64_t, std::uint32_t> edges_; // edge (or vertex) -> point
};

} // namespace

std::string isoSurfaceName(const IsoValue& iso) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, iso.value);
    return iso.field + "=" + std::string(buf, r.ptr);
}

std::optional<IsoValue> parseIsoValue(std::string_view text) {
    const std::size_t eq = text.rfind('=');
    if (eq == std::string_view::npos || eq == 0 || eq + 1 == text.size()) return std::nullopt;
    IsoValue iso{std::string(text.substr(0, eq)), 0};
    const char* end = text.data() + text.size();
    const auto r = std::from_chars(text.data() + eq + 1, end, iso.value);
    if (r.ec != std::errc{} || r.ptr != end || !std::isfinite(iso.value)) return std::nullopt;
    return iso;
}

std::vector<SurfacePatch> isoSurfaces(const PolyMesh& mesh, std::span<const IsoValue> isos,
                                      std::span<const Field> pointFields) {
    if (isos.empty()) return {};
    std::vector<std::string> isoFields;
    for (const IsoValue& iso : isos) {
        if (!std::isfinite(iso.value))
            throw std::invalid_argument("iso-surface " + isoSurfaceName(iso) +
                                        ": the value is not a finite number");
        isoFields.push_back(iso.field);
    }
    // Each iso field at the points once: a carried one as carried, the others averaged here.
    const auto carriedIndex = [&](const std::string& name) {
        return std::find_if(pointFields.begin(), pointFields.end(),
                            [&](const Field& f) { return f.name == name; }) -
               pointFields.begin();
    };
    std::vector<std::string> missing;
    for (const std::string& name : isoFields)
        if (carriedIndex(name) == std::ssize(pointFields) &&
            std::find(missing.begin(), missing.end(), name) == missing.end())
            missing.push_back(name);
    const std::vector<Field> averaged = fieldsAtPoints(mesh, missing); // (names checked)
    std::map<std::string, const Field*> isoAtPoints;
    for (const Field& f : averaged)
        isoAtPoints[f.name] = &f;
    for (const std::string& name : isoFields) {
        const auto k = carriedIndex(name);
        const Field& f = k < std::ssize(pointFields) ? pointFields[static_cast<std::size_t>(k)]
                                                     : *isoAtPoints.at(name);
        if (f.components != 1)
            throw std::invalid_argument("iso-surface of '" + name + "': it has " +
                                        std::to_string(f.components) +
                                        " components; iso-surfaces are of scalar fields");
        isoAtPoints[name] = &f;
    }
    const Tetrahedralization t = tetrahedralize(mesh, TetScheme::Centroid, /*check=*/false);
    const auto onTets = [&](const Field& f) {
        return tetField(mesh, t.triangulation, t.fanCentroid, t.tets, f);
    };
    TetPointFields carried;
    for (const Field& f : pointFields) {
        carried.fields.push_back(onTets(f));
        const Field* source = mesh.findField(f.name);
        carried.of.push_back(source != nullptr ? source->centring : FieldCentring::Point);
    }
    std::map<std::string, std::vector<double>> isoOnTets; // (a carried one: as carried)
    for (const auto& [name, f] : isoAtPoints) {
        const auto k = carriedIndex(name);
        isoOnTets[name] = k < std::ssize(pointFields)
                              ? carried.fields[static_cast<std::size_t>(k)].values
                              : onTets(*f).values;
    }
    std::vector<SurfacePatch> out;
    for (std::size_t i = 0; i < isos.size(); ++i) {
        const std::vector<double>& s = isoOnTets.at(isos[i].field);
        SurfacePatch patch;
        patch.name = isoSurfaceName(isos[i]);
        for (std::size_t k = 0; k < pointFields.size(); ++k)
            patch.fields.push_back({pointFields[k].name,
                                    pointFields[k].components,
                                    {},
                                    pointFields[k].units,
                                    carried.of[k]});
        IsoMarcher(t.tets, s, isos[i].value, carried, patch).march();
        out.push_back(std::move(patch));
    }
    return out;
}

} // namespace tsfsl
