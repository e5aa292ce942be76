// The choice of a kD node's split plane (the rule in KdBricking.hpp): candidate planes ranked on a
// sample of the node's cells, the best few recounted on all of them where a sampling error could
// cost a leaf.
#pragma once

#include "KdNode.hpp"

#include <optional>

namespace tsfsl::kd {

struct Plan {
    int axis = 0;
    double pos = 0;
};

// Chooses the split plane of a node (the rule in KdBricking.hpp); none if no plane leaves a cell
// out of each side.
[[nodiscard]] std::optional<Plan> choosePlane(const Context& ctx, const Node& n,
                                              const Estimator& est);

} // namespace tsfsl::kd
