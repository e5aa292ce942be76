// Where a ray crosses a face (paper §4.3.2): what the ray-face intersection returns and a
// traversal Segment carries at its ends.
#pragma once

#include <array>
#include <cstdint>
#include <span>

namespace tsfsl::render {

// The ray parameter and the point as barycentric weights of one of the face's triangles (brick
// vertex ids; a fan's centroid is a brick vertex too).
struct FaceHit {
    double t = 0;
    std::uint32_t face = 0; // header address
    std::array<std::uint32_t, 3> vertices{};
    std::array<double, 3> weights{}; // non-negative, sum 1
};

// The value of a point field (one value per brick vertex) at the crossing: barycentric on the
// crossed triangle, as the face values of §4.3.3 are.
[[nodiscard]] inline double faceValue(std::span<const float> field, const FaceHit& h) {
    return h.weights[0] * field[h.vertices[0]] + h.weights[1] * field[h.vertices[1]] +
           h.weights[2] * field[h.vertices[2]];
}

} // namespace tsfsl::render
