#include "tsfsl/render/TetTraversal.hpp"

#include "RayFaceIntersection.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

// The exit test (Marmitt and Slusallek, EuroVis 2006; Platis and Theoharis, "Fast ray-tetrahedron
// intersection using Plücker coordinates", JGT 2003): the ray leaves a tet by the face it passes
// on the inner side of all three edges, which the signs of the edges' products with the ray
// decide, with no ray parameter compared. Here the products are the 2D edge functions of Woop,
// Benthin and Wald's watertight test (RayFaceIntersection.hpp: the vertices sheared into the frame
// where the ray is the z axis, crossTriangle's U, V, W), which are Plücker products in that frame.
// Each edge's function is computed once per ray, in one canonical vertex order (the smaller point
// id first) and negated for the other, and its sign is exact for the sheared coordinates as they
// are rounded; a ray exactly on an edge's line is moved off it by symbolic perturbation. The signs
// are then those of one real configuration (points in the plane and the ray's point in general
// position), in which the four faces of a tet cover the ray's point exactly twice, once each way,
// or not at all: the face a tet is entered by is its only one facing the ray, the exit is unique,
// and the walk can neither be lost nor come back to a tet. The ray setup tests boundary faces the
// same way, so it agrees with the walk on every face; entries are used in the order of their
// crossings, each once (a plane is crossed once). Only the ray parameters are rounded: a face seen
// edge-on gets its crossing from the tet's other faces (exitCrossing).

