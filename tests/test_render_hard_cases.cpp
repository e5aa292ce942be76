// The numerical stability suite of the ray caster (paper §4): generated meshes, each traced with
// >= 10^5 rays, structured ones aimed at the classic failure points (axis-aligned rays through
// vertices, along edges and in face planes of regular grids; faces seen exactly edge-on; rays
// through or grazing vertices shared by many cells; strongly non-planar and polygon faces;
// non-convex cells; concave and disconnected domains; slivers, needles and a 1:10^4 size ratio;
// the whole mesh translated by 10^6) plus random ones. Each case is built as one brick and
// bricked (16- and 32-bit indices), and tetrahedralised (the tetra library's centroid scheme,
// TetGen for the cells not star-shaped from their centre) for the classic tet ray caster
// (render's TetTraversal), and every ray is checked:
//  * no ray is lost (RayStats::lost, lostEvents), no NaN;
//  * the length inside the mesh equals the exact chord through the domain (ExactChord: exact
//    intersections with the boundary surface, CGAL) to 1e-6 of the mesh's diagonal;
//  * steps <= 2 x the (brick, cell) pairs whose padded box the ray meets (tets: no tet twice, and
//    steps <= 1 x the tets met, on every 4th ray and wherever they exceed 2 x the tets crossed);
//  * the segments (visitor version): t0 <= t1, entry.t <= t0 <= t1 <= exit.t, front to back
//    without overlaps, no gap where the domain is, weights finite, non-negative, summing to 1,
//    and their lengths and counts agree with the RayStats of both traceRay versions.
// The tets keep the mesh's double positions and its boundary triangles, so their lengths have no
// float32 excuse: every check must pass on every ray.
// Failures are counted per case, file variant and check, and the first few printed with the ray
// (%.17g), the lengths (also the exact chord of the stored float geometry, which tells a
// traversal error from the float32 rounding of positions) and the step counts.
#include "support/ExactChord.hpp"
#include "support/HardCaseMeshes.hpp"
#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/builder/TsfslBuilder.hpp"
#include "tsfsl/formats/TsfslTraversal.hpp"
#include "tsfsl/mesh/MeshCheck.hpp"
#include "tsfsl/render/BrickTraversal.hpp"
#include "tsfsl/render/Scene.hpp"
#include "tsfsl/render/TetScene.hpp"
#include "tsfsl/render/TetTraversal.hpp"
#include "tsfsl/tetra/CentroidTetrahedralization.hpp"
#include "tsfsl/tetra/TetMeshCheck.hpp"
#include "tsfsl/tetra/TetgenCells.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <gtest/gtest.h>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <vector>

namespace tsfsl {
namespace {

using render::Ray;
using render::RayStats;
using render::Scene;
using render::Segment;
using render::TetRayStats;
using render::TetScene;
using render::TetSegment;
using test::Box3;
using test::BoxTree;
using test::ChordResult;
using test::ExactChord;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kLengthTol = 1e-6; // times the mesh's diagonal
// rays per case; TSFSL_HARD_CASE_RAYS overrides it (quick runs while debugging)
std::size_t raysPerCase() {
    static const std::size_t n = [] {
        const char* e = std::getenv("TSFSL_HARD_CASE_RAYS");
        return e && std::atol(e) > 0 ? static_cast<std::size_t>(std::atol(e)) : 100000;
    }();
    return n;
}
constexpr int kPrintPerKind = 2;           // failures printed per case, variant, check and ray kind
constexpr std::size_t kPlainStride = 8;    // rays also traced with the plain traceRay
constexpr std::size_t kTetBoundStride = 4; // tets: rays whose step bound is always computed

std::string fmtVec(const Vec3& v) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "(%.17g, %.17g, %.17g)", v.x, v.y, v.z);
    return buf;
}

Vec3 unit(const Vec3& v) {
    return v / norm(v);
}

Box3 boundsOf(const std::vector<Vec3>& pts) {
    Box3 b;
    for (const Vec3& p : pts)
        b.add(p);
    return b;
}

// a - b, and whether it is exact (TwoSum's error term is zero)
bool exactDifference(double a, double b, double& r) {
    r = a - b;
    const double bb = r - a;
    const double err = (a - (r - bb)) + (-b - bb);
    return err == 0 && std::isfinite(r);
}

void RayMaker_set(Vec3& p, int a, double v) {
    (a == 0 ? p.x : (a == 1 ? p.y : p.z)) = v;
}

double pow2AtLeast(double x) {
    return std::exp2(std::ceil(std::log2(x)));
}

// A ray through `p` exactly, from o = p - s d outside `box` (s a power of two, from the smallest
// that leaves the box backwards). keepDirection: d = unit(dir) exactly as given (its zero and
// equal components stay so: axis-aligned, in-plane and diagonal rays), which needs o = p - s d
// exactly. Otherwise o is rounded to the granularity of p (ulp(p_i) per coordinate) and
// d = (p - o) / s, exact when p - o is: a generic p (53 significant bits) allows only origins
// of magnitude about |p_i| or less per coordinate, hence the short s. |d| = 1 within the
// rounding of o relative to s (up to ~1e-9 at 10^6 from the origin: lengths change by that
// relative amount). nullopt when nothing works out (try another direction).
std::optional<Ray> rayThrough(const Vec3& p, const Vec3& dir, const Box3& box, bool keepDirection) {
    const Vec3 d = unit(dir);
    const int nonzero = (d.x != 0) + (d.y != 0) + (d.z != 0);
    double back = kInf; // the distance along -d to leave the box
    for (int a = 0; a < 3; ++a) {
        if (d[a] > 0) back = std::min(back, (p[a] - box.lo[a]) / d[a]);
        if (d[a] < 0) back = std::min(back, (p[a] - box.hi[a]) / d[a]);
    }
    back = std::max(back, 0.0) * (1 + 1e-6) + 1e-6 * box.diagonal();
    auto outside = [&](const Vec3& o) {
        return o.x < box.lo.x || o.y < box.lo.y || o.z < box.lo.z || o.x > box.hi.x ||
               o.y > box.hi.y || o.z > box.hi.z;
    };
    for (double s = pow2AtLeast(back); s <= 16 * pow2AtLeast(back); s *= 2) {
        const Vec3 sd = s * d; // exact: s is a power of two
        Vec3 o;
        if (keepDirection) {
            const bool exact = exactDifference(p.x, sd.x, o.x) & exactDifference(p.y, sd.y, o.y) &
                               exactDifference(p.z, sd.z, o.z);
            if ((nonzero <= 1 || exact) && outside(o)) return Ray{o, d};
            continue;
        }
        o = p - sd;
        for (int a = 0; a < 3; ++a) {
            const double pa = p[a];
            if (pa == 0) continue;
            const double u = std::abs(pa - std::nextafter(pa, 0.0)); // the granularity of p_a
            RayMaker_set(o, a, std::nearbyint(o[a] / u) * u);
        }
        Vec3 diff;
        if (!(exactDifference(p.x, o.x, diff.x) && exactDifference(p.y, o.y, diff.y) &&
              exactDifference(p.z, o.z, diff.z)) ||
            !outside(o))
            continue;
        const Vec3 dd = diff / s; // exact
        if (std::abs(norm(dd) - 1) < 1e-9) return Ray{o, dd};
    }
    return std::nullopt;
}

// ---- cases -----------------------------------------------------------------------------------

struct HardCase {
    std::string name;
    PolyMesh mesh;
    // a rectilinear structure (grid planes per axis) to aim axis-aligned and in-plane rays at
    std::array<std::vector<double>, 3> grid;
    bool kuhn = false; // Kuhn tetrahedra on a uniform grid: diagonal planes x_a - x_b = k h
    // where random rays are aimed besides the whole box (a region of small cells)
    std::optional<Box3> focus;
    std::int64_t maxBrickCells = 64;
};

// Points of the mesh with the most cells around them (a vertex shared by many cells).
std::vector<Vec3> manyCellVertices(const PolyMesh& mesh, std::size_t count) {
    std::vector<std::vector<Label>> cellsOf(mesh.points.size());
    for (Label f = 0; f < mesh.nFaces(); ++f)
        for (const Label v : mesh.face(f)) {
            auto& c = cellsOf[static_cast<std::size_t>(v)];
            for (const Label cell : {mesh.owner[static_cast<std::size_t>(f)],
                                     mesh.neighbour[static_cast<std::size_t>(f)]})
                if (cell != kNoCell && std::find(c.begin(), c.end(), cell) == c.end())
                    c.push_back(cell);
        }
    std::vector<std::size_t> order(mesh.points.size());
    for (std::size_t i = 0; i < order.size(); ++i)
        order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return cellsOf[a].size() > cellsOf[b].size();
    });
    std::vector<Vec3> out;
    for (std::size_t i = 0; i < std::min(count, order.size()); ++i)
        out.push_back(mesh.points[order[i]]);
    return out;
}

