// Face triangulation: classification, coverage and orientation of every split, as properties over
// many random polygons (star-shaped, L shapes, combs, spirals, deep stars; planar, warped, far
// from the origin), quads of every kind, degenerate faces and whole generated meshes. Every
// property is checked independently of the implementation (faceGeometry's area vector, a long
// double fan test, an O(n^2) simplicity test of the projection), and the checks themselves are
// shown to fail on broken triangulations.
#include "support/MeshGenerators.hpp"
#include "support/TestSupport.hpp"
#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/math/HugePages.hpp"
#include "tsfsl/mesh/Geometry.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <gtest/gtest.h>
#include <map>
#include <numbers>
#include <oneapi/tbb/global_control.h>
#include <random>
#include <span>
#include <string>
#include <utility>
#include <vector>

using namespace tsfsl;

namespace {

using Tri = std::array<Label, 3>;
using P2 = std::array<double, 2>;
using Poly2 = std::vector<P2>;
using Rng = std::mt19937_64;

double uniform(Rng& rng, double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
}
int uniformInt(Rng& rng, int lo, int hi) {
    return std::uniform_int_distribution<int>(lo, hi)(rng);
}

Vec3 triArea(const Vec3& a, const Vec3& b, const Vec3& c) {
    return 0.5 * cross(b - a, c - a);
}

// ---- the checks -----------------------------------------------------------------------------

// Points of a face's triangles: mesh points, and the fan centroid under id nPoints().
struct FacePoints {
    const PolyMesh& m;
    Vec3 centroid;
    const Vec3& operator()(Label id) const {
        return id == m.nPoints() ? centroid : m.points[static_cast<std::size_t>(id)];
    }
};

double faceDiameter(const PolyMesh& m, Label f) {
    BoundingBox bb;
    for (const Label v : m.face(f))
        bb.add(m.points[static_cast<std::size_t>(v)]);
    return bb.diagonal();
}

std::vector<Tri> splitOf(const PolyMesh& m, const FaceTriangulation& t, Label f) {
    std::vector<Tri> out;
    appendFaceTriangles(m, t, f, m.nPoints(), out);
    return out;
}

// The triangles' area vectors sum to faceGeometry's area vector, to 1e-12 relative (plus a
// round-off floor of 1e-15 L^2 for faces of next to no area).
testing::AssertionResult coversFace(const PolyMesh& m, Label f, std::span<const Tri> tris) {
    const FacePoints P{m, faceFan(m.points, m.face(f)).centroid};
    const Vec3 A = faceGeometry(m.points, m.face(f)).area;
    Vec3 sum;
    double mags = 0;
    for (const Tri& t : tris) {
        const Vec3 a = triArea(P(t[0]), P(t[1]), P(t[2]));
        sum += a;
        mags += norm(a);
    }
    const double L = faceDiameter(m, f);
    const double err = norm(sum - A), tol = 1e-12 * (mags + norm(A)) + 1e-15 * L * L;
    if (err <= tol) return testing::AssertionSuccess();
    return testing::AssertionFailure() << "face " << f << ": triangles sum to (" << sum.x << ", "
                                       << sum.y << ", " << sum.z << "), face area (" << A.x << ", "
                                       << A.y << ", " << A.z << "), error " << err << " > " << tol;
}

// No triangle's area vector points against the face's (beyond round-off).
testing::AssertionResult noFlips(const PolyMesh& m, Label f, std::span<const Tri> tris) {
    const FacePoints P{m, faceFan(m.points, m.face(f)).centroid};
    const Vec3 A = faceGeometry(m.points, m.face(f)).area;
    const double L = faceDiameter(m, f);
    for (const Tri& t : tris) {
        const double d = dot(triArea(P(t[0]), P(t[1]), P(t[2])), A);
        if (d < -1e-12 * L * L * norm(A))
            return testing::AssertionFailure()
                   << "face " << f << ": triangle (" << t[0] << ", " << t[1] << ", " << t[2]
                   << ") flips, area . A = " << d;
    }
    return testing::AssertionSuccess();
}

// An orthonormal basis (e1, e2) of the plane normal to A with e1 x e2 along A (not the
// implementation's choice of axis).
std::pair<Vec3, Vec3> planeBasis(const Vec3& A) {
    const Vec3 n = A / norm(A);
    Vec3 h = Vec3{1, 2, 3} / std::sqrt(14.0);
    if (std::abs(dot(h, n)) > 0.9) h = Vec3{3, -1, 2} / std::sqrt(14.0);
    Vec3 e1 = h - dot(h, n) * n;
    e1 /= norm(e1);
    return {e1, cross(n, e1)};
}

std::vector<P2> projectFace(const PolyMesh& m, Label f) {
    const auto face = m.face(f);
    const auto [e1, e2] = planeBasis(faceGeometry(m.points, face).area);
    const Vec3 p0 = m.points[static_cast<std::size_t>(face[0])];
    std::vector<P2> out;
    for (const Label v : face) {
        const Vec3 q = m.points[static_cast<std::size_t>(v)] - p0;
        out.push_back({dot(q, e1), dot(q, e2)});
    }
    return out;
}

double orient(const P2& a, const P2& b, const P2& c) {
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

// A triangulation of the polygon by its own vertices: n - 2 triangles, every polygon edge once in
// the face's direction, every other edge once each way, no triangle flipped in the projection
// onto the plane normal to the area vector, nor in 3D.
testing::AssertionResult isPolygonTriangulation(const PolyMesh& m, Label f,
                                                std::span<const Tri> tris) {
    const auto face = m.face(f);
    const auto n = static_cast<int>(face.size());
    if (static_cast<int>(tris.size()) != n - 2)
        return testing::AssertionFailure()
               << "face " << f << ": " << tris.size() << " triangles for " << n << " vertices";
    std::map<std::pair<int, int>, int> uses;
    for (const Tri& t : tris) {
        std::array<int, 3> loc{};
        for (int k = 0; k < 3; ++k) {
            const auto it = std::find(face.begin(), face.end(), t[static_cast<std::size_t>(k)]);
            if (it == face.end())
                return testing::AssertionFailure()
                       << "face " << f << ": triangle vertex " << t[static_cast<std::size_t>(k)]
                       << " is not a face vertex";
            loc[static_cast<std::size_t>(k)] = static_cast<int>(it - face.begin());
        }
        for (int k = 0; k < 3; ++k)
            ++uses[{loc[static_cast<std::size_t>(k)], loc[static_cast<std::size_t>((k + 1) % 3)]}];
    }
    for (const auto& [e, count] : uses) {
        const auto [a, b] = e;
        const auto rev = uses.find({b, a});
        const int back = rev == uses.end() ? 0 : rev->second;
        const bool boundaryFwd = (a + 1) % n == b, boundaryRev = (b + 1) % n == a;
        if (boundaryRev)
            return testing::AssertionFailure()
                   << "face " << f << ": polygon edge " << b << "-" << a << " used backwards";
        if (boundaryFwd ? count != 1 : (count != 1 || back != 1))
            return testing::AssertionFailure() << "face " << f << ": edge " << a << "-" << b
                                               << " used " << count << " times, reverse " << back;
    }
    for (int i = 0; i < n; ++i)
        if (!uses.contains({i, (i + 1) % n}))
            return testing::AssertionFailure()
                   << "face " << f << ": polygon edge " << i << " is not covered";
    const std::vector<P2> q = projectFace(m, f);
    const double L = faceDiameter(m, f);
    for (const Tri& t : tris) {
        std::array<P2, 3> p{};
        for (int k = 0; k < 3; ++k)
            p[static_cast<std::size_t>(k)] = q[static_cast<std::size_t>(
                std::find(face.begin(), face.end(), t[static_cast<std::size_t>(k)]) -
                face.begin())];
        if (orient(p[0], p[1], p[2]) < -1e-12 * L * L)
            return testing::AssertionFailure() << "face " << f << ": triangle (" << t[0] << ", "
                                               << t[1] << ", " << t[2] << ") flipped in 2D";
    }
    return noFlips(m, f, tris);
}

enum class Verdict { Yes, No, Unclear };

// Whether the fan about the vertex mean has no flipped triangle (long double, faceGeometry's
// area vector); Unclear within round-off of the decision.
Verdict starAboutMean(const PolyMesh& m, Label f) {
    const auto face = m.face(f);
    const Vec3 A = faceGeometry(m.points, face).area;
    const Vec3 p0 = m.points[static_cast<std::size_t>(face[0])];
    using LV = std::array<long double, 3>;
    std::vector<LV> q;
    LV c{0, 0, 0};
    for (const Label v : face) {
        const Vec3 d = m.points[static_cast<std::size_t>(v)] - p0;
        q.push_back({d.x, d.y, d.z});
        for (int k = 0; k < 3; ++k)
            c[static_cast<std::size_t>(k)] += q.back()[static_cast<std::size_t>(k)];
    }
    for (auto& x : c)
        x /= static_cast<long double>(face.size());
    const double L = faceDiameter(m, f);
    const long double thr = 1e-9L * L * L * norm(A);
    long double minDot = 1e300L;
    for (std::size_t i = 0; i < q.size(); ++i) {
        const LV& a = q[i];
        const LV& b = q[(i + 1) % q.size()];
        const LV u{a[0] - c[0], a[1] - c[1], a[2] - c[2]}, w{b[0] - c[0], b[1] - c[1], b[2] - c[2]};
        const LV t{u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
        minDot = std::min(minDot, t[0] * A.x + t[1] * A.y + t[2] * A.z);
    }
    if (minDot < -thr) return Verdict::No;
    return minDot > thr ? Verdict::Yes : Verdict::Unclear;
}

// The smallest fan triangle's area . A relative to L^2 |A| (how far from not being star-shaped).
double fanMargin(const PolyMesh& m, Label f) {
    const auto face = m.face(f);
    const Vec3 A = faceGeometry(m.points, face).area;
    const Vec3 c = faceFan(m.points, face).centroid;
    const double L = faceDiameter(m, f);
    double least = 1e300;
    for (std::size_t i = 0; i < face.size(); ++i)
        least = std::min(
            least, dot(triArea(c, m.points[static_cast<std::size_t>(face[i])],
                               m.points[static_cast<std::size_t>(face[(i + 1) % face.size()])]),
                       A));
    return least / (L * L * norm(A));
}

double pointSegmentDistance(const P2& p, const P2& a, const P2& b) {
    const double dx = b[0] - a[0], dy = b[1] - a[1];
    const double len2 = dx * dx + dy * dy;
    double t = len2 > 0 ? ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2 : 0;
    t = std::clamp(t, 0.0, 1.0);
    return std::hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy);
}

// Whether the projection onto the plane normal to the area vector is a simple polygon: no two
// edges cross or touch (other than neighbours at their shared vertex), no fold-back.
Verdict projectionIsSimple(const PolyMesh& m, Label f) {
    const std::vector<P2> q = projectFace(m, f);
    const std::size_t n = q.size();
    const double L = faceDiameter(m, f);
    const double eps = 1e-9 * L * L, delta = 1e-7 * L;
    bool unclear = false;
    for (std::size_t i = 0; i < n; ++i) {
        const P2 &a = q[i], &b = q[(i + 1) % n];
        for (std::size_t j = i + 1; j < n; ++j) {
            const P2 &c = q[j], &d = q[(j + 1) % n];
            const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if (adjacent) {
                // shared vertex; a fold-back puts the other end on the first edge
                const P2& shared = j == i + 1 ? b : a;
                const P2& other = j == i + 1 ? d : c;
                const P2& first = j == i + 1 ? a : b;
                if (pointSegmentDistance(other, first, shared) < delta ||
                    pointSegmentDistance(first, shared, other) < delta)
                    return Verdict::No;
                continue;
            }
            const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a),
                         o4 = orient(c, d, b);
            if (std::min({std::abs(o1), std::abs(o2), std::abs(o3), std::abs(o4)}) > eps &&
                (o1 < 0) != (o2 < 0) && (o3 < 0) != (o4 < 0))
                return Verdict::No;
            const double dist =
                std::min({pointSegmentDistance(a, c, d), pointSegmentDistance(b, c, d),
                          pointSegmentDistance(c, a, b), pointSegmentDistance(d, a, b)});
            if (dist < delta) unclear = true;
        }
    }
    return unclear ? Verdict::Unclear : Verdict::Yes;
}

// Every property that holds for any face, whatever its split; returns the split.
FaceSplit checkFace(const PolyMesh& m, const FaceTriangulation& t, Label f) {
    const FaceSplit s = t.split[static_cast<std::size_t>(f)];
    const std::vector<Tri> tris = splitOf(m, t, f);
    const auto n = m.faceSize(f);
    // the sum holds for every split (BadQuad and Unresolved overlap, they still sum to A)
    EXPECT_TRUE(coversFace(m, f, tris));
    if (s != FaceSplit::Triangulated) {
        EXPECT_TRUE(t.trianglesOf(f).empty()) << "face " << f;
    }
    switch (s) {
    case FaceSplit::Triangle:
        EXPECT_EQ(n, 3);
        break;
    case FaceSplit::Quad:
    case FaceSplit::QuadRotated:
        EXPECT_EQ(n, 4);
        EXPECT_TRUE(noFlips(m, f, tris));
        break;
    case FaceSplit::BadQuad:
        EXPECT_EQ(n, 4);
        EXPECT_FALSE(noFlips(m, f, tris)) << "face " << f << " is BadQuad without a flip";
        break;
    case FaceSplit::Fan:
        EXPECT_TRUE(n > 4 || n < 3) << "face " << f;
        EXPECT_TRUE(noFlips(m, f, tris));
        EXPECT_NE(starAboutMean(m, f), Verdict::No) << "face " << f;
        break;
    case FaceSplit::Triangulated:
        EXPECT_GT(n, 4);
        EXPECT_FALSE(t.trianglesOf(f).empty()) << "face " << f;
        EXPECT_TRUE(isPolygonTriangulation(m, f, tris));
        EXPECT_NE(starAboutMean(m, f), Verdict::Yes) << "face " << f;
        break;
    case FaceSplit::Unresolved:
        EXPECT_GT(n, 4);
        EXPECT_NE(starAboutMean(m, f), Verdict::Yes) << "face " << f;
        EXPECT_NE(projectionIsSimple(m, f), Verdict::Yes)
            << "face " << f << ": unresolved, but its projection is simple";
        break;
    default:
        ADD_FAILURE() << "face " << f << ": split value " << static_cast<int>(s);
    }
    return s;
}

// The structure of the result: counts, increasing triangulated faces, offsets.
void checkStructure(const PolyMesh& m, const FaceTriangulation& t) {
    ASSERT_EQ(t.split.size(), static_cast<std::size_t>(m.nFaces()));
    std::array<std::int64_t, kFaceSplitCount> counts{};
    for (const FaceSplit s : t.split)
        ++counts[static_cast<std::size_t>(s)];
    EXPECT_EQ(counts, t.counts);
    std::int64_t total = 0;
    for (const auto c : t.counts)
        total += c;
    EXPECT_EQ(total, m.nFaces());
    ASSERT_EQ(t.triangleOffsets.size(), t.triangulatedFaces.size() + 1);
    EXPECT_EQ(t.triangleOffsets.front(), 0);
    EXPECT_EQ(t.triangleOffsets.back(), static_cast<Offset>(t.triangles.size()));
    EXPECT_TRUE(std::is_sorted(t.triangleOffsets.begin(), t.triangleOffsets.end()));
    EXPECT_TRUE(std::adjacent_find(t.triangulatedFaces.begin(), t.triangulatedFaces.end(),
                                   std::greater_equal<>()) == t.triangulatedFaces.end())
        << "triangulated faces not strictly increasing";
    EXPECT_EQ(static_cast<std::int64_t>(t.triangulatedFaces.size()),
              t.counts[static_cast<std::size_t>(FaceSplit::Triangulated)]);
    for (const Label f : t.triangulatedFaces)
        EXPECT_EQ(t.split[static_cast<std::size_t>(f)], FaceSplit::Triangulated);
}

std::array<std::int64_t, kFaceSplitCount> checkAll(const PolyMesh& m, const FaceTriangulation& t) {
    checkStructure(m, t);
    std::array<std::int64_t, kFaceSplitCount> counts{};
    for (Label f = 0; f < m.nFaces(); ++f)
        ++counts[static_cast<std::size_t>(checkFace(m, t, f))];
    return counts;
}

// ---- polygon generators (counter-clockwise, size about 1) ----------------------------------

Poly2 jitter(Poly2 p, Rng& rng, double amount) {
    for (P2& v : p)
        v[0] += uniform(rng, -amount, amount), v[1] += uniform(rng, -amount, amount);
    return p;
}

// Angles in increasing order around the circle, every gap at least `minGap`.
std::vector<double> sortedAngles(Rng& rng, int n, double minGap) {
    for (;;) {
        std::vector<double> a;
        for (int i = 0; i < n; ++i)
            a.push_back(uniform(rng, 0, 2 * std::numbers::pi));
        std::sort(a.begin(), a.end());
        bool ok = a.front() + 2 * std::numbers::pi - a.back() >= minGap;
        for (std::size_t i = 0; i + 1 < a.size(); ++i)
            ok = ok && a[i + 1] - a[i] >= minGap;
        if (ok) return a;
    }
}

// convex: points of an ellipse in angular order
Poly2 ellipseQuad(Rng& rng) {
    const double ax = uniform(rng, 0.5, 1.5), ay = uniform(rng, 0.5, 1.5);
    Poly2 q;
    for (const double a : sortedAngles(rng, 4, 0.3))
        q.push_back({ax * std::cos(a), ay * std::sin(a)});
    return q;
}

// star-shaped about the origin, angles and radii random
Poly2 radialPolygon(Rng& rng, int n, double rMin) {
    Poly2 p;
    for (int i = 0; i < n; ++i) {
        const double a = 2 * std::numbers::pi * (i + uniform(rng, -0.35, 0.35)) / n;
        const double r = uniform(rng, rMin, 1.0);
        p.push_back({r * std::cos(a), r * std::sin(a)});
    }
    return p;
}

Poly2 lShape(Rng& rng) {
    const double a = uniform(rng, 1, 2), b = uniform(rng, 1, 2);
    const double t = uniform(rng, 0.1, 0.3) * std::min(a, b);
    Poly2 p{{0, 0}, {a, 0}, {a, t}, {t, t}, {t, b}, {0, b}};
    // extra vertices along the arms' outer edges
    Poly2 out;
    for (std::size_t i = 0; i < p.size(); ++i) {
        out.push_back(p[i]);
        const P2 &u = p[i], &v = p[(i + 1) % p.size()];
        if (i == 0 || i == 4) {
            const int k = uniformInt(rng, 0, 3);
            for (int j = 1; j <= k; ++j) {
                const double s = static_cast<double>(j) / (k + 1);
                out.push_back({u[0] + s * (v[0] - u[0]), u[1] + s * (v[1] - u[1])});
            }
        }
    }
    return out;
}

Poly2 comb(Rng& rng) {
    const int k = uniformInt(rng, 3, 6);
    const double w = uniform(rng, 0.1, 0.3), g = uniform(rng, 0.1, 0.3), h = uniform(rng, 0.1, 0.5);
    const double W = k * w + (k - 1) * g;
    Poly2 p{{0, 0}, {W, 0}};
    for (int j = k - 1; j >= 0; --j) {
        const double xl = j * (w + g), xr = xl + w, top = h + uniform(rng, 1, 3);
        if (j < k - 1) p.push_back({xr, h});
        p.push_back({xr, top});
        p.push_back({xl, top});
        if (j > 0) p.push_back({xl, h});
    }
    return p;
}

Poly2 spiral(Rng& rng) {
    const double T = uniform(rng, 1.6, 3.5) * std::numbers::pi, b = uniform(rng, 0.15, 0.3);
    const double width = uniform(rng, 0.3, 0.8) * 2 * std::numbers::pi * b;
    const int m = static_cast<int>(std::ceil(T / 0.25));
    Poly2 p;
    for (int i = 0; i <= m; ++i) {
        const double th = T * i / m, r = 2 + b * th;
        p.push_back({r * std::cos(th), r * std::sin(th)});
    }
    for (int i = m; i >= 0; --i) {
        const double th = T * i / m, r = 2 + b * th - width;
        p.push_back({r * std::cos(th), r * std::sin(th)});
    }
    return p;
}

// spikes over part of the circle: deep concavities, the vertex mean off the centre
Poly2 deepStar(Rng& rng) {
    const int spikes = uniformInt(rng, 3, 10);
    // uneven gaps, one of them wide, none beyond 0.9 pi (the polygon stays radial about 0)
    std::vector<double> gaps;
    for (;;) {
        gaps.clear();
        double sum = 0;
        for (int i = 0; i < 2 * spikes; ++i)
            sum += gaps.emplace_back(uniform(rng, 0.3, 1.0) * (i == 0 ? uniform(rng, 1, 6) : 1));
        for (double& g : gaps)
            g *= 2 * std::numbers::pi / sum;
        if (*std::max_element(gaps.begin(), gaps.end()) < 0.9 * std::numbers::pi) break;
    }
    std::vector<double> angles{0};
    for (std::size_t i = 0; i + 1 < gaps.size(); ++i)
        angles.push_back(angles.back() + gaps[i]);
    Poly2 p;
    for (std::size_t i = 0; i < angles.size(); ++i) {
        const double r = i % 2 == 0 ? uniform(rng, 0.7, 1.0) : uniform(rng, 0.03, 0.3);
        p.push_back({r * std::cos(angles[i]), r * std::sin(angles[i])});
    }
    return p;
}

// ---- embedding in 3D -----------------------------------------------------------------------

struct Placement {
    double warp = 0;      // out-of-plane displacement, relative to the polygon's size
    bool farAway = false; // translated by about 1e6
};

Vec3 randomUnit(Rng& rng) {
    for (;;) {
        const Vec3 v{uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)};
        const double l = norm(v);
        if (l > 0.1 && l <= 1) return v / l;
    }
}

