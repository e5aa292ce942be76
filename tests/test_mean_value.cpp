// Mean value coordinates (render/MeanValueCoordinates) and cell sampling (render/CellSampling),
// the interpolation of the paper's §4.3.3: property tests on generated closed polyhedra
// (tetrahedra, perturbed hexahedra and prisms with non-planar faces, random convex hulls, and
// non-convex cells: an L-shaped prism, a star prism, a cube with dimpled faces, random star-shaped
// polyhedra) at interior points, on faces, at vertices and at every distance from the surface;
// then on every cell of bricks built by TsfslBuilder, gathered through the TSFSL links alone.
#include "support/HardCaseMeshes.hpp"
#include "support/MeshGenerators.hpp"
#include "tsfsl/builder/TsfslBuilder.hpp"
#include "tsfsl/math/MeanValueCoordinates.hpp"
#include "tsfsl/mesh/CellFaceMatching.hpp"
#include "tsfsl/render/CellSampling.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace tsfsl::render {
namespace {

using Tri = std::array<std::uint32_t, 3>;

// A closed triangle mesh, oriented outward.
struct Poly {
    std::string name;
    std::vector<Vec3> v;
    std::vector<Tri> t;
    bool convex = false;
};

double signedVolume(std::span<const Vec3> v, std::span<const Tri> t) {
    double s = 0;
    for (const Tri& f : t)
        s += dot(v[f[0]], cross(v[f[1]], v[f[2]]));
    return s / 6;
}

// Winding number by solid angles (Van Oosterom & Strackee): 1 inside, 0 outside.
double winding(const Poly& p, const Vec3& x) {
    double s = 0;
    for (const Tri& f : p.t) {
        const Vec3 a = p.v[f[0]] - x, b = p.v[f[1]] - x, c = p.v[f[2]] - x;
        const double la = norm(a), lb = norm(b), lc = norm(c);
        s += 2 * std::atan2(dot(a, cross(b, c)),
                            la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb);
    }
    return s / (4 * std::numbers::pi);
}

// ---- polyhedra -------------------------------------------------------------------------------

void addQuad(Poly& p, std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d,
             bool otherDiagonal) {
    if (otherDiagonal) {
        p.t.push_back({a, b, d});
        p.t.push_back({b, c, d});
    } else {
        p.t.push_back({a, b, c});
        p.t.push_back({a, c, d});
    }
}

Poly tetrahedron(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0, 1);
    Poly p{"tetrahedron", {}, {}, true};
    for (;;) {
        p.v.clear();
        for (int k = 0; k < 4; ++k)
            p.v.push_back({u(rng), u(rng), u(rng)});
        const double vol = dot(p.v[1] - p.v[0], cross(p.v[2] - p.v[0], p.v[3] - p.v[0])) / 6;
        if (std::abs(vol) < 0.02) continue; // no slivers: barycentric coordinates well conditioned
        if (vol < 0) std::swap(p.v[2], p.v[3]);
        break;
    }
    p.t = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    return p;
}

// A unit cube with each corner moved by up to `jitter` per coordinate: non-planar faces, each
// split along a random diagonal (so possibly folded inward: not convex unless jitter == 0).
Poly hexahedron(std::mt19937_64& rng, double jitter) {
    std::uniform_real_distribution<double> u(-1, 1);
    Poly p{"hexahedron", {}, {}, jitter == 0};
    for (int k = 0; k < 8; ++k)
        p.v.push_back(Vec3{double(k & 1), double((k >> 1) & 1), double((k >> 2) & 1)} +
                      jitter * Vec3{u(rng), u(rng), u(rng)});
    const std::uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                       {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : quads)
        addQuad(p, q[0], q[1], q[2], q[3], u(rng) > 0);
    return p;
}

// A triangle extruded, corners moved by up to `jitter`, side quads split along random diagonals.
Poly prism(std::mt19937_64& rng, double jitter) {
    std::uniform_real_distribution<double> u(-1, 1);
    Poly p{"prism", {}, {}, jitter == 0};
    const Vec3 base[3] = {{0, 0, 0}, {1, 0.1, 0}, {0.3, 0.9, 0}};
    for (int z = 0; z < 2; ++z)
        for (const Vec3& b : base)
            p.v.push_back(b + Vec3{0, 0, double(z)} + jitter * Vec3{u(rng), u(rng), u(rng)});
    p.t = {{0, 2, 1}, {3, 4, 5}};
    for (std::uint32_t i = 0; i < 3; ++i) {
        const std::uint32_t j = (i + 1) % 3;
        addQuad(p, i, j, 3 + j, 3 + i, u(rng) > 0);
    }
    return p;
}

// The convex hull of the points (in general position), by brute force: a triple is a face when
// every other point lies on one side of its plane.
std::vector<Tri> hull(const std::vector<Vec3>& pts) {
    std::vector<Tri> t;
    const auto n = static_cast<std::uint32_t>(pts.size());
    for (std::uint32_t i = 0; i < n; ++i)
        for (std::uint32_t j = i + 1; j < n; ++j)
            for (std::uint32_t k = j + 1; k < n; ++k) {
                const Vec3 nrm = cross(pts[j] - pts[i], pts[k] - pts[i]);
                int above = 0, below = 0;
                for (std::uint32_t m = 0; m < n; ++m) {
                    if (m == i || m == j || m == k) continue;
                    (dot(nrm, pts[m] - pts[i]) > 0 ? above : below)++;
                }
                if (above == 0) t.push_back({i, j, k});
                if (below == 0) t.push_back({i, k, j});
            }
    return t;
}

