// Ray-face intersection (paper §4.3.2) on one brick's TSFSL array, in brick-local double
// precision.
//
// Triangles are tested with the watertight algorithm of Woop, Benthin and Wald, "Watertight
// ray/triangle intersection" (JCGT 2013): the vertices are sheared into a frame where the ray is
// the z axis, and the three 2D edge functions decide inside/outside. An edge shared by two
// triangles gets edge functions that are exact negatives of each other in the two (same
// products, subtraction swapped; the library is compiled with -ffp-contract=off so no fused
// multiply-add breaks this), so a ray through an edge or a vertex of a closed surface is never
// let through: the walk never leaks between the triangles of a face, the faces of a cell or the
// cells of a brick. A hit counts only if the triangle faces the wanted way (the paper's
// normal-along-ray test, which the sign of the edge functions gives for free) and lies at
// t >= tMin (the cell entry, less a tolerance of rounding size): this skips the entry face and
// makes faces seen exactly edge-on (zero determinant) invisible.
#pragma once

#include "tsfsl/formats/FaceRecord.hpp"
#include "tsfsl/math/Vec3.hpp"
#include "tsfsl/render/FaceHit.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <utility>

namespace tsfsl::render::detail {

// A ray in a brick's frame, with the Woop et al. shear precomputed.
struct RayFrame {
    double o[3];
    double d[3];
    int kx = 0, ky = 1, kz = 2;
    double sx = 0, sy = 0, sz = 1;

    // A ray along +z (orthographic views, whose vertices the renderer has rotated into view
    // space): the shear is the identity and the intersection code below skips it
    // (ViewAligned = true). It is the same arithmetic, less multiplications by 0 and 1.
    static RayFrame alongZ(const Vec3& origin) { return RayFrame(origin, Vec3{0, 0, 1}); }

    RayFrame(const Vec3& origin, const Vec3& direction) {
        o[0] = origin.x, o[1] = origin.y, o[2] = origin.z;
        d[0] = direction.x, d[1] = direction.y, d[2] = direction.z;
        const double ax = std::fabs(d[0]), ay = std::fabs(d[1]), az = std::fabs(d[2]);
        kz = ax > ay ? (ax > az ? 0 : 2) : (ay > az ? 1 : 2);
        kx = (kz + 1) % 3;
        ky = (kx + 1) % 3;
        if (d[kz] < 0) std::swap(kx, ky); // keep the winding
        sx = d[kx] / d[kz];
        sy = d[ky] / d[kz];
        sz = 1.0 / d[kz];
    }
};

// Vertex p sheared into the ray frame.
struct Sheared {
    double x, y, z;
};
template <bool ViewAligned = false> inline Sheared shear(const RayFrame& r, const double* p) {
    if constexpr (ViewAligned) {
        return {p[0] - r.o[0], p[1] - r.o[1], p[2] - r.o[2]};
    } else {
        const double a = p[r.kx] - r.o[r.kx], b = p[r.ky] - r.o[r.ky], c = p[r.kz] - r.o[r.kz];
        return {a - r.sx * c, b - r.sy * c, r.sz * c};
    }
}

// Triangle (a, b, c), right-hand normal n. frontCell == true asks for rays with n . d < 0 (the
// ray leaves the cell in front of the face, which the normal points into), false for n . d > 0.
// On a hit with tMin <= t < tBest, stores t and the barycentric weights of a, b, c and returns
// true.
template <bool ViewAligned = false>
inline bool crossTriangle(const RayFrame& r, const double* pa, const double* pb, const double* pc,
                          bool frontCell, double tMin, double tBest, double& t, double (&w)[3]) {
    const Sheared a = shear<ViewAligned>(r, pa), b = shear<ViewAligned>(r, pb),
                  c = shear<ViewAligned>(r, pc);
    double u = c.x * b.y - c.y * b.x;
    double v = a.x * c.y - a.y * c.x;
    double x = b.x * a.y - b.y * a.x;
    // One branch, on all three signs at once (|, not ||): which triangle holds the ray is
    // data, and each branch on it is a chance of a misprediction.
    if (frontCell ? (u < 0) | (v < 0) | (x < 0) : (u > 0) | (v > 0) | (x > 0)) return false;
    const double det = u + v + x;
    if (det == 0) return false; // edge-on: the ray lies in the triangle's plane
    const double tt = (u * a.z + v * b.z + x * c.z) / det;
    if (!(tt >= tMin && tt < tBest)) return false; // also rejects NaN
    t = tt;
    const double inv = 1.0 / det;
    w[0] = u * inv, w[1] = v * inv, w[2] = x * inv;
    return true;
}

// A brick's array and positions. The records are decoded by format/FaceRecord.hpp, inline: this is
// the inner loop of the renderer. The brick is validated (readTsfsl), so the trusted decoders do.
struct BrickArrays {
    const std::uint32_t* words = nullptr;
    std::uint32_t nWords = 0;
    const double* pos = nullptr; // 3 per vertex
    bool bits16 = true;
    // Added to each bounding-sphere radius: r2 may have been computed from positions before
    // their rounding to float32, which moves a vertex by up to 2^-24 of the brick's extent —
    // much more than r2's own rounding for a face 10^4 times smaller than its brick.
    double sphereSlack = 0;