// The vertices a .tsfsl file has: mesh points and the fan centroids of non-triangle faces;
// interiorOnly: those not on the domain boundary (no boundary face uses them).
std::vector<Vec3> meshVertices(const PolyMesh& mesh, bool interiorOnly) {
    std::vector<std::uint8_t> onBoundary(mesh.points.size(), 0);
    for (Label f = mesh.nInternalFaces; f < mesh.nFaces(); ++f)
        for (const Label v : mesh.face(f))
            onBoundary[static_cast<std::size_t>(v)] = 1;
    std::vector<Vec3> v;
    for (std::size_t i = 0; i < mesh.points.size(); ++i)
        if (!interiorOnly || !onBoundary[i]) v.push_back(mesh.points[i]);
    const FaceTriangulation tri = triangulateFaces(mesh);
    for (Label f = 0; f < (interiorOnly ? mesh.nInternalFaces : mesh.nFaces()); ++f) {
        const FaceSplit s = tri.split[static_cast<std::size_t>(f)];
        if (s == FaceSplit::Fan || s == FaceSplit::Unresolved || s == FaceSplit::Triangulated)
            v.push_back(faceFan(mesh.points, mesh.face(f)).centroid);
    }
    return v;
}

std::vector<double> interior(const std::vector<double>& g) {
    return g.size() > 2 ? std::vector<double>(g.begin() + 1, g.end() - 1) : std::vector<double>{};
}

// ---- rays ------------------------------------------------------------------------------------

enum RayKind : int {
    kGridLine,       // axis-aligned along a grid line: through vertices, along edges
    kAxisInPlane,    // axis-aligned in an interior grid plane: along faces
    kObliqueInPlane, // in an interior grid plane, oblique: faces seen exactly edge-on
    kDiagonalPlane,  // Kuhn: in a diagonal plane x_a - x_b = k h, edge-on to the tets' faces
    kDiagonalEdge,   // Kuhn: along cube diagonals, edges shared by six tetrahedra
    kThroughVertex,  // exactly through a vertex (random, axis and face-diagonal directions)
    kGrazing,        // through or within 1e-15..1e-7 D of a vertex shared by many cells
    kRandom,         // from outside toward a random point inside
    kRayKinds
};
const char* const kKindNames[kRayKinds] = {"gridLine",      "axisInPlane",  "obliqueInPlane",
                                           "diagonalPlane", "diagonalEdge", "throughVertex",
                                           "grazing",       "random"};

struct TestRay {
    Ray ray;
    RayKind kind = kRandom;
};

class RayMaker {
public:
    RayMaker(const HardCase& c, std::uint64_t seed)
        : c_(c), rng_(seed), box_(boundsOf(c.mesh.points)), diag_(box_.diagonal()),
          centre_(0.5 * (box_.lo + box_.hi)), vertices_(meshVertices(c.mesh, false)),
          interiorVertices_(meshVertices(c.mesh, true)), hubs_(manyCellVertices(c.mesh, 16)) {}

    double uniform(double a, double b) {
        return std::uniform_real_distribution<double>(a, b)(rng_);
    }
    std::size_t pick(std::size_t n) {
        return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_);
    }
    Vec3 randomDirection() {
        std::normal_distribution<double> g;
        Vec3 d;
        do
            d = {g(rng_), g(rng_), g(rng_)};
        while (norm(d) < 1e-3);
        return unit(d);
    }
    Vec3 randomPointIn(const Box3& b) {
        return {uniform(b.lo.x, b.hi.x), uniform(b.lo.y, b.hi.y), uniform(b.lo.z, b.hi.z)};
    }
    double coord(const Vec3& p, int a) const { return p[a]; }
    static void set(Vec3& p, int a, double v) { (a == 0 ? p.x : (a == 1 ? p.y : p.z)) = v; }
    static Vec3 axis(int a, double sign = 1) {
        Vec3 e;
        set(e, a, sign);
        return e;
    }
    // An origin outside the box for a ray with direction d through p (not exact).
    Ray from(const Vec3& p, const Vec3& d) const {
        const double s = 1.5 * diag_ + norm(p - centre_);
        return {p - s * d, d};
    }

    void add(std::vector<TestRay>& out, std::optional<Ray> r, RayKind k) {
        if (r)
            out.push_back({*r, k});
        else
            ++failedExact;
    }

    // axis-aligned rays along all interior grid lines (both directions)
    void gridLines(std::vector<TestRay>& out, std::size_t cap) {
        std::vector<TestRay> all;
        for (int a = 0; a < 3; ++a) {
            const int b = (a + 1) % 3, c = (a + 2) % 3;
            for (const double vb : interior(c_.grid[static_cast<std::size_t>(b)]))
                for (const double vc : interior(c_.grid[static_cast<std::size_t>(c)]))
                    for (const double sign : {1.0, -1.0}) {
                        Vec3 p = centre_;
                        set(p, b, vb);
                        set(p, c, vc);
                        const Vec3 d = axis(a, sign);
                        Ray r = from(p, d);
                        set(r.origin, b, vb); // exactly on the line
                        set(r.origin, c, vc);
                        all.push_back({r, kGridLine});
                    }
        }
        std::shuffle(all.begin(), all.end(), rng_);
        if (all.size() > cap) all.resize(cap);
        out.insert(out.end(), all.begin(), all.end());
    }

    // axis-aligned rays in an interior grid plane of another axis, at a random offset or through
    // the middle of a face row
    void axisInPlane(std::vector<TestRay>& out, std::size_t n) {
        for (std::size_t i = 0; i < n; ++i) {
            const int a = static_cast<int>(pick(3));
            const int b = (a + 1 + static_cast<int>(pick(2))) % 3, c = 3 - a - b;
            const auto planes = interior(c_.grid[static_cast<std::size_t>(b)]);
            if (planes.empty()) continue;
            const double vb = planes[pick(planes.size())];
            const auto& gc = c_.grid[static_cast<std::size_t>(c)];
            double vc;
            if (i % 2 == 0 && gc.size() >= 2) { // the middle of a face row
                const std::size_t k = pick(gc.size() - 1);
                vc = 0.5 * (gc[k] + gc[k + 1]);
            } else {
                vc = uniform(coord(box_.lo, c), coord(box_.hi, c));
            }
            Vec3 p = centre_;
            set(p, b, vb);
            set(p, c, vc);
            Ray r = from(p, axis(a, i % 4 < 2 ? 1 : -1));
            set(r.origin, b, vb);
            set(r.origin, c, vc);
            out.push_back({r, kAxisInPlane});
        }
    }

    // oblique rays in an interior grid plane (direction component 0 along its normal), through a
    // random point of the plane or exactly through a vertex in it
    void obliqueInPlane(std::vector<TestRay>& out, std::size_t n) {
        for (std::size_t i = 0; i < n; ++i) {
            const int b = static_cast<int>(pick(3));
            const auto planes = interior(c_.grid[static_cast<std::size_t>(b)]);
            if (planes.empty()) continue;
            const double vb = planes[pick(planes.size())];
            Vec3 d = randomDirection();
            set(d, b, 0);
            if (norm(d) < 1e-3) continue;
            d = unit(d);
            if (i % 4 == 0) { // face diagonals: equal components
                const int a = (b + 1) % 3, c = (b + 2) % 3;
                Vec3 e;
                set(e, a, pick(2) ? 1 : -1);
                set(e, c, pick(2) ? 1 : -1);
                d = unit(e);
            }
            Vec3 p = randomPointIn(box_);
            set(p, b, vb);
            if (i % 2 == 0) { // through a grid vertex of the plane
                for (int a = 0; a < 3; ++a) {
                    if (a == b) continue;
                    const auto& g = c_.grid[static_cast<std::size_t>(a)];
                    set(p, a, g[pick(g.size())]);
                }
                add(out, rayThrough(p, d, box_, true), kObliqueInPlane);
                continue;
            }
            Ray r = from(p, d);
            set(r.origin, b, vb);
            out.push_back({r, kObliqueInPlane});
        }
    }

    // Kuhn tetrahedra on a uniform grid of spacing h: rays in the planes x_a - x_b = k h with
    // d_a = d_b (edge-on to the tetrahedra's diagonal faces), and along cube diagonals through
    // grid vertices (edges shared by six tetrahedra)
    void kuhnRays(std::vector<TestRay>& out, std::size_t nPlane, std::size_t nEdge) {
        const auto& g = c_.grid[0];
        const double h = g[1] - g[0];
        const int n = static_cast<int>(g.size()) - 1;
        for (std::size_t i = 0; i < nPlane; ++i) {
            const int a = static_cast<int>(pick(3)), b = (a + 1 + static_cast<int>(pick(2))) % 3;
            const int c = 3 - a - b;
            const int k = static_cast<int>(pick(static_cast<std::size_t>(2 * n - 1))) - (n - 1);
            const double m = k * h; // x_a - x_b = m
            Vec3 d;
            const double u = uniform(-1, 1), w = uniform(-1, 1);
            set(d, a, u);
            set(d, b, u);
            set(d, c, w);
            if (norm(d) < 1e-3) continue;
            d = unit(d); // d_a == d_b exactly
            // a point of the plane inside the box: x_b random, x_a = x_b + m
            Vec3 p = randomPointIn(box_);
            const double lo = std::max(0.0, -m), hi = std::min(1.0, 1.0 - m);
            if (!(lo < hi)) continue;
            double xb = uniform(lo, hi);
            if (i % 2 == 0) xb = g[static_cast<std::size_t>(std::lround(xb / h))]; // a vertex
            set(p, b, xb);
            set(p, a, xb + m); // exact: dyadic grid
            if (i % 4 == 0) set(p, c, g[pick(g.size())]);
            // the origin: x_a - x_b = m exactly, so the whole line lies in the plane
            Ray r = from(p, d);
            double oa;
            if (!exactDifference(coord(r.origin, b), -m, oa)) continue;
            set(r.origin, a, oa);
            out.push_back({r, kDiagonalPlane});
        }
        for (std::size_t i = 0; i < nEdge; ++i) {
            const Vec3 p{g[pick(g.size())], g[pick(g.size())], g[pick(g.size())]};
            // +-(1,1,1), the Kuhn edge of every cube (shared by its six tetrahedra), or another
            // cube diagonal (through vertices, crossing the cubes' interiors)
            const double s = pick(2) ? 1.0 : -1.0;
            const Vec3 d =
                pick(2) ? Vec3{s, s, s} : Vec3{pick(2) ? 1.0 : -1.0, pick(2) ? 1.0 : -1.0, s};
            add(out, rayThrough(p, d, box_, true), kDiagonalEdge);
        }
    }

    // exactly through vertices of the file (mesh points, fan centroids): random directions,
    // and axis directions and face diagonals through interior vertices (through a boundary
    // vertex they would run along the boundary's planes: chords the float32 rounding of the
    // stored positions changes, or not defined)
    void throughVertices(std::vector<TestRay>& out, std::size_t n) {
        for (std::size_t i = 0, tries = 0; i < n && tries < 200 * n; ++tries) {
            const bool special = tries % 4 < 2 && !interiorVertices_.empty();
            const auto& from = special ? interiorVertices_ : vertices_;
            const Vec3& p = from[pick(from.size())];
            Vec3 d;
            bool keep = true;
            switch (special ? tries % 4 : 2) { // (by tries: a kind that cannot be made exact
                                               // does not block)
            case 0:
                d = axis(static_cast<int>(pick(3)), pick(2) ? 1 : -1);
                break;
            case 1: {
                const int a = static_cast<int>(pick(3));
                set(d, a, pick(2) ? 1 : -1);
                set(d, (a + 1) % 3, pick(2) ? 1 : -1);
                break;
            }
            default:
                d = randomDirection();
                keep = false;
            }
            const auto r = rayThrough(p, d, box_, keep);
            if (!r) {
                ++failedExact;
                continue;
            }
            out.push_back({*r, kThroughVertex});
            ++i;
        }
    }

    // through a vertex shared by many cells, exactly or passing it at 1e-15 .. 1e-7 D
    void grazing(std::vector<TestRay>& out, std::size_t n) {
        for (std::size_t i = 0, tries = 0; i < n && tries < 200 * n; ++tries) {
            const Vec3& hub = hubs_[pick(hubs_.size())];
            const Vec3 d = randomDirection();
            if (tries % 2 == 0) {
                const auto r = rayThrough(hub, d, box_, false);
                if (!r) {
                    ++failedExact;
                    continue;
                }
                out.push_back({*r, kGrazing});
            } else {
                Vec3 q = cross(d, randomDirection());
                if (norm(q) < 1e-3) continue;
                q = unit(q);
                const double dist =
                    diag_ * std::pow(10.0, -15.0 + 2.0 * static_cast<double>(pick(5)));
                out.push_back({from(hub + dist * q, d), kGrazing});
            }
            ++i;
        }
    }

    void random(std::vector<TestRay>& out, std::size_t n) {
        for (std::size_t i = 0; i < n; ++i) {
            const Vec3 target =
                c_.focus && i % 2 == 1 ? randomPointIn(*c_.focus) : randomPointIn(box_);
            const Vec3 o = centre_ + (diag_ * uniform(0.8, 1.5)) * randomDirection();
            out.push_back({Ray{o, unit(target - o)}, kRandom});
        }
    }

    std::vector<TestRay> structured(std::size_t total) {
        std::vector<TestRay> out;
        const bool rectilinear = !c_.grid[0].empty();
        if (rectilinear) {
            gridLines(out, total / 10);
            axisInPlane(out, total / 10);
            obliqueInPlane(out, total / 10);
        }
        if (c_.kuhn) kuhnRays(out, total / 10, total / 40);
        throughVertices(out, total / 5);
        grazing(out, total / 10);
        return out;
    }

    std::size_t failedExact = 0; // tries at an exact passage that did not work out

