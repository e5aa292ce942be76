#include "CellCullingTree.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace tsfsl::viewer {

namespace {

constexpr std::array<double, 6> kEmpty{HUGE_VAL,  HUGE_VAL,  HUGE_VAL,
                                       -HUGE_VAL, -HUGE_VAL, -HUGE_VAL};

void grow(std::array<double, 6>& box, const double* b) {
    for (int k = 0; k < 3; ++k) {
        box[k] = std::min(box[k], b[k]);
        box[3 + k] = std::max(box[3 + k], b[3 + k]);
    }
}

} // namespace

CellCullingTree::CellCullingTree(std::span<const double> cellBoxes, int wantDepth) {
    const std::size_t n = cellBoxes.size() / 6;
    if (wantDepth < 0) {
        wantDepth = 0;
        while (wantDepth < 20 && (n >> wantDepth) > 1)
            ++wantDepth;
    }
    depth = wantDepth;
    order.resize(n);
    std::iota(order.begin(), order.end(), 0u);
    const std::size_t leaves = std::size_t(1) << depth;
    leafBegin.assign(leaves + 1, 0);
    boxes.assign(2 * leaves - 1, kEmpty);
    auto centre = [&](std::uint32_t c, int axis) {
        return cellBoxes[6 * c + axis] + cellBoxes[6 * c + 3 + axis];
    };
    // (iterative over nodes in index order: a node's range is set before its children's)
    std::vector<std::array<std::size_t, 2>> range(boxes.size());
    range[0] = {0, n};
    for (std::size_t node = 0; node < boxes.size(); ++node) {
        const auto [b, e] = range[node];
        std::array<double, 6>& box = boxes[node];
        for (std::size_t i = b; i < e; ++i)
            grow(box, &cellBoxes[6 * order[i]]);
        if (node >= leaves - 1) {
            leafBegin[node - (leaves - 1)] = std::uint32_t(b);
            continue;
        }
        int axis = 0;
        for (int k = 1; k < 3; ++k)
            if (box[3 + k] - box[k] > box[3 + axis] - box[axis]) axis = k;
        const std::size_t mid = b + (e - b) / 2;
        std::nth_element(
            order.begin() + b, order.begin() + mid, order.begin() + e,
            [&](std::uint32_t x, std::uint32_t y) { return centre(x, axis) < centre(y, axis); });
        range[2 * node + 1] = {b, mid};
        range[2 * node + 2] = {mid, e};
    }
    leafBegin[leaves] = std::uint32_t(n);
}

} // namespace tsfsl::viewer