namespace tsfsl::render {

namespace {

using detail::RayFrame;
using detail::Sheared;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Shewchuk's error-free sum and difference ("Adaptive precision floating-point arithmetic and fast
// robust geometric predicates", DCG 1997): x + y == a + b (a - b) exactly, round to nearest and
// no fused multiply-add (render/ is compiled with -ffp-contract=off).
inline void twoSum(double a, double b, double& x, double& y) {
    x = a + b;
    const double bv = x - a, av = x - bv;
    y = (a - av) + (b - bv);
}
inline void twoDiff(double a, double b, double& x, double& y) {
    x = a - b;
    const double bv = a - x, av = x + bv;
    y = (a - av) + (bv - b);
}

// The sign of E exactly when the filter cannot tell: l + le and r + re are the two products
// exactly (fma rounds once), (l + le) - (r + re) is a nonoverlapping expansion (Two_Two_Diff) whose
// sign is that of its largest nonzero component. A ray exactly on the line through p and q (E = 0)
// is moved off it by the symbolic perturbation of Edelsbrunner and Mücke ("Simulation of
// simplicity", ACM TOG 1990): the ray's point goes to (eps, eps^2) in the sheared plane, which
// adds eps (q.y - p.y) + eps^2 (p.x - q.x) to E. 0 only where p and q project to one point (an
// edge parallel to the ray, whose faces the ray then cannot cross).
[[gnu::noinline]] int exactSign(const Sheared& p, const Sheared& q, double l, double r) {
    const double le = std::fma(q.x, p.y, -l), re = std::fma(q.y, p.x, -r);
    double i, j, z, x0, x1, x2, x3;
    twoDiff(le, re, i, x0);
    twoSum(l, i, j, z);
    twoDiff(z, r, i, x1);
    twoSum(j, i, x3, x2);
    for (const double c : {x3, x2, x1, x0})
        if (c != 0) return c > 0 ? 1 : -1;
    if (q.y != p.y) return q.y > p.y ? 1 : -1;
    if (p.x != q.x) return p.x > q.x ? 1 : -1;
    return 0;
}

// The edge function E(p, q) = q.x p.y - q.y p.x of the sheared points (crossTriangle's, for the
// edge p -> q): its rounded value (for the barycentric weights), a bound on that value's error,
// and its exact, perturbed sign.
struct EdgeFunction {
    double value = 0, error = 0;
    int sign = 0;
};
inline EdgeFunction edgeFunction(const Sheared& p, const Sheared& q) {
    const double l = q.x * p.y, r = q.y * p.x;
    const double e = l - r;
    // Beyond the rounding of the two products, e's sign is theirs (Shewchuk's orient2d filter).
    const double bound = 0x1p-52 * (std::fabs(l) + std::fabs(r));
    if (e > bound) return {e, bound, 1};
    if (e < -bound) return {e, bound, -1};
    return {e, bound, exactSign(p, q, l, r)};
}
// In the canonical order: the smaller point id first.
inline EdgeFunction edgeBetween(std::uint32_t idP, const Sheared& p, std::uint32_t idQ,
                                const Sheared& q) {
    if (idP < idQ) return edgeFunction(p, q);
    const EdgeFunction e = edgeFunction(q, p);
    return {-e.value, e.error, -e.sign};
}

// The crossing of triangle (a, b, c) whose edge functions U = E(b, c), V = E(c, a), W = E(a, b)
// all have the sign `sign` (+1: entering a tet by its outward-wound face, -1: leaving by it):
// the barycentric weights of a, b, c (the values with that sign, normalised) and the ray
// parameter. Where rounding leaves no weight (a sliver seen edge-on, the signs decided exactly),
// the centroid stands in.
inline double crossing(int sign, double u, double v, double w, const Sheared& a, const Sheared& b,
                       const Sheared& c, double (&weights)[3]) {
    weights[0] = std::max(0.0, sign * u);
    weights[1] = std::max(0.0, sign * v);
    weights[2] = std::max(0.0, sign * w);
    const double sum = weights[0] + weights[1] + weights[2];
    if (!(sum > 0)) weights[0] = weights[1] = weights[2] = 1;
    const double inv = 1 / (sum > 0 ? sum : 3);
    for (double& x : weights)
        x *= inv;
    return weights[0] * a.z + weights[1] * b.z + weights[2] * c.z;
}

// The faces the ray entered the mesh by at the last entry's t: the next entry is looked for at
// or beyond that t, without them (a ray through a vertex or an edge of the boundary may enter
// several faces at one t, between exits at the same t).
struct EntriesAt {
    static constexpr std::size_t kMax = 32;
    std::array<std::uint32_t, kMax> faces{};
    std::size_t n = 0;
    double t = -kInf;
    [[nodiscard]] bool has(std::uint32_t face) const {
        return std::find(faces.begin(), faces.begin() + std::ptrdiff_t(n), face) !=
               faces.begin() + std::ptrdiff_t(n);
    }
    // False when the list is full (more faces than kMax entered at one point).
    bool note(std::uint32_t face, double at) {
        if (at > t) n = 0, t = at;
        if (n == kMax) return false;
        faces[n++] = face;
        return true;
    }
};

// The ray setup's test of a boundary face (TetScene::nearestBoundaryFace): the ray enters the
// mesh by it, at t >= tLo, and it is not one of `entered`.
class EntryTest final : public BoundaryFaceTest {
public:
    EntryTest(const TetScene& scene, const RayFrame& frame, double tLo, const EntriesAt& entered)
        : scene_(scene), frame_(frame), tLo_(tLo), entered_(entered) {}

    bool cross(std::uint32_t face, double& tBest) override {
        if (entered_.has(face)) return false;
        const auto& v = scene_.tet(face / 4);
        const std::uint8_t* f = TetScene::kFaceVertices[face % 4];
        const std::uint32_t ia = v[f[0]], ib = v[f[1]], ic = v[f[2]];
        const Sheared a = detail::shear(frame_, scene_.localPosition(ia)),
                      b = detail::shear(frame_, scene_.localPosition(ib)),
                      c = detail::shear(frame_, scene_.localPosition(ic));
        const EdgeFunction w = edgeBetween(ia, a, ib, b);
        if (w.sign <= 0) return false;
        const EdgeFunction u = edgeBetween(ib, b, ic, c);
        if (u.sign <= 0) return false;
        const EdgeFunction vv = edgeBetween(ic, c, ia, a);
        if (vv.sign <= 0) return false;
        double weights[3];
        const double t = crossing(1, u.value, vv.value, w.value, a, b, c, weights);
        if (!(t >= tLo_ && t < tBest)) return false;
        tBest = t_ = t;
        face_ = face;
        weights_ = {0, 0, 0, 0};
        for (int k = 0; k < 3; ++k)
            weights_[f[k]] = weights[k];
        return true;
    }