private:
    const HardCase& c_;
    std::mt19937_64 rng_;
    Box3 box_;
    double diag_;
    Vec3 centre_;
    std::vector<Vec3> vertices_, interiorVertices_, hubs_;
};

// ---- file variants and checks ------------------------------------------------------------------

struct Variant {
    std::string name;
    TsfslBuildOptions options;
    std::unique_ptr<format::TsfslFile> file; // (the scene keeps its address)
    TsfslBuildReport report;
    std::unique_ptr<Scene> scene;
    BoxTree cellBoxes;                // every (brick, cell) pair's box, world coordinates
    std::vector<ExactChord> surfaces; // per brick: its stored submesh boundary (diagnostics)
};

enum Check : int {
    kLost,
    kLostEvents,
    kNotFinite,
    kLength, // |L - L*| > 1e-6 D, and L is not the stored geometry's exact chord either
    // |L - L*| > 1e-6 D, but L is the exact chord of the stored (float32) geometry:
    kLengthTangent, // ... and so is the one-brick file's: rounding the positions to float32
                    // moves the chord by more than 1e-6 D (near-tangent rays)
    kLengthCrack,   // ... but the one-brick file's chord is L*: the bricks' differently rounded
                    // copies of their shared faces leave cracks (or overlaps) between bricks
    kSteps,
    kSegmentOrder,   // t0 > t1, entry.t > exit.t, [t0, t1] not within [entry.t, exit.t]
    kSegmentOverlap, // a segment starting before the previous one ended
    kSegmentGap,     // a gap between segments where the domain is
    kWeights,        // not finite, negative, or not summing to 1
    kStatsMismatch,  // visitor/plain RayStats or segment sums disagree
    kTetTwice,       // tets: a tet visited twice
    kChecks
};
const char* const kCheckNames[kChecks] = {
    "lost",
    "lostEvents",
    "notFinite",
    "length (traversal)",
    "length (= stored float32 chord, also in one brick: near-tangent)",
    "length (= stored float32 chord, cracks between bricks)",
    "steps",
    "segmentOrder",
    "segmentOverlap",
    "segmentGap",
    "weights",
    "statsMismatch",
    "tetTwice"};

struct VariantResult {
    std::array<std::int64_t, kChecks> failures{};
    std::array<std::array<std::int64_t, kRayKinds>, kChecks> byKind{};
    std::array<std::vector<std::pair<int, std::string>>, kChecks> examples; // (ray kind, text)
    std::array<std::array<int, kRayKinds>, kChecks> printed{};
    std::int64_t rays = 0, failedRays = 0, steps = 0, segments = 0, folded = 0;
    double maxAbsErr = 0, maxRelErr = 0, maxStepRatio = 0, maxDiscontinuity = 0;
    double seconds = 0;

    void merge(const VariantResult& o) {
        for (int k = 0; k < kChecks; ++k) {
            failures[static_cast<std::size_t>(k)] += o.failures[static_cast<std::size_t>(k)];
            for (int j = 0; j < kRayKinds; ++j)
                byKind[static_cast<std::size_t>(k)][static_cast<std::size_t>(j)] +=
                    o.byKind[static_cast<std::size_t>(k)][static_cast<std::size_t>(j)];
            // (merging keeps at most kPrintPerKind examples per check and ray kind)
            auto& ex = examples[static_cast<std::size_t>(k)];
            for (const auto& [kind, text] : o.examples[static_cast<std::size_t>(k)]) {
                auto& n = printed[static_cast<std::size_t>(k)][static_cast<std::size_t>(kind)];
                if (n < kPrintPerKind) ++n, ex.emplace_back(kind, text);
            }
        }
        rays += o.rays, failedRays += o.failedRays, steps += o.steps, segments += o.segments;
        folded += o.folded;
        maxAbsErr = std::max(maxAbsErr, o.maxAbsErr);
        maxRelErr = std::max(maxRelErr, o.maxRelErr);
        maxStepRatio = std::max(maxStepRatio, o.maxStepRatio);
        maxDiscontinuity = std::max(maxDiscontinuity, o.maxDiscontinuity);
    }
};

Variant makeVariant(const PolyMesh& mesh, std::string name, std::int64_t maxBrickCells,
                    int indexBits) {
    Variant v;
    v.name = std::move(name);
    v.options.maxBrickCells = maxBrickCells;
    v.options.indexBits = indexBits;
    v.file = std::make_unique<format::TsfslFile>(buildTsfslFile(mesh, v.options, &v.report));
    std::vector<Box3> boxes;
    std::vector<format::FaceSide> faces;
    std::vector<std::uint32_t> verts;
    for (const format::Brick& b : v.file->bricks) {
        const format::BrickWalker w(b);
        const Vec3 origin{b.origin[0], b.origin[1], b.origin[2]};
        for (std::uint32_t c = 0; c < b.nCells; ++c) {
            Box3 box;
            w.facesOfCell(w.firstFace(c), faces);
            for (const format::FaceSide& s : faces) {
                w.faceVertices(s.face, verts);
                for (const std::uint32_t vi : verts)
                    box.add(origin + Vec3{b.positions[3 * vi], b.positions[3 * vi + 1],
                                          b.positions[3 * vi + 2]});
            }
            boxes.push_back(box);
        }
        v.surfaces.push_back(ExactChord::ofBrick(b));
    }
    v.cellBoxes = BoxTree(std::move(boxes));
    v.scene = std::make_unique<Scene>(*v.file);
    return v;
}