// Appends the polygon as a face of `m` (its own points): rotated, scaled, warped, translated.
Label addPolygon(PolyMesh& m, const Poly2& poly, Rng& rng, const Placement& pl) {
    const Vec3 w = randomUnit(rng);
    Vec3 u = cross(w, randomUnit(rng));
    u /= norm(u);
    const Vec3 v = cross(w, u); // u x v = w: counter-clockwise in (u, v) faces along w
    const double scale = std::pow(10.0, uniform(rng, -3, 1));
    const Vec3 origin =
        pl.farAway ? Vec3{1e6 + uniform(rng, -10, 10), -2e6 + uniform(rng, -10, 10),
                          5e5 + uniform(rng, -10, 10)}
                   : Vec3{uniform(rng, -10, 10), uniform(rng, -10, 10), uniform(rng, -10, 10)};
    const double ca = uniform(rng, -1, 1), cb = uniform(rng, -1, 1), cc = uniform(rng, -1, 1);
    std::vector<Label> face;
    for (const P2& p : poly) {
        const double z = pl.warp * (ca * p[0] * p[0] + cb * p[0] * p[1] + cc * p[1] * p[1] +
                                    0.2 * uniform(rng, -1, 1));
        face.push_back(m.nPoints());
        m.points.push_back(origin + scale * (p[0] * u + p[1] * v + z * w));
    }
    test::addFace(m, face, 0, kNoCell);
    return m.nFaces() - 1;
}