Poly convexHull(std::mt19937_64& rng, int n) {
    std::uniform_real_distribution<double> u(0, 1);
    Poly p{"convex hull", {}, {}, true};
    for (int k = 0; k < n; ++k)
        p.v.push_back({u(rng), u(rng), 0.6 * u(rng)});
    p.t = hull(p.v);
    // drop the points inside the hull (they would be vertices without triangles)
    std::vector<std::uint32_t> used(p.v.size(), 0), map(p.v.size());
    for (const Tri& f : p.t)
        for (std::uint32_t v : f)
            used[v] = 1;
    std::vector<Vec3> kept;
    for (std::size_t v = 0; v < p.v.size(); ++v)
        if (used[v]) {
            map[v] = static_cast<std::uint32_t>(kept.size());
            kept.push_back(p.v[v]);
        }
    for (Tri& f : p.t)
        for (std::uint32_t& v : f)
            v = map[v];
    p.v = std::move(kept);
    return p;
}

// Star-shaped about the origin, not convex: the hull of points on the unit sphere (all of them
// hull vertices), each then moved radially to a random radius in [0.5, 1.5].
Poly radialStar(std::mt19937_64& rng, int n) {
    std::normal_distribution<double> g(0, 1);
    std::uniform_real_distribution<double> u(0.5, 1.5);
    Poly p{"radial star", {}, {}, false};
    for (int k = 0; k < n; ++k) {
        const Vec3 d{g(rng), g(rng), g(rng)};
        p.v.push_back(d / norm(d));
    }
    p.t = hull(p.v);
    for (Vec3& v : p.v)
        v *= u(rng);
    return p;
}

// A polygon (counter-clockwise in xy) extruded from z = 0 to z = 1; the caps are fans about
// vertex `fan`, or about an added centre vertex when fan < 0.
Poly extrude(std::string name, const std::vector<std::array<double, 2>>& poly, int fan) {
    Poly p{std::move(name), {}, {}, false};
    const auto n = static_cast<std::uint32_t>(poly.size());
    for (int z = 0; z < 2; ++z)
        for (const auto& q : poly)
            p.v.push_back({q[0], q[1], double(z)});
    for (std::uint32_t i = 0; i < n; ++i) {
        const std::uint32_t j = (i + 1) % n;
        addQuad(p, i, j, n + j, n + i, false);
    }
    if (fan >= 0) {
        const auto f = static_cast<std::uint32_t>(fan);
        for (std::uint32_t i = 1; i + 1 < n; ++i) {
            const std::uint32_t a = (f + i) % n, b = (f + i + 1) % n;
            p.t.push_back({f, b, a});
            p.t.push_back({n + f, n + a, n + b});
        }
    } else {
        Vec3 c{};
        for (const auto& q : poly)
            c += Vec3{q[0], q[1], 0};
        c /= n;
        const auto c0 = static_cast<std::uint32_t>(p.v.size());
        p.v.push_back(c);
        p.v.push_back(c + Vec3{0, 0, 1});
        for (std::uint32_t i = 0; i < n; ++i) {
            const std::uint32_t j = (i + 1) % n;
            p.t.push_back({c0, j, i});
            p.t.push_back({c0 + 1, n + i, n + j});
        }
    }
    return p;
}

