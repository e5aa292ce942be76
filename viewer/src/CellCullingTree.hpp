// The VSBUFFER engine's culling tree (vsbuffer paper §4 "Performance tuning", after Wilhelms et
// al.): a kD tree over the cells' boxes, built once for every view. Each scanline draws the cells
// of the leaves whose boxes its sweep plane cuts; a shallow tree draws more cells than touch the
// plane, a deep one walks more nodes. Median splits of the box centres along the widest axis,
// to a fixed depth, so the tree is complete: node i has children 2i + 1 and 2i + 2, and leaf l
// (node 2^depth - 1 + l) holds cells order[leafBegin[l], leafBegin[l + 1]). A node's box is the
// union of its cells' boxes. By default the leaves hold about one cell each: deeper trees drew
// fewer cells and were faster in every measurement (docs/benchmarks.md, "The VSBUFFER baseline").
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace tsfsl::viewer {

struct CellCullingTree {
    int depth = 0;
    std::vector<std::uint32_t> order;         // the cells, leaf by leaf
    std::vector<std::uint32_t> leafBegin;     // 2^depth + 1
    std::vector<std::array<double, 6>> boxes; // per node: lo, hi (empty: lo > hi)

    // boxes: 6 per cell (lo, hi). depth < 0: about one cell per leaf (at most depth 20).
    CellCullingTree(std::span<const double> cellBoxes, int depth);

    [[nodiscard]] std::size_t leafCount() const { return leafBegin.size() - 1; }

    // Calls leaf(l) for every leaf, in order, whose box and those of all its ancestors satisfy
    // cuts(box).
    template <class Cuts, class Leaf> void visit(const Cuts& cuts, const Leaf& leaf) const {
        visitNode(0, 0, cuts, leaf);
    }

private:
    template <class Cuts, class Leaf>
    void visitNode(std::size_t node, int level, const Cuts& cuts, const Leaf& leaf) const {
        const std::array<double, 6>& b = boxes[node];
        if (b[0] > b[3] || !cuts(b)) return;
        if (level == depth) {
            leaf(node - ((std::size_t(1) << depth) - 1));
            return;
        }
        visitNode(2 * node + 1, level + 1, cuts, leaf);
        visitNode(2 * node + 2, level + 1, cuts, leaf);
    }
};

} // namespace tsfsl::viewer