PolyMesh emptySoup() {
    PolyMesh m;
    m.nCells = 1;
    return m;
}

void finishSoup(PolyMesh& m) {
    m.patches = {{"walls", "wall", 0, m.nFaces()}};
}

const char* name(FaceSplit s) {
    static const char* names[] = {"Triangle",     "Quad",       "QuadRotated", "Fan",
                                  "Triangulated", "Unresolved", "BadQuad"};
    return names[static_cast<std::size_t>(s)];
}

} // namespace

// ---- faceFan ---------------------------------------------------------------------------------

TEST(FaceFan, SquareAndEmpty) {
    const std::vector<Vec3> pts{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 7}};
    const std::vector<Label> sq{0, 1, 2, 3};
    const FaceFan ff = faceFan(pts, sq);
    EXPECT_DOUBLE_EQ(ff.centroid.x, 0.5);
    EXPECT_DOUBLE_EQ(ff.centroid.y, 0.5);
    EXPECT_DOUBLE_EQ(ff.centroid.z, 0.0);
    EXPECT_DOUBLE_EQ(ff.radius2, 0.5);
    const FaceFan e = faceFan(pts, std::span<const Label>{});
    EXPECT_EQ(e.centroid, Vec3{});
    EXPECT_EQ(e.radius2, 0.0);
}

