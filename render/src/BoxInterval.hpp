// boxInterval: the part of a ray inside a brick's box, which bounds each brick's walk
// (BrickTraversal.cpp). Private to render/ (the GL tests include it to give the GPU walk the same
// interval).
#pragma once

#include "tsfsl/math/Vec3.hpp"
#include "tsfsl/render/Camera.hpp"

#include <algorithm>
#include <utility>

namespace tsfsl::render::detail {

// The ray's parameter interval inside a box (slab test); empty when t0 > t1. A ray lying in a
// split plane (direction component exactly 0, origin on the plane) would be inside both boxes
// beside the plane and counted twice: boxes are half-open, [lo, hi), except at the top of the
// whole tree (`top`).
inline std::pair<double, double> boxInterval(const Ray& ray, const Vec3& lo, const Vec3& hi,
                                             const Vec3& top) {
    double t0 = ray.tMin, t1 = ray.tMax;
    for (int a = 0; a < 3; ++a) {
        const double o = ray.origin[a], d = ray.direction[a];
        const double l = lo[a], h = hi[a];
        if (d == 0) {
            if (o < l || o > h || (o == h && h < top[a])) return {1, 0};
            continue;
        }
        double ta = (l - o) / d, tb = (h - o) / d;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    return {t0, t1};
}

} // namespace tsfsl::render::detail
