// Mean value coordinates for closed triangle meshes (Ju, Schaefer, Warren 2005): the interpolation
// inside general cells of the TSFSL paper's §4.3.3.
//
// Per triangle, corner i (mod 3) lies at distance d_i from x in the unit direction u_i. The edge
// opposite corner k subtends the angle θ_k between u_{k+1} and u_{k+2}, and e_k = u_{k+1} × u_{k+2}
// (|e_k| = sin θ_k) is the normal of the plane through x and that edge; D = det[u_0, u_1, u_2].
// The triangle's part of the mean vector is m = ½ Σ_k θ_k ê_k (Ju et al., by Stokes' theorem) and
// its weights are w_i = (e_i · m) / (d_i D). These are the numbers of their robust pseudo-code:
// there w_i = (θ_i − c_{i+1} θ_{i+2} − c_{i+2} θ_{i+1}) / (d_i sin θ_{i+1} s_{i+2}) with
// c_j = −ê_{j+1} · ê_{j+2} and, by the spherical law of sines, s_j = D / (sin θ_{j+1} sin θ_{j+2}).
// D carries the sign of the triangle's orientation as seen from x, so consistently flipping every
// triangle flips every raw weight and leaves the normalised ones unchanged.
//
// Three evaluations differ from the pseudo-code, where it keeps too few digits near the surface
// (measured against a quad-precision evaluation: the pseudo-code with its eps = 1e-8 is off by up
// to 1e-5 of the field's range at 1e-5 of the cell size from a face, 1e-2 near an edge; this
// version by at most a few 1e-16 at any distance):
//  * θ = 2 atan2(|a − b|, |a + b|) (Kahan) instead of 2 asin(|a − b| / 2), which loses half the
//    digits as θ → π, i.e. near an edge;
//  * D itself instead of s_j = sign(D) sqrt(1 − c_j²), which loses half the digits as c_j → −1,
//    i.e. for the triangle nearest to a point close to a face, whose weights dominate there;
//  * the numerator θ_i + Σ θ_k (ê_i · ê_k) without cancellation: ê_i · ê_k = ±(1 − q) with
//    q = |ê_i ∓ ê_k|² / 2, and θ_i ± θ_{i+1} ± θ_{i+2} is 2h or ±2σ_k (h = Σθ / 2, σ_k = h − θ_k).
//    For a point near the plane of a triangle but outside it the smallest σ_k is the defect of a
//    spherical triangle inequality, O(D²), so it comes from D² = 4 sin h Π sin σ_k (the "sine" of a
//    spherical triangle, e.g. Todhunter, Spherical Trigonometry) rather than as a difference of
//    angles. Without this, the weights are off by ~1e-16 / |s| (2e-9 at 1e-8 of the cell size
//    from the plane of a reflex face of an L-shaped cell), though linear fields still come out
//    right: the error only moves the triangle's mean vector, which linear precision never sees.
#include "tsfsl/math/MeanValueCoordinates.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace tsfsl {