TEST(FaceFan, MeanAndSphereOfRandomFacesKeepPrecisionFarAway) {
    Rng rng(11);
    for (int trial = 0; trial < 2000; ++trial) {
        const int n = uniformInt(rng, 3, 40);
        std::vector<Vec3> local;
        for (int i = 0; i < n; ++i)
            local.push_back({uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)});
        const Vec3 shift{1e6, -1e6, 3e6};
        std::vector<Vec3> far;
        for (const Vec3& p : local)
            far.push_back(p + shift);
        std::vector<Label> face(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i)
            face[static_cast<std::size_t>(i)] = i;
        std::shuffle(face.begin(), face.end(), rng);

        Vec3 mean;
        for (const Vec3& p : local)
            mean += p;
        mean /= n;
        double r2 = 0;
        for (const Vec3& p : local)
            r2 = std::max(r2, dot(p - mean, p - mean));

        const FaceFan a = faceFan(local, face);
        EXPECT_NEAR(norm(a.centroid - mean), 0, 1e-15);
        EXPECT_NEAR(a.radius2, r2, 1e-14);
        const FaceFan b = faceFan(far, face);
        // the centroid to within rounding at the shift's magnitude (the far points are rounded
        // once, the centroid once: one ulp), not a sum's accumulated error
        for (int k = 0; k < 3; ++k) {
            const double ulp = std::nextafter(std::abs(shift[k]), 1e300) - std::abs(shift[k]);
            EXPECT_LE(std::abs(b.centroid[k] - shift[k] - mean[k]), ulp) << "component " << k;
        }
        EXPECT_NEAR(b.radius2, r2, 1e-9 * r2);
        // the sphere about the stored centroid holds every vertex
        for (const Vec3& p : far)
            EXPECT_LE(dot(p - b.centroid, p - b.centroid), b.radius2);
    }
}

// ---- single faces of every kind ---------------------------------------------------------------

TEST(FaceTriangulation, TrianglesAndConvexQuadsAreKept) {
    Rng rng(1);
    PolyMesh m = emptySoup();
    for (int i = 0; i < 300; ++i) {
        addPolygon(m, jitter({{0, 0}, {1, 0}, {0, 1}}, rng, 0.2), rng, {0, i % 2 == 1});
        // convex: points on an ellipse in angular order, warped a little
        addPolygon(m, ellipseQuad(rng), rng, {i % 3 == 0 ? 0.0 : 0.05, i % 2 == 1});
    }
    finishSoup(m);
    const FaceTriangulation t = triangulateFaces(m);
    checkAll(m, t);
    for (Label f = 0; f < m.nFaces(); ++f) {
        if (m.faceSize(f) == 3) {
            EXPECT_EQ(t.split[static_cast<std::size_t>(f)], FaceSplit::Triangle);
        } else if (projectionIsSimple(m, f) == Verdict::Yes) {
            EXPECT_EQ(t.split[static_cast<std::size_t>(f)], FaceSplit::Quad) << "face " << f;
        }
    }
}

