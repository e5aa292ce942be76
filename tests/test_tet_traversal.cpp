// The classic tetrahedral ray caster (render's TetScene, TetTraversal, TetRenderer), the baseline
// TSFSL is compared with, against closed forms: on boxes split into Kuhn tets (built here, six
// per cube) the length of random, axis-aligned, in-plane, through-vertex and along-edge rays is
// the box's chord to 1e-12 of its diagonal, no ray is lost, no tet visited twice, the segments
// follow each other without gap or overlap and their weights give the points they claim; an
// L-shaped and a two-box domain give the analytic sums; a constant cell field renders
// 1 - exp(-sigma L); a linear point field with a linear opacity ramp renders the exact integral;
// the images of renderTetFrame and renderFrame on the same tet mesh (written as a .tsfsl) agree;
// and bad input is refused.
#include "support/HardCaseMeshes.hpp"
#include "tsfsl/builder/TsfslBuilder.hpp"
#include "tsfsl/render/ImageCompare.hpp"
#include "tsfsl/render/Renderer.hpp"
#include "tsfsl/render/Scene.hpp"
#include "tsfsl/render/TetRenderer.hpp"
#include "tsfsl/render/TetScene.hpp"
#include "tsfsl/render/TetTraversal.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <gtest/gtest.h>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace tsfsl::render {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- meshes ------------------------------------------------------------------------------------

struct Tets {
    std::vector<Vec3> points;
    std::vector<std::array<std::uint32_t, 4>> tets;
};

double orientation(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    return dot(cross(b - a, c - a), d - a);
}

// Kuhn's six tets per cube of the grid xs x ys x zs (each has the cube's main diagonal as an edge;
// the cubes conform), positively oriented, appended to `m` with points of their own: two grids
// are two disconnected solids. keep(i, j, k) says which cubes are meshed.
void addKuhnGrid(Tets& m, const std::vector<double>& xs, const std::vector<double>& ys,
                 const std::vector<double>& zs,
                 const std::function<bool(int, int, int)>& keep = nullptr) {
    const int nx = int(xs.size()) - 1, ny = int(ys.size()) - 1, nz = int(zs.size()) - 1;
    const auto base = std::uint32_t(m.points.size());
    for (int k = 0; k <= nz; ++k)
        for (int j = 0; j <= ny; ++j)
            for (int i = 0; i <= nx; ++i)
                m.points.push_back({xs[std::size_t(i)], ys[std::size_t(j)], zs[std::size_t(k)]});
    auto id = [&](const int(&c)[3]) {
        return base + std::uint32_t(c[0] + (nx + 1) * (c[1] + (ny + 1) * c[2]));
    };
    const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                if (keep && !keep(i, j, k)) continue;
                for (const auto& p : perms) {
                    int c[3] = {i, j, k};
                    std::array<std::uint32_t, 4> t{};
                    t[0] = id(c);
                    for (int s = 0; s < 3; ++s) {
                        ++c[p[s]];
                        t[std::size_t(s) + 1] = id(c);
                    }
                    if (orientation(m.points[t[0]], m.points[t[1]], m.points[t[2]],
                                    m.points[t[3]]) < 0)
                        std::swap(t[1], t[2]);
                    m.tets.push_back(t);
                }
            }
}

std::vector<double> coords(int n, double lo, double hi) {
    return test::hard::uniformCoords(n, lo, hi);
}

// The box of the tests: 8 x 8 x 4 cubes of side 1/4 (dyadic: rays exactly through its vertices).
const Vec3 kLo{-1, 0, 0.5}, kHi{1, 2, 1.5};
Tets kuhnBox() {
    Tets m;
    addKuhnGrid(m, coords(8, kLo.x, kHi.x), coords(8, kLo.y, kHi.y), coords(4, kLo.z, kHi.z));
    return m;
}

TetScene sceneOf(const Tets& m, std::vector<TetField> fields = {}) {
    return TetScene(m.points, m.tets, std::move(fields));
}

// ---- closed forms -----------------------------------------------------------------------------

// The parameter interval of the line o + t d inside the closed box [lo, hi] (empty: t0 > t1).
std::pair<double, double> boxInterval(const Vec3& lo, const Vec3& hi, const Vec3& o,
                                      const Vec3& d) {
    double t0 = -kInf, t1 = kInf;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0) {
            if (o[a] < lo[a] || o[a] > hi[a]) return {1, 0};
            continue;
        }
        double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta), t1 = std::min(t1, tb);
    }
    return {t0, t1};
}

// The box's chord of the ray (|d| = 1) within [tMin, tMax].
double boxChord(const Vec3& lo, const Vec3& hi, const Ray& r) {
    const auto [t0, t1] = boxInterval(lo, hi, r.origin, r.direction);
    return std::max(0.0, std::min(t1, r.tMax) - std::max(t0, r.tMin));
}

