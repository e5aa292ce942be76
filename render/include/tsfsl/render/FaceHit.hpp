// Where a ray crosses a face (paper §4.3.2): what the ray-face intersection returns and a
// traversal Segment carries at its ends.
#pragma once

#include <array>
#include <cstdint>

namespace tsfsl::render {

// The ray parameter and the point as barycentric weights of one of the face's triangles (brick
// vertex ids; a fan's centroid is a brick vertex too).
struct FaceHit {
    double t = 0;
    std::uint32_t face = 0; // header address
    std::array<std::uint32_t, 3> vertices{};
    std::array<double, 3> weights{}; // non-negative, sum 1
};

} // namespace tsfsl::render