TEST(FaceTriangulation, DartQuadsUseTheInsideDiagonal) {
    Rng rng(2);
    PolyMesh m = emptySoup();
    std::vector<int> reflexAt;
    for (int i = 0; i < 800; ++i) {
        // a triangle with a 4th vertex inside it, next to the edge it is inserted in: reflex
        const Poly2 tri = jitter({{0, 0}, {2, 0}, {1, 1.5}}, rng, 0.3);
        const double s = uniform(rng, 0.15, 0.6), r = uniform(rng, 0.15, 0.6);
        // inside point, barycentric with weights (r, s, 1 - r - s) clamped positive
        const double wa = r, wb = s * (1 - r), wc = 1 - wa - wb;
        const P2 inside{wa * tri[0][0] + wb * tri[1][0] + wc * tri[2][0],
                        wa * tri[0][1] + wb * tri[1][1] + wc * tri[2][1]};
        Poly2 dart{tri[0], tri[1], tri[2], inside}; // reflex vertex at index 3
        const int rot = uniformInt(rng, 0, 3);
        std::rotate(dart.begin(), dart.begin() + rot, dart.end());
        reflexAt.push_back((3 - rot + 4) % 4);
        addPolygon(m, dart, rng, {0, i % 2 == 1});
    }
    finishSoup(m);
    const FaceTriangulation t = triangulateFaces(m);
    checkAll(m, t);
    for (Label f = 0; f < m.nFaces(); ++f)
        EXPECT_EQ(t.split[static_cast<std::size_t>(f)],
                  reflexAt[static_cast<std::size_t>(f)] % 2 == 0 ? FaceSplit::Quad
                                                                 : FaceSplit::QuadRotated)
            << "face " << f << ", reflex vertex " << reflexAt[static_cast<std::size_t>(f)];
}

TEST(FaceTriangulation, BowTieQuadsAreBad) {
    Rng rng(3);
    PolyMesh m = emptySoup();
    for (int i = 0; i < 500; ++i) {
        Poly2 q = ellipseQuad(rng);
        std::swap(q[1], q[2]); // edges 0-1 and 2-3 are now the convex quad's diagonals: they cross
        addPolygon(m, q, rng, {0, i % 2 == 1});
    }
    finishSoup(m);
    const FaceTriangulation t = triangulateFaces(m);
    const auto counts = checkAll(m, t);
    EXPECT_EQ(counts[static_cast<std::size_t>(FaceSplit::BadQuad)], m.nFaces());
}

TEST(FaceTriangulation, StarShapedPolygonsAreFans) {
    Rng rng(4);
    PolyMesh m = emptySoup();
    std::vector<Placement> placed;
    int generated = 0;
    for (double warp : {0.0, 0.02, 0.1, 0.4, 1.5})
        for (bool far : {false, true})
            for (int i = 0; i < 150; ++i) {
                // star-shaped about the vertex mean: rejection on the planar polygon
                for (;;) {
                    ++generated;
                    PolyMesh probe = emptySoup();
                    const Poly2 p = radialPolygon(rng, uniformInt(rng, 5, 40), 0.5);
                    addPolygon(probe, p, rng, {});
                    if (!(fanMargin(probe, 0) > 1e-3)) continue;
                    addPolygon(m, p, rng, {warp, far});
                    placed.push_back({warp, far});
                    break;
                }
            }
    finishSoup(m);
    const FaceTriangulation t = triangulateFaces(m);
    const auto counts = checkAll(m, t);
    int planarFans = 0, warpedNotFan = 0;
    for (Label f = 0; f < m.nFaces(); ++f) {
        const FaceSplit s = t.split[static_cast<std::size_t>(f)];
        const Verdict star = starAboutMean(m, f);
        if (placed[static_cast<std::size_t>(f)].warp == 0) {
            EXPECT_EQ(s, FaceSplit::Fan) << "face " << f;
            planarFans += s == FaceSplit::Fan;
        } else if (star == Verdict::Yes) {
            EXPECT_EQ(s, FaceSplit::Fan) << "face " << f;
        } else if (star == Verdict::No) {
            ++warpedNotFan;
            const Verdict simple = projectionIsSimple(m, f);
            if (simple == Verdict::Yes) {
                EXPECT_EQ(s, FaceSplit::Triangulated) << "face " << f;
            }
            if (simple == Verdict::No) {
                EXPECT_EQ(s, FaceSplit::Unresolved) << "face " << f;
            }
        }
    }
    EXPECT_EQ(planarFans, 2 * 150);
    std::printf("[ info ] %d faces (%d drawn): Fan %lld, Triangulated %lld, Unresolved %lld; "
                "strongly warped, no longer star-shaped: %d\n",
                m.nFaces(), generated,
                static_cast<long long>(counts[static_cast<std::size_t>(FaceSplit::Fan)]),
                static_cast<long long>(counts[static_cast<std::size_t>(FaceSplit::Triangulated)]),
                static_cast<long long>(counts[static_cast<std::size_t>(FaceSplit::Unresolved)]),
                warpedNotFan);
}

TEST(FaceTriangulation, NonStarPolygonsAreTriangulated) {
    Rng rng(5);
    struct Kind {
        const char* name;
        Poly2 (*make)(Rng&);
    };
    const Kind kinds[] = {
        {"L", lShape}, {"comb", comb}, {"spiral", spiral}, {"deep star", deepStar}};
    for (const Kind& kind : kinds) {
        SCOPED_TRACE(kind.name);
        PolyMesh m = emptySoup();
        std::vector<Placement> placed;
        for (double warp : {0.0, 0.05, 0.3, 1.0, 3.0})
            for (bool far : {false, true})
                for (int i = 0; i < 60; ++i) {
                    // small in-plane noise: no exactly collinear vertices (see Collinear* below)
                    const Poly2 p = jitter(kind.make(rng), rng, 1e-4);
                    addPolygon(m, p, rng, {warp, far});
                    placed.push_back({warp, far});
                }
        finishSoup(m);
        const FaceTriangulation t = triangulateFaces(m);
        const auto counts = checkAll(m, t);
        int nonStarPlanar = 0, warpedTriangulated = 0;
        for (Label f = 0; f < m.nFaces(); ++f) {
            const FaceSplit s = t.split[static_cast<std::size_t>(f)];
            const Verdict star = starAboutMean(m, f);
            const bool deep = std::string(kind.name) == "deep star";
            if (placed[static_cast<std::size_t>(f)].warp == 0) {
                // L, comb and spiral are never star-shaped about their vertex mean; a deep star
                // may be
                if (!deep) {
                    EXPECT_EQ(star, Verdict::No) << "face " << f;
                }
                if (star == Verdict::No) {
                    EXPECT_EQ(projectionIsSimple(m, f), Verdict::Yes) << "face " << f;
                    EXPECT_EQ(s, FaceSplit::Triangulated) << "face " << f;
                    ++nonStarPlanar;
                }
            }
            // strongly non-planar faces whose projection is simple: triangulated, and (checkFace)
            // no triangle flips in 3D either
            if (placed[static_cast<std::size_t>(f)].warp >= 1 && s == FaceSplit::Triangulated)
                ++warpedTriangulated;
            if (star == Verdict::Yes) {
                EXPECT_EQ(s, FaceSplit::Fan) << "face " << f;
            }
            if (star == Verdict::No) {
                const Verdict simple = projectionIsSimple(m, f);
                if (simple == Verdict::Yes) {
                    EXPECT_EQ(s, FaceSplit::Triangulated) << "face " << f;
                }
                if (simple == Verdict::No) {
                    EXPECT_EQ(s, FaceSplit::Unresolved) << "face " << f;
                }
            }
        }
        EXPECT_GT(nonStarPlanar, 40); // the deep stars too: most are not star-shaped
        EXPECT_GT(warpedTriangulated, 20);
        std::printf(
            "[ info ] %-9s %d faces: Fan %lld, Triangulated %lld, Unresolved %lld\n", kind.name,
            m.nFaces(), static_cast<long long>(counts[static_cast<std::size_t>(FaceSplit::Fan)]),
            static_cast<long long>(counts[static_cast<std::size_t>(FaceSplit::Triangulated)]),
            static_cast<long long>(counts[static_cast<std::size_t>(FaceSplit::Unresolved)]));
    }
}