// The exact chord of the stored geometry: per brick, the chord of its submesh boundary (float
// positions, brick-local) within its box. Differs from the mesh's chord by the float32 rounding.
// NaN where it is not defined: the ray lies in the plane of a face of some brick's submesh
// boundary (a brick's split plane, say).
// A ray in a split plane (a brick box face) is counted in the brick above the plane only:
// boxes are taken half-open, [lo, hi) per axis (closed at the mesh's top faces).
double storedChord(const Variant& v, const Ray& ray) {
    std::array<double, 3> top{-kInf, -kInf, -kInf};
    for (const format::Brick& b : v.file->bricks)
        for (std::size_t a = 0; a < 3; ++a)
            top[a] = std::max(top[a], b.hi[a]);
    double sum = 0;
    for (std::size_t i = 0; i < v.file->bricks.size(); ++i) {
        const format::Brick& b = v.file->bricks[i];
        const Vec3 origin{b.origin[0], b.origin[1], b.origin[2]};
        double t0 = 0, t1 = kInf;
        for (int a = 0; a < 3; ++a) {
            const double d = ray.direction[a], o = ray.origin[a];
            const auto au = static_cast<std::size_t>(a);
            const double lo = b.lo[au], hi = b.hi[au];
            if (d == 0) {
                if (o < lo || o > hi || (o == hi && hi < top[au])) t1 = -kInf;
                continue;
            }
            double ta = (lo - o) / d, tb = (hi - o) / d;
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta), t1 = std::min(t1, tb);
        }
        if (!(t0 < t1)) continue;
        const ChordResult r = v.surfaces[i].chord(ray.origin - origin, ray.direction, t0, t1);
        if (r.ambiguous) return std::numeric_limits<double>::quiet_NaN();
        sum += r.length;
    }
    return sum;
}

// The length of the domain's part of the line between a and b.
double insideBetween(const ChordResult& exact, double a, double b) {
    double in = 0;
    for (const auto& i : exact.inside)
        in += std::max(0.0, std::min(i[1], b) - std::max(i[0], a));
    return in;
}

std::string insideText(const ChordResult& exact) {
    std::string e = "; exact inside";
    char buf[96];
    for (const auto& in : exact.inside) {
        std::snprintf(buf, sizeof buf, " [%.17g %.17g]", in[0], in[1]);
        e += buf;
    }
    return e;
}

// Counts the ray's failed checks in `res`, keeping the text `describe(check)` gives for the first
// kPrintPerKind rays per check and ray kind.
void recordFailures(VariantResult& res, const std::array<bool, kChecks>& bad, RayKind kind,
                    const std::function<std::string(int)>& describe) {
    bool any = false;
    for (int k = 0; k < kChecks; ++k) {
        if (!bad[static_cast<std::size_t>(k)]) continue;
        any = true;
        ++res.failures[static_cast<std::size_t>(k)];
        ++res.byKind[static_cast<std::size_t>(k)][kind];
        if (res.printed[static_cast<std::size_t>(k)][kind] < kPrintPerKind) {
            ++res.printed[static_cast<std::size_t>(k)][kind];
            res.examples[static_cast<std::size_t>(k)].emplace_back(kind, describe(k));
        }
    }
    if (any) ++res.failedRays;
}

struct CaseRun {
    std::string name;
    std::size_t rays = 0, ambiguous = 0, exactMisses = 0;
    std::array<std::int64_t, kRayKinds> raysByKind{};
    double diag = 0, oracleSeconds = 0, buildSeconds = 0;
    std::vector<VariantResult> results;
    std::vector<std::string> variantNames;
    TsfslBuildReport report; // of the one-brick file
    std::size_t tets = 0, tetgenCells = 0;
    double tetSeconds = 0;      // tetrahedralisation, proof and TetScene
    double tetSceneSeconds = 0; // the TetScene alone
};

void checkRay(const Variant& v, const Variant& oneBrick, std::size_t index, const TestRay& tr,
              const ChordResult& exact, double diag, VariantResult& res,
              std::vector<Segment>& segs) {
    const Ray& ray = tr.ray;
    const double tol = kLengthTol * diag;
    const double segTol = 1e-9 * diag;
    std::array<bool, kChecks> bad{};
    std::string detail;

    // the visitor version (the kD-tree walk the renderer runs) for every ray; the plain version,
    // which is the same walk without a visitor, for every kPlainStride-th: the two must agree
    // exactly (test_ray_traversal: the tree walk gives the segments of an ordered one)
    segs.clear();
    const RayStats visited = render::traceRay(*v.scene, ray, [&](const Segment& s) {
        segs.push_back(s);
        return true;
    });
    std::optional<RayStats> plain;
    if (index % kPlainStride == 0) plain = render::traceRay(*v.scene, ray);

    for (const RayStats* st : {&visited, plain ? &*plain : &visited}) {
        if (st->lost) bad[kLost] = true;
        if (st->lostEvents != 0) bad[kLostEvents] = true;
        if (!std::isfinite(st->length)) bad[kNotFinite] = true;
    }
    const double err = std::abs(visited.length - exact.length);
    double stored = std::numeric_limits<double>::quiet_NaN();
    double storedOne = std::numeric_limits<double>::quiet_NaN();
    if (!(err <= tol)) {
        // the traversal's, or the float32 storage's? (the rounding of stored positions moves
        // faces by ~1e-7 of the brick's size, which rays at grazing angles magnify)
        stored = storedChord(v, ray);
        storedOne = &v == &oneBrick ? stored : storedChord(oneBrick, ray);
        if (!(std::abs(visited.length - stored) <= tol))
            bad[kLength] = true;
        else if (std::abs(storedOne - exact.length) <= tol)
            bad[kLengthCrack] = true;
        else
            bad[kLengthTangent] = true;
    }

    // steps <= 2 x the (brick, cell) pairs whose padded box the ray meets. The distinct pairs
    // of the segments are some of those: only when they do not suffice is the box tree asked.
    std::vector<std::uint64_t> pairs(segs.size());
    for (std::size_t i = 0; i < segs.size(); ++i)
        pairs[i] = (std::uint64_t{segs[i].brick} << 32) | segs[i].cellIndex;
    std::sort(pairs.begin(), pairs.end());
    std::uint64_t met =
        static_cast<std::uint64_t>(std::unique(pairs.begin(), pairs.end()) - pairs.begin());
    if (visited.steps > 2 * met) {
        std::vector<std::uint32_t> hit;
        v.cellBoxes.onLine(ray.origin, ray.direction, ray.tMin, ray.tMax, 1e-6 * diag, hit);
        met = hit.size();
    }
    const std::uint64_t bound = 2 * met;
    if (visited.steps > bound) bad[kSteps] = true;
    if (met > 0)
        res.maxStepRatio = std::max(res.maxStepRatio,
                                    static_cast<double>(visited.steps) / static_cast<double>(met));

    // segments
    double sum = 0, lastEnd = -kInf;
    std::uint32_t cells = 0;
    for (std::size_t i = 0; i < segs.size(); ++i) {
        const Segment& s = segs[i];
        const bool finite = std::isfinite(s.t0) && std::isfinite(s.t1) &&
                            std::isfinite(s.entry.t) && std::isfinite(s.exit.t);
        if (!finite) bad[kNotFinite] = true;
        if (!(s.t0 <= s.t1) || !(s.entry.t <= s.exit.t + segTol) || !(s.entry.t <= s.t0 + segTol) ||
            !(s.t1 <= s.exit.t + segTol))
            bad[kSegmentOrder] = true;
        for (const render::FaceHit* h : {&s.entry, &s.exit}) {
            double ws = 0;
            for (const double w : h->weights) {
                if (!std::isfinite(w) || w < -1e-9) bad[kWeights] = true;
                ws += w;
            }
            if (!(std::abs(ws - 1) <= 1e-9)) bad[kWeights] = true;
        }
        if (!(s.t1 > s.t0)) continue;
        ++cells;
        sum += s.t1 - s.t0;
        if (s.t0 < lastEnd - segTol) bad[kSegmentOverlap] = true;
        if (std::isfinite(lastEnd)) {
            res.maxDiscontinuity = std::max(res.maxDiscontinuity, std::abs(s.t0 - lastEnd));
            // a gap: the domain must be absent there
            if (s.t0 > lastEnd + segTol && insideBetween(exact, lastEnd, s.t0) > tol)
                bad[kSegmentGap] = true;
        }
        lastEnd = std::max(lastEnd, s.t1);
    }
    if (std::abs(sum - visited.length) > segTol * 10 || cells != visited.cells)
        bad[kStatsMismatch] = true;
    if (plain && (plain->length != visited.length || plain->steps != visited.steps ||
                  plain->cells != visited.cells || plain->lostEvents != visited.lostEvents))
        bad[kStatsMismatch] = true;

    ++res.rays;
    res.steps += static_cast<std::int64_t>(visited.steps);
    res.folded += visited.foldedCells;
    res.segments += static_cast<std::int64_t>(segs.size());
    if (std::isfinite(err)) {
        res.maxAbsErr = std::max(res.maxAbsErr, err / diag);
        if (exact.length > 1e-3 * diag) res.maxRelErr = std::max(res.maxRelErr, err / exact.length);
    }
    recordFailures(res, bad, tr.kind, [&](int k) {
        char buf[768];
        std::snprintf(buf, sizeof buf,
                      "%s ray o=%s d=%s: length %.17g exact %.17g (exact for the stored "
                      "float32 geometry: this file %.17g, one-brick file %.17g), "
                      "|err|/D %.3g; steps %" PRIu64 " bound %" PRIu64
                      "; lost %d events %u folded %u; %zu segments, sum %.17g",
                      kKindNames[tr.kind], fmtVec(ray.origin).c_str(),
                      fmtVec(ray.direction).c_str(), visited.length, exact.length,
                      std::isnan(stored) ? storedChord(v, ray) : stored,
                      std::isnan(storedOne) ? storedChord(oneBrick, ray) : storedOne, err / diag,
                      visited.steps, bound, visited.lost, visited.lostEvents, visited.foldedCells,
                      segs.size(), sum);
        std::string e = buf;
        if (k == kSegmentOverlap || k == kSegmentGap || k == kSegmentOrder || k == kLength ||
            k == kLengthCrack || k == kLengthTangent) {
            e += "; segments (brick cell: t0 t1)";
            for (std::size_t i = 0; i < std::min<std::size_t>(segs.size(), 8); ++i) {
                std::snprintf(buf, sizeof buf, " [%u %u: %.17g %.17g]", segs[i].brick,
                              segs[i].cellIndex, segs[i].t0, segs[i].t1);
                e += buf;
            }
            if (segs.size() > 8) e += " ...";
            e += insideText(exact);
        }
        return e;
    });
}