// ---- rays -------------------------------------------------------------------------------------

Vec3 unit(const Vec3& v) {
    return v / norm(v);
}

class Rays {
public:
    Rays(const Vec3& lo, const Vec3& hi, std::uint64_t seed)
        : lo_(lo), hi_(hi), rng_(seed), diag_(norm(hi - lo)) {}

    double uniform(double a, double b) {
        return std::uniform_real_distribution<double>(a, b)(rng_);
    }
    Vec3 direction() {
        std::normal_distribution<double> g;
        return unit({g(rng_), g(rng_), g(rng_)});
    }
    Vec3 inside() { return {uniform(lo_.x, hi_.x), uniform(lo_.y, hi_.y), uniform(lo_.z, hi_.z)}; }
    // From outside toward a random point of the box.
    Ray random() {
        const Vec3 target = inside();
        const Vec3 o = 0.5 * (lo_ + hi_) + (diag_ * uniform(0.8, 1.5)) * direction();
        return {o, unit(target - o)};
    }
    // The line through p along d, from outside the box: o = p - s e for a dyadic s and e = d up
    // to scale, so that the line contains p exactly whenever d's equal or zero components stay
    // so (axis, face- and cube-diagonal directions).
    Ray through(const Vec3& p, const Vec3& d) const {
        const Vec3 e = d / std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
        return {p - (4 * std::exp2(std::ceil(std::log2(diag_)))) * e, unit(d)};
    }

private:
    Vec3 lo_, hi_;
    std::mt19937_64 rng_;
    double diag_;
};

// Random rays, and the degenerate ones of the Kuhn box's grid of spacing h on [lo, hi]: along
// interior grid lines (through vertices, along edges) both ways, axis-aligned in interior grid
// planes (along faces), along cube diagonals through grid vertices (the edges six tets share),
// along face diagonals in grid planes, and through grid vertices in random directions.
std::vector<Ray> kuhnBoxRays(const Vec3& lo, const Vec3& hi, double h, std::size_t nRandom,
                             std::uint64_t seed) {
    Rays maker(lo, hi, seed);
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < nRandom; ++i)
        rays.push_back(maker.random());
    const int n[3] = {int(std::lround((hi.x - lo.x) / h)), int(std::lround((hi.y - lo.y) / h)),
                      int(std::lround((hi.z - lo.z) / h))};
    auto gridPoint = [&](int i, int j, int k) {
        return Vec3{lo.x + i * h, lo.y + j * h, lo.z + k * h};
    };
    std::mt19937_64 rng(seed + 1);
    auto pick = [&](int m) { return std::uniform_int_distribution<int>(0, m)(rng); };
    for (int a = 0; a < 3; ++a) { // grid lines along axis a, interior in the other two
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        for (int ib = 1; ib < n[b]; ++ib)
            for (int ic = 1; ic < n[c]; ++ic)
                for (const double sign : {1.0, -1.0}) {
                    int idx[3] = {0, 0, 0};
                    idx[b] = ib, idx[c] = ic;
                    Vec3 d;
                    (a == 0 ? d.x : a == 1 ? d.y : d.z) = sign;
                    rays.push_back(maker.through(gridPoint(idx[0], idx[1], idx[2]), d));
                }
    }
    for (int i = 0; i < 400; ++i) { // in an interior grid plane of axis b, along axis a
        const int a = pick(2), b = (a + 1 + pick(1)) % 3;
        Vec3 p = maker.inside(), d;
        const double v = (b == 0 ? lo.x : b == 1 ? lo.y : lo.z) + (1 + pick(n[b] - 2)) * h;
        (b == 0 ? p.x : b == 1 ? p.y : p.z) = v;
        (a == 0 ? d.x : a == 1 ? d.y : d.z) = pick(1) ? 1 : -1;
        rays.push_back(maker.through(p, d));
    }
    for (int i = 0; i < 400; ++i) { // cube diagonals, and face diagonals in interior grid planes
        int idx[3] = {pick(n[0]), pick(n[1]), pick(n[2])};
        double d[3] = {pick(1) ? 1.0 : -1.0, pick(1) ? 1.0 : -1.0, pick(1) ? 1.0 : -1.0};
        if (i % 2) {
            const int a = pick(2);
            d[a] = 0;
            idx[a] = 1 + pick(n[a] - 2);
        }
        rays.push_back(maker.through(gridPoint(idx[0], idx[1], idx[2]), {d[0], d[1], d[2]}));
    }
    for (int i = 0; i < 400; ++i) // through interior grid vertices, random directions
        rays.push_back(
            maker.through(gridPoint(1 + pick(n[0] - 2), 1 + pick(n[1] - 2), 1 + pick(n[2] - 2)),
                          maker.direction()));
    return rays;
}