// Non-convex: the reflex edge's planes x = 1 and y = 1 cut through the cell.
Poly lPrism() {
    return extrude("L prism", {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, 3);
}

Poly starPrism() {
    std::vector<std::array<double, 2>> q;
    for (int i = 0; i < 10; ++i) {
        const double a = std::numbers::pi * i / 5, r = i % 2 ? 0.4 : 1;
        q.push_back({r * std::cos(a), r * std::sin(a)});
    }
    return extrude("star prism", q, -1);
}

// A unit cube whose faces are fans about their centres, pushed inward: reflex spokes.
Poly dimpledCube(double dent) {
    Poly p{"dimpled cube", {}, {}, false};
    for (int k = 0; k < 8; ++k)
        p.v.push_back({double(k & 1), double((k >> 1) & 1), double((k >> 2) & 1)});
    const std::uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                       {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : quads) {
        Vec3 m{};
        for (std::uint32_t k : q)
            m += p.v[k];
        m /= 4;
        const auto c = static_cast<std::uint32_t>(p.v.size());
        p.v.push_back(m + 2 * dent * (Vec3{0.5, 0.5, 0.5} - m));
        for (int k = 0; k < 4; ++k)
            p.t.push_back({c, q[k], q[(k + 1) % 4]});
    }
    return p;
}

// x -> A x + b with det A > 0 (orientation kept): planes stay planes, convex stays convex.
Poly affine(Poly p, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(-0.4, 0.4);
    for (;;) {
        const Vec3 r0{1 + u(rng), u(rng), u(rng)}, r1{u(rng), 1 + u(rng), u(rng)},
            r2{u(rng), u(rng), 1 + u(rng)};
        if (dot(r0, cross(r1, r2)) < 0.3) continue;
        const Vec3 b{u(rng), u(rng), u(rng)};
        for (Vec3& v : p.v)
            v = Vec3{dot(r0, v), dot(r1, v), dot(r2, v)} + b;
        p.name += " (affine)";
        return p;
    }
}

std::vector<Poly> polyhedra(std::uint64_t seed = 20240611) {
    std::mt19937_64 rng(seed);
    std::vector<Poly> out;
    for (int k = 0; k < 12; ++k)
        out.push_back(tetrahedron(rng));
    for (int k = 0; k < 12; ++k)
        out.push_back(hexahedron(rng, 0.2));
    for (int k = 0; k < 4; ++k)
        out.push_back(affine(hexahedron(rng, 0), rng));
    for (int k = 0; k < 8; ++k)
        out.push_back(prism(rng, k < 2 ? 0.0 : 0.2));
    for (int k = 0; k < 8; ++k)
        out.push_back(convexHull(rng, 8 + 2 * k));
    for (int k = 0; k < 6; ++k)
        out.push_back(radialStar(rng, 10 + 2 * k));
    out.push_back(lPrism());
    out.push_back(affine(lPrism(), rng));
    out.push_back(starPrism());
    out.push_back(dimpledCube(0.3));
    out.push_back(dimpledCube(-0.2)); // low pyramids on the faces: still convex
    out.back().name = "bulged cube";
    out.back().convex = true;
    for (const Poly& p : out)
        EXPECT_GT(signedVolume(p.v, p.t), 0) << p.name; // the generators orient outward
    return out;
}

// ---- points ----------------------------------------------------------------------------------

struct Box {
    Vec3 lo, hi;
};
Box boxOf(std::span<const Vec3> v) {
    Box b{v[0], v[0]};
    for (const Vec3& p : v)
        b.lo = min(b.lo, p), b.hi = max(b.hi, p);
    return b;
}

// Random points of the bounding box inside p (|winding| = 1, whichever way p is oriented); fewer
// than n only for a (broken) polyhedron with hardly any inside.
std::vector<Vec3> interiorPoints(const Poly& p, std::mt19937_64& rng, int n) {
    std::uniform_real_distribution<double> u(0, 1);
    const Box b = boxOf(p.v);
    std::vector<Vec3> out;
    for (int tries = 0; static_cast<int>(out.size()) < n && tries < 1000 * n; ++tries) {
        const Vec3 x{b.lo.x + (b.hi.x - b.lo.x) * u(rng), b.lo.y + (b.hi.y - b.lo.y) * u(rng),
                     b.lo.z + (b.hi.z - b.lo.z) * u(rng)};
        if (std::abs(winding(p, x)) > 0.5) out.push_back(x);
    }
    EXPECT_EQ(static_cast<int>(out.size()), n) << p.name << ": no inside to sample";
    return out;
}

Vec3 onTriangle(const Poly& p, const Tri& t, double r1, double r2) {
    if (r1 + r2 > 1) r1 = 1 - r1, r2 = 1 - r2;
    return p.v[t[0]] + r1 * (p.v[t[1]] - p.v[t[0]]) + r2 * (p.v[t[2]] - p.v[t[0]]);
}

Vec3 randomDirection(std::mt19937_64& rng) {
    std::normal_distribution<double> g(0, 1);
    const Vec3 d{g(rng), g(rng), g(rng)};
    return d / norm(d);
}

// Points on faces, and at distances 1e-1 .. 1e-17 (of the cell's size) from faces (inward),
// edges and vertices (random directions, so also outside), and the vertices themselves.
std::vector<Vec3> surfacePoints(const Poly& p, std::mt19937_64& rng, int perLevel) {
    std::uniform_real_distribution<double> u(0, 1);
    const Box b = boxOf(p.v);
    const double size = norm(b.hi - b.lo);
    std::vector<Vec3> out(p.v);
    auto triangle = [&]() -> const Tri& { return p.t[rng() % p.t.size()]; };
    for (int k = 0; k < 4 * perLevel; ++k)
        out.push_back(onTriangle(p, triangle(), u(rng), u(rng)));
    for (int level = 1; level <= 17; ++level) {
        const double h = size * std::pow(10.0, -level);
        for (int k = 0; k < perLevel; ++k) {
            const Tri& t = triangle();
            Vec3 n = cross(p.v[t[1]] - p.v[t[0]], p.v[t[2]] - p.v[t[0]]);
            n /= norm(n);
            out.push_back(onTriangle(p, t, u(rng), u(rng)) - h * n);
            const Tri& e = triangle();
            const double along = k % 2 ? u(rng) : std::pow(u(rng), 4); // also close to a vertex
            out.push_back(p.v[e[0]] + along * (p.v[e[1]] - p.v[e[0]]) + h * randomDirection(rng));
            out.push_back(p.v[triangle()[0]] + h * randomDirection(rng));
        }
    }
    return out;
}

// ---- checks ----------------------------------------------------------------------------------

struct Linear {
    double a;
    Vec3 b;
    double operator()(const Vec3& x) const { return a + dot(b, x); }
};

Linear randomLinear(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(-2, 2);
    return {u(rng), {u(rng), u(rng), u(rng)}};
}

// Weights exist, sum to 1 and reproduce f at x, relative to f's size on the vertices.
void expectLinearPrecision(const Poly& p, const Vec3& x, const Linear& f, std::vector<double>& w) {
    w.assign(p.v.size(), -1);
    ASSERT_TRUE(meanValueWeights(x, p.v, p.t, w))
        << p.name << " at " << x.x << " " << x.y << " " << x.z;
    double sum = 0, value = 0, scale = 0;
    for (std::size_t i = 0; i < w.size(); ++i) {
        ASSERT_TRUE(std::isfinite(w[i]));
        sum += w[i];
        value += w[i] * f(p.v[i]);
        scale = std::max(scale, std::abs(f(p.v[i])));
    }
    EXPECT_NEAR(sum, 1, 1e-12) << p.name << " at " << x.x << " " << x.y << " " << x.z;
    EXPECT_NEAR(value, f(x), 1e-10 * scale) << p.name << " at " << x.x << " " << x.y << " " << x.z;
}

TEST(MeanValue, PartitionOfUnityAndLinearPrecisionInteriorPoints) {
    std::mt19937_64 rng(1);
    std::vector<double> w;
    for (const std::uint64_t seed : {1, 2, 3})
        for (const Poly& p : polyhedra(seed)) {
            SCOPED_TRACE(p.name + ", seed " + std::to_string(seed));
            const Linear f = randomLinear(rng);
            for (const Vec3& x : interiorPoints(p, rng, 40))
                expectLinearPrecision(p, x, f, w);
        }
}

TEST(MeanValue, PartitionOfUnityAndLinearPrecisionOnAndNearTheSurface) {
    std::mt19937_64 rng(2);
    std::vector<double> w;
    for (const std::uint64_t seed : {1, 2, 3, 4})
        for (const Poly& p : polyhedra(seed)) {
            SCOPED_TRACE(p.name + ", seed " + std::to_string(seed));
            const Linear f = randomLinear(rng);
            for (const Vec3& x : surfacePoints(p, rng, 3))
                expectLinearPrecision(p, x, f, w);
        }
}

TEST(MeanValue, LinearPrecisionWithinRoundingOfEveryEdge) {
    // Where a point is within rounding of an edge, one of the two triangles there may count it
    // as in its plane and the other not: it must still land on the edge (a regression: the
    // in-plane triangle was once taken for "outside" and skipped, losing the edge's weight).
    std::mt19937_64 rng(13);
    std::vector<double> w;
    for (const Poly& p : polyhedra()) {
        SCOPED_TRACE(p.name);
        const Linear f = randomLinear(rng);
        const double size = norm(boxOf(p.v).hi - boxOf(p.v).lo);
        for (const Tri& t : p.t)
            for (int k = 0; k < 3; ++k) {
                const Vec3 a = p.v[t[static_cast<std::size_t>(k)]];
                const Vec3 b = p.v[t[static_cast<std::size_t>((k + 1) % 3)]];
                for (const double along : {0.03, 0.5, 0.9})
                    for (const double h : {1e-16, 1e-15, 1e-14, 1e-13, 1e-12})
                        expectLinearPrecision(
                            p, a + along * (b - a) + h * size * randomDirection(rng), f, w);
            }
    }
}

TEST(MeanValue, OnTheSurfaceTheCoordinatesAreTheTriangles) {
    // at a vertex: that vertex; on a triangle: its barycentric coordinates, nothing elsewhere
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<double> w;
    for (const Poly& p : polyhedra()) {
        SCOPED_TRACE(p.name);
        w.resize(p.v.size());
        for (std::size_t v = 0; v < p.v.size(); ++v) {
            ASSERT_TRUE(meanValueWeights(p.v[v], p.v, p.t, w));
            for (std::size_t i = 0; i < w.size(); ++i)
                EXPECT_EQ(w[i], i == v ? 1.0 : 0.0);
        }
        for (int k = 0; k < 10; ++k) {
            const Tri& t = p.t[rng() % p.t.size()];
            const Vec3 x = onTriangle(p, t, u(rng), u(rng));
            ASSERT_TRUE(meanValueWeights(x, p.v, p.t, w));
            for (std::size_t i = 0; i < w.size(); ++i) {
                EXPECT_GE(w[i], 0);
                if (std::find(t.begin(), t.end(), i) == t.end()) {
                    EXPECT_LE(w[i], 1e-15);
                }
            }
        }
    }
}

TEST(MeanValue, NonNegativeInsideConvexCells) {
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<double> w;
    int convex = 0;
    for (const Poly& p : polyhedra()) {
        if (!p.convex) continue;
        ++convex;
        SCOPED_TRACE(p.name);
        w.resize(p.v.size());
        std::vector<Vec3> xs = interiorPoints(p, rng, 60);
        for (int k = 0; k < 20; ++k)
            xs.push_back(onTriangle(p, p.t[rng() % p.t.size()], u(rng), u(rng)));
        for (const Vec3& x : xs) {
            ASSERT_TRUE(meanValueWeights(x, p.v, p.t, w));
            for (const double wi : w)
                EXPECT_GE(wi, 0);
        }
    }
    EXPECT_GE(convex, 25);
}

TEST(MeanValue, NegativeSomewhereInsideNonConvexCells) {
    // the counterpart: behind a reflex edge some weight is negative (MVC are not barycentric
    // there), so the test above is not vacuous
    std::mt19937_64 rng(5);
    std::vector<double> w;
    const Poly p = lPrism();
    w.resize(p.v.size());
    bool negative = false;
    for (const Vec3& x : interiorPoints(p, rng, 200)) {
        ASSERT_TRUE(meanValueWeights(x, p.v, p.t, w));
        negative = negative || *std::min_element(w.begin(), w.end()) < 0;
    }
    EXPECT_TRUE(negative);
}

TEST(MeanValue, TetrahedraGiveBarycentricCoordinates) {
    std::mt19937_64 rng(6);
    std::vector<double> w(4);
    for (int k = 0; k < 50; ++k) {
        const Poly p = tetrahedron(rng);
        const Vec3 e1 = p.v[1] - p.v[0], e2 = p.v[2] - p.v[0], e3 = p.v[3] - p.v[0];
        const double vol = dot(e1, cross(e2, e3));
        std::vector<Vec3> xs = interiorPoints(p, rng, 20);
        const std::vector<Vec3> s = surfacePoints(p, rng, 1);
        xs.insert(xs.end(), s.begin(), s.end());
        for (const Vec3& x : xs) {
            const Vec3 d = x - p.v[0];
            const double b1 = dot(d, cross(e2, e3)) / vol, b2 = dot(e1, cross(d, e3)) / vol,
                         b3 = dot(e1, cross(e2, d)) / vol;
            const double b[4] = {1 - b1 - b2 - b3, b1, b2, b3};
            ASSERT_TRUE(meanValueWeights(x, p.v, p.t, w));
            for (int i = 0; i < 4; ++i)
                EXPECT_NEAR(w[static_cast<std::size_t>(i)], b[i], 1e-12)
                    << k << ": " << x.x << " " << x.y << " " << x.z;
        }
    }
}

TEST(MeanValue, OrientationDoesNotMatter) {
    std::mt19937_64 rng(7);
    std::vector<double> w, wf;
    for (const Poly& p : polyhedra()) {
        SCOPED_TRACE(p.name);
        Poly flipped = p;
        for (Tri& t : flipped.t)
            std::swap(t[1], t[2]);
        // a rotated triangle is the same triangle: the result must not depend on the corner order
        Poly rotated = p;
        for (Tri& t : rotated.t)
            t = {t[1], t[2], t[0]};
        w.resize(p.v.size());
        wf.resize(p.v.size());
        std::vector<Vec3> xs = interiorPoints(p, rng, 20);
        const std::vector<Vec3> s = surfacePoints(p, rng, 1);
        xs.insert(xs.end(), s.begin(), s.end());
        for (const Vec3& x : xs) {
            ASSERT_TRUE(meanValueWeights(x, p.v, p.t, w));
            for (const Poly* q : {&flipped, &rotated}) {
                ASSERT_TRUE(meanValueWeights(x, q->v, q->t, wf));
                for (std::size_t i = 0; i < w.size(); ++i)
                    EXPECT_NEAR(w[i], wf[i], 1e-12) << x.x << " " << x.y << " " << x.z;
            }
        }
    }
}

TEST(MeanValue, TranslationInvariantFarFromTheOrigin) {
    // Coordinates on a grid of 2^-24 within [-4, 4] stay exact when translated by integers up to
    // 2^20 (far from the origin, as a brick's world coordinates can be), and so do their
    // differences: the weights must be bit for bit those of the untranslated cell, i.e. only
    // differences to x enter.
    std::mt19937_64 rng(8);
    std::uniform_real_distribution<double> u(0, 1);
    auto quantize = [](Vec3 v) {
        auto q = [](double c) { return std::ldexp(std::round(std::ldexp(c, 24)), -24); };
        return Vec3{q(v.x), q(v.y), q(v.z)};
    };
    std::vector<double> w, w2;
    for (Poly p : polyhedra()) {
        SCOPED_TRACE(p.name);
        for (Vec3& v : p.v)
            v = quantize(v);
        w.resize(p.v.size());
        w2.resize(p.v.size());
        std::vector<Vec3> xs = interiorPoints(p, rng, 10);
        for (int k = 0; k < 5; ++k)
            xs.push_back(onTriangle(p, p.t[rng() % p.t.size()], u(rng), u(rng)));
        xs.push_back(p.v[0] + Vec3{0x1p-24, 0, 0}); // next to a vertex
        for (const Vec3& x0 : xs) {
            const Vec3 x = quantize(x0);
            ASSERT_TRUE(meanValueWeights(x, p.v, p.t, w));
            for (const Vec3 shift : {Vec3{1048576, -1048576, 777777}, Vec3{-3, 5, 1000}}) {
                Poly q = p;
                for (Vec3& v : q.v)
                    v += shift;
                ASSERT_TRUE(meanValueWeights(x + shift, q.v, q.t, w2));
                for (std::size_t i = 0; i < w.size(); ++i)
                    EXPECT_EQ(std::bit_cast<std::uint64_t>(w[i]),
                              std::bit_cast<std::uint64_t>(w2[i]))
                        << "shift " << shift.x << ": " << w[i] << " vs " << w2[i];
            }
        }
    }
}

TEST(MeanValue, ScaleInvariantTolerances) {
    // Scaling by a power of two is exact, so tolerances relative to the cell give bit-identical
    // weights for a cell of size 2^-40 or 2^40, also 1e-13 of the size from a vertex, an edge or
    // a face, where absolute tolerances would snap for the small cell only.
    std::mt19937_64 rng(12);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<double> w, w2;
    for (const Poly& p : polyhedra()) {
        SCOPED_TRACE(p.name);
        w.resize(p.v.size());
        w2.resize(p.v.size());
        std::vector<Vec3> xs = interiorPoints(p, rng, 5);
        const Tri& t = p.t[rng() % p.t.size()];
        xs.push_back(p.v[t[0]] + 1e-13 * randomDirection(rng));
        xs.push_back(0.5 * (p.v[t[0]] + p.v[t[1]]) + 1e-13 * randomDirection(rng));
        xs.push_back(onTriangle(p, t, u(rng), u(rng)) + 1e-13 * randomDirection(rng));
        for (const Vec3& x : xs) {
            ASSERT_TRUE(meanValueWeights(x, p.v, p.t, w));
            for (const int e : {-40, 40}) {
                const double s = std::ldexp(1.0, e);
                Poly q = p;
                for (Vec3& v : q.v)
                    v *= s;
                ASSERT_TRUE(meanValueWeights(s * x, q.v, q.t, w2));
                for (std::size_t i = 0; i < w.size(); ++i)
                    EXPECT_EQ(std::bit_cast<std::uint64_t>(w[i]),
                              std::bit_cast<std::uint64_t>(w2[i]))
                        << "scale 2^" << e << ": " << w[i] << " vs " << w2[i];
            }
        }
    }
}

// The plain vector form of Ju et al. (w_i = (e_i · m) / (d_i D), no special cases) in extended
// precision: a reference away from the planes of the triangles.
std::vector<double> extendedReference(const Poly& p, const Vec3& xd) {
    using L = long double;
    struct V {
        L x, y, z;
    };
    auto sub = [](V a, V b) { return V{a.x - b.x, a.y - b.y, a.z - b.z}; };
    auto add = [](V a, V b) { return V{a.x + b.x, a.y + b.y, a.z + b.z}; };
    auto mul = [](V a, L s) { return V{a.x * s, a.y * s, a.z * s}; };
    auto dt = [](V a, V b) { return a.x * b.x + a.y * b.y + a.z * b.z; };
    auto cr = [](V a, V b) {
        return V{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
    };
    auto nm = [&](V a) { return std::sqrt(dt(a, a)); };
    const V x{xd.x, xd.y, xd.z};
    std::vector<L> w(p.v.size(), 0);
    for (const Tri& t : p.t) {
        V u[3];
        L d[3];
        for (int i = 0; i < 3; ++i) {
            const Vec3& q = p.v[t[i]];
            const V v = sub(V{q.x, q.y, q.z}, x);
            d[i] = nm(v);
            u[i] = mul(v, 1 / d[i]);
        }
        V e[3], m{0, 0, 0};
        for (int k = 0; k < 3; ++k) {
            const V a = u[(k + 1) % 3], b = u[(k + 2) % 3];
            e[k] = cr(a, b);
            m = add(m, mul(e[k], 2 * std::atan2(nm(sub(a, b)), nm(add(a, b))) / nm(e[k])));
        }
        const L det = dt(u[0], e[0]);
        for (int i = 0; i < 3; ++i)
            w[t[i]] += dt(e[i], m) / (d[i] * det);
    }
    L sum = 0;
    for (const L a : w)
        sum += a;
    std::vector<double> out;
    for (const L a : w)
        out.push_back(static_cast<double>(a / sum));
    return out;
}

TEST(MeanValue, MatchesExtendedPrecisionNearFacesEdgesAndPlanes) {
    // Linear precision does not see every error (one moving a triangle's mean vector keeps it),
    // so compare the weights themselves with a long double evaluation, at 1e-2 .. 1e-8 of the
    // size from faces, edges and the planes of reflex faces that cut through non-convex cells.
    // (The reference keeps ~1e-19 / distance and agrees to 4e-13; Ju et al.'s pseudo-code taken
    // literally is off by up to 1e-5 near faces and 1e-2 near edges, and without the σ identity
    // this implementation is off by 1e-10 .. 2e-9 at 1e-7 .. 1e-8 from a reflex plane.)
    if (std::numeric_limits<long double>::digits < 64) GTEST_SKIP() << "no extended precision";
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<double> w;
    auto compare = [&](const Poly& p, const Vec3& x) {
        ASSERT_TRUE(meanValueWeights(x, p.v, p.t, w));
        const std::vector<double> r = extendedReference(p, x);
        for (std::size_t i = 0; i < w.size(); ++i) {
            EXPECT_NEAR(w[i], r[i], 1e-11) << p.name << " at " << x.x << " " << x.y << " " << x.z;
        }
    };
    for (const Poly& p : polyhedra()) {
        SCOPED_TRACE(p.name);
        w.resize(p.v.size());
        const double size = norm(boxOf(p.v).hi - boxOf(p.v).lo);
        for (int level = 2; level <= 8; ++level) {
            const double h = size * std::pow(10.0, -level);
            for (int k = 0; k < 2; ++k) {
                const Tri& t = p.t[rng() % p.t.size()];
                Vec3 n = cross(p.v[t[1]] - p.v[t[0]], p.v[t[2]] - p.v[t[0]]);
                n /= norm(n);
                compare(p, onTriangle(p, t, u(rng), u(rng)) - h * n);
                const Tri& e = p.t[rng() % p.t.size()];
                compare(p, p.v[e[0]] + (0.1 + 0.8 * u(rng)) * (p.v[e[1]] - p.v[e[0]]) +
                               h * randomDirection(rng));
            }
        }
    }
    const Poly l = lPrism();
    w.resize(l.v.size());
    for (int level = 1; level <= 8; ++level)
        for (int k = 0; k < 10; ++k) {
            const double h = (k % 2 ? 1 : -1) * std::pow(10.0, -level);
            compare(l, {1 + h, 0.05 + 0.9 * u(rng), 0.05 + 0.9 * u(rng)}); // plane x = 1
            compare(l, {0.05 + 0.9 * u(rng), 1 + h, 0.05 + 0.9 * u(rng)}); // plane y = 1
        }
}

TEST(MeanValue, DegenerateInputFailsWithoutNaN) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> w;
    auto expectFails = [&](const Poly& p, const Vec3& x, const char* what) {
        w.assign(p.v.size(), 0.5);
        EXPECT_FALSE(meanValueWeights(x, p.v, p.t, w)) << what;
        for (const double wi : w)
            EXPECT_EQ(wi, 0) << what;
    };
    // zero volume: a tetrahedron with its fourth vertex inside the opposite face
    Poly flat{"flat tetrahedron", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.3, 0}}, {}, false};
    flat.t = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}};
    ASSERT_NEAR(signedVolume(flat.v, flat.t), 0, 1e-15);
    expectFails(flat, {0.2, 0.2, 0.5}, "above a flat tetrahedron");
    expectFails(flat, {0.2, 0.2, -1e-9}, "just below a flat tetrahedron");
    expectFails(flat, {2, 2, 0}, "in a flat tetrahedron's plane, off it");
    // ... though on it the coordinates of the triangle there are still well defined
    w.resize(4);
    ASSERT_TRUE(meanValueWeights({0.1, 0.2, 0}, flat.v, flat.t, w));
    for (const double wi : w)
        EXPECT_TRUE(std::isfinite(wi) && wi >= 0);
    // zero volume: a cube pressed flat (top and bottom coincide, the sides have no area)
    std::mt19937_64 rng(10);
    Poly pressed = hexahedron(rng, 0);
    for (Vec3& v : pressed.v)
        v.z = 0;
    expectFails(pressed, {0.5, 0.5, 0.25}, "above a pressed cube");
    expectFails(pressed, {0.5, 0.5, -3}, "below a pressed cube");
    // no area at all: every vertex on one line
    Poly needle = tetrahedron(rng);
    for (std::size_t i = 0; i < 4; ++i)
        needle.v[i] = {double(i), 2.0 * double(i), 0};
    expectFails(needle, {0.5, 0.1, 0.2}, "beside a needle");
    // non-finite coordinates
    const Poly hex = hexahedron(rng, 0.1);
    expectFails(hex, {nan, 0.5, 0.5}, "NaN point");
    expectFails(hex, {0.5, inf, 0.5}, "infinite point");
    Poly broken = hex;
    broken.v[3].y = nan;
    expectFails(broken, {0.5, 0.5, 0.5}, "a NaN vertex");
    broken.v[3].y = -inf;
    expectFails(broken, {0.5, 0.5, 0.5}, "an infinite vertex");
    // no triangles; weights of the wrong size
    Poly empty = hex;
    empty.t.clear();
    expectFails(empty, {0.5, 0.5, 0.5}, "no triangles");
    std::vector<double> shortWeights(3, 0.5);
    EXPECT_FALSE(meanValueWeights({0.5, 0.5, 0.5}, hex.v, hex.t, shortWeights));
}