void printRun(const CaseRun& run) {
    std::printf("[hard case] %s: %zu rays (%zu ambiguous skipped: in a boundary face's plane; "
                "%zu exact-passage constructions retried), D = %.6g, oracle %.2f s, build %.2f s\n",
                run.name.c_str(), run.rays, run.ambiguous, run.exactMisses, run.diag,
                run.oracleSeconds, run.buildSeconds);
    std::printf("    mesh: %" PRId64 " cells, %" PRId64 " faces, %" PRId64 " points; face splits"
                " tri/quad/quadRot/fan/triangulated/unresolved/badQuad:",
                run.report.cells, run.report.faces, run.report.points);
    for (const auto n : run.report.faceSplits)
        std::printf(" %" PRId64, n);
    std::printf("\n    tets: %zu (the centroid scheme, TetGen for %zu cells), made, proved and "
                "prepared in %.2f s (the TetScene: %.3f s)",
                run.tets, run.tetgenCells, run.tetSeconds, run.tetSceneSeconds);
    std::printf("\n    rays by kind:");
    for (int k = 0; k < kRayKinds; ++k)
        std::printf(" %s %" PRId64, kKindNames[k], run.raysByKind[static_cast<std::size_t>(k)]);
    std::printf("\n");
    for (std::size_t i = 0; i < run.results.size(); ++i) {
        const VariantResult& r = run.results[i];
        std::printf("    %-10s %.2f s: failed rays %" PRId64 "/%" PRId64
                    "; max |L-L*|/D %.3g, max |L-L*|/L* %.3g (L* > 1e-3 D), mean steps %.2f, "
                    "max steps/cells met %.2f (cells crossed, or met where more), max segment "
                    "discontinuity/D %.3g, folded cells %" PRId64 "\n",
                    run.variantNames[i].c_str(), r.seconds, r.failedRays, r.rays, r.maxAbsErr,
                    r.maxRelErr,
                    r.rays ? static_cast<double>(r.steps) / static_cast<double>(r.rays) : 0.0,
                    r.maxStepRatio, r.maxDiscontinuity / run.diag, r.folded);
        for (int k = 0; k < kChecks; ++k) {
            if (r.failures[static_cast<std::size_t>(k)] == 0) continue;
            std::printf("      %s: %" PRId64 " rays (", kCheckNames[k],
                        r.failures[static_cast<std::size_t>(k)]);
            bool first = true;
            for (int j = 0; j < kRayKinds; ++j)
                if (const auto n =
                        r.byKind[static_cast<std::size_t>(k)][static_cast<std::size_t>(j)]) {
                    std::printf("%s%s %" PRId64, first ? "" : ", ", kKindNames[j], n);
                    first = false;
                }
            std::printf(")\n");
            for (const auto& e : r.examples[static_cast<std::size_t>(k)])
                std::printf("        %s\n", e.second.c_str());
        }
    }
    std::fflush(stdout);
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void checkMeshValid(const HardCase& c) {
    const MeshCheckReport rep = checkMesh(c.mesh);
    ASSERT_FALSE(rep.fatal()) << c.name;
    for (const char* name : {"openCells", "negativeVolumes", "inconsistentOrientation"}) {
        const CheckFinding* f = rep.find(name);
        ASSERT_NE(f, nullptr);
        EXPECT_EQ(f->count, 0) << c.name << ": " << name;
    }
    // no overlapping triangles in the stored faces: the oracle's surface and the renderer's agree
    const FaceTriangulation tri = triangulateFaces(c.mesh);
    EXPECT_EQ(tri.counts[static_cast<std::size_t>(FaceSplit::Unresolved)], 0) << c.name;
    EXPECT_EQ(tri.counts[static_cast<std::size_t>(FaceSplit::BadQuad)], 0) << c.name;
}

// ---- the tet variant ----------------------------------------------------------------------------

// The case tetrahedralised as the tetra library makes the comparison baselines: the centroid
// scheme on the build's face triangulation, TetGen for the cells not star-shaped from their
// centre, proved by exact predicates (the TetScene relies on every tet being positive).
struct TetVariant {
    TetMesh mesh;
    std::unique_ptr<TetScene> scene; // null if the tets failed their proof
    BoxTree tetBoxes;                // per tet (world)
    std::size_t tetgenCells = 0;
    double sceneSeconds = 0;
};

TetVariant makeTetVariant(const PolyMesh& mesh) {
    TetVariant v;
    const FaceTriangulation tri = triangulateFaces(mesh);
    v.mesh = centroidTetrahedralization(mesh, tri);
    const std::vector<Label> fans = fanCentroidIds(mesh, tri);
    TetMeshCheck chk = checkTetMesh(mesh, tri, v.mesh, fans);
    if (!chk.badCells.empty()) {
        const std::vector<Label> refused =
            retetrahedralizeCells(mesh, tri, fans, chk.badCells, v.mesh);
        EXPECT_TRUE(refused.empty()) << refused.size() << " cells refused by TetGen";
        v.tetgenCells = chk.badCells.size();
        chk = checkTetMesh(mesh, tri, v.mesh, fans);
    }
    EXPECT_TRUE(chk.exact()) << chk.negativeTets << " negative, " << chk.flatTets << " flat, "
                             << chk.nonConformingTriangles << " non-conforming, volume error "
                             << chk.volumeError();
    if (chk.negativeTets > 0 || chk.flatTets > 0) return v;
    std::vector<std::array<std::uint32_t, 4>> tets(v.mesh.tets.size());
    std::vector<Box3> boxes(v.mesh.tets.size());
    for (std::size_t t = 0; t < tets.size(); ++t)
        for (std::size_t k = 0; k < 4; ++k) {
            tets[t][k] = static_cast<std::uint32_t>(v.mesh.tets[t][k]);
            boxes[t].add(v.mesh.points[tets[t][k]]);
        }
    const auto t0 = std::chrono::steady_clock::now();
    v.scene = std::make_unique<TetScene>(v.mesh.points, tets, std::vector<render::TetField>{});
    v.sceneSeconds = secondsSince(t0);
    v.tetBoxes = BoxTree(std::move(boxes));
    return v;
}

// checkRay for the tets: the same checks, and no tet twice (a tet is convex: a ray crosses it
// once) and steps <= the tets whose padded box the ray meets (each visited tet, those crossed at
// one point included, is one of them).
void checkTetRay(const TetVariant& v, std::size_t index, const TestRay& tr,
                 const ChordResult& exact, double diag, VariantResult& res,
                 std::vector<TetSegment>& segs) {
    const Ray& ray = tr.ray;
    const double tol = kLengthTol * diag;
    const double segTol = 1e-9 * diag;
    std::array<bool, kChecks> bad{};

    segs.clear();
    const TetRayStats visited = render::traceTetRay(*v.scene, ray, [&](const TetSegment& s) {
        segs.push_back(s);
        return true;
    });
    std::optional<TetRayStats> plain;
    if (index % kPlainStride == 0) plain = render::traceTetRay(*v.scene, ray);
    for (const TetRayStats* st : {&visited, plain ? &*plain : &visited}) {
        if (st->lost) bad[kLost] = true;
        if (st->lostEvents != 0) bad[kLostEvents] = true;
        if (!std::isfinite(st->length)) bad[kNotFinite] = true;
    }
    const double err = std::abs(visited.length - exact.length);
    if (!(err <= tol)) bad[kLength] = true;

    // The distinct tets of the segments first; the box tree only where they do not suffice, and
    // (rays through vertices and edges visit many tets at one point: asking it for all of them
    // would take most of the variant's time) only on every kTetBoundStride-th ray, or where the
    // steps exceed twice the tets crossed.
    std::vector<std::uint32_t> crossed(segs.size());
    for (std::size_t i = 0; i < segs.size(); ++i)
        crossed[i] = segs[i].tet;
    std::sort(crossed.begin(), crossed.end());
    std::uint64_t met =
        static_cast<std::uint64_t>(std::unique(crossed.begin(), crossed.end()) - crossed.begin());
    if (met < segs.size()) bad[kTetTwice] = true;
    bool asked = false;
    if (visited.steps > met && (index % kTetBoundStride == 0 || visited.steps > 2 * met)) {
        std::vector<std::uint32_t> hit;
        v.tetBoxes.onLine(ray.origin, ray.direction, ray.tMin, ray.tMax, 1e-6 * diag, hit);
        met = hit.size();
        asked = true;
    }
    const std::uint64_t bound = asked || visited.steps <= met ? met : 2 * met;
    if (visited.steps > bound) bad[kSteps] = true;
    if (met > 0 && bound == met)
        res.maxStepRatio = std::max(res.maxStepRatio,
                                    static_cast<double>(visited.steps) / static_cast<double>(met));

    // segments: in order, each at the points its weights give
    double sum = 0, lastEnd = -kInf;
    for (const TetSegment& s : segs) {
        if (!std::isfinite(s.t0) || !std::isfinite(s.t1)) bad[kNotFinite] = true;
        if (!(s.t0 < s.t1)) bad[kSegmentOrder] = true;
        const auto& tet = v.mesh.tets[s.tet];
        for (const auto& [w, t] :
             {std::pair{&s.entryWeights, s.t0}, std::pair{&s.exitWeights, s.t1}}) {
            double ws = 0;
            Vec3 p;
            for (std::size_t k = 0; k < 4; ++k) {
                if (!std::isfinite((*w)[k]) || (*w)[k] < 0) bad[kWeights] = true;
                ws += (*w)[k];
                p += (*w)[k] * v.mesh.points[static_cast<std::size_t>(tet[k])];
            }
            if (!(std::abs(ws - 1) <= 1e-12) ||
                !(norm(p - (ray.origin + t * ray.direction)) <= segTol))
                bad[kWeights] = true;
        }
        sum += s.t1 - s.t0;
        if (s.t0 < lastEnd - segTol) bad[kSegmentOverlap] = true;
        if (std::isfinite(lastEnd)) {
            res.maxDiscontinuity = std::max(res.maxDiscontinuity, std::abs(s.t0 - lastEnd));
            if (s.t0 > lastEnd + segTol && insideBetween(exact, lastEnd, s.t0) > tol)
                bad[kSegmentGap] = true;
        }
        lastEnd = std::max(lastEnd, s.t1);
    }
    if (std::abs(sum - visited.length) > segTol * 10 || segs.size() != visited.cells)
        bad[kStatsMismatch] = true;
    if (plain && (plain->length != visited.length || plain->steps != visited.steps ||
                  plain->cells != visited.cells || plain->lostEvents != visited.lostEvents))
        bad[kStatsMismatch] = true;

    ++res.rays;
    res.steps += static_cast<std::int64_t>(visited.steps);
    res.segments += static_cast<std::int64_t>(segs.size());
    if (std::isfinite(err)) {
        res.maxAbsErr = std::max(res.maxAbsErr, err / diag);
        if (exact.length > 1e-3 * diag) res.maxRelErr = std::max(res.maxRelErr, err / exact.length);
    }
    recordFailures(res, bad, tr.kind, [&](int k) {
        char buf[512];
        std::snprintf(buf, sizeof buf,
                      "%s ray o=%s d=%s: length %.17g exact %.17g, |err|/D %.3g; steps %" PRIu64
                      " bound %" PRIu64 "; lost %d events %u; %zu segments, sum %.17g",
                      kKindNames[tr.kind], fmtVec(ray.origin).c_str(),
                      fmtVec(ray.direction).c_str(), visited.length, exact.length, err / diag,
                      visited.steps, bound, visited.lost, visited.lostEvents, segs.size(), sum);
        std::string e = buf;
        if (k == kSegmentOverlap || k == kSegmentGap || k == kSegmentOrder || k == kLength ||
            k == kTetTwice || k == kWeights) {
            e += "; segments (tet: t0 t1)";
            for (std::size_t i = 0; i < std::min<std::size_t>(segs.size(), 8); ++i) {
                std::snprintf(buf, sizeof buf, " [%u: %.17g %.17g]", segs[i].tet, segs[i].t0,
                              segs[i].t1);
                e += buf;
            }
            if (segs.size() > 8) e += " ...";
            e += insideText(exact);
        }
        return e;
    });
}

// check(i, result, scratch) for every ray index i, in parallel; their results merged.
template <class Scratch, class Check>
VariantResult checkAllRays(std::size_t rays, const Check& check) {
    VariantResult total;
    const auto t0 = std::chrono::steady_clock::now();
    std::mutex m;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays, 512),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          VariantResult local;
                          Scratch scratch;
                          for (std::size_t i = r.begin(); i != r.end(); ++i)
                              check(i, local, scratch);
                          const std::lock_guard<std::mutex> lock(m);
                          total.merge(local);
                      });
    total.seconds = secondsSince(t0);
    return total;
}

