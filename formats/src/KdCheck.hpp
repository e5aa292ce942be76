// The kD-tree checks shared by the reader and the writer (formats/tsfsl-format.md, "kD tree").
// Internal to formats/.
#pragma once

#include "tsfsl/formats/TsfslFormat.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

namespace tsfsl::format::detail {

struct BrickBox {
    std::array<double, 3> lo{}, hi{};
};

struct KdFault {
    std::uint64_t node = 0; // the node at fault (nodes.size() for the tree as a whole)
    std::string what;
};

// Checks that the nodes form one tree rooted at node 0 (each node reached exactly once, walked
// iteratively, so a cycle or a deep chain is no danger), axes and splits are valid, the leaves
// name each brick of `boxes` exactly once, and each brick's box lies on its side of every split
// above its leaf (the condition front-to-back order needs).
[[nodiscard]] std::optional<KdFault> checkKdTree(std::span<const KdNode> nodes,
                                                 std::span<const BrickBox> boxes);

} // namespace tsfsl::format::detail
