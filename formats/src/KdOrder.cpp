// Front-to-back order: a depth-first walk of the kD-tree with an explicit stack, the near child
// pushed last so that it is popped first (paper §4.1). The reached-marks make a malformed tree an
// exception, not a hang.
#include "tsfsl/formats/KdOrder.hpp"

#include <stdexcept>
#include <string>

namespace tsfsl::format {
namespace {

template <class LowFirst>
std::vector<std::uint32_t> frontToBack(std::span<const KdNode> nodes, LowFirst lowFirst) {
    std::vector<std::uint32_t> order;
    if (nodes.empty()) return order;
    std::vector<std::uint8_t> reached(nodes.size(), 0);
    std::vector<std::uint32_t> stack{0};
    reached[0] = 1;
    auto bad = [](std::uint32_t i, const std::string& what) {
        return std::invalid_argument("kD-tree node " + std::to_string(i) + ": " + what);
    };
    while (!stack.empty()) {
        const std::uint32_t i = stack.back();
        stack.pop_back();
        const KdNode& n = nodes[i];
        if (n.axis == KdNode::kLeaf) {
            order.push_back(n.low);
            continue;
        }
        if (n.axis > KdNode::kLeaf) throw bad(i, "axis " + std::to_string(n.axis));
        const bool low = lowFirst(n);
        for (const std::uint32_t child : {low ? n.high : n.low, low ? n.low : n.high}) {
            if (child >= nodes.size())
                throw bad(i, "child " + std::to_string(child) + " out of range");
            if (reached[child]) throw bad(i, "child " + std::to_string(child) + " reached twice");
            reached[child] = 1;
            stack.push_back(child);
        }
    }
    return order;
}

} // namespace

std::vector<std::uint32_t> bricksFrontToBack(std::span<const KdNode> nodes,
                                             std::array<double, 3> viewDirection) {
    return frontToBack(nodes, [&](const KdNode& n) { return viewDirection[n.axis] > 0; });
}

std::vector<std::uint32_t> bricksFrontToBackFromEye(std::span<const KdNode> nodes,
                                                    std::array<double, 3> eye) {
    return frontToBack(nodes, [&](const KdNode& n) { return eye[n.axis] <= n.split; });
}

} // namespace tsfsl::format