namespace {

// All tolerances are relative: distances to the farthest vertex, the rest are sines and
// differences of unit vectors (dimensionless).
constexpr double kVertexEps = 1e-14; // d_i below this fraction of the cell's extent: at vertex i
constexpr double kEdgeEps = 1e-14;   // |u_a + u_b| below this: x on the segment ab
constexpr double kPlaneEps = 1e-14;  // |s_j| below this: x in the triangle's plane
constexpr double kInsideEps = 1e-12; // x's projection this far outside (per size²): still on it
constexpr double kCancelEps = 1e-12; // |Σ w| below this fraction of Σ |w|: the weights cancel

// The 2D barycentric coordinates of x on the triangle (Ju et al.'s case of x on t), from the
// signed areas of the sub-triangles (p_{i+1} − x) × (p_{i+2} − x) along the triangle's normal,
// given v_i = p_i − x. False when x projects outside the triangle by more than kInsideEps of its
// size (or the triangle has no area): near an edge the sign of the small area there is noise,
// which the tolerance absorbs, so a point on an edge is on both triangles there.
bool onTriangle(const std::array<std::uint32_t, 3>& tri, const Vec3 (&v)[3],
                std::span<double> weights) {
    Vec3 c[3];
    for (int i = 0; i < 3; ++i)
        c[i] = cross(v[(i + 1) % 3], v[(i + 2) % 3]);
    const Vec3 n = c[0] + c[1] + c[2]; // twice the triangle's vector area
    const double n2 = dot(n, n);
    double b[3], sum = 0;
    for (int i = 0; i < 3; ++i) {
        b[i] = dot(c[i], n);
        if (!(b[i] >= -kInsideEps * n2)) return false;
        b[i] = std::max(b[i], 0.0);
        sum += b[i];
    }
    if (!(sum > 0)) return false;
    std::fill(weights.begin(), weights.end(), 0.0);
    for (int i = 0; i < 3; ++i)
        weights[tri[i]] += b[i] / sum; // += : a degenerate triangle may repeat a vertex
    return true;
}

// What one triangle needs of the vertices and edges it is made of: per corner i, v_i = p_i − x,
// d_i = |v_i| and (through the edges) u_i; per edge k (opposite corner k, from corner k+1 to
// k+2), θ_k, e_k = u_{k+1} × u_{k+2}, |e_k| and ê_k, oriented as the triangle runs.
// (Pointers: the vectors are read in place, a reversed edge's from its negated copies.)
struct TriangleView {
    const Vec3* v[3];
    double d[3];
    const Vec3* e[3];
    const Vec3* nrm[3];
    double len[3], theta[3];
    bool onEdge = false;
};

enum class TriangleResult { Added, Skipped, OnIt };

// The triangle's raw weights added to `weights` (and their magnitudes to `magnitude`), or OnIt
// with `weights` set to its barycentric coordinates when x lies on it.
TriangleResult addTriangle(const std::array<std::uint32_t, 3>& tri, const Vec3& u0,
                           const TriangleView& t, std::span<double> weights, double& magnitude) {
    auto onIt = [&] {
        const Vec3 v[3] = {*t.v[0], *t.v[1], *t.v[2]};
        return onTriangle(tri, v, weights);
    };
    if (t.onEdge && onIt()) return TriangleResult::OnIt;
    const double det = dot(u0, *t.e[0]);

    // In the triangle's plane (to rounding): on the triangle, its barycentric coordinates;
    // outside it, the triangle's weights vanish and it is skipped (as Ju et al. do).
    bool planar = false;
    for (int j = 0; j < 3; ++j)
        planar = planar || t.len[j] == 0 ||
                 !(std::abs(det) > kPlaneEps * t.len[(j + 1) % 3] * t.len[(j + 2) % 3]);
    if (planar) return onIt() ? TriangleResult::OnIt : TriangleResult::Skipped;

    // pair p: edge normals p and p+1; ê_p · ê_{p+1} = sign[p] (1 - q[p])
    double sign[3], q[3];
    for (int p = 0; p < 3; ++p) {
        const Vec3& a = *t.nrm[p];
        const Vec3& b = *t.nrm[(p + 1) % 3];
        sign[p] = dot(a, b) >= 0 ? 1.0 : -1.0;
        const Vec3 diff = sign[p] > 0 ? a - b : a + b;
        q[p] = 0.5 * dot(diff, diff);
    }
    const double* theta = t.theta;
    const double h = 0.5 * (theta[0] + theta[1] + theta[2]);
    double sigma[3];
    for (int k = 0; k < 3; ++k)
        sigma[k] = h - theta[k];
    const int k = static_cast<int>(std::min_element(sigma, sigma + 3) - sigma);
    const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
    // the identity is the more accurate where σ_k < rest (relative errors ~1/sqrt(σ_k rest)
    // against 1/σ_k). rest = sin h sin σ_k+1 sin σ_k+2 is at most the product of min(1, |·|) of
    // the three (|sin s| <= min(1, |s|), and so for the rounded sines and their rounded product):
    // where σ_k is not below that bound the sines are not needed, and the result is the same.
    auto bound = [](double s) { return std::min(1.0, std::abs(s)); };
    if (sigma[k] < bound(h) * bound(sigma[k1]) * bound(sigma[k2])) {
        const double rest = std::sin(h) * std::sin(sigma[k1]) * std::sin(sigma[k2]);
        if (rest > 0 && sigma[k] < rest)
            sigma[k] = std::asin(std::min(1.0, det * det / (4 * rest)));
    }

    for (int i = 0; i < 3; ++i) {
        const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
        const double s1 = sign[i], s2 = sign[i2]; // ê_i·ê_{i+1}, ê_i·ê_{i+2}
        double base;
        if (s1 > 0 && s2 > 0)
            base = 2 * h;
        else if (s1 < 0 && s2 < 0)
            base = -2 * sigma[i];
        else if (s1 > 0)
            base = 2 * sigma[i2];
        else
            base = 2 * sigma[i1];
        const double num = base - s1 * theta[i1] * q[i] - s2 * theta[i2] * q[i2];
        const double w = t.len[i] * num / (t.d[i] * det);
        weights[tri[i]] += w;
        magnitude += std::abs(w);
    }
    return TriangleResult::Added;
}

// The edge (a, b) seen from x, a and b unit directions: θ, e = a × b, |e|, ê, and whether x is
// on the segment. The same numbers for (b, a), negated where they are vectors: |a − b| = |b − a|
// and a + b = b + a exactly, and b × a is -(a × b) exactly (no fused multiply-add).
using EdgeView = MeanValueSurface::EdgeView;
EdgeView edgeView(const Vec3& a, const Vec3& b) {
    EdgeView v;
    const double across = norm(a + b);
    v.onEdge = across <= kEdgeEps;
    v.theta = 2 * std::atan2(norm(a - b), across);
    v.e = cross(a, b);
    v.len = norm(v.e);
    v.nrm = v.e / v.len;
    v.eNeg = -v.e, v.nrmNeg = -v.nrm;
    return v;
}

// At a vertex (to rounding) the coordinates are that vertex's (Ju et al.); the test also rejects
// non-finite input, which would otherwise spread NaN through every weight. d[v] = |p_v − x|.
// False for non-finite input; `at` is the vertex x is at, or n.
bool nearVertex(std::span<const double> d, std::size_t& at) {
    double extent = 0, nearest = std::numeric_limits<double>::infinity();
    std::size_t nearestVertex = 0;
    for (std::size_t v = 0; v < d.size(); ++v) {
        if (!std::isfinite(d[v])) return false;
        extent = std::max(extent, d[v]);
        if (d[v] < nearest) nearest = d[v], nearestVertex = v;
    }
    at = nearest <= kVertexEps * extent ? nearestVertex : d.size();
    return true;
}

// The weights normalised, or false (every weight 0) where they cancel.
bool normalise(std::span<double> weights, double magnitude) {
    double total = 0;
    for (const double w : weights)
        total += w;
    if (!std::isfinite(total) || !(std::abs(total) > kCancelEps * magnitude)) {
        std::fill(weights.begin(), weights.end(), 0.0);
        return false;
    }
    const double inv = 1 / total;
    for (double& w : weights)
        w *= inv;
    return true;
}

} // namespace