// ---- the per-ray checks ------------------------------------------------------------------------

struct RayCheck {
    std::size_t rays = 0, lost = 0, lengthFailures = 0, revisits = 0, stepFailures = 0, gaps = 0,
                weightFailures = 0, statsMismatches = 0;
    double maxAbsErr = 0, maxRelErr = 0; // |L - L*| / D, and / L* where L* > 1e-3 D
    std::uint64_t steps = 0;

    void expectClean(const std::string& what) const {
        EXPECT_GT(rays, 0u) << what;
        EXPECT_EQ(lost, 0u) << what;
        EXPECT_EQ(lengthFailures, 0u) << what << ": max |L - L*| / D " << maxAbsErr;
        EXPECT_EQ(revisits, 0u) << what;
        EXPECT_EQ(stepFailures, 0u) << what;
        EXPECT_EQ(gaps, 0u) << what;
        EXPECT_EQ(weightFailures, 0u) << what;
        EXPECT_EQ(statsMismatches, 0u) << what;
        std::printf("[tet traversal] %s: %zu rays, %zu lost, max |L-L*|/D %.3g, max |L-L*|/L* "
                    "%.3g, mean steps %.2f\n",
                    what.c_str(), rays, lost, maxAbsErr, maxRelErr,
                    double(steps) / double(std::max<std::size_t>(rays, 1)));
    }
};

// Traces `ray` with and without a visitor and checks it against `exact` (its length inside the
// domain, whose inside intervals are `inside`): the length to tol * D; no tet twice; steps at
// most the tets whose box the line meets; segments front to back, each starting where the last
// ended unless the domain is absent between them; weights non-negative, summing to 1, at the
// points o + t d.
void checkRay(const Tets& m, const TetScene& scene, const Ray& ray, double exact,
              const std::vector<std::pair<double, double>>& inside, double tol, RayCheck& out) {
    const double diag = scene.scale();
    std::vector<TetSegment> segs;
    const TetRayStats st = traceTetRay(scene, ray, [&](const TetSegment& s) {
        segs.push_back(s);
        return true;
    });
    const TetRayStats plain = traceTetRay(scene, ray);
    ++out.rays;
    out.steps += st.steps;
    out.lost += st.lost || st.lostEvents > 0;
    const double err = std::fabs(st.length - exact);
    out.maxAbsErr = std::max(out.maxAbsErr, err / diag);
    if (exact > 1e-3 * diag) out.maxRelErr = std::max(out.maxRelErr, err / exact);
    if (!(err <= tol * diag)) ++out.lengthFailures;
    if (plain.length != st.length || plain.steps != st.steps || plain.cells != st.cells ||
        st.cells != segs.size())
        ++out.statsMismatches;

    std::set<std::uint32_t> seen;
    double sum = 0, last = -kInf;
    bool gap = false, weights = false;
    for (const TetSegment& s : segs) {
        if (!seen.insert(s.tet).second) ++out.revisits;
        sum += s.t1 - s.t0;
        if (!(s.t0 < s.t1)) gap = true;
        if (std::isfinite(last) && s.t0 != last) {
            // a jump: only over a part of the line outside the domain
            double missed = 0;
            for (const auto& [a, b] : inside)
                missed += std::max(0.0, std::min(b, s.t0) - std::max(a, last));
            if (s.t0 < last || missed > tol * diag) gap = true;
        }
        last = s.t1;
        const auto& tet = scene.tet(s.tet);
        for (const auto& [w, t] :
             {std::pair{s.entryWeights, s.t0}, std::pair{s.exitWeights, s.t1}}) {
            double ws = 0;
            Vec3 p;
            for (int k = 0; k < 4; ++k) {
                weights |= !(w[std::size_t(k)] >= 0);
                ws += w[std::size_t(k)];
                p += w[std::size_t(k)] * m.points[tet[std::size_t(k)]];
            }
            weights |= !(std::fabs(ws - 1) <= 1e-12);
            weights |= !(norm(p - (ray.origin + t * ray.direction)) <= 1e-9 * diag);
        }
    }
    if (std::fabs(sum - st.length) > 1e-12 * diag) ++out.statsMismatches;
    out.gaps += gap;
    out.weightFailures += weights;
    // the bound: tets whose box (padded by rounding) the line meets
    if (st.steps > seen.size()) {
        std::uint64_t met = 0;
        for (const auto& t : m.tets) {
            Vec3 lo{kInf, kInf, kInf}, hi{-kInf, -kInf, -kInf};
            for (const std::uint32_t v : t)
                lo = min(lo, m.points[v]), hi = max(hi, m.points[v]);
            const Vec3 pad{1e-9 * diag, 1e-9 * diag, 1e-9 * diag};
            const auto [t0, t1] = boxInterval(lo - pad, hi + pad, ray.origin, ray.direction);
            met += t0 <= t1;
        }
        if (st.steps > met) ++out.stepFailures;
    }
}