    // The accepted face (the nearest), where it is crossed, and the weights there (over its tet's
    // points, TetScene::tet order).
    [[nodiscard]] std::uint32_t face() const { return face_; }
    [[nodiscard]] double t() const { return t_; }
    [[nodiscard]] const std::array<double, 4>& weights() const { return weights_; }

private:
    const TetScene& scene_;
    const RayFrame& frame_;
    double tLo_;
    const EntriesAt& entered_;
    std::uint32_t face_ = 0;
    double t_ = 0;
    std::array<double, 4> weights_{};
};

// One ray through the mesh: entries from the BVH, the walk of Marmitt and Slusallek from each.
// The current tet's points sit in four slots that a step keeps but for the one point it leaves
// behind, so the shared points' sheared coordinates and edge functions stay where they are.
class TetWalk {
public:
    TetWalk(const TetScene& scene, const Ray& ray, const TetSegmentVisitor* onSegment,
            TetRayStats& stats)
        : scene_(scene), ray_(ray), onSegment_(onSegment), stats_(stats),
          frame_(scene.local(ray.origin), ray.direction), maxSteps_(scene.tetCount() + 1),
          tTol_(1e-9 * scene.scale()) {}

    void run() {
        // The walks start at the entries along the whole line (clipped to [tMin, tMax] when
        // emitted), nearest first; each is the nearest entry not yet used at or beyond the last.
        EntriesAt entered;
        const Vec3 o = scene_.local(ray_.origin);
        for (;;) {
            EntryTest test(scene_, frame_, entered.t, entered);
            if (!scene_.nearestBoundaryFace(o, ray_.direction, entered.t, ray_.tMax, test)) return;
            if (!entered.note(test.face(), test.t())) {
                ++stats_.lostEvents;
                return;
            }
            // (an entry comes after the last exit: where rounding puts it before, at the exit,
            // so that the segments stay in order)
            if (!walk(test.face(), std::max(entered.t, tLeft_), test.weights())) return;
        }
    }

private:
    using Weights = std::array<double, 4>; // per slot

    // Loads tet t: its points in slots 0-3 (its own order), sheared, and all six edge functions.
    void load(std::uint32_t t) {
        tet_ = t;
        v_ = scene_.tet(t);
        for (int i = 0; i < 4; ++i) {
            slot_[i] = i;
            id_[i] = v_[i];
            s_[i] = detail::shear(frame_, scene_.localPosition(v_[i]));
        }
        for (int i = 0; i < 4; ++i)
            for (int k = i + 1; k < 4; ++k)
                setEdge(i, k);
    }
    // The edge function between the points in slots a and b.
    void setEdge(int a, int b) {
        const EdgeFunction e = edgeBetween(id_[a], s_[a], id_[b], s_[b]);
        value_[a][b] = e.value, sign_[a][b] = std::int8_t(e.sign);
        value_[b][a] = -e.value, sign_[b][a] = std::int8_t(-e.sign);
        error_[a][b] = error_[b][a] = e.error;
    }

    // Steps from the current tet across its face opposite local vertex `j` into tet `next`: its
    // point takes the slot of the one left behind and is sheared, and its three edges computed
    // (Marmitt and Slusallek: three new products per step). False if `next` does not share the
    // face (a broken neighbour array).
    bool step(int j, std::uint32_t next, Weights& weights) {
        const int free = slot_[j];
        const auto& u = scene_.tet(next);
        int slot[4], fresh = -1;
        for (int i = 0; i < 4; ++i) {
            slot[i] = -1;
            for (int k = 0; k < 4; ++k)
                if (k != free && id_[k] == u[i]) slot[i] = k;
            if (slot[i] < 0) {
                if (fresh >= 0) return false;
                fresh = i, slot[i] = free;
            }
        }
        if (fresh < 0) return false;
        tet_ = next;
        v_ = u;
        std::copy(slot, slot + 4, slot_);
        id_[free] = u[fresh];
        s_[free] = detail::shear(frame_, scene_.localPosition(u[fresh]));
        for (int k = 0; k < 4; ++k)
            if (k != free) setEdge(free, k);
        in_ = fresh;
        // (the weight of the point left behind is 0, but where exitCrossing moved the exit)
        const double left = weights[free];
        weights[free] = 0;
        if (left != 0 && left < 1)
            for (double& w : weights)
                w /= 1 - left;
        return true;
    }