// The prepared surface shares each edge's numbers between its two triangles (read negated by the
// one that runs it the other way) and each vertex's between its triangles: the weights must be
// those of the one-call form to the last bit, inside, near and on the surface, at vertices, for
// surfaces with repeated vertices in a triangle, and where they cannot be formed.
TEST(MeanValue, PreparedSurfaceGivesTheSameBits) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<double> w, ws;
    MeanValueSurface surface;
    std::size_t compared = 0;
    auto same = [&](const Poly& p, const Vec3& x) {
        w.assign(p.v.size(), 0.5), ws.assign(p.v.size(), -0.5);
        const bool ok = meanValueWeights(x, p.v, p.t, w);
        ASSERT_EQ(surface.weights(x, ws), ok) << p.name;
        for (std::size_t i = 0; i < w.size(); ++i)
            ASSERT_EQ(std::bit_cast<std::uint64_t>(w[i]), std::bit_cast<std::uint64_t>(ws[i]))
                << p.name << " at " << x.x << " " << x.y << " " << x.z << ", weight " << i;
        ++compared;
    };
    std::vector<Poly> polys = polyhedra(3);
    Poly pinched = hexahedron(rng, 0.2); // a triangle with a repeated corner: no area
    pinched.name = "hexahedron with a degenerate triangle";
    pinched.t.push_back({0, 1, 1});
    pinched.t.push_back({1, 0, 1});
    polys.push_back(pinched);
    for (const Poly& p : polys) {
        surface.assign(p.v, p.t);
        ASSERT_EQ(surface.vertexCount(), p.v.size());
        for (const Vec3& x : interiorPoints(p, rng, 20))
            same(p, x);
        const double size = norm(boxOf(p.v).hi - boxOf(p.v).lo);
        for (int level = 0; level <= 12; level += 3) {
            const Tri& t = p.t[rng() % p.t.size()];
            const Vec3 on = onTriangle(p, t, u(rng), u(rng));
            same(p, on);
            same(p, on + size * std::pow(10.0, -level) * randomDirection(rng));
            same(p, p.v[t[0]] + (p.v[t[1]] - p.v[t[0]]) * u(rng)); // on an edge
        }
        for (const Vec3& v : p.v)
            same(p, v);
        same(p, boxOf(p.v).hi * 3.0);                              // outside
        same(p, {std::numeric_limits<double>::quiet_NaN(), 0, 0}); // no weights
    }
    EXPECT_GT(compared, 500u);
}

