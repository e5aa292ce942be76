// kD-tree checks: an explicit stack instead of recursion (a hostile file may chain millions of
// nodes), and a reached-mark per node (so a cycle or a shared subtree stops the walk at once).
#include "KdCheck.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace tsfsl::format::detail {

std::optional<KdFault> checkKdTree(std::span<const KdNode> nodes, std::span<const BrickBox> boxes) {
    auto num = [](std::uint64_t v) { return std::to_string(v); };
    if (nodes.empty()) {
        if (boxes.empty()) return std::nullopt;
        return KdFault{0, "the tree has no nodes, but there are " + num(boxes.size()) + " bricks"};
    }
    struct Item {
        std::uint32_t node;
        std::array<double, 3> lo, hi; // the region the splits above leave to this node
    };
    constexpr double kInf = std::numeric_limits<double>::infinity();
    std::vector<std::uint8_t> reached(nodes.size(), 0);
    std::vector<std::uint32_t> leafOf(boxes.size(), 0xFFFFFFFFu);
    std::vector<Item> stack;
    stack.push_back({0, {-kInf, -kInf, -kInf}, {kInf, kInf, kInf}});
    reached[0] = 1;
    std::size_t nReached = 1;
    while (!stack.empty()) {
        const Item item = stack.back();
        stack.pop_back();
        const std::uint32_t i = item.node;
        const KdNode& n = nodes[i];
        if (n.axis > KdNode::kLeaf)
            return KdFault{i, "axis " + num(n.axis) + ": must be 0, 1, 2, or 3 (a leaf)"};
        if (n.axis == KdNode::kLeaf) {
            const std::uint32_t b = n.low;
            if (n.high != 0 || n.split != 0)
                return KdFault{i, "leaf with high = " + num(n.high) +
                                      " or a split: both must be 0 in a leaf"};
            if (b >= boxes.size())
                return KdFault{i, "leaf names brick " + num(b) + ", but there are " +
                                      num(boxes.size()) + " bricks"};
            if (leafOf[b] != 0xFFFFFFFFu)
                return KdFault{i, "leaf names brick " + num(b) + ", which leaf node " +
                                      num(leafOf[b]) + " names already"};
            leafOf[b] = i;
            for (int a = 0; a < 3; ++a)
                if (boxes[b].lo[a] < item.lo[a] || boxes[b].hi[a] > item.hi[a])
                    return KdFault{
                        i, "the box of brick " + num(b) + " crosses a split plane on axis " +
                               num(static_cast<unsigned>(a)) + " of a node above its leaf"};
            continue;
        }
        if (!std::isfinite(n.split)) return KdFault{i, "the split is not finite"};
        for (int side = 1; side >= 0; --side) { // low popped first: messages in tree order
            const std::uint32_t child = side == 0 ? n.low : n.high;
            if (child >= nodes.size())
                return KdFault{i, std::string(side == 0 ? "low" : "high") + " child " + num(child) +
                                      " is not a node (the tree has " + num(nodes.size()) +
                                      " nodes)"};
            if (reached[child])
                return KdFault{i, std::string(side == 0 ? "low" : "high") + " child " + num(child) +
                                      " is reached a second time: the nodes do not form a tree"};
            reached[child] = 1;
            ++nReached;
            Item next{child, item.lo, item.hi};
            if (side == 0)
                next.hi[n.axis] = std::min(next.hi[n.axis], n.split);
            else
                next.lo[n.axis] = std::max(next.lo[n.axis], n.split);
            stack.push_back(next);
        }
    }
    if (nReached != nodes.size())
        for (std::size_t i = 0; i < nodes.size(); ++i)
            if (!reached[i])
                return KdFault{i, "node " + num(i) + " is not reachable from the root"};
    for (std::size_t b = 0; b < boxes.size(); ++b)
        if (leafOf[b] == 0xFFFFFFFFu) return KdFault{nodes.size(), "no leaf names brick " + num(b)};
    return std::nullopt;
}

} // namespace tsfsl::format::detail