    [[nodiscard]] format::FaceRecord record(std::uint32_t face) const {
        return format::decodeRecord(words, face, bits16);
    }
    [[nodiscard]] std::uint32_t index(const format::FaceRecord& r, std::uint32_t i) const {
        return format::recordIndex(words, r.stream, i, bits16);
    }
    [[nodiscard]] const double* vertex(std::uint32_t v) const { return pos + 3 * std::size_t(v); }
};

// Whether the ray's part at t in [tMin, tMax] meets the bounding sphere about the centroid of a
// fan or triangulated face (§4.3.2), padded for the float32 storage of r2: the squared distance
// of the centre from the ray's line against the squared radius, then the interval along the ray.
template <bool ViewAligned>
inline bool meetsBoundingSphere(const BrickArrays& b, const RayFrame& r,
                                const format::FaceRecord& rec, double tMin, double tMax) {
    const auto r2f = std::bit_cast<float>(b.words[rec.r2Word]);
    const double* pc = b.vertex(b.index(rec, 0));
    const double q[3] = {pc[0] - r.o[0], pc[1] - r.o[1], pc[2] - r.o[2]};
    double dist2, along;
    if constexpr (ViewAligned) { // the paper's screen-space test: a 2D distance
        dist2 = q[0] * q[0] + q[1] * q[1];
        along = q[2];
    } else {
        const double x = q[1] * r.d[2] - q[2] * r.d[1], y = q[2] * r.d[0] - q[0] * r.d[2],
                     z = q[0] * r.d[1] - q[1] * r.d[0];
        dist2 = x * x + y * y + z * z;
        along = q[0] * r.d[0] + q[1] * r.d[1] + q[2] * r.d[2];
    }
    const double radius = std::sqrt(std::max(0.0, double(r2f))) * (1 + 1e-6) + b.sphereSlack;
    if (dist2 > radius * radius) return false;
    return !(along + radius < tMin || along - radius > tMax);
}

// Triangle (c, a, b) of a fan whose radial edge functions ra = edge (c, a) and rb = edge (c, b)
// hold the ray on its side of both: U = edge (a, b), V = edge (b, c) = -rb, W = edge (c, a) = ra,
// then as crossTriangle.
inline bool crossWedge(const Sheared& sc, const Sheared& sa, const Sheared& sb, double ra,
                       double rb, bool frontCell, double tMin, std::uint32_t face, std::uint32_t c,
                       std::uint32_t ia, std::uint32_t ib, FaceHit& hit) {
    const double v = -rb, x = ra;
    const double u = sb.x * sa.y - sb.y * sa.x;
    if (frontCell ? u < 0 : u > 0) return false;
    const double det = u + v + x;
    if (det == 0) return false;
    const double tt = (u * sc.z + v * sa.z + x * sb.z) / det;
    if (!(tt >= tMin && tt < hit.t)) return false;
    const double inv = 1.0 / det;
    hit.t = tt;
    hit.face = face;
    hit.vertices = {c, ia, ib};
    hit.weights = {u * inv, v * inv, x * inv};
    return true;
}

// The fans whose radial signs fit one 64-bit mask each.
inline constexpr std::uint32_t kFanMaskBits = 64;

// A fan of n <= kFanMaskBits vertices in two passes: first every vertex's radial edge function
// and its signs, as bit masks and without a branch (which wedge holds the ray is data: a branch
// per vertex on it is often mispredicted); then only the wedges whose two radial signs hold the
// ray, in the order of the one-pass loop below, so that the same numbers decide the same hit.
template <bool ViewAligned>
inline bool crossFanWedges(const BrickArrays& b, const RayFrame& r, const format::FaceRecord& rec,
                           const Sheared& sc, std::uint32_t face, bool frontCell, double tMin,
                           FaceHit& hit) {
    const std::uint32_t n = rec.nPolygon;
    double radial[kFanMaskBits];
    std::uint64_t nonNegative = 0, nonPositive = 0;
    for (std::uint32_t k = 0; k < n; ++k) {
        const Sheared s = shear<ViewAligned>(r, b.vertex(b.index(rec, 1 + k)));
        const double rk = s.x * sc.y - s.y * sc.x;
        radial[k] = rk;
        nonNegative |= std::uint64_t(rk >= 0) << k;
        nonPositive |= std::uint64_t(rk <= 0) << k;
    }
    // Wedge k is (c, v_k, v_k+1): it needs ra = radial[k] and rb = radial[k+1 mod n] on the
    // ray's side: ra >= 0 and rb <= 0 for the front cell, the other way round for the back.
    auto next = [n](std::uint64_t m) { return (m >> 1) | ((m & 1) << (n - 1)); };
    std::uint64_t wedges =
        frontCell ? nonNegative & next(nonPositive) : nonPositive & next(nonNegative);
    bool found = false;
    while (wedges) {
        const auto k = std::uint32_t(std::countr_zero(wedges));
        wedges &= wedges - 1;
        const std::uint32_t k1 = k + 1 == n ? 0 : k + 1;
        const std::uint32_t ia = b.index(rec, 1 + k), ib = b.index(rec, 1 + k1);
        found |=
            crossWedge(sc, shear<ViewAligned>(r, b.vertex(ia)), shear<ViewAligned>(r, b.vertex(ib)),
                       radial[k], radial[k1], frontCell, tMin, face, b.index(rec, 0), ia, ib, hit);
    }
    return found;
}

// The ray's first crossing of `face` at t in [tMin, hit.t), oriented as for crossTriangle; on a
// hit overwrites `hit` and returns true. Fans and triangulated faces are first rejected by their
// bounding sphere.
template <bool ViewAligned = false>
inline bool crossFace(const BrickArrays& b, const RayFrame& r, std::uint32_t face, bool frontCell,
                      double tMin, FaceHit& hit) {
    const format::FaceRecord rec = b.record(face);
    double t = 0, bw[3];
    bool found = false;
    auto test = [&](std::uint32_t i0, std::uint32_t i1, std::uint32_t i2) {
        if (crossTriangle<ViewAligned>(r, b.vertex(i0), b.vertex(i1), b.vertex(i2), frontCell, tMin,
                                       hit.t, t, bw)) {
            hit.t = t;
            hit.face = face;
            hit.vertices = {i0, i1, i2};
            hit.weights = {bw[0], bw[1], bw[2]};
            found = true;
        }
    };
    if (!format::hasCentroid(rec.shape)) { // triangle, quad
        const std::uint32_t v0 = b.index(rec, 0), v1 = b.index(rec, 1), v2 = b.index(rec, 2);
        test(v0, v1, v2);
        if (rec.shape == 4) test(v0, v2, b.index(rec, 3));
        return found;
    }
    const std::uint32_t n = rec.nPolygon;
    if (!meetsBoundingSphere<ViewAligned>(b, r, rec, tMin, hit.t)) return false;
    const std::uint32_t c = b.index(rec, 0);
    if (rec.shape == format::kShapeTriangulated) {
        const std::uint32_t t0 = 1 + n;
        for (std::uint32_t k = 0; k < rec.nTriangles; ++k)
            test(b.index(rec, t0 + 3 * k), b.index(rec, t0 + 3 * k + 1),
                 b.index(rec, t0 + 3 * k + 2));
        return found;
    }
    // A fan (c, v_k, v_k+1): each vertex is sheared once and each radial edge function (c, v_k)
    // computed once for the two triangles beside it. These are the very numbers crossTriangle
    // would compute for each triangle (W of one triangle is -V of the next, an exact negation),
    // so the fan stays watertight with itself, with the other cell's view of the same face and
    // with the neighbouring faces.
    const Sheared sc = shear<ViewAligned>(r, b.vertex(c));
    if (n <= kFanMaskBits)
        return crossFanWedges<ViewAligned>(b, r, rec, sc, face, frontCell, tMin, hit);
    const std::uint32_t v0 = b.index(rec, 1);
    Sheared s0 = shear<ViewAligned>(r, b.vertex(v0)), sa = s0;
    double radial0 = sa.x * sc.y - sa.y * sc.x, ra = radial0; // edge function of (c, v0)
    std::uint32_t ia = v0;
    for (std::uint32_t k = 1; k <= n; ++k) {
        const bool wrap = k == n;
        const std::uint32_t ib = wrap ? v0 : b.index(rec, 1 + k);
        const Sheared sb = wrap ? s0 : shear<ViewAligned>(r, b.vertex(ib));
        const double rb = wrap ? radial0 : sb.x * sc.y - sb.y * sc.x;
        // triangle (c, a, b): U = edge (a, b), V = edge (b, c) = -rb, W = edge (c, a) = ra.
        // The two radial signs first: only the wedge holding the ray needs the ring edge.
        if (frontCell ? (rb <= 0 && ra >= 0) : (rb >= 0 && ra <= 0))
            found |= crossWedge(sc, sa, sb, ra, rb, frontCell, tMin, face, c, ia, ib, hit);
        sa = sb, ra = rb, ia = ib;
    }
    return found;
}

} // namespace tsfsl::render::detail