// ---- real bricks -----------------------------------------------------------------------------

// The shared generators of the hard-case suite (HardCaseMeshes.hpp).
using test::hard::hexBox;
using test::hard::subdivideEdges;

// Kuhn's six tetrahedra per cube of a regular n^3 grid.
PolyMesh tetBox(int n) {
    const std::vector<double> c = test::hard::uniformCoords(n);
    return test::hard::tetGrid(c, c, c);
}

// 2x2x1 blocks of hexahedra, three of each merged into an L (non-convex), the fourth alone.
PolyMesh lCells(int n) {
    return test::hard::lCells(n, 0, 1);
}

// A point field linear in position, "lin" = a + b · p, replacing any other point field.
const Linear kLin{0.75, {1.5, -2.25, 0.5}};
PolyMesh withLinearField(PolyMesh mesh) {
    std::erase_if(mesh.fields, [](const Field& f) { return f.centring == FieldCentring::Point; });
    Field f{"lin", FieldCentring::Point, 1, {}};
    for (const Vec3& p : mesh.points)
        f.values.push_back(kLin(p));
    mesh.fields.push_back(std::move(f));
    return mesh;
}

struct BrickCase {
    std::string name;
    PolyMesh mesh;
    std::int64_t maxBrickCells;
};

std::vector<BrickCase> brickCases() {
    std::vector<BrickCase> out;
    out.push_back({"perturbed hexahedra", hexBox(4, 3, 3, 0.24, 3), 1 << 20});
    out.push_back({"perturbed hexahedra, bricks", hexBox(5, 4, 4, 0.24, 4), 12});
    out.push_back({"tetrahedra", tetBox(2), 20});
    {
        const PolyMesh box = hexBox(3, 3, 3, 0.2, 9);
        std::vector<Label> faces;
        for (Label f = 0; f < box.nFaces(); f += 2)
            faces.push_back(f);
        out.push_back({"fan-split polyhedra", splitFacesIntoFans(box, faces), 10});
    }
    for (std::uint64_t seed = 1; seed <= 2; ++seed)
        out.push_back({"polygon faces, non-planar and non-star",
                       subdivideEdges(hexBox(4, 4, 3, 0.15, seed), 0.6, 0.3 * double(seed), seed),
                       12});
    out.push_back({"L-shaped cells", lCells(2), 16});
    {
        // far from the origin: sampled in the brick's frame, where the float positions keep
        // their precision
        HexBoxOptions o;
        o.nx = o.ny = o.nz = 3;
        o.lo = {1e6, -2e6, 5e5};
        o.hi = o.lo + Vec3{0.01, 0.02, 0.01};
        o.jitter = 0.2;
        out.push_back({"perturbed hexahedra far from the origin", makeHexBox(o), 14});
    }
    for (BrickCase& c : out)
        c.mesh = withLinearField(std::move(c.mesh));
    return out;
}