bool meanValueWeights(const Vec3& x, std::span<const Vec3> vertices,
                      std::span<const std::array<std::uint32_t, 3>> triangles,
                      std::span<double> weights) {
    const std::size_t n = vertices.size();
    std::fill(weights.begin(), weights.end(), 0.0);
    if (n == 0 || weights.size() != n || triangles.empty()) return false;
    // (weights as scratch for the distances: they are cleared again below)
    for (std::size_t v = 0; v < n; ++v)
        weights[v] = norm(vertices[v] - x);
    std::size_t at = n;
    const bool finite = nearVertex(weights, at);
    std::fill(weights.begin(), weights.end(), 0.0);
    if (!finite) return false;
    if (at < n) {
        weights[at] = 1;
        return true;
    }

    double magnitude = 0; // Σ |w| over every triangle's contributions, before they cancel
    for (const auto& tri : triangles) {
        Vec3 v[3], u[3];
        TriangleView t;
        for (int i = 0; i < 3; ++i) {
            v[i] = vertices[tri[i]] - x;
            t.v[i] = &v[i];
            t.d[i] = norm(v[i]);
            u[i] = v[i] / t.d[i];
        }
        EdgeView edges[3];
        for (int k = 0; k < 3; ++k) {
            const EdgeView& e = edges[k] = edgeView(u[(k + 1) % 3], u[(k + 2) % 3]);
            t.e[k] = &e.e, t.nrm[k] = &e.nrm, t.len[k] = e.len, t.theta[k] = e.theta;
            t.onEdge = t.onEdge || e.onEdge;
        }
        if (addTriangle(tri, u[0], t, weights, magnitude) == TriangleResult::OnIt) return true;
    }
    return normalise(weights, magnitude);
}