// No failure of any check, except near-tangent float32 chords (kLengthTangent) on at most
// tangentRays / 200 rays.
void expectNoFailures(const std::string& caseName, const std::string& variant,
                      const VariantResult& total, std::size_t tangentRays) {
    for (int k = 0; k < kChecks; ++k) {
        const std::int64_t n = total.failures[static_cast<std::size_t>(k)];
        if (k == kLengthTangent) {
            // Not the traversal: the rendered length is the exact chord of the stored float32
            // geometry, and rounding to float32 moves a near-tangent chord by more than
            // 1e-6 D. Bounded, not excused: at most 0.5% of the rays.
            EXPECT_LE(n, static_cast<std::int64_t>(tangentRays / 200))
                << caseName << " " << variant << ": " << kCheckNames[k];
        } else {
            EXPECT_EQ(n, 0) << caseName << " " << variant << ": " << kCheckNames[k];
        }
    }
}

void runCase(const HardCase& c, std::uint64_t seed) {
    SCOPED_TRACE(c.name);
    checkMeshValid(c);
    if (testing::Test::HasFatalFailure()) return;
    CaseRun run;
    run.name = c.name;
    const ExactChord oracle = ExactChord::ofMesh(c.mesh);
    const Box3 box = boundsOf(c.mesh.points);
    run.diag = box.diagonal();

    // rays: the structured ones, random ones up to raysPerCase() unambiguous rays
    RayMaker maker(c, seed);
    std::vector<TestRay> rays = maker.structured(raysPerCase());
    std::vector<ChordResult> exact;
    const auto tOracle = std::chrono::steady_clock::now();
    auto evaluate = [&](std::size_t from) {
        exact.resize(rays.size());
        tbb::parallel_for(tbb::blocked_range<std::size_t>(from, rays.size(), 256),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t i = r.begin(); i != r.end(); ++i)
                                  exact[i] = oracle.chord(rays[i].ray.origin, rays[i].ray.direction,
                                                          rays[i].ray.tMin, rays[i].ray.tMax);
                          });
        // drop the ambiguous rays (lying on a boundary face: the chord is not defined)
        std::size_t w = from;
        for (std::size_t i = from; i < rays.size(); ++i) {
            if (exact[i].ambiguous) {
                ++run.ambiguous;
                continue;
            }
            rays[w] = rays[i];
            exact[w] = std::move(exact[i]);
            ++w;
        }
        rays.resize(w);
        exact.resize(w);
    };
    run.exactMisses = maker.failedExact;
    evaluate(0);
    while (rays.size() < raysPerCase()) {
        const std::size_t from = rays.size();
        maker.random(rays, raysPerCase() - from);
        evaluate(from);
    }
    run.oracleSeconds = secondsSince(tOracle);
    run.rays = rays.size();
    for (const TestRay& r : rays)
        ++run.raysByKind[r.kind];
    for (std::size_t i = 0; i < rays.size(); ++i)
        ASSERT_TRUE(std::isfinite(exact[i].length))
            << "oracle: not closed for ray " << fmtVec(rays[i].ray.origin) << " "
            << fmtVec(rays[i].ray.direction);

    // the files: one brick; bricked with 16- and 32-bit indices
    const auto tBuild = std::chrono::steady_clock::now();
    std::vector<Variant> variants;
    variants.push_back(makeVariant(c.mesh, "one-brick", c.mesh.nCells + 1, 32));
    variants.push_back(makeVariant(c.mesh, "bricks-16", c.maxBrickCells, 16));
    variants.push_back(makeVariant(c.mesh, "bricks-32", 3 * c.maxBrickCells, 32));
    run.buildSeconds = secondsSince(tBuild);
    run.report = variants[0].report;
    EXPECT_EQ(variants[0].file->bricks.size(), 1u);
    EXPECT_GT(variants[1].file->bricks.size(), 4u);
    EXPECT_GT(variants[2].file->bricks.size(), 1u);

    for (const Variant& v : variants) {
        run.variantNames.push_back(v.name + "(" + std::to_string(v.file->bricks.size()) + ")");
        const VariantResult total = checkAllRays<std::vector<Segment>>(
            rays.size(), [&](std::size_t i, VariantResult& res, std::vector<Segment>& segs) {
                checkRay(v, variants[0], i, rays[i], exact[i], run.diag, res, segs);
            });
        expectNoFailures(c.name, v.name, total, rays.size());
        run.results.push_back(total);
    }

    // the tets of the case through the tet ray caster
    const auto tTets = std::chrono::steady_clock::now();
    const TetVariant tv = makeTetVariant(c.mesh);
    run.tetSeconds = secondsSince(tTets);
    run.tetSceneSeconds = tv.sceneSeconds;
    run.tets = tv.mesh.tets.size();
    run.tetgenCells = tv.tetgenCells;
    if (!tv.scene) {
        printRun(run);
        return;
    }
    run.variantNames.push_back("tets(" + std::to_string(run.tets) + ")");
    const VariantResult tetTotal = checkAllRays<std::vector<TetSegment>>(
        rays.size(), [&](std::size_t i, VariantResult& res, std::vector<TetSegment>& segs) {
            checkTetRay(tv, i, rays[i], exact[i], run.diag, res, segs);
        });
    expectNoFailures(c.name, "tets", tetTotal, 0);
    run.results.push_back(tetTotal);
    printRun(run);
}

