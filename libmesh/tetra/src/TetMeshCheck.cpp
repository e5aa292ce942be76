#include "tsfsl/tetra/TetMeshCheck.hpp"

#include "tsfsl/mesh/Geometry.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace tsfsl {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

Kernel::Point_3 point(const Vec3& p) {
    return {p.x, p.y, p.z};
}

// A triangle as its sorted point ids, with which way round it was seen: +1 for an even
// permutation of the sorted order, -1 for an odd one.
struct Key {
    std::array<Label, 3> ids;
    int parity;
};
Key keyOf(std::array<Label, 3> t) {
    int parity = 1;
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2 - i; ++j)
            if (t[std::size_t(j)] > t[std::size_t(j) + 1])
                std::swap(t[std::size_t(j)], t[std::size_t(j) + 1]), parity = -parity;
    return {t, parity};
}
struct KeyHash {
    std::size_t operator()(const std::array<Label, 3>& k) const {
        std::size_t h = 1469598103934665603ull;
        for (const Label v : k)
            h = (h ^ static_cast<std::size_t>(static_cast<std::uint32_t>(v))) * 1099511628211ull;
        return h;
    }
};

// How often a triangle is seen, and with which orientation summed (+1 outward from a tet whose
// face it is, as the tet's other vertex sees it from behind).
struct Seen {
    int count = 0;
    int orientation = 0;
    int boundary = 0; // +1 or -1: a boundary face's triangle, with its outward orientation
};

double tetVolume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    return dot(b - a, cross(c - a, d - a)) / 6;
}

} // namespace

double TetMeshCheck::volumeError() const {
    return enclosedVolume != 0 ? std::fabs(tetVolume - enclosedVolume) / std::fabs(enclosedVolume)
                               : std::fabs(tetVolume);
}

bool TetMeshCheck::exact(double volumeTolerance) const {
    return negativeTets == 0 && flatTets == 0 && nonConformingTriangles == 0 &&
           missingBoundaryTriangles == 0 && extraBoundaryTriangles == 0 &&
           volumeError() <= volumeTolerance;
}

TetMeshCheck checkTetMesh(const PolyMesh& mesh, const FaceTriangulation& triangulation,
                          const TetMesh& tets, std::span<const Label> fanCentroid) {
    TetMeshCheck out;
    std::unordered_map<std::array<Label, 3>, Seen, KeyHash> seen;
    seen.reserve(tets.size() * 2);
    const auto at = [&](Label v) -> const Vec3& {
        return tets.points[static_cast<std::size_t>(v)];
    };
    for (std::size_t i = 0; i < tets.size(); ++i) {
        const std::array<Label, 4>& t = tets.tets[i];
        const CGAL::Orientation o =
            CGAL::orientation(point(at(t[0])), point(at(t[1])), point(at(t[2])), point(at(t[3])));
        if (o != CGAL::POSITIVE) {
            (o == CGAL::NEGATIVE ? out.negativeTets : out.flatTets) += 1;
            out.badCells.push_back(tets.tetCell[i]);
        }
        out.tetVolume += tetVolume(at(t[0]), at(t[1]), at(t[2]), at(t[3]));
        // The faces, each oriented so that its right-hand normal points out of the tet.
        const std::array<std::array<Label, 3>, 4> faces{
            {{t[0], t[2], t[1]}, {t[0], t[1], t[3]}, {t[1], t[2], t[3]}, {t[0], t[3], t[2]}}};
        for (const auto& f : faces) {
            const Key k = keyOf(f);
            Seen& s = seen[k.ids];
            ++s.count;
            s.orientation += k.parity;
        }
    }
    std::sort(out.badCells.begin(), out.badCells.end());
    out.badCells.erase(std::unique(out.badCells.begin(), out.badCells.end()), out.badCells.end());

    // The boundary faces' triangles, outward (a boundary face's area vector points out of its
    // owner, out of the mesh), and the volume they enclose, measured from a point near the mesh.
    std::vector<std::array<Label, 3>> triangles;
    const Vec3 ref = tets.points.empty() ? Vec3{} : tets.points.front();
    for (Label f = mesh.nInternalFaces; f < mesh.nFaces(); ++f) {
        triangles.clear();
        appendFaceTriangles(mesh, triangulation, f, fanCentroid[static_cast<std::size_t>(f)],
                            triangles);
        for (const auto& t : triangles) {
            out.enclosedVolume += tetVolume(ref, at(t[0]), at(t[1]), at(t[2]));
            const Key k = keyOf(t);
            auto it = seen.find(k.ids);
            if (it == seen.end()) {
                ++out.missingBoundaryTriangles;
                continue;
            }
            it->second.boundary = k.parity;
        }
    }
    for (const auto& [ids, s] : seen) {
        if (s.boundary != 0) {
            // once, from the inside: the tet's outward face is the boundary's outward triangle
            if (s.count != 1 || s.orientation != s.boundary) ++out.nonConformingTriangles;
        } else if (s.count == 1) {
            ++out.extraBoundaryTriangles;
        } else if (s.count != 2 || s.orientation != 0) {
            ++out.nonConformingTriangles; // inside: two tets, one on each side
        }
    }
    return out;
}

} // namespace tsfsl