void MeanValueSurface::assign(std::span<const Vec3> vertices,
                              std::span<const std::array<std::uint32_t, 3>> triangles) {
    vertices_.assign(vertices.begin(), vertices.end());
    triangles_.assign(triangles.begin(), triangles.end());
    // Each triangle's edge k runs from corner k+1 to corner k+2; an edge is stored the way its
    // first triangle runs it, and a triangle running it the other way reads it negated.
    struct HalfEdge {
        std::uint64_t key;  // (min, max) vertex pair
        std::uint32_t slot; // 3 * triangle + k
    };
    std::vector<HalfEdge> half;
    half.reserve(3 * triangles.size());
    for (std::size_t f = 0; f < triangles.size(); ++f)
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = triangles[f][(k + 1) % 3], b = triangles[f][(k + 2) % 3];
            half.push_back({std::uint64_t(std::min(a, b)) << 32 | std::max(a, b),
                            static_cast<std::uint32_t>(3 * f + k)});
        }
    std::sort(half.begin(), half.end(), [](const HalfEdge& p, const HalfEdge& q) {
        return p.key != q.key ? p.key < q.key : p.slot < q.slot;
    });
    edges_.clear();
    triangleEdges_.assign(3 * triangles.size(), 0);
    for (std::size_t i = 0; i < half.size(); ++i) {
        const std::uint32_t f = half[i].slot / 3, k = half[i].slot % 3;
        const std::uint32_t a = triangles[f][(k + 1) % 3], b = triangles[f][(k + 2) % 3];
        if (i == 0 || half[i].key != half[i - 1].key) edges_.push_back({a, b});
        const std::uint32_t edge = static_cast<std::uint32_t>(edges_.size() - 1);
        const bool reversed = edges_[edge][0] != a || edges_[edge][1] != b;
        triangleEdges_[half[i].slot] = edge << 1 | (reversed ? 1u : 0u);
    }
}

bool MeanValueSurface::weights(const Vec3& x, std::span<double> weights) {
    const std::size_t n = vertices_.size();
    std::fill(weights.begin(), weights.end(), 0.0);
    if (n == 0 || weights.size() != n || triangles_.empty()) return false;
    v_.resize(n), u_.resize(n), d_.resize(n), edgeViews_.resize(edges_.size());
    for (std::size_t i = 0; i < n; ++i) {
        v_[i] = vertices_[i] - x;
        d_[i] = norm(v_[i]);
    }
    std::size_t at = n;
    if (!nearVertex(d_, at)) return false;
    if (at < n) {
        weights[at] = 1;
        return true;
    }
    for (std::size_t i = 0; i < n; ++i)
        u_[i] = v_[i] / d_[i];
    for (std::size_t k = 0; k < edges_.size(); ++k)
        edgeViews_[k] = edgeView(u_[edges_[k][0]], u_[edges_[k][1]]);

    double magnitude = 0;
    for (std::size_t f = 0; f < triangles_.size(); ++f) {
        const auto& tri = triangles_[f];
        TriangleView t;
        for (int i = 0; i < 3; ++i) {
            t.v[i] = &v_[tri[i]];
            t.d[i] = d_[tri[i]];
        }
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t ref = triangleEdges_[3 * f + k];
            const EdgeView& e = edgeViews_[ref >> 1];
            const bool reversed = (ref & 1u) != 0;
            t.e[k] = reversed ? &e.eNeg : &e.e;
            t.nrm[k] = reversed ? &e.nrmNeg : &e.nrm;
            t.len[k] = e.len, t.theta[k] = e.theta;
            t.onEdge = t.onEdge || e.onEdge;
        }
        if (addTriangle(tri, u_[tri[0]], t, weights, magnitude) == TriangleResult::OnIt)
            return true;
    }
    return normalise(weights, magnitude);
}

} // namespace tsfsl