// ---- the tests --------------------------------------------------------------------------------

TEST(TetScene, NeighboursBoundaryAndBytes) {
    const Tets m = kuhnBox();
    const TetScene scene =
        sceneOf(m, {{"c", format::Centring::Cell, std::vector<float>(m.tets.size(), 1.0f)}});
    ASSERT_EQ(scene.tetCount(), 8u * 8 * 4 * 6);
    std::size_t boundary = 0;
    for (std::uint32_t t = 0; t < scene.tetCount(); ++t)
        for (int k = 0; k < 4; ++k) {
            const std::uint32_t n = scene.neighbours(t)[std::size_t(k)];
            if (n == TetScene::kBoundary) {
                ++boundary;
                continue;
            }
            // across the face opposite vertex k: the neighbour shares exactly that face and has
            // this tet as its neighbour across it
            const auto& a = scene.tet(t);
            const auto& b = scene.tet(n);
            int shared = 0, back = 0;
            for (int i = 0; i < 4; ++i) {
                const bool inB = std::find(b.begin(), b.end(), a[std::size_t(i)]) != b.end();
                shared += inB;
                if (i == k) {
                    EXPECT_FALSE(inB);
                }
            }
            EXPECT_EQ(shared, 3);
            for (int i = 0; i < 4; ++i)
                back += scene.neighbours(n)[std::size_t(i)] == t;
            EXPECT_EQ(back, 1);
        }
    // two triangles per boundary square
    EXPECT_EQ(boundary, 4u * (8 * 8 + 8 * 4 + 4 * 8));
    EXPECT_EQ(scene.boundaryFaces().size(), boundary);
    EXPECT_EQ(scene.lo(), kLo);
    EXPECT_EQ(scene.hi(), kHi);
    EXPECT_EQ(scene.standardBytes(), m.points.size() * 24 + m.tets.size() * (32 + 4));
    EXPECT_GT(scene.preparedBytes(), m.points.size() * 24 + m.tets.size() * (32 + 4));
}

TEST(TetTraversal, KuhnBoxChordsExact) {
    const Tets m = kuhnBox();
    const TetScene scene = sceneOf(m);
    RayCheck check;
    for (const Ray& r : kuhnBoxRays(kLo, kHi, 0.25, 20000, 1)) {
        const auto [t0, t1] = boxInterval(kLo, kHi, r.origin, r.direction);
        checkRay(m, scene, r, boxChord(kLo, kHi, r), {{t0, t1}}, 1e-12, check);
    }
    check.expectClean("Kuhn box");
}

// A ray that starts inside, or ends inside, counts only its part in [tMin, tMax]; a visitor that
// returns false stops the ray.
TEST(TetTraversal, HonoursTMinTMaxAndStops) {
    const Tets m = kuhnBox();
    const TetScene scene = sceneOf(m);
    Rays maker(kLo, kHi, 2);
    for (int i = 0; i < 2000; ++i) {
        Ray r{maker.inside(), maker.direction()};
        if (i % 2) r.tMin = -0.3, r.tMax = 0.4;
        const TetRayStats st = traceTetRay(scene, r);
        EXPECT_FALSE(st.lost);
        EXPECT_NEAR(st.length, boxChord(kLo, kHi, r), 1e-12);
    }
    Ray r = maker.random();
    int calls = 0;
    const TetRayStats st = traceTetRay(scene, r, [&](const TetSegment&) { return ++calls < 3; });
    EXPECT_EQ(calls, 3);
    EXPECT_EQ(st.cells, 3u);
}

// A mesh 10^6 away from the origin keeps its precision (positions relative to a local origin).
TEST(TetTraversal, TranslatedBy1e6KeepsPrecision) {
    Tets m = kuhnBox();
    const Vec3 by{1e6, -1e6, 1e6};
    for (Vec3& p : m.points)
        p += by; // exact: dyadic coordinates
    const TetScene scene = sceneOf(m);
    RayCheck check;
    Rays maker(kLo + by, kHi + by, 3);
    for (int i = 0; i < 5000; ++i) {
        const Ray r = maker.random();
        const auto [t0, t1] = boxInterval(kLo + by, kHi + by, r.origin, r.direction);
        checkRay(m, scene, r, boxChord(kLo + by, kHi + by, r), {{t0, t1}}, 1e-9, check);
    }
    check.expectClean("Kuhn box + 1e6");
}

