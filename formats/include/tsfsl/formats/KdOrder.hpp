// Front-to-back brick order from the kD-tree (paper §4.1, Fig. 4): bricks are rendered and
// composited one at a time, nearest first. At each inner node the child on the viewer's side of
// the split plane is visited first; since kD-tree cells are convex and separated by that plane,
// nothing in the far child can occlude anything in the near one.
#pragma once

#include "tsfsl/formats/TsfslFormat.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace tsfsl::format {

// Orthographic view along `viewDirection` (from the eye into the scene): at a node splitting axis
// a, the low child first iff viewDirection[a] > 0. Returns the leaves' brick indices.
// Throws std::invalid_argument for a malformed tree (index out of range, a node reached twice,
// a bad axis); readTsfsl has checked a file's tree already.
[[nodiscard]] std::vector<std::uint32_t> bricksFrontToBack(std::span<const KdNode> nodes,
                                                           std::array<double, 3> viewDirection);

// Perspective view from `eye`: at each node the child on the eye's side of the split first
// (low first iff eye[a] <= split).
[[nodiscard]] std::vector<std::uint32_t> bricksFrontToBackFromEye(std::span<const KdNode> nodes,
                                                                  std::array<double, 3> eye);

} // namespace tsfsl::format