TEST(FaceTriangulation, CollinearVerticesAndExactInputs) {
    // Exactly collinear runs (an L with points along its edges, a comb's gap bottoms) in the
    // z = 0 plane and far away: triangulated, covering, no flips beyond round-off.
    PolyMesh m = emptySoup();
    const std::vector<std::vector<P2>> polys{
        {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {3, 1}, {1, 1}, {1, 3}, {0, 3}, {0, 2}, {0, 1}},
        {{0, 0},
         {5, 0},
         {5, 3},
         {4, 3},
         {4, 1},
         {3, 1},
         {3, 3},
         {2, 3},
         {2, 1},
         {1, 1},
         {1, 3},
         {0, 3}}};
    for (const Vec3 shift : {Vec3{}, Vec3{1e6, 1e6, 1e6}})
        for (const auto& p : polys) {
            std::vector<Label> face;
            for (const P2& v : p) {
                face.push_back(m.nPoints());
                m.points.push_back(shift + Vec3{v[0], v[1], 0});
            }
            test::addFace(m, face, 0, kNoCell);
        }
    finishSoup(m);
    const FaceTriangulation t = triangulateFaces(m);
    const auto counts = checkAll(m, t);
    EXPECT_EQ(counts[static_cast<std::size_t>(FaceSplit::Triangulated)], m.nFaces());
}

TEST(FaceTriangulation, DegenerateFaces) {
    std::vector<Vec3> pts{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                          {2, 0, 0}, {3, 0, 0}, {4, 0, 0}};
    // an L (not star-shaped about its mean) at 7..12, its first point repeated at 13
    for (const P2 v : std::vector<P2>{{0, 0}, {3, 0}, {3, 0.5}, {0.5, 0.5}, {0.5, 3}, {0, 3}})
        pts.push_back({v[0], v[1], 1});
    pts.push_back({0, 0, 1});
    // two triangles touching at a vertex lying on the other's edge (pinched) at 14..18
    for (const P2 v : std::vector<P2>{{0, 0}, {4, 0}, {4, 2}, {2, 0}, {0, 2}})
        pts.push_back({v[0], v[1], 2});
    // a self-intersecting hexagon whose fan flips (a figure eight with unequal loops) at 19..24
    for (const P2 v : std::vector<P2>{{0, 0}, {4, 0}, {4, 3}, {2, 3}, {2, -1}, {1, -1}})
        pts.push_back({v[0], v[1], 3});
    const std::vector<std::vector<Label>> faces{
        {0, 1, 1, 2},              // quad with a repeated vertex: a zero-area triangle is no flip
        {0, 0, 0, 0},              // a point
        {0, 1, 4, 5, 6},           // collinear along x: zero area, nothing flips
        {0, 0, 0, 0, 0, 0},        // a point, six times
        {0, 1},                    // fewer than 3 vertices
        {7, 8, 9, 10, 11, 12},     // the L itself
        {7, 8, 8, 9, 10, 11, 12},  // the L with a repeated vertex id
        {7, 8, 9, 10, 11, 12, 13}, // the L with a repeated point (other id)
        {14, 15, 16, 17, 18},      // pinched
        {19, 20, 21, 22, 23, 24},  // self-intersecting
    };
    PolyMesh m = test::singleCell(pts, faces);
    const FaceTriangulation t = triangulateFaces(m);
    checkStructure(m, t);
    const std::vector<FaceSplit> expected{FaceSplit::Quad,       FaceSplit::Quad,
                                          FaceSplit::Fan,        FaceSplit::Fan,
                                          FaceSplit::Fan,        FaceSplit::Triangulated,
                                          FaceSplit::Unresolved, FaceSplit::Unresolved,
                                          FaceSplit::Unresolved, FaceSplit::Unresolved};
    for (Label f = 0; f < m.nFaces(); ++f) {
        EXPECT_EQ(t.split[static_cast<std::size_t>(f)], expected[static_cast<std::size_t>(f)])
            << "face " << f << ": " << name(t.split[static_cast<std::size_t>(f)]);
        EXPECT_TRUE(coversFace(m, f, splitOf(m, t, f)));
    }
    EXPECT_TRUE(isPolygonTriangulation(m, 5, t.trianglesOf(5)));
    EXPECT_EQ(splitOf(m, t, 4).size(), 2u); // (c, 0, 1), (c, 1, 0)
}

// ---- the checks catch errors ----------------------------------------------------------------

TEST(FaceTriangulation, ChecksCatchBrokenTriangulations) {
    Rng rng(6);
    PolyMesh m = emptySoup();
    for (int i = 0; i < 20; ++i)
        addPolygon(m, jitter(comb(rng), rng, 1e-4), rng, {0, i % 2 == 1});
    finishSoup(m);
    const FaceTriangulation t = triangulateFaces(m);
    for (Label f = 0; f < m.nFaces(); ++f) {
        ASSERT_EQ(t.split[static_cast<std::size_t>(f)], FaceSplit::Triangulated);
        const std::vector<Tri> good = splitOf(m, t, f);
        ASSERT_TRUE(coversFace(m, f, good));
        ASSERT_TRUE(isPolygonTriangulation(m, f, good));
        for (std::size_t k = 0; k < good.size(); ++k) {
            std::vector<Tri> dropped = good;
            dropped.erase(dropped.begin() + static_cast<std::ptrdiff_t>(k));
            EXPECT_FALSE(coversFace(m, f, dropped)) << "dropped triangle " << k;
            EXPECT_FALSE(isPolygonTriangulation(m, f, dropped));
            std::vector<Tri> flipped = good;
            std::swap(flipped[k][1], flipped[k][2]);
            EXPECT_FALSE(coversFace(m, f, flipped)) << "flipped triangle " << k;
            EXPECT_FALSE(isPolygonTriangulation(m, f, flipped));
            EXPECT_FALSE(noFlips(m, f, flipped));
        }
        // the comb's fan (what Unresolved would keep) covers the face but flips
        std::vector<Tri> fan;
        const auto face = m.face(f);
        for (std::size_t i = 0; i < face.size(); ++i)
            fan.push_back({m.nPoints(), face[i], face[(i + 1) % face.size()]});
        EXPECT_TRUE(coversFace(m, f, fan));
        EXPECT_FALSE(noFlips(m, f, fan));
        EXPECT_FALSE(isPolygonTriangulation(m, f, fan));
        EXPECT_EQ(starAboutMean(m, f), Verdict::No);
        // a triangle duplicated in place of another: the sum may be close, the edges are not
        std::vector<Tri> duplicated = good;
        duplicated[0] = duplicated[1];
        EXPECT_FALSE(isPolygonTriangulation(m, f, duplicated));
    }
}

