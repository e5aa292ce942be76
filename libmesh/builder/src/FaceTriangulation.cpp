#include "tsfsl/builder/FaceTriangulation.hpp"

#include "tsfsl/math/HugePages.hpp"
#include "tsfsl/mesh/Geometry.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <exception>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/combinable.h>
#include <oneapi/tbb/parallel_for.h>
#include <span>
#include <utility>
#include <vector>

namespace tsfsl {

namespace {

inline const Vec3& at(const Vec3* pts, Label v) {
    return pts[static_cast<std::size_t>(v)];
}

inline std::size_t idx(FaceSplit s) {
    return static_cast<std::size_t>(s);
}

// Vertex mean relative to the face's first vertex: the differences are exact (or nearly) for a
// face far from the origin, so the mean keeps the face's own precision instead of the
// coordinates' magnitude. faceFan and the classification share it, so the fan that is checked is
// the fan that faceFan's centroid builds.
inline Vec3 relativeMean(const Vec3* pts, const Label* fv, std::size_t n, const Vec3& p0) {
    Vec3 s;
    for (std::size_t i = 1; i < n; ++i)
        s += at(pts, fv[i]) - p0;
    return s / static_cast<double>(n);
}

// Whether some fan triangle (c, v_i, v_(i+1)) has an area vector against the face's area vector
// (the sum of the fan's: OpenFOAM's face area, whose value does not depend on the fan's apex).
// `rel(i)` is v_i - c. A zero (or NaN) dot product is not a flip.
template <class Rel> bool fanFlips(std::size_t n, Rel rel) {
    const Vec3 first = rel(0);
    Vec3 area;
    Vec3 prev = first;
    for (std::size_t i = 1; i <= n; ++i) {
        const Vec3 cur = i < n ? rel(i) : first;
        area += cross(prev, cur);
        prev = cur;
    }
    prev = first;
    for (std::size_t i = 1; i <= n; ++i) {
        const Vec3 cur = i < n ? rel(i) : first;
        if (dot(cross(prev, cur), area) < 0) return true;
        prev = cur;
    }
    return false;
}

// Faces up to this size keep v_i - c on the stack; larger ones (rare) recompute it.
constexpr std::size_t kStackVertices = 16;

bool isStarAboutMean(const Vec3* pts, const Label* fv, std::size_t n) {
    const Vec3 p0 = at(pts, fv[0]);
    const Vec3 c = relativeMean(pts, fv, n, p0);
    if (n <= kStackVertices) {
        Vec3 u[kStackVertices];
        for (std::size_t i = 0; i < n; ++i)
            u[i] = (at(pts, fv[i]) - p0) - c;
        return !fanFlips(n, [&](std::size_t i) { return u[i]; });
    }
    return !fanFlips(n, [&](std::size_t i) { return (at(pts, fv[i]) - p0) - c; });
}

// A quad's area vector is t1 + t2 for either diagonal (the vector area of a closed loop does not
// depend on how it is triangulated), so it equals faceGeometry's up to round-off; taken relative
// to v0 it needs no centroid. t1.A + t2.A = |A|^2 >= 0, so at most one triangle of a diagonal
// flips.
FaceSplit classifyQuad(const Vec3* pts, const Label* fv) {
    const Vec3 p0 = at(pts, fv[0]);
    const Vec3 q1 = at(pts, fv[1]) - p0, q2 = at(pts, fv[2]) - p0, q3 = at(pts, fv[3]) - p0;
    const Vec3 t1 = cross(q1, q2), t2 = cross(q2, q3);
    const Vec3 area = t1 + t2;
    if (!(dot(t1, area) < 0) && !(dot(t2, area) < 0)) return FaceSplit::Quad;
    // (v1, v2, v3) and (v1, v3, v0), relative to v1
    const Vec3 r2 = q2 - q1, r3 = q3 - q1;
    const Vec3 s1 = cross(r2, r3), s2 = cross(r3, -q1);
    if (!(dot(s1, area) < 0) && !(dot(s2, area) < 0)) return FaceSplit::QuadRotated;
    return FaceSplit::BadQuad;
}

// A prefetch hint that survives optimisation: GCC 12 deletes an inlined loop whose only
// statements are __builtin_prefetch calls as dead code; the empty asm taking the address is a
// side effect that keeps it (and costs no instruction).
inline void prefetch(const void* p) {
    __builtin_prefetch(p);
    asm volatile("" : : "r"(p));
}

inline void prefetchPoints(const Offset* off, const Label* fv, const Vec3* pts, Label f) {
    const Offset b = off[f], e = off[f + 1];
    if (e - b == 3) return; // triangles read no points
    for (Offset k = b; k < e; ++k) {
        // a 24-byte point straddles two cache lines 3 times in 8
        const char* p = reinterpret_cast<const char*>(pts + fv[k]);
        prefetch(p);
        prefetch(p + sizeof(Vec3) - 1);
    }
}

// ---- constrained Delaunay triangulation of the faces that are not star-shaped ----------------

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
struct VertexInfo {
    int index = -1; // face-local vertex index; -1: a vertex CGAL made (constraint intersection)
};
struct FaceInfo {
    int nesting = -1; // number of polygon edges crossed from the infinite face; odd = inside
};
using Vb = CGAL::Triangulation_vertex_base_with_info_2<VertexInfo, Kernel>;
using Fbb = CGAL::Triangulation_face_base_with_info_2<FaceInfo, Kernel>;
using Fb = CGAL::Constrained_triangulation_face_base_2<Kernel, Fbb>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::Exact_predicates_tag>;
using Point2 = Kernel::Point_2;

// Nesting levels by flood fill across unconstrained edges (CGAL's polygon-triangulation example).
void markDomains(Cdt& cdt) {
    for (Cdt::Face_handle fh : cdt.all_face_handles())
        fh->info().nesting = -1;
    std::vector<Cdt::Edge> border;
    std::vector<Cdt::Face_handle> queue;
    const auto fill = [&](Cdt::Face_handle start, int level) {
        if (start->info().nesting != -1) return;
        queue.assign(1, start);
        while (!queue.empty()) {
            const Cdt::Face_handle fh = queue.back();
            queue.pop_back();
            if (fh->info().nesting != -1) continue;
            fh->info().nesting = level;
            for (int i = 0; i < 3; ++i) {
                const Cdt::Face_handle nb = fh->neighbor(i);
                if (nb->info().nesting != -1) continue;
                if (cdt.is_constrained(Cdt::Edge(fh, i)))
                    border.emplace_back(fh, i);
                else
                    queue.push_back(nb);
            }
        }
    };
    fill(cdt.infinite_face(), 0);
    while (!border.empty()) {
        const Cdt::Edge e = border.back();
        border.pop_back();
        const Cdt::Face_handle nb = e.first->neighbor(e.second);
        if (nb->info().nesting == -1) fill(nb, e.first->info().nesting + 1);
    }
}

// Triangulates the polygon projected onto the plane normal to its area vector. Returns false
// (the face stays Unresolved) unless the result is a triangulation of the polygon by its own
// vertices: n - 2 inside triangles, every polygon edge used once in the face's direction, every
// diagonal once in each direction. CGAL's finite faces are counter-clockwise under exact
// predicates, and the projected polygon is counter-clockwise about the area vector, so each
// triangle is oriented like the face; its 3D area vector has the same component along the area
// vector as its projection (projection along n keeps the n-component of an area vector), so
// non-planarity cannot flip a triangle whose projection is not flipped. A self-intersecting
// projection makes CGAL insert intersection vertices (rejected), a repeated point would merge two
// vertices (rejected before CGAL sees a zero-length constraint), a vertex on another edge splits
// that edge (the triangle count no longer matches). The edge and diagonal checks are a last
// guard: no input tried (400k random polygons on a 5x5 integer grid) gets past the counts.
bool triangulatePolygon(const Vec3* pts, std::span<const Label> face,
                        std::vector<std::array<Label, 3>>& tris) {
    tris.clear();
    const std::size_t n = face.size();
    const Vec3 p0 = at(pts, face[0]);
    const Vec3 c = relativeMean(pts, face.data(), n, p0);
    std::vector<Vec3> q(n);
    for (std::size_t i = 0; i < n; ++i)
        q[i] = at(pts, face[i]) - p0;
    Vec3 area;
    for (std::size_t i = 0; i < n; ++i)
        area += cross(q[i] - c, q[i + 1 == n ? 0 : i + 1] - c);
    const double mag = norm(area);
    if (!(mag > 0) || !std::isfinite(mag)) return false;
    const Vec3 nrm = area / mag;
    // 2D basis (e1, e2) with e1 x e2 = nrm, from the axis least aligned with the normal
    const double ax = std::abs(nrm.x), ay = std::abs(nrm.y), az = std::abs(nrm.z);
    const Vec3 axis =
        ax <= ay && ax <= az ? Vec3{1, 0, 0} : (ay <= az ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
    Vec3 e1 = cross(nrm, axis);
    e1 /= norm(e1);
    const Vec3 e2 = cross(nrm, e1);

    try {
        Cdt cdt;
        std::vector<Cdt::Vertex_handle> vh(n);
        std::vector<Point2> p2(n);
        for (std::size_t i = 0; i < n; ++i) {
            p2[i] = Point2(dot(q[i], e1), dot(q[i], e2));
            vh[i] = cdt.insert(p2[i]);
            if (vh[i]->info().index != -1) return false; // repeated point
            vh[i]->info().index = static_cast<int>(i);
        }
        for (std::size_t i = 0; i < n; ++i)
            cdt.insert_constraint(vh[i], vh[i + 1 == n ? 0 : i + 1]);
        if (cdt.number_of_vertices() != n) return false; // intersection vertices
        markDomains(cdt);

        std::vector<int> boundaryUse(n, 0);
        std::vector<std::pair<int, int>> diagonals; // (from, to)
        for (Cdt::Face_handle fh : cdt.finite_face_handles()) {
            if (fh->info().nesting % 2 != 1) continue;
            std::array<int, 3> v{};
            for (int k = 0; k < 3; ++k) {
                v[static_cast<std::size_t>(k)] = fh->vertex(k)->info().index;
                if (v[static_cast<std::size_t>(k)] < 0) return false;
            }
            const auto P = [&](int k) {
                return p2[static_cast<std::size_t>(v[static_cast<std::size_t>(k)])];
            };
            if (CGAL::orientation(P(0), P(1), P(2)) != CGAL::LEFT_TURN) return false;
            for (int k = 0; k < 3; ++k) {
                const int a = v[static_cast<std::size_t>(k)],
                          b = v[static_cast<std::size_t>((k + 1) % 3)];
                const int ni = static_cast<int>(n);
                if ((a + 1) % ni == b)
                    ++boundaryUse[static_cast<std::size_t>(a)];
                else if ((b + 1) % ni == a)
                    return false; // a polygon edge against the face's direction
                else
                    diagonals.emplace_back(a, b);
            }
            tris.push_back({face[static_cast<std::size_t>(v[0])],
                            face[static_cast<std::size_t>(v[1])],
                            face[static_cast<std::size_t>(v[2])]});
        }
        if (tris.size() != n - 2) return false;
        if (!std::all_of(boundaryUse.begin(), boundaryUse.end(), [](int u) { return u == 1; }))
            return false;
        // each diagonal exactly once in each direction
        std::vector<std::pair<int, int>> fwd, rev;
        for (const auto& [a, b] : diagonals)
            (a < b ? fwd : rev).emplace_back(std::min(a, b), std::max(a, b));
        std::sort(fwd.begin(), fwd.end());
        std::sort(rev.begin(), rev.end());
        if (fwd != rev || std::adjacent_find(fwd.begin(), fwd.end()) != fwd.end()) return false;
        return true;
    } catch (const std::exception&) {
        // CGAL's precondition/assertion failures on degenerate input
        return false;
    }
}

} // namespace

FaceFan faceFan(std::span<const Vec3> points, std::span<const Label> face) {
    const std::size_t n = face.size();
    if (n == 0) return {};
    const Vec3* pts = points.data();
    const Vec3 p0 = at(pts, face[0]);
    const Vec3 c = p0 + relativeMean(pts, face.data(), n, p0);
    // from the rounded centroid that is stored, so the sphere holds every vertex
    double r2 = 0;
    for (const Label v : face) {
        const Vec3 d = at(pts, v) - c;
        r2 = std::max(r2, dot(d, d));
    }
    return {c, r2};
}

std::span<const std::array<Label, 3>> FaceTriangulation::trianglesOf(Label f) const {
    const auto it = std::lower_bound(triangulatedFaces.begin(), triangulatedFaces.end(), f);
    if (it == triangulatedFaces.end() || *it != f) return {};
    const auto i = static_cast<std::size_t>(it - triangulatedFaces.begin());
    const auto b = static_cast<std::size_t>(triangleOffsets[i]);
    const auto e = static_cast<std::size_t>(triangleOffsets[i + 1]);
    return {triangles.data() + b, e - b};
}

FaceTriangulation triangulateFaces(const PolyMesh& mesh) {
    FaceTriangulation out;
    const Label nFaces = mesh.nFaces();
    out.split = hugeVector<FaceSplit>(static_cast<std::size_t>(nFaces), FaceSplit::Triangle);
    const Offset* off = mesh.faceOffsets.data();
    const Label* fvAll = mesh.faceVertices.data();
    const Vec3* pts = mesh.points.data();
    FaceSplit* split = out.split.data();

    using Counts = std::array<std::int64_t, kFaceSplitCount>;
    tbb::combinable<Counts> counts([] { return Counts{}; });
    tbb::combinable<std::vector<Label>> nonStar;

    tbb::parallel_for(
        tbb::blocked_range<Label>(0, nFaces, 4096), [&](const tbb::blocked_range<Label>& r) {
            Counts local{};
            std::vector<Label> localNonStar;
            const Label end = r.end();
            const Label prefetchEnd =
                std::min(end, static_cast<Label>(r.begin() + kPrefetchDistance));
            for (Label f = r.begin(); f < prefetchEnd; ++f)
                prefetchPoints(off, fvAll, pts, f);
            for (Label f = r.begin(); f != end; ++f) {
                if (f + kPrefetchDistance < end)
                    prefetchPoints(off, fvAll, pts, f + kPrefetchDistance);
                const Offset b = off[f];
                const auto n = static_cast<std::size_t>(off[f + 1] - b);
                const Label* fv = fvAll + b;
                FaceSplit s;
                if (n == 3)
                    s = FaceSplit::Triangle;
                else if (n == 4)
                    s = classifyQuad(pts, fv);
                else if (n < 3 || isStarAboutMean(pts, fv, n))
                    // fewer than 3 vertices: a degenerate fan (zero area, nothing flips)
                    s = FaceSplit::Fan;
                else {
                    s = FaceSplit::Unresolved; // until the triangulation below succeeds
                    localNonStar.push_back(f);
                }
                split[f] = s;
                ++local[idx(s)];
            }
            Counts& c = counts.local();
            for (std::size_t i = 0; i < c.size(); ++i)
                c[i] += local[i];
            if (!localNonStar.empty()) {
                std::vector<Label>& ns = nonStar.local();
                ns.insert(ns.end(), localNonStar.begin(), localNonStar.end());
            }
        });
    out.counts = counts.combine([](const Counts& a, const Counts& b) {
        Counts s{};
        for (std::size_t i = 0; i < s.size(); ++i)
            s[i] = a[i] + b[i];
        return s;
    });

    std::vector<Label> faces;
    nonStar.combine_each(
        [&](const std::vector<Label>& v) { faces.insert(faces.end(), v.begin(), v.end()); });
    if (faces.empty()) return out;
    std::sort(faces.begin(), faces.end());

    std::vector<std::vector<std::array<Label, 3>>> result(faces.size());
    std::vector<char> ok(faces.size(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faces.size(), 16),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i)
                              ok[i] = triangulatePolygon(pts, mesh.face(faces[i]), result[i]);
                      });
    for (std::size_t i = 0; i < faces.size(); ++i) {
        if (!ok[i]) continue;
        split[faces[i]] = FaceSplit::Triangulated;
        --out.counts[idx(FaceSplit::Unresolved)];
        ++out.counts[idx(FaceSplit::Triangulated)];
        out.triangulatedFaces.push_back(faces[i]);
        out.triangles.insert(out.triangles.end(), result[i].begin(), result[i].end());
        out.triangleOffsets.push_back(static_cast<Offset>(out.triangles.size()));
    }
    return out;
}

void appendFaceTriangles(const PolyMesh& mesh, const FaceTriangulation& tri, Label f,
                         Label centroidId, std::vector<std::array<Label, 3>>& out) {
    const std::span<const Label> v = mesh.face(f);
    const std::size_t n = v.size();
    switch (tri.split[static_cast<std::size_t>(f)]) {
    case FaceSplit::Triangle:
        out.push_back({v[0], v[1], v[2]});
        return;
    case FaceSplit::Quad:
    case FaceSplit::BadQuad:
        out.push_back({v[0], v[1], v[2]});
        out.push_back({v[0], v[2], v[3]});
        return;
    case FaceSplit::QuadRotated:
        out.push_back({v[1], v[2], v[3]});
        out.push_back({v[1], v[3], v[0]});
        return;
    case FaceSplit::Triangulated: {
        const auto t = tri.trianglesOf(f);
        out.insert(out.end(), t.begin(), t.end());
        return;
    }
    case FaceSplit::Fan:
    case FaceSplit::Unresolved:
        for (std::size_t i = 0; i < n; ++i)
            out.push_back({centroidId, v[i], v[i + 1 == n ? 0 : i + 1]});
        return;
    }
}

} // namespace tsfsl