// Non-convex and disconnected domains: the BVH finds each re-entry.
TEST(TetTraversal, LShapedAndTwoBoxesGiveTheAnalyticSums) {
    // [0,1]^3 without [0.5,1] x [0.5,1] x [0,1]
    const Vec3 lo{0, 0, 0}, hi{1, 1, 1}, notchLo{0.5, 0.5, 0};
    Tets l;
    addKuhnGrid(l, coords(4, 0, 1), coords(4, 0, 1), coords(4, 0, 1),
                [](int i, int j, int) { return i < 2 || j < 2; });
    const TetScene lScene = sceneOf(l);
    // and a second box [2,3] x [0,1.5] x [0.25,1] of other cubes
    const Vec3 bLo{2, 0, 0.25}, bHi{3, 1.5, 1};
    Tets two;
    addKuhnGrid(two, coords(4, 0, 1), coords(4, 0, 1), coords(4, 0, 1));
    addKuhnGrid(two, coords(4, bLo.x, bHi.x), coords(6, bLo.y, bHi.y), coords(3, bLo.z, bHi.z));
    const TetScene twoScene = sceneOf(two);

    std::vector<Ray> lRays = kuhnBoxRays(lo, hi, 0.25, 20000, 4);
    Rays maker(lo, hi, 5);
    for (int i = 0; i < 2000; ++i) { // through the reflex edge x = y = 0.5
        const Vec3 p{0.5, 0.5, maker.uniform(0.05, 0.95)};
        lRays.push_back(maker.through(
            p, {maker.uniform(-1, 1), maker.uniform(-1, 1), i % 2 ? 0.0 : maker.uniform(-1, 1)}));
    }
    RayCheck lCheck;
    for (const Ray& r : lRays) {
        // (in the plane of a notch face: the chord is not defined)
        if ((r.direction.x == 0 && r.origin.x == 0.5) || (r.direction.y == 0 && r.origin.y == 0.5))
            continue;
        // the notch's chord off the box's: the segments may jump over the notch only
        const auto [t0, t1] = boxInterval(lo, hi, r.origin, r.direction);
        const auto [n0, n1] = boxInterval(notchLo, hi, r.origin, r.direction);
        std::vector<std::pair<double, double>> inside{{t0, t1}};
        if (n0 <= n1) inside = {{t0, n0}, {n1, t1}};
        checkRay(l, lScene, r, boxChord(lo, hi, r) - boxChord(notchLo, hi, r), inside, 1e-12,
                 lCheck);
    }
    lCheck.expectClean("L-shaped");

    RayCheck twoCheck;
    Rays both(lo, bHi, 6);
    std::vector<Ray> twoRays;
    for (int i = 0; i < 20000; ++i)
        twoRays.push_back(both.random());
    for (int i = 0; i < 1000; ++i) // along x through both
        twoRays.push_back(both.through({0, both.uniform(0.3, 0.9), both.uniform(0.3, 0.9)},
                                       {i % 2 ? 1.0 : -1.0, 0, 0}));
    for (const Ray& r : twoRays) {
        const auto a = boxInterval(lo, hi, r.origin, r.direction);
        const auto b = boxInterval(bLo, bHi, r.origin, r.direction);
        checkRay(two, twoScene, r, boxChord(lo, hi, r) + boxChord(bLo, bHi, r), {a, b}, 1e-12,
                 twoCheck);
    }
    twoCheck.expectClean("two boxes");
}

// A white, opacity-only transfer function: sigma = density * the linear ramp over [lo, hi].
TransferFunction opacityRamp(double lo, double hi, double density) {
    return TransferFunction({{0, {1, 1, 1}}, {1, {1, 1, 1}}}, {{0, 0}, {1, 1}}, lo, hi, density);
}

RenderResult renderTets(const TetScene& scene, RenderOptions o, RenderMode mode, Projection p,
                        const Vec3& lo, const Vec3& hi) {
    ViewSpec v;
    v.width = 96, v.height = 72, v.projection = p, v.azimuth = 37, v.elevation = 23;
    o.mode = mode;
    return renderTetFrame(scene, makeCamera(v, lo, hi), o);
}