    // The plane of the current tet's face k (outward wound): its edge functions, its signed
    // projected area (negative where the ray leaves by it), where the ray crosses the plane, and
    // whether rounding leaves that crossing determined to tTol_ (not so for a face seen edge-on).
    struct FacePlane {
        int a, b, c; // slots
        double u, v, w, det, t;
        bool determined;
    };
    [[nodiscard]] FacePlane plane(int k) const {
        const std::uint8_t* f = TetScene::kFaceVertices[k];
        FacePlane p;
        const int a = p.a = slot_[f[0]], b = p.b = slot_[f[1]], c = p.c = slot_[f[2]];
        p.u = value_[b][c], p.v = value_[c][a], p.w = value_[a][b];
        p.det = p.u + p.v + p.w;
        p.t = (p.u * s_[a].z + p.v * s_[b].z + p.w * s_[c].z) / p.det;
        const double error = error_[b][c] + error_[c][a] + error_[a][b] +
                             0x1p-52 * (std::fabs(p.u) + std::fabs(p.v) + std::fabs(p.w));
        const double spread =
            std::max({s_[a].z, s_[b].z, s_[c].z}) - std::min({s_[a].z, s_[b].z, s_[c].z});
        p.determined = p.det != 0 && error * spread <= tTol_ * std::fabs(p.det);
        return p;
    }

    // The face the ray leaves the current tet by: the one other than the entry face with all
    // three outward edge functions negative (crossTriangle's leaving side). -1 for none (which the
    // exact signs rule out).
    [[nodiscard]] int exitFace() const {
        for (int j = 0; j < 4; ++j) {
            if (j == in_) continue;
            const std::uint8_t* f = TetScene::kFaceVertices[j];
            const int a = slot_[f[0]], b = slot_[f[1]], c = slot_[f[2]];
            if (sign_[a][b] < 0 && sign_[b][c] < 0 && sign_[c][a] < 0) return j;
        }
        return -1;
    }

    // Where the ray leaves the current tet (entered at tIn) by its face j, with the weights there:
    // the crossing of face j. A face seen edge-on (the ray in or nearly in its plane) has edge
    // functions of rounding size, which put its crossing anywhere on it, beyond the tet's chord
    // too; there the nearest plane crossing of the tet's other faces the ray leaves by, which is
    // where the chord ends, stands in (its weights moved onto face j: the point is on their
    // common edge).
    double exitCrossing(int j, double tIn, Weights& weights) const {
        const FacePlane pj = plane(j);
        double fw[3];
        double t = crossing(-1, pj.u, pj.v, pj.w, s_[pj.a], s_[pj.b], s_[pj.c], fw);
        weights = {};
        weights[pj.a] = fw[0], weights[pj.b] = fw[1], weights[pj.c] = fw[2];
        if (!pj.determined) {
            FacePlane cap{};
            bool found = false;
            for (int k = 0; k < 4; ++k) {
                if (k == j || k == in_) continue;
                const FacePlane pk = plane(k);
                if (pk.determined && pk.det < 0 && (!found || pk.t < cap.t)) cap = pk, found = true;
            }
            if (found) {
                (void)crossing(-1, cap.u, cap.v, cap.w, s_[cap.a], s_[cap.b], s_[cap.c], fw);
                Weights w{};
                w[cap.a] = fw[0], w[cap.b] = fw[1], w[cap.c] = fw[2];
                w[slot_[j]] = 0;
                const double sum = w[0] + w[1] + w[2] + w[3];
                if (sum > 0) {
                    for (int k = 0; k < 4; ++k)
                        weights[k] = w[k] / sum;
                    t = cap.t;
                }
            }
        }
        return std::max(t, tIn);
    }