// ---- the cases ---------------------------------------------------------------------------------

HardCase regularHex() {
    HardCase c{"regular-hex", test::hard::hexBox(8, 8, 8), {}, false, {}, 40};
    c.grid = {test::hard::uniformCoords(8), test::hard::uniformCoords(8),
              test::hard::uniformCoords(8)};
    return c;
}

HardCase kuhnTets() {
    const auto g = test::hard::uniformCoords(8);
    HardCase c{"kuhn-tets", test::hard::tetGrid(g, g, g), {g, g, g}, true, {}, 240};
    return c;
}

HardCase perturbedHex() {
    PolyMesh m = test::hard::hexBox(10, 10, 10, 0.24, 5);
    // a third of the faces split into fans: general polyhedra with non-planar fan faces
    m = splitFacesIntoFans(m, test::hard::everyKthFace(m, 3, 1));
    return {"perturbed-hex-fans", std::move(m), {}, false, {}, 60};
}

HardCase polygonFaces() {
    // dents of up to half an edge: 12 non-star faces (explicitly triangulated), none unresolved
    PolyMesh m = test::hard::subdivideEdges(test::hard::hexBox(7, 7, 7, 0.15, 12), 0.6, 0.5, 12);
    return {"polygon-faces", std::move(m), {}, false, {}, 40};
}

HardCase nonConvexCells() {
    HardCase c{"non-convex-cells", test::hard::lCells(4, 0, 1), {}, false, {}, 16};
    c.grid = {test::hard::uniformCoords(8), test::hard::uniformCoords(8),
              test::hard::uniformCoords(4)};
    return c;
}

HardCase concaveDomain() {
    HardCase c{"concave-comb", test::hard::comb(8), {}, false, {}, 30};
    c.grid = {test::hard::uniformCoords(8), test::hard::uniformCoords(8),
              test::hard::uniformCoords(8)};
    return c;
}

HardCase concaveJittered() {
    return {"concave-L-jittered", test::hard::concaveBox(10, 0.2, 3), {}, false, {}, 50};
}

HardCase twoSolids() {
    using test::hard::hexBox;
    PolyMesh a = hexBox(8, 8, 8), b = hexBox(8, 12, 4, 0.2, 9, {2, 0, 0}, {3, 1.5, 0.5});
    HardCase c{"two-solids", mergeMeshes(a, b), {}, false, {}, 60};
    return c;
}

HardCase slivers() {
    // Kuhn tetrahedra of a grid with thin layers (1e-5) in every direction: flat tetrahedra
    // (slivers) in the thin layers, needles where two thin layers cross
    const std::vector<double> g{0, 0.125, 0.25, 0.375, 0.375 + 1e-5, 0.5, 0.625, 0.75, 1};
    HardCase c{"slivers-needles", test::hard::tetGrid(g, g, g), {g, g, g}, false, {}, 200};
    c.focus = Box3{{0.37, 0.37, 0.37}, {0.38, 0.38, 0.38}};
    return c;
}

HardCase graded() {
    // geometric grading 1:10^4 along x and y, uniform along z: plates and needles 1e-4 thin
    const auto gx = test::hard::gradedCoords(12, 1e4);
    const auto gz = test::hard::uniformCoords(6);
    PolyMesh m = test::hard::rectilinearHex(gx, gx, gz);
    HardCase c{"graded-1e4", std::move(m), {gx, gx, gz}, false, {}, 60};
    c.focus = Box3{{0, 0, 0}, {gx[3], gx[3], 1}};
    return c;
}

HardCase translatedPolyhedra() {
    PolyMesh m = test::hard::subdivideEdges(test::hard::hexBox(6, 6, 6, 0.2, 21), 0.5, 0.25, 21);
    return {"translated-1e6",
            test::hard::translated(std::move(m), {1e6, -1e6, 1e6}),
            {},
            false,
            {},
            30};
}

const Box3 kUnitBox{{0, 0, 0}, {1, 1, 1}};

// ---- oracle self-tests
// ---------------------------------------------------------------------------

// The chord of a line through an axis-aligned box, in double.
double boxChord(const Vec3& lo, const Vec3& hi, const Vec3& o, const Vec3& d) {
    double t0 = -kInf, t1 = kInf;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0) {
            if (o[a] < lo[a] || o[a] > hi[a]) return 0;
            continue;
        }
        double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta), t1 = std::min(t1, tb);
    }
    return t1 > t0 ? (t1 - t0) * norm(d) : 0;
}

TEST(ExactChordOracle, BoxAgainstAnalytic) {
    const ExactChord box = ExactChord::ofMesh(test::hard::hexBox(2, 3, 2));
    std::mt19937_64 rng(1);
    std::normal_distribution<double> g;
    for (int i = 0; i < 20000; ++i) {
        const Vec3 o{2 * g(rng), 2 * g(rng), 2 * g(rng)};
        const Vec3 d = unit({g(rng), g(rng), g(rng)});
        const ChordResult r = box.chord(o, d);
        EXPECT_FALSE(r.ambiguous);
        ASSERT_NEAR(r.length, boxChord({0, 0, 0}, {1, 1, 1}, o, d), 1e-12)
            << fmtVec(o) << fmtVec(d);
    }
    // the main diagonal, through two corners; an edge of a boundary quad's split; the ray
    // parameter range
    const double s3 = std::sqrt(3.0);
    EXPECT_NEAR(box.chord({-1, -1, -1}, unit({1, 1, 1})).length, s3, 1e-15);
    EXPECT_NEAR(box.chord({-1, -1, -1}, unit({1, 1, 1}), 0, s3).length, 0, 1e-15);
    EXPECT_NEAR(box.chord({-1, -1, -1}, unit({1, 1, 1}), 0, 1.5 * s3).length, 0.5 * s3, 1e-15);
    EXPECT_NEAR(box.chord({-1, -1, -1}, {1, 1, 1}).length, s3, 1e-15); // |d| != 1
    // through the centre vertex of the top face (shared by four quads), tilted
    const auto through = rayThrough({0.5, 0.5, 1}, {0.3, -0.2, -1}, kUnitBox, false);
    ASSERT_TRUE(through);
    EXPECT_NEAR(box.chord(through->origin, through->direction).length,
                boxChord({0, 0, 0}, {1, 1, 1}, through->origin, through->direction), 1e-14);
    // touching the box along a vertical edge only (a supporting line): chord 0
    const ChordResult touch = box.chord({2, 0, 0.5}, unit({-1, 1, 0}));
    EXPECT_FALSE(touch.ambiguous);
    EXPECT_EQ(touch.length, 0);
    EXPECT_GT(touch.perturbed, 0);
    // touching the box at a corner only
    EXPECT_EQ(box.chord({2, 2, 0}, unit({-1, -1, 1})).length, 0);
    // along a boundary face or a boundary edge: ambiguous
    EXPECT_TRUE(box.chord({-1, 0.3, 1}, {1, 0, 0}).ambiguous);
    EXPECT_TRUE(box.chord({-1, 1, 1}, {1, 0, 0}).ambiguous);
    EXPECT_TRUE(box.chord({-1, 0, 0.5}, unit({1, 0, 0.2})).ambiguous);
    // in the plane of a boundary face but missing it: fine
    const ChordResult miss = box.chord({-1, 3, 1}, {1, 0, 0});
    EXPECT_FALSE(miss.ambiguous);
    EXPECT_EQ(miss.length, 0);
    // axis ray through interior vertices (interior faces are not part of the surface)
    EXPECT_EQ(box.chord({-1, 0.5, 0.5}, {1, 0, 0}).length, 1);
    EXPECT_EQ(box.chord({0.5, 2, 0.5}, {0, -1, 0}).length, 1);
    // axis ray through boundary vertices, crossing the box: x = 0.5 is a vertex line of the top
    // and bottom faces' grids
    EXPECT_EQ(box.chord({0.5, 1.0 / 3.0, -3}, {0, 0, 1}).length, 1);
}