// Cell sampling of a constant field: 1 - exp(-sigma L) per pixel, on the L-shaped domain.
TEST(TetRenderer, ConstantCellFieldGivesTheAnalyticOpacity) {
    Tets l;
    addKuhnGrid(l, coords(4, 0, 1), coords(4, 0, 1), coords(4, 0, 1),
                [](int i, int j, int) { return i < 2 || j < 2; });
    const TetScene scene =
        sceneOf(l, {{"one", format::Centring::Cell, std::vector<float>(l.tets.size(), 1.0f)}});
    const double density = 1.7;
    const TransferFunction tf = opacityRamp(0, 1, density); // value 1: sigma = density
    RenderOptions o;
    o.sampling = Sampling::Cell;
    o.transfer = &tf;
    o.terminationOpacity = 2; // the closed form is for the whole ray
    for (const Projection p : {Projection::Orthographic, Projection::Perspective}) {
        const RenderResult color =
            renderTets(scene, o, RenderMode::Color, p, scene.lo(), scene.hi());
        const RenderResult thick =
            renderTets(scene, o, RenderMode::Thickness, p, scene.lo(), scene.hi());
        EXPECT_EQ(color.stats.raysLost, 0u);
        EXPECT_EQ(color.stats.raysEntered, thick.stats.raysEntered);
        double worst = 0;
        for (std::size_t i = 0; i < thick.image.pixels.size(); ++i)
            for (std::size_t c = 0; c < 3; ++c)
                worst = std::max(
                    worst, std::fabs(color.image.pixels[3 * i + c] -
                                     (1 - std::exp(-density * double(thick.image.pixels[i])))));
        EXPECT_GT(thick.stats.raysEntered, 2000u);
        EXPECT_LT(worst, 2e-6); // float32 pixels
    }
}

// A linear point field f = a.x + b with a linear opacity ramp and Linear sampling: sigma is linear
// along the ray, so each piece's alpha is exact and the opacity is 1 - exp(-density * the integral
// of the ramp over the chord), the chord's end values averaged times its length.
TEST(TetRenderer, LinearPointFieldGivesTheExactIntegral) {
    const Tets m = kuhnBox();
    const Vec3 a{0.5, 0.25, -1};
    const double b = 2.125;
    auto f = [&](const Vec3& p) { return dot(a, p) + b; };
    std::vector<float> values;
    for (const Vec3& p : m.points)
        values.push_back(float(f(p))); // exact: dyadic
    const TetScene scene = sceneOf(m, {{"f", format::Centring::Point, values}});
    const double lo = -1, hi = 4, density = 0.8; // f in [0.125, 3.125]: inside the window
    const TransferFunction tf = opacityRamp(lo, hi, density);
    RenderOptions o;
    o.sampling = Sampling::Linear;
    o.transfer = &tf;
    o.terminationOpacity = 2;
    for (const Projection p : {Projection::Orthographic, Projection::Perspective}) {
        ViewSpec v;
        v.width = 96, v.height = 72, v.projection = p, v.azimuth = 37, v.elevation = 23;
        const Camera cam = makeCamera(v, scene.lo(), scene.hi());
        o.mode = RenderMode::Color;
        const RenderResult img = renderTetFrame(scene, cam, o);
        double worst = 0;
        int covered = 0;
        for (int py = 0; py < cam.height; ++py)
            for (int px = 0; px < cam.width; ++px) {
                const Ray r = cam.primaryRay(px, py);
                auto [t0, t1] = boxInterval(kLo, kHi, r.origin, r.direction);
                t0 = std::max(t0, r.tMin);
                double integral = 0;
                if (t1 > t0) {
                    auto ramp = [&](double t) {
                        return (f(r.origin + t * r.direction) - lo) / (hi - lo);
                    };
                    integral = 0.5 * (ramp(t0) + ramp(t1)) * (t1 - t0);
                    ++covered;
                }
                const double expected = -std::expm1(-density * integral);
                const std::size_t at = 3 * (std::size_t(py) * std::size_t(cam.width) + px);
                for (std::size_t c = 0; c < 3; ++c)
                    worst = std::max(worst, std::fabs(img.image.pixels[at + c] - expected));
            }
        EXPECT_GT(covered, 2000);
        EXPECT_EQ(std::uint64_t(covered), img.stats.raysEntered);
        EXPECT_LT(worst, 2e-6) << (p == Projection::Orthographic ? "orthographic" : "perspective");
    }
}

// ---- against the TSFSL renderer on the same tet mesh ---------------------------------------