    // The walk from boundary face `face` entered at tEntry with `entry` (TetScene::tet order).
    // False when the ray is done (stopped by the visitor, or past tMax); true when it left the
    // mesh or got lost.
    bool walk(std::uint32_t face, double tEntry, const std::array<double, 4>& entry) {
        load(face / 4);
        in_ = int(face % 4);
        Weights weights = entry; // (slots are the tet's order after load)
        double tIn = tEntry;
        for (std::uint64_t steps = 1;; ++steps) {
            ++stats_.steps;
            const int j = steps > maxSteps_ ? -1 : exitFace();
            if (j < 0) {
                ++stats_.lostEvents;
                return true;
            }
            Weights out;
            const double tOut = exitCrossing(j, tIn, out);
            if (!emit(tIn, weights, tOut, out)) return false;
            if (tOut >= ray_.tMax) return false;
            const std::uint32_t next = scene_.neighbours(tet_)[j];
            if (next == TetScene::kBoundary) {
                tLeft_ = tOut;
                return true;
            }
            if (!step(j, next, out)) {
                ++stats_.lostEvents;
                return true;
            }
            weights = out;
            tIn = tOut;
        }
    }

    // Hands the current tet's part in [tMin, tMax] to the visitor (the weights, per slot,
    // interpolated where it is clipped: they are affine along the segment); false when it asked
    // to stop.
    bool emit(double te, const Weights& we, double tx, const Weights& wx) {
        const double t0 = std::clamp(te, ray_.tMin, ray_.tMax);
        const double t1 = std::clamp(tx, ray_.tMin, ray_.tMax);
        if (!(t1 > t0)) return true;
        stats_.length += t1 - t0;
        ++stats_.cells;
        if (!onSegment_) return true;
        auto at = [&](double t, std::array<double, 4>& w) {
            const double s = t == te ? 0 : t == tx ? 1 : (t - te) / (tx - te);
            for (int i = 0; i < 4; ++i) {
                const int k = slot_[i];
                w[i] = s == 0 ? we[k] : s == 1 ? wx[k] : we[k] + (wx[k] - we[k]) * s;
            }
        };
        TetSegment seg;
        seg.tet = tet_;
        seg.t0 = t0, seg.t1 = t1;
        at(t0, seg.entryWeights);
        at(t1, seg.exitWeights);
        return (*onSegment_)(seg);
    }

    const TetScene& scene_;
    const Ray& ray_;
    const TetSegmentVisitor* onSegment_;
    TetRayStats& stats_;
    RayFrame frame_;
    std::uint64_t maxSteps_;
    double tTol_;          // a crossing's ray parameter is determined when rounding moves it less
    double tLeft_ = -kInf; // where the ray last left the mesh
    // The current tet and the local vertex opposite its entry face; per local vertex, its slot;
    // per slot, the point id, the sheared point, and the edge functions between slots
    // (value_[a][b] = E(p_a, p_b), antisymmetric), their error bounds and exact signs.
    std::uint32_t tet_ = 0;
    std::array<std::uint32_t, 4> v_{};
    int in_ = 0;
    int slot_[4]{};
    std::uint32_t id_[4]{};
    Sheared s_[4]{};
    double value_[4][4]{}, error_[4][4]{};
    std::int8_t sign_[4][4]{};
};

} // namespace

TetRayStats traceTetRay(const TetScene& scene, const Ray& ray, const TetSegmentVisitor& onSegment) {
    TetRayStats stats;
    TetWalk(scene, ray, onSegment ? &onSegment : nullptr, stats).run();
    stats.lost = stats.lostEvents > 0;
    return stats;
}

TetRayStats traceTetRay(const TetScene& scene, const Ray& ray) {
    return traceTetRay(scene, ray, TetSegmentVisitor{});
}

} // namespace tsfsl::render