TEST(CellSampling, RealBricksClosedOutwardAndLinearPrecision) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0, 1);
    CellBoundary cell, again;
    std::map<std::uint32_t, std::size_t> shapes; // face record shapes met, for coverage
    for (const BrickCase& bc : brickCases()) {
        SCOPED_TRACE(bc.name);
        TsfslBuildOptions options;
        options.maxBrickCells = bc.maxBrickCells;
        const format::TsfslFile file = buildTsfslFile(bc.mesh, options);
        std::size_t lin = file.fields.size();
        for (std::size_t k = 0; k < file.fields.size(); ++k)
            if (file.fields[k].name == "lin") lin = k;
        ASSERT_LT(lin, file.fields.size());
        std::size_t cells = 0, behind = 0, samples = 0;
        for (const format::Brick& brick : file.bricks) {
            const format::BrickWalker walker(brick);
            const std::vector<double> positions(brick.positions.begin(), brick.positions.end());
            // coordinate fields, exact in float (they are the stored positions), and a constant:
            // every linear field is a combination of these
            std::vector<float> coord[4];
            for (std::uint32_t v = 0; v < brick.nVertices; ++v) {
                for (int a = 0; a < 3; ++a)
                    coord[a].push_back(brick.positions[3 * v + static_cast<std::uint32_t>(a)]);
                coord[3].push_back(1.0f);
            }
            const Vec3 origin{brick.origin[0], brick.origin[1], brick.origin[2]};
            for (std::uint32_t c = 0; c < brick.nCells; ++c) {
                ++cells;
                gatherCellBoundary(walker, positions, walker.firstFace(c), cell);
                SCOPED_TRACE("cell " + std::to_string(c));
                // the vertices: distinct, in the brick, with their positions
                ASSERT_TRUE(std::is_sorted(cell.vertices.begin(), cell.vertices.end()));
                ASSERT_EQ(std::adjacent_find(cell.vertices.begin(), cell.vertices.end()),
                          cell.vertices.end());
                ASSERT_EQ(cell.positions.size(), cell.vertices.size());
                ASSERT_GE(cell.vertices.size(), 4u);
                for (std::size_t i = 0; i < cell.vertices.size(); ++i) {
                    ASSERT_LT(cell.vertices[i], brick.nVertices);
                    const std::size_t v = 3 * static_cast<std::size_t>(cell.vertices[i]);
                    EXPECT_EQ(cell.positions[i].x, positions[v]);
                    EXPECT_EQ(cell.positions[i].y, positions[v + 1]);
                    EXPECT_EQ(cell.positions[i].z, positions[v + 2]);
                }
                for (const format::FaceSide& s : cell.faces) {
                    behind += s.cellInFront ? 0 : 1;
                    ++shapes[std::min(walker.shape(s.face), 5u)]; // 5: any fan
                }
                // closed and consistently oriented: every directed edge once, and its reverse once
                std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
                for (const Tri& t : cell.triangles)
                    for (int k = 0; k < 3; ++k) {
                        ASSERT_LT(t[static_cast<std::size_t>(k)], cell.vertices.size());
                        ++edges[{t[static_cast<std::size_t>(k)],
                                 t[static_cast<std::size_t>((k + 1) % 3)]}];
                    }
                for (const auto& [e, n] : edges) {
                    EXPECT_EQ(n, 1);
                    const auto r = edges.find({e.second, e.first});
                    EXPECT_TRUE(r != edges.end() && r->second == 1);
                }
                // oriented outward
                const Box box = boxOf(cell.positions);
                const double size = norm(box.hi - box.lo);
                EXPECT_GT(signedVolume(cell.positions, cell.triangles), 1e-3 * size * size * size);
                // the same cell from another of its faces: the same boundary
                gatherCellBoundary(walker, positions, cell.faces.back(), again);
                EXPECT_EQ(again.vertices, cell.vertices);
                auto sorted = [](std::vector<Tri> t) {
                    for (Tri& f : t)
                        std::rotate(f.begin(), std::min_element(f.begin(), f.end()), f.end());
                    std::sort(t.begin(), t.end());
                    return t;
                };
                EXPECT_EQ(sorted(again.triangles), sorted(cell.triangles));

                // samples: inside, on a face, at a vertex
                const Poly p{"cell", cell.positions, cell.triangles, false};
                std::vector<Vec3> xs = interiorPoints(p, rng, 3);
                xs.push_back(onTriangle(p, p.t[rng() % p.t.size()], u(rng), u(rng)));
                xs.push_back(p.v[rng() % p.v.size()]);
                double scale[4] = {0, 0, 0, 1};
                for (const Vec3& q : p.v)
                    for (int a = 0; a < 3; ++a)
                        scale[a] = std::max(scale[a], std::abs(q[a]));
                for (const Vec3& x : xs) {
                    ++samples;
                    for (int a = 0; a < 4; ++a) {
                        double value = 0;
                        ASSERT_TRUE(sampleMeanValue(cell, coord[a], x, value));
                        EXPECT_NEAR(value, a < 3 ? x[a] : 1.0, 1e-10 * scale[a]) << "axis " << a;
                    }
                    // the stored field: linear up to float rounding (values and positions)
                    double value = 0;
                    ASSERT_TRUE(sampleMeanValue(cell, brick.fields[lin], x, value));
                    const double f = kLin(origin + x);
                    EXPECT_NEAR(value, f, 1e-6 * (std::abs(f) + 4 * norm(origin + x) + 1));
                }
                double untouched = 42;
                EXPECT_FALSE(sampleMeanValue(
                    cell, coord[0], {std::numeric_limits<double>::quiet_NaN(), 0, 0}, untouched));
                EXPECT_EQ(untouched, 42);
            }
        }
        EXPECT_EQ(cells, [&] {
            std::size_t n = 0;
            for (const format::Brick& b : file.bricks)
                n += b.nCells;
            return n;
        }());
        EXPECT_GT(behind, 0u); // both flip paths ran
        EXPECT_GT(samples, 0u);
    }
    for (const std::uint32_t shape : {format::kShapeTriangulated, 3u, 4u, 5u})
        EXPECT_GT(shapes[shape], 0u) << "no face record of shape " << shape;
}

} // namespace
} // namespace tsfsl::render