TEST(ExactChordOracle, LShapedDomainAgainstAnalytic) {
    // [0,1]^3 without [0.5,1] x [0.5,1] x [0,1]
    const ExactChord l = ExactChord::ofMesh(test::hard::concaveBox(4, 0, 1));
    auto analytic = [](const Vec3& o, const Vec3& d) {
        return boxChord({0, 0, 0}, {1, 1, 1}, o, d) - boxChord({0.5, 0.5, 0}, {1, 1, 1}, o, d);
    };
    std::mt19937_64 rng(2);
    std::normal_distribution<double> g;
    for (int i = 0; i < 20000; ++i) {
        const Vec3 o{2 * g(rng), 2 * g(rng), 2 * g(rng)};
        const Vec3 d = unit({g(rng), g(rng), g(rng)});
        ASSERT_NEAR(l.chord(o, d).length, analytic(o, d), 1e-12) << fmtVec(o) << fmtVec(d);
    }
    // axis rays: through the notch and not
    EXPECT_EQ(l.chord({-1, 0.75, 0.5}, {1, 0, 0}).length, 0.5);
    EXPECT_EQ(l.chord({-1, 0.25, 0.5}, {1, 0, 0}).length, 1);
    // diagonal rays through the reflex edge (x = y = 0.5)
    const double s2 = std::sqrt(2.0);
    const auto d1 = rayThrough({0.5, 0.5, 0.5}, {1, -1, 0}, kUnitBox, true);
    ASSERT_TRUE(d1);
    EXPECT_NEAR(l.chord(d1->origin, d1->direction).length, s2, 1e-15);
    const auto d2 = rayThrough({0.5, 0.5, 0.5}, {1, 1, 0}, kUnitBox, true);
    ASSERT_TRUE(d2);
    EXPECT_NEAR(l.chord(d2->origin, d2->direction).length, 0.5 * s2, 1e-15);
    const auto d3 =
        rayThrough({0.5, 0.5, 0.25}, {1, 1, 1}, kUnitBox, true); // through the edge, tilted
    ASSERT_TRUE(d3);
    EXPECT_NEAR(l.chord(d3->origin, d3->direction).length, analytic(d3->origin, d3->direction),
                1e-14);
    // in the plane of a cut face (x = 0.5) through the notch: ambiguous; the same plane below
    // the notch only meets interior faces... and the boundary at y = 0.5: also ambiguous
    EXPECT_TRUE(l.chord({0.5, -1, 0.5}, {0, 1, 0}).ambiguous);
    EXPECT_FALSE(l.chord({0.5, 0.25, -1}, {0, 0, 1}).ambiguous);
    EXPECT_EQ(l.chord({0.5, 0.25, -1}, {0, 0, 1}).length, 1);
    // two intervals: through both arms
    const ChordResult two = l.chord({0.75, -1, 0.5}, {0, 1, 0});
    EXPECT_EQ(two.length, 0.5);
    const ChordResult arms = l.chord({-1, 0.25, 0.5}, unit({1, 0.5, 0}));
    EXPECT_NEAR(arms.length, analytic({-1, 0.25, 0.5}, unit({1, 0.5, 0})), 1e-14);
}

TEST(ExactChordOracle, TwoSolidsGiveTwoIntervals) {
    using test::hard::hexBox;
    const ExactChord two = ExactChord::ofMesh(
        mergeMeshes(hexBox(2, 2, 2), hexBox(2, 2, 2, 0, 1, {2, 0, 0}, {3, 1, 1})));
    const ChordResult r = two.chord({-1, 0.5, 0.5}, {1, 0, 0});
    EXPECT_EQ(r.length, 2);
    ASSERT_EQ(r.inside.size(), 2u);
    EXPECT_EQ(r.inside[0][0], 1);
    EXPECT_EQ(r.inside[0][1], 2);
    EXPECT_EQ(r.inside[1][0], 3);
    EXPECT_EQ(r.inside[1][1], 4);
}

// The domain's chord equals the sum of the cells' chords (each cell's closed surface, its faces
// triangulated as the file does): a consistency check on warped polygon faces, fans, non-star
// faces and rays through vertices, where the interior faces' degeneracies are exercised too.
TEST(ExactChordOracle, DomainIsTheSumOfItsCells) {
    // the first seed that gives non-star faces (explicitly triangulated)
    PolyMesh mesh;
    FaceTriangulation tri;
    for (std::uint64_t seed = 1; seed < 50; ++seed) {
        mesh = test::hard::subdivideEdges(test::hard::hexBox(3, 3, 3, 0.15, seed), 0.6, 0.4, seed);
        tri = triangulateFaces(mesh);
        if (tri.counts[static_cast<std::size_t>(FaceSplit::Triangulated)] > 0) break;
    }
    ASSERT_GT(tri.counts[static_cast<std::size_t>(FaceSplit::Triangulated)], 0);
    EXPECT_EQ(tri.counts[static_cast<std::size_t>(FaceSplit::Unresolved)], 0);
    std::vector<Vec3> verts = mesh.points;
    std::vector<Label> centroid(static_cast<std::size_t>(mesh.nFaces()), -1);
    for (Label f = 0; f < mesh.nFaces(); ++f) {
        const FaceSplit s = tri.split[static_cast<std::size_t>(f)];
        if (s == FaceSplit::Fan || s == FaceSplit::Unresolved) {
            centroid[static_cast<std::size_t>(f)] = static_cast<Label>(verts.size());
            verts.push_back(faceFan(mesh.points, mesh.face(f)).centroid);
        }
    }
    std::vector<std::vector<std::array<std::uint32_t, 3>>> cellTris(
        static_cast<std::size_t>(mesh.nCells));
    std::vector<std::array<Label, 3>> t;
    for (Label f = 0; f < mesh.nFaces(); ++f) {
        t.clear();
        appendFaceTriangles(mesh, tri, f, centroid[static_cast<std::size_t>(f)], t);
        for (const auto& x : t) {
            const std::array<std::uint32_t, 3> u{static_cast<std::uint32_t>(x[0]),
                                                 static_cast<std::uint32_t>(x[1]),
                                                 static_cast<std::uint32_t>(x[2])};
            cellTris[static_cast<std::size_t>(mesh.owner[static_cast<std::size_t>(f)])].push_back(
                u);
            if (mesh.isInternal(f))
                cellTris[static_cast<std::size_t>(mesh.neighbour[static_cast<std::size_t>(f)])]
                    .push_back({u[0], u[2], u[1]});
        }
    }
    std::vector<ExactChord> cells;
    for (auto& ct : cellTris)
        cells.emplace_back(verts, std::move(ct));
    const ExactChord domain = ExactChord::ofMesh(mesh);
    HardCase hc{"cells", mesh, {}, false, {}, 0};
    RayMaker maker(hc, 3);
    std::vector<TestRay> rays;
    maker.throughVertices(rays, 300);
    maker.random(rays, 300);
    int compared = 0;
    for (const TestRay& r : rays) {
        const ChordResult whole = domain.chord(r.ray.origin, r.ray.direction);
        double sum = 0;
        bool ambiguous = whole.ambiguous; // along a boundary face
        for (const ExactChord& c : cells) {
            const ChordResult cr = c.chord(r.ray.origin, r.ray.direction);
            ambiguous |= cr.ambiguous;
            sum += cr.length;
        }
        if (ambiguous) continue; // along an interior face: a cell's chord is not defined
        ++compared;
        ASSERT_NEAR(sum, whole.length, 1e-12) << fmtVec(r.ray.origin) << fmtVec(r.ray.direction);
    }
    EXPECT_GT(compared, 500);
}

// The exact-passage ray construction.
TEST(ExactChordOracle, RaysThroughPoints) {
    const auto a = rayThrough({0.25, 0.5, 0.75}, {1, 1, 1}, kUnitBox, true);
    ASSERT_TRUE(a);
    EXPECT_EQ(a->direction.x, a->direction.y);
    EXPECT_EQ(a->direction.y, a->direction.z);
    const Vec3 p{1e6 + 0.3, -1e6 + 0.1, 1e6};
    const Box3 far{p - Vec3{0.5, 0.5, 0.5}, p + Vec3{0.5, 0.5, 0.5}};
    const auto b = rayThrough(p, {0.3, 0.5, -0.7}, far, false);
    ASSERT_TRUE(b);
    EXPECT_NEAR(norm(b->direction), 1, 1e-9);
    // generic points need a few directions before p - s d comes out exact
    std::mt19937_64 rng(5);
    std::normal_distribution<double> g;
    int tries = 0;
    std::optional<Ray> c;
    while (!c && tries++ < 1000)
        c = rayThrough({0.3, 0.1, 0.7}, {g(rng), g(rng), g(rng)}, kUnitBox, false);
    ASSERT_TRUE(c) << tries;
    EXPECT_NEAR(norm(c->direction), 1, 1e-15);
    // the line passes exactly through the point: p - o is s d exactly, s a power of two
    const double s = std::exp2(std::round(std::log2(norm(p - b->origin))));
    for (int a = 0; a < 3; ++a) {
        double diff;
        ASSERT_TRUE(exactDifference(p[a], b->origin[a], diff));
        EXPECT_EQ(diff / s, b->direction[a]);
    }
}

// ---- the suite
// -----------------------------------------------------------------------------------

#define HARD_CASE(name) TEST(RenderHardCases, name)

HARD_CASE(RegularHexAxisAligned) {
    runCase(regularHex(), 101);
}
HARD_CASE(KuhnTetsEdgeOn) {
    runCase(kuhnTets(), 102);
}
HARD_CASE(PerturbedHexNonPlanar) {
    runCase(perturbedHex(), 103);
}
HARD_CASE(PolygonFacesNonStar) {
    runCase(polygonFaces(), 104);
}
HARD_CASE(NonConvexCells) {
    runCase(nonConvexCells(), 105);
}
HARD_CASE(ConcaveComb) {
    runCase(concaveDomain(), 106);
}
HARD_CASE(ConcaveJittered) {
    runCase(concaveJittered(), 107);
}
HARD_CASE(TwoDisconnectedSolids) {
    runCase(twoSolids(), 108);
}
HARD_CASE(SliversAndNeedles) {
    runCase(slivers(), 109);
}
HARD_CASE(SizeRatio1e4) {
    runCase(graded(), 110);
}
HARD_CASE(Translated1e6) {
    runCase(translatedPolyhedra(), 111);
}

} // namespace
} // namespace tsfsl
