// RegionTree (the top of the distributed build's kD tree): the regions tile the root, every box
// is in the regions the membership rule puts it in, planes lie on the grid, and the sample's
// cells are shared out about evenly, for 1 to 9 regions over random and layered boxes.
#include "tsfsl/parallel/RegionTree.hpp"

#include <algorithm>
#include <gtest/gtest.h>
#include <random>
#include <vector>

namespace tsfsl::parallel {
namespace {

double volume(const BoundingBox& b) {
    const Vec3 s = b.size();
    return s.x * s.y * s.z;
}

// The rule of KdBricking.hpp, box against region: on every axis, hi > lo of the region unless
// that is the root's face, and lo < hi of the region (or hi <= it) unless that is the root's.
bool inRegion(const BoundingBox& c, const BoundingBox& r, const BoundingBox& root) {
    for (int a = 0; a < 3; ++a) {
        if (r.lo[a] != root.lo[a] && !(c.hi[a] > r.lo[a])) return false;
        if (r.hi[a] != root.hi[a] && !(c.lo[a] < r.hi[a] || c.hi[a] <= r.hi[a])) return false;
    }
    return true;
}

std::vector<BoundingBox> randomBoxes(int n, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> at(0, 1), size(0.001, 0.05);
    std::vector<BoundingBox> out;
    for (int i = 0; i < n; ++i) {
        BoundingBox b;
        const Vec3 lo{at(rng), 0.5 * at(rng), 0.25 * at(rng)};
        b.add(lo), b.add(lo + Vec3{size(rng), size(rng), size(rng)});
        out.push_back(b);
    }
    return out;
}

void check(const std::vector<BoundingBox>& boxes, int nRegions) {
    BoundingBox root;
    for (const BoundingBox& b : boxes)
        root.add(b.lo), root.add(b.hi);
    PositionGrid grid{std::ldexp(1.0, -20), {0.5, 0.25, 0.125}};
    const RegionTree t = buildRegionTree(boxes, root, nRegions, grid);
    ASSERT_EQ(t.regions.size(), static_cast<std::size_t>(nRegions));
    double tiled = 0;
    for (const BoundingBox& r : t.regions)
        tiled += volume(r);
    EXPECT_NEAR(tiled, volume(root), 1e-9 * volume(root));
    for (const format::KdNode& n : t.nodes) {
        if (n.axis < 3) {
            EXPECT_EQ(n.split, grid.snap(n.split, n.axis)) << "a plane off the grid";
        }
    }
    std::vector<int> got, perRegion(static_cast<std::size_t>(nRegions), 0);
    for (const BoundingBox& b : boxes) {
        regionsOf(t, b, got);
        ASSERT_FALSE(got.empty());
        EXPECT_TRUE(std::is_sorted(got.begin(), got.end()));
        for (int r = 0; r < nRegions; ++r) {
            const bool in = std::binary_search(got.begin(), got.end(), r);
            EXPECT_EQ(in, inRegion(b, t.regions[static_cast<std::size_t>(r)], root))
                << "region " << r;
            perRegion[static_cast<std::size_t>(r)] += in;
        }
    }
    // balance: within the 5% window per split, plus the cells cut
    const double even = static_cast<double>(boxes.size()) / nRegions;
    for (int r = 0; r < nRegions; ++r) {
        EXPECT_GT(perRegion[static_cast<std::size_t>(r)], 0.6 * even) << "region " << r;
        EXPECT_LT(perRegion[static_cast<std::size_t>(r)], 1.6 * even) << "region " << r;
    }
}

TEST(RegionTree, RandomBoxes) {
    const std::vector<BoundingBox> boxes = randomBoxes(4000, 5);
    for (int n = 1; n <= 9; ++n)
        check(boxes, n);
}

// Layers of unit cubes: the planes fall between layers, so no cell is in two regions.
TEST(RegionTree, LayersAreNotCut) {
    std::vector<BoundingBox> boxes;
    for (int i = 0; i < 16; ++i)
        for (int j = 0; j < 8; ++j)
            for (int k = 0; k < 4; ++k) {
                BoundingBox b;
                b.add({double(i), double(j), double(k)}), b.add({i + 1.0, j + 1.0, k + 1.0});
                boxes.push_back(b);
            }
    check(boxes, 4);
    BoundingBox root;
    for (const BoundingBox& b : boxes)
        root.add(b.lo), root.add(b.hi);
    const RegionTree t = buildRegionTree(boxes, root, 4, {1.0 / 1024, {8, 4, 2}});
    std::vector<int> got;
    for (const BoundingBox& b : boxes) {
        regionsOf(t, b, got);
        EXPECT_EQ(got.size(), 1u);
    }
}

TEST(RegionTree, BadArguments) {
    EXPECT_THROW(buildRegionTree({}, BoundingBox{}, 2, {}), std::invalid_argument);
    BoundingBox unit;
    unit.add({0, 0, 0}), unit.add({1, 1, 1});
    EXPECT_THROW(buildRegionTree({}, unit, 0, {}), std::invalid_argument);
    // no sample: the longest side is halved
    const RegionTree t = buildRegionTree({}, unit, 2, {1.0 / 1024, {0.5, 0.5, 0.5}});
    EXPECT_EQ(t.regions[0].hi.x, 0.5);
}

} // namespace
} // namespace tsfsl::parallel