// The tets of a tet-only mesh, cell c as tet c, positively oriented, with its fields.
TetScene tetSceneOf(const PolyMesh& mesh) {
    std::vector<std::array<std::uint32_t, 4>> tets(std::size_t(mesh.nCells));
    std::vector<int> n(std::size_t(mesh.nCells), 0);
    for (Label f = 0; f < mesh.nFaces(); ++f)
        for (const Label c : {mesh.owner[std::size_t(f)], mesh.neighbour[std::size_t(f)]}) {
            if (c == kNoCell) continue;
            for (const Label v : mesh.face(f)) {
                auto& t = tets[std::size_t(c)];
                int& k = n[std::size_t(c)];
                if (std::find(t.begin(), t.begin() + k, std::uint32_t(v)) == t.begin() + k) {
                    EXPECT_LT(k, 4);
                    if (k < 4) t[std::size_t(k++)] = std::uint32_t(v);
                }
            }
        }
    for (auto& t : tets) {
        const auto& p = mesh.points;
        if (orientation(p[t[0]], p[t[1]], p[t[2]], p[t[3]]) < 0) std::swap(t[1], t[2]);
    }
    std::vector<TetField> fields;
    for (const Field& fl : mesh.fields) {
        if (fl.components != 1) continue;
        TetField tf{fl.name,
                    fl.centring == FieldCentring::Cell ? format::Centring::Cell
                                                       : format::Centring::Point,
                    {}};
        for (const double v : fl.values)
            tf.values.push_back(float(v));
        fields.push_back(std::move(tf));
    }
    return TetScene(mesh.points, tets, std::move(fields));
}

std::size_t fieldIndex(std::span<const format::FieldInfo> fields, const std::string& name) {
    for (std::size_t i = 0; i < fields.size(); ++i)
        if (fields[i].name == name) return i;
    ADD_FAILURE() << "no field " << name;
    return 0;
}

TEST(TetRenderer, MatchesRenderFrameOnTheSameTetMesh) {
    // graded, on a box whose corners float32 does not hold
    PolyMesh mesh = test::hard::tetGrid(test::hard::gradedCoords(5, 3, 0.1, 1.37),
                                        test::hard::gradedCoords(4, 2, -0.3, 0.9),
                                        test::hard::gradedCoords(6, 1.5, 0.05, 0.8));
    mesh.fields.clear();
    Field q{"q", FieldCentring::Point, 1, {}};
    for (const Vec3& p : mesh.points)
        q.values.push_back(p.x * p.x + 0.5 * p.y - p.z * p.y);
    Field cell{"cell", FieldCentring::Cell, 1, {}};
    for (Label i = 0; i < mesh.nCells; ++i)
        cell.values.push_back(0.2 + 0.6 * double((i * 7919) % 101) / 100);
    mesh.fields = {q, cell};
    const TetScene tets = tetSceneOf(mesh);
    const TransferFunction tf = TransferFunction::fromColormap("viridis", -0.5, 1.5, 3);
    for (const std::int64_t maxBrickCells : {std::int64_t(1) << 20, std::int64_t(200)}) {
        TsfslBuildOptions bo;
        bo.maxBrickCells = maxBrickCells;
        const format::TsfslFile file = buildTsfslFile(mesh, bo);
        const Scene scene(file);
        for (const Projection p : {Projection::Orthographic, Projection::Perspective})
            for (const auto& [name, sampling] : {std::pair{std::string("q"), Sampling::Linear},
                                                 std::pair{std::string("cell"), Sampling::Cell}}) {
                ViewSpec v;
                v.width = 128, v.height = 96, v.projection = p, v.azimuth = 37, v.elevation = 23;
                const Camera cam = makeCamera(v, scene.lo(), scene.hi());
                RenderOptions o;
                o.sampling = sampling;
                o.transfer = &tf;
                o.field = fieldIndex(file.fields, name);
                const RenderResult ts = renderFrame(scene, cam, o);
                o.field = fieldIndex(tets.fieldInfos(), name);
                const RenderResult tt = renderTetFrame(tets, cam, o);
                const ImageDifference d = compareImages(ts.image, tt.image);
                o.mode = RenderMode::Thickness;
                const ImageDifference dl = compareImages(renderFrame(scene, cam, o).image,
                                                         renderTetFrame(tets, cam, o).image);
                std::printf("[tet vs tsfsl] %zu brick(s), %s, %s sampling: RMSE %.3g, max %.3g; "
                            "thickness RMSE %.3g, max %.3g; rays entered %llu / %llu, steps "
                            "%llu / %llu\n",
                            file.bricks.size(),
                            p == Projection::Orthographic ? "orthographic" : "perspective",
                            std::string(samplingName(sampling)).c_str(), d.rmseAll, d.maxAbsAll,
                            dl.rmseAll, dl.maxAbsAll, (unsigned long long)ts.stats.raysEntered,
                            (unsigned long long)tt.stats.raysEntered,
                            (unsigned long long)ts.stats.steps, (unsigned long long)tt.stats.steps);
                EXPECT_EQ(tt.stats.raysLost, 0u);
                EXPECT_EQ(ts.stats.raysEntered, tt.stats.raysEntered);
                EXPECT_GT(tt.stats.raysEntered, 3000u);
                // float32 positions in the .tsfsl; in several bricks, the straddling tets are
                // composited in one piece per brick
                EXPECT_LT(d.rmseAll, 1e-5);
                EXPECT_LT(dl.rmseAll, 1e-5);
            }
    }
}