// ---- whole meshes ---------------------------------------------------------------------------

TEST(FaceTriangulation, JitteredHexBoxHasOnlyGoodQuads) {
    HexBoxOptions o;
    o.nx = 12, o.ny = 10, o.nz = 8, o.jitter = 0.2, o.seed = 7;
    const PolyMesh m = makeHexBox(o);
    const FaceTriangulation t = triangulateFaces(m);
    const auto counts = checkAll(m, t);
    EXPECT_EQ(counts[static_cast<std::size_t>(FaceSplit::Quad)] +
                  counts[static_cast<std::size_t>(FaceSplit::QuadRotated)],
              m.nFaces());
    EXPECT_EQ(counts[static_cast<std::size_t>(FaceSplit::BadQuad)], 0);
    EXPECT_TRUE(t.triangulatedFaces.empty());
}

TEST(FaceTriangulation, FanSplitFacesAreTriangles) {
    HexBoxOptions o;
    o.nx = 8, o.ny = 7, o.nz = 6, o.jitter = 0.2, o.seed = 8;
    const PolyMesh box = makeHexBox(o);
    std::vector<Label> chosen;
    for (Label f = 0; f < box.nFaces(); f += 3)
        chosen.push_back(f);
    const PolyMesh m = splitFacesIntoFans(box, chosen);
    const FaceTriangulation t = triangulateFaces(m);
    const auto counts = checkAll(m, t);
    EXPECT_EQ(counts[static_cast<std::size_t>(FaceSplit::Triangle)],
              4 * static_cast<std::int64_t>(chosen.size()));
    EXPECT_EQ(counts[static_cast<std::size_t>(FaceSplit::Quad)] +
                  counts[static_cast<std::size_t>(FaceSplit::QuadRotated)],
              box.nFaces() - static_cast<std::int64_t>(chosen.size()));
}

namespace {

// The boundary loop of a set of consistently oriented faces that form a disk.
std::vector<Label> mergeFaces(const PolyMesh& m, const std::vector<Label>& faces) {
    std::map<std::pair<Label, Label>, int> edges;
    for (const Label f : faces) {
        const auto v = m.face(f);
        for (std::size_t i = 0; i < v.size(); ++i)
            ++edges[{v[i], v[(i + 1) % v.size()]}];
    }
    std::map<Label, Label> next;
    for (const auto& [e, c] : edges)
        if (!edges.contains({e.second, e.first})) next[e.first] = e.second;
    std::vector<Label> loop{next.begin()->first};
    while (next[loop.back()] != loop.front())
        loop.push_back(next[loop.back()]);
    EXPECT_EQ(loop.size(), next.size()) << "not a single loop";
    return loop;
}

} // namespace

TEST(FaceTriangulation, MeshWithMergedPolygonFaces) {
    // The zMin patch of a jittered box (planar), tiled with L tetrominoes (not star-shaped about
    // their vertex mean) and dominoes, each merged into one face; the rest of the box as it is.
    HexBoxOptions o;
    o.nx = 12, o.ny = 12, o.nz = 3, o.jitter = 0.15, o.seed = 9;
    const PolyMesh box = makeHexBox(o);
    const Patch* zMin = nullptr;
    for (const Patch& p : box.patches)
        if (p.name == "zMin") zMin = &p;
    ASSERT_NE(zMin, nullptr);
    std::map<std::pair<int, int>, Label> at;
    for (Label f = zMin->start; f < zMin->start + zMin->size; ++f) {
        const Vec3 c = faceGeometry(box.points, box.face(f)).centre;
        at[{static_cast<int>(c.x * o.nx), static_cast<int>(c.y * o.ny)}] = f;
    }
    ASSERT_EQ(at.size(), static_cast<std::size_t>(o.nx * o.ny));

    PolyMesh m;
    m.points = box.points;
    m.nCells = box.nCells;
    for (Label f = 0; f < box.nFaces(); ++f)
        if (f < zMin->start || f >= zMin->start + zMin->size)
            test::addFace(m, {box.face(f).begin(), box.face(f).end()},
                          box.owner[static_cast<std::size_t>(f)],
                          box.neighbour[static_cast<std::size_t>(f)]);
    const Label firstMerged = m.nFaces();
    std::vector<std::vector<Label>> parts;
    std::vector<bool> isL;
    for (int bi = 0; bi < o.nx; bi += 3)
        for (int bj = 0; bj < o.ny; bj += 2) {
            const auto cell = [&](int i, int j) { return at.at({bi + i, bj + j}); };
            parts.push_back({cell(0, 0), cell(1, 0), cell(2, 0), cell(0, 1)});
            isL.push_back(true);
            parts.push_back({cell(1, 1), cell(2, 1)});
            isL.push_back(false);
        }
    for (const auto& part : parts)
        test::addFace(m, mergeFaces(box, part), box.owner[static_cast<std::size_t>(part[0])],
                      kNoCell);
    m.patches = {{"all", "patch", 0, m.nFaces()}};

    const FaceTriangulation t = triangulateFaces(m);
    checkAll(m, t);
    int triangulatedL = 0;
    for (std::size_t k = 0; k < parts.size(); ++k) {
        const Label f = firstMerged + static_cast<Label>(k);
        // the merged face's area is the sum of its quads'; its triangles cover that
        Vec3 sum;
        for (const Label q : parts[k])
            sum += faceGeometry(box.points, box.face(q)).area;
        Vec3 tsum;
        const FacePoints P{m, faceFan(m.points, m.face(f)).centroid};
        for (const Tri& tr : splitOf(m, t, f))
            tsum += triArea(P(tr[0]), P(tr[1]), P(tr[2]));
        EXPECT_LE(norm(tsum - sum), 1e-12 * norm(sum)) << "face " << f;
        const FaceSplit s = t.split[static_cast<std::size_t>(f)];
        if (isL[k]) {
            EXPECT_EQ(m.faceSize(f), 10);
            const Verdict star = starAboutMean(m, f);
            EXPECT_EQ(s, star == Verdict::Yes ? FaceSplit::Fan : FaceSplit::Triangulated);
            triangulatedL += s == FaceSplit::Triangulated;
        } else {
            EXPECT_EQ(m.faceSize(f), 6);
            EXPECT_EQ(s, FaceSplit::Fan) << "face " << f;
        }
    }
    EXPECT_GE(triangulatedL, 20); // of 24
}

