#include "tsfsl/parallel/RegionTree.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tsfsl::parallel {
namespace {

double at(const Vec3& v, int a) {
    return a == 0 ? v.x : a == 1 ? v.y : v.z;
}
void set(Vec3& v, int a, double x) {
    (a == 0 ? v.x : a == 1 ? v.y : v.z) = x;
}

bool goesHigh(const BoundingBox& b, int a, double s) {
    return !b.empty() && at(b.hi, a) > s;
}
bool goesLow(const BoundingBox& b, int a, double s) {
    return b.empty() || at(b.lo, a) < s || !goesHigh(b, a, s);
}

struct Plane {
    int axis = -1;
    double split = 0;
    double cuts = 0, imbalance = 0;
};

// The plane for a node of `k` regions (floor(k/2) low) over `sample`, or axis -1 when no plane
// inside `box` separates the sample.
Plane choosePlane(std::span<const BoundingBox> sample, const BoundingBox& box, int k,
                  const PositionGrid& grid) {
    const double want = static_cast<double>(k / 2) / k;
    Plane best;
    for (int a = 0; a < 3; ++a) {
        const double lo = at(box.lo, a), hi = at(box.hi, a);
        if (!(hi > lo)) continue;
        std::vector<double> centres;
        for (const BoundingBox& b : sample)
            if (!b.empty()) centres.push_back(0.5 * (at(b.lo, a) + at(b.hi, a)));
        if (centres.empty()) continue;
        std::sort(centres.begin(), centres.end());
        const auto n = static_cast<double>(centres.size());
        const auto quantile = [&](double f) {
            return centres[static_cast<std::size_t>(std::clamp(f * n, 0.0, n - 1))];
        };
        // the quantile (always a candidate), and the box ends near it: a plane between two
        // layers of cells cuts none
        std::vector<double> candidates{quantile(want)};
        const double from = quantile(want - 0.05), to = quantile(want + 0.05);
        std::vector<double> ends;
        for (const BoundingBox& b : sample)
            for (const double e : {at(b.lo, a), at(b.hi, a)})
                if (!b.empty() && e >= from && e <= to) ends.push_back(e);
        std::sort(ends.begin(), ends.end());
        ends.erase(std::unique(ends.begin(), ends.end()), ends.end());
        const std::size_t step = std::max<std::size_t>(1, ends.size() / 64);
        for (std::size_t i = 0; i < ends.size(); i += step)
            candidates.push_back(ends[i]);
        for (std::size_t c = 0; c < candidates.size(); ++c) {
            const double s = grid.snap(candidates[c], a);
            if (!(s > lo && s < hi)) continue;
            double cuts = 0, low = 0;
            for (const BoundingBox& b : sample) {
                cuts += goesHigh(b, a, s) && goesLow(b, a, s);
                low += !b.empty() && 0.5 * (at(b.lo, a) + at(b.hi, a)) < s;
            }
            const double imbalance = std::abs(low / n - want);
            if (c > 0 && imbalance > 0.05) continue;
            if (best.axis < 0 || cuts < best.cuts ||
                (cuts == best.cuts && imbalance < best.imbalance))
                best = {a, s, cuts, imbalance};
        }
    }
    return best;
}

void build(RegionTree& t, const std::vector<BoundingBox>& sample, const BoundingBox& box, int first,
           int k, const PositionGrid& grid) {
    const std::size_t me = t.nodes.size();
    t.nodes.emplace_back();
    if (k == 1) {
        t.nodes[me] = {format::KdNode::kLeaf, 0, static_cast<std::uint32_t>(first), 0};
        t.regions[static_cast<std::size_t>(first)] = box;
        return;
    }
    Plane p = choosePlane(sample, box, k, grid);
    if (p.axis < 0) { // no sample to go by: halve the longest side
        const Vec3 d = box.hi - box.lo;
        p.axis = d.x >= d.y && d.x >= d.z ? 0 : d.y >= d.z ? 1 : 2;
        p.split = grid.snap(0.5 * (at(box.lo, p.axis) + at(box.hi, p.axis)), p.axis);
        if (!(p.split > at(box.lo, p.axis) && p.split < at(box.hi, p.axis)))
            throw std::runtime_error("the mesh's box is too small to split into " +
                                     std::to_string(k) + " regions");
    }
    std::vector<BoundingBox> low, high;
    for (const BoundingBox& b : sample) {
        if (goesLow(b, p.axis, p.split)) low.push_back(b);
        if (goesHigh(b, p.axis, p.split)) high.push_back(b);
    }
    BoundingBox lowBox = box, highBox = box;
    set(lowBox.hi, p.axis, p.split);
    set(highBox.lo, p.axis, p.split);
    t.nodes[me] = {static_cast<std::uint8_t>(p.axis), p.split, static_cast<std::uint32_t>(me + 1),
                   0};
    build(t, low, lowBox, first, k / 2, grid);
    t.nodes[me].high = static_cast<std::uint32_t>(t.nodes.size());
    build(t, high, highBox, first + k / 2, k - k / 2, grid);
}

void collect(const RegionTree& t, std::uint32_t node, const BoundingBox& cell,
             std::vector<int>& out) {
    const format::KdNode& n = t.nodes[node];
    if (n.axis == format::KdNode::kLeaf) {
        out.push_back(static_cast<int>(n.low));
        return;
    }
    if (goesLow(cell, n.axis, n.split)) collect(t, n.low, cell, out);
    if (goesHigh(cell, n.axis, n.split)) collect(t, n.high, cell, out);
}

} // namespace

RegionTree buildRegionTree(std::span<const BoundingBox> sample, const BoundingBox& root,
                           int nRegions, const PositionGrid& grid) {
    if (nRegions < 1) throw std::invalid_argument("at least one region");
    if (root.empty()) throw std::invalid_argument("the root box is empty");
    RegionTree t;
    t.regions.resize(static_cast<std::size_t>(nRegions));
    build(t, {sample.begin(), sample.end()}, root, 0, nRegions, grid);
    return t;
}

void regionsOf(const RegionTree& tree, const BoundingBox& cell, std::vector<int>& out) {
    out.clear();
    collect(tree, 0, cell, out); // depth-first, low first: regions come out ascending
}

} // namespace tsfsl::parallel
