// The bounds of a .tsfsl file's mesh: every brick's vertices (centroids included), in the world
// frame as the ray casters compute them (origin + the float32 position widened to double), and
// the top of its kD tree's box. One home, so that both renderers frame the same camera on the
// same box and close the same brick boxes.
#pragma once

#include "tsfsl/formats/TsfslFormat.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <limits>
#include <utility>

namespace tsfsl::format {

// {lo, hi}; lo > hi (infinities) for a file without vertices.
inline std::pair<std::array<double, 3>, std::array<double, 3>> meshBounds(const TsfslFile& file) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    std::array<double, 3> lo{inf, inf, inf}, hi{-inf, -inf, -inf};
    for (const Brick& b : file.bricks)
        for (std::size_t i = 0; i + 2 < b.positions.size(); i += 3)
            for (std::size_t a = 0; a < 3; ++a) {
                const double w = b.origin[a] + double(b.positions[i + a]);
                lo[a] = std::min(lo[a], w), hi[a] = std::max(hi[a], w);
            }
    return {lo, hi};
}

// The top corner of the kD tree's box, the largest of the bricks' box corners: where the boxes'
// half-open intervals close (the ray casters' boxInterval).
inline std::array<double, 3> treeBoxTop(const TsfslFile& file) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    std::array<double, 3> top{-inf, -inf, -inf};
    for (const Brick& b : file.bricks)
        for (std::size_t a = 0; a < 3; ++a)
            top[a] = std::max(top[a], b.hi[a]);
    return top;
}

} // namespace tsfsl::format
