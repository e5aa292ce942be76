// The length scale of a brick's tolerances, for both ray casters (render/'s traversal and the GL
// viewer's): the diagonal of the brick's box, or of its vertices where they reach further
// (straddling cells). One home, so that the CPU and the GPU walks use the same tolerances to the
// last bit.
#pragma once

#include "tsfsl/formats/TsfslFormat.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace tsfsl::format {

// 1 for a brick without extent or with non-finite positions.
inline double brickLengthScale(const Brick& b) {
    double lo[3], hi[3];
    for (int a = 0; a < 3; ++a)
        lo[a] = b.lo[a] - b.origin[a], hi[a] = b.hi[a] - b.origin[a];
    for (std::size_t i = 0; i + 2 < b.positions.size(); i += 3)
        for (int a = 0; a < 3; ++a) {
            const double p = b.positions[i + std::size_t(a)];
            lo[a] = std::min(lo[a], p), hi[a] = std::max(hi[a], p);
        }
    const double dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    const double scale = std::sqrt(dx * dx + dy * dy + dz * dz);
    return scale > 0 && std::isfinite(scale) ? scale : 1;
}

// The slack added to each fan's bounding-sphere radius (RayFaceIntersection), per unit of scale:
// r2 may have been computed from positions before their rounding to float32.
inline constexpr double kSphereSlackPerScale = 1e-6;

} // namespace tsfsl::format