TEST(FaceTriangulation, MixedSoupIsIndependentOfThreadCount) {
    Rng rng(10);
    PolyMesh m = emptySoup();
    for (int i = 0; i < 3000; ++i) {
        Poly2 p;
        switch (i % 6) {
        case 0:
            p = radialPolygon(rng, uniformInt(rng, 3, 12), 0.3);
            break;
        case 1:
            p = lShape(rng);
            break;
        case 2:
            p = comb(rng);
            break;
        case 3:
            p = deepStar(rng);
            break;
        case 4:
            p = spiral(rng);
            break;
        default:
            p = radialPolygon(rng, 4, 0.1);
            break;
        }
        addPolygon(m, jitter(p, rng, 1e-4), rng,
                   {uniform(rng, 0, 1) < 0.5 ? 0.0 : uniform(rng, 0, 2), i % 2 == 1});
        // cheap triangles in between: the polygons fall into many parallel chunks
        for (int k = uniformInt(rng, 0, 12); k > 0; --k)
            addPolygon(m, jitter({{0, 0}, {1, 0}, {0, 1}}, rng, 0.2), rng, {});
    }
    ASSERT_GT(m.nFaces(), 4 * 4096);
    finishSoup(m);
    const FaceTriangulation t = triangulateFaces(m);
    const auto counts = checkAll(m, t);
    for (std::size_t s = 0; s < counts.size(); ++s)
        std::printf("[ info ] %-12s %lld\n", name(static_cast<FaceSplit>(s)),
                    static_cast<long long>(counts[s]));
    FaceTriangulation serial;
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        serial = triangulateFaces(m);
    }
    EXPECT_EQ(serial.split, t.split);
    EXPECT_EQ(serial.counts, t.counts);
    EXPECT_EQ(serial.triangulatedFaces, t.triangulatedFaces);
    EXPECT_EQ(serial.triangleOffsets, t.triangleOffsets);
    EXPECT_EQ(serial.triangles, t.triangles);
}

TEST(FaceTriangulation, EmptyMesh) {
    const PolyMesh m;
    const FaceTriangulation t = triangulateFaces(m);
    EXPECT_TRUE(t.split.empty());
    EXPECT_EQ(t.triangleOffsets, std::vector<Offset>{0});
    EXPECT_TRUE(t.trianglesOf(0).empty());
}

// ---- throughput (run explicitly: --gtest_also_run_disabled_tests, Release build) -------------

namespace {

// Renumbers the points randomly: a face's points far apart in memory, as in polyDualMesh output.
// Points and face vertices in huge pages, as the readers allocate them.
PolyMesh scatterPoints(PolyMesh m, std::uint64_t seed) {
    std::vector<Label> perm(m.points.size());
    for (std::size_t i = 0; i < perm.size(); ++i)
        perm[i] = static_cast<Label>(i);
    Rng rng(seed);
    std::shuffle(perm.begin(), perm.end(), rng);
    std::vector<Vec3> pts = hugeVector<Vec3>(m.points.size());
    for (std::size_t i = 0; i < perm.size(); ++i)
        pts[static_cast<std::size_t>(perm[i])] = m.points[i];
    m.points = std::move(pts);
    std::vector<Label> fv = hugeVector<Label>(m.faceVertices.size());
    for (std::size_t k = 0; k < fv.size(); ++k)
        fv[k] = perm[static_cast<std::size_t>(m.faceVertices[k])];
    m.faceVertices = std::move(fv);
    return m;
}

// Pentagons: each quad with a point added in edge v0-v1 (its own point), nudged off the edge.
PolyMesh pentagons(const PolyMesh& box) {
    PolyMesh m;
    m.points = box.points;
    m.nCells = box.nCells;
    for (Label f = 0; f < box.nFaces(); ++f) {
        const auto v = box.face(f);
        const Vec3 a = box.points[static_cast<std::size_t>(v[0])],
                   b = box.points[static_cast<std::size_t>(v[1])],
                   c = box.points[static_cast<std::size_t>(v[2])];
        const Label mid = m.nPoints();
        m.points.push_back(0.5 * (a + b) + 0.05 * (c - b));
        test::addFace(m, {v[0], mid, v[1], v[2], v[3]}, box.owner[static_cast<std::size_t>(f)],
                      box.neighbour[static_cast<std::size_t>(f)]);
    }
    return m;
}

double bestSeconds(const std::function<void()>& run, int reps) {
    double best = 1e300;
    for (int rep = 0; rep < reps; ++rep) {
        const auto t0 = std::chrono::steady_clock::now();
        run();
        best = std::min(
            best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return best;
}

// Best of several runs, with all threads and with one (the per-core rate, less sensitive to a
// busy machine), and computeFaceGeometry on the same mesh for scale.
void timeIt(const char* label, const PolyMesh& m) {
    FaceTriangulation t;
    const double all = bestSeconds([&] { t = triangulateFaces(m); }, 7);
    double one = 0;
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        one = bestSeconds([&] { t = triangulateFaces(m); }, 5);
    }
    const double geom = bestSeconds([&] { (void)computeFaceGeometry(m); }, 3);
    const double nf = m.nFaces();
    std::printf(
        "[ time ] %-34s %9d faces: %6.1f M faces/s (%d threads), %6.1f M faces/s (1 "
        "thread); computeFaceGeometry %5.1f M faces/s; Fan %lld Triangulated %lld\n",
        label, m.nFaces(), nf / all / 1e6,
        static_cast<int>(
            tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)),
        nf / one / 1e6, nf / geom / 1e6,
        static_cast<long long>(t.counts[static_cast<std::size_t>(FaceSplit::Fan)]),
        static_cast<long long>(t.counts[static_cast<std::size_t>(FaceSplit::Triangulated)]));
}

} // namespace

TEST(FaceTriangulation, DISABLED_Throughput) {
    HexBoxOptions o;
    o.nx = o.ny = o.nz = 100;
    o.jitter = 0.2;
    const PolyMesh box = makeHexBox(o);
    timeIt("hex box 100^3 (quads)", box);
    timeIt("hex box, points scattered", scatterPoints(box, 1));
    const PolyMesh penta = scatterPoints(pentagons(box), 2);
    timeIt("pentagons, points scattered", penta);
    std::vector<Label> all(static_cast<std::size_t>(box.nFaces()));
    for (Label f = 0; f < box.nFaces(); ++f)
        all[static_cast<std::size_t>(f)] = f;
    timeIt("every face fan-split (triangles)", splitFacesIntoFans(box, all));
    // the constrained triangulation's own rate, on L shapes (6-12 vertices) and combs (12-24)
    Rng rng(12);
    PolyMesh nonStar = emptySoup();
    for (int i = 0; i < 20000; ++i)
        addPolygon(nonStar, jitter(i % 2 == 0 ? lShape(rng) : comb(rng), rng, 1e-4), rng, {});
    finishSoup(nonStar);
    timeIt("L shapes and combs (CGAL)", nonStar);
}