// ---- bad input -----------------------------------------------------------------------------

void expectRefusal(const std::function<void()>& make, const std::string& naming) {
    try {
        make();
        ADD_FAILURE() << "no error, expected one naming '" << naming << "'";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(naming), std::string::npos) << e.what();
    }
}

TEST(TetScene, RefusesBadInput) {
    const Tets good = kuhnBox();
    {
        Tets m = good;
        m.tets[17][2] = std::uint32_t(m.points.size());
        expectRefusal([&] { (void)sceneOf(m); }, "tet 17 ");
        m.tets[17][2] = m.tets[17][0];
        expectRefusal([&] { (void)sceneOf(m); }, "tet 17 ");
    }
    {
        Tets m = good;
        m.points[5].y = std::nan("");
        expectRefusal([&] { (void)sceneOf(m); }, "not finite");
    }
    expectRefusal(
        [&] {
            (void)sceneOf(
                good, {{"c", format::Centring::Cell, std::vector<float>(good.tets.size() - 1)}});
        },
        "'c'");
    expectRefusal(
        [&] {
            (void)sceneOf(good,
                          {{"p", format::Centring::Point, std::vector<float>(good.tets.size())}});
        },
        "'p'");
    {
        // a third tet on an inside face (face 0 of tet 0 lies in the grid plane x = -0.75): its
        // apex across the face from tet 0's
        Tets m = good;
        const auto t = m.tets[0];
        const Vec3 centre = (m.points[t[1]] + m.points[t[2]] + m.points[t[3]]) / 3;
        m.points.push_back(centre + (centre - m.points[t[0]]) * 0.5);
        std::array<std::uint32_t, 4> extra{std::uint32_t(m.points.size() - 1), t[1], t[2], t[3]};
        if (orientation(m.points[extra[0]], m.points[extra[1]], m.points[extra[2]],
                        m.points[extra[3]]) < 0)
            std::swap(extra[1], extra[2]);
        m.tets.push_back(extra);
        expectRefusal([&] { (void)sceneOf(m); }, std::to_string(m.tets.size() - 1) + " (more");
    }
    {
        // a second tet on the inner side of a boundary face: its apex inside the face's tet
        Tets m = good;
        const std::uint32_t face = sceneOf(good).boundaryFaces()[0];
        const auto t = m.tets[face / 4];
        Vec3 centroid;
        for (const std::uint32_t v : t)
            centroid += 0.25 * m.points[v];
        m.points.push_back(centroid);
        std::array<std::uint32_t, 4> extra{std::uint32_t(m.points.size() - 1), 0, 0, 0};
        for (int c = 0, k = 1; c < 4; ++c)
            if (c != int(face % 4)) extra[std::size_t(k++)] = t[std::size_t(c)];
        if (orientation(m.points[extra[0]], m.points[extra[1]], m.points[extra[2]],
                        m.points[extra[3]]) < 0)
            std::swap(extra[1], extra[2]);
        m.tets.push_back(extra);
        expectRefusal([&] { (void)sceneOf(m); }, "same side");
        // the same tet twice
        Tets twice = good;
        twice.tets.push_back(twice.tets[3]);
        expectRefusal([&] { (void)sceneOf(twice); }, std::to_string(twice.tets.size() - 1));
    }
    // renderTetFrame's option checks are renderFrame's
    const TetScene scene = sceneOf(
        good, {{"c", format::Centring::Cell, std::vector<float>(good.tets.size(), 1.0f)},
               {"p", format::Centring::Point, std::vector<float>(good.points.size(), 1.0f)}});
    const Camera cam = makeCamera(ViewSpec{}, scene.lo(), scene.hi());
    const TransferFunction tf = opacityRamp(0, 1, 1);
    RenderOptions o;
    o.transfer = &tf;
    o.sampling = Sampling::Linear;
    o.field = 0;
    EXPECT_THROW((void)renderTetFrame(scene, cam, o), std::invalid_argument);
    o.sampling = Sampling::Cell;
    o.field = 1;
    EXPECT_THROW((void)renderTetFrame(scene, cam, o), std::invalid_argument);
    o.field = 2;
    EXPECT_THROW((void)renderTetFrame(scene, cam, o), std::invalid_argument);
    o.field = 0;
    o.transfer = nullptr;
    EXPECT_THROW((void)renderTetFrame(scene, cam, o), std::invalid_argument);
}

} // namespace
} // namespace tsfsl::render
