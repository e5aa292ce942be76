// RegionTree: the top of the whole mesh's kD tree (paper §4.1) when its bricks are built on
// several MPI ranks: `root` split into one region per rank, each a kD node whose subtree that
// rank builds (TsfslBuilder.hpp's TsfslPart). Planes are chosen on a sample of cell boxes, so
// every rank can build its tree from the same few thousand boxes.
//
// Membership is the rule of the bricks below (KdBricking.hpp): at a split (axis a, position s) a
// cell goes high if its box has hi[a] > s, low if lo[a] < s or if it does not go high. A cell
// straddling a plane is in both regions, as in two bricks.
//
// Split rule: a node for k regions puts floor(k/2) of them low, at the plane of the three axes
// that cuts the fewest sample boxes among those leaving floor(k/2)/k of the sample's box centres
// low, give or take 5% of them (ties: the more balanced plane). Planes lie on `grid`, as the
// file's planes do.
#pragma once

#include "tsfsl/builder/TsfslBuilder.hpp"
#include "tsfsl/formats/TsfslFormat.hpp"
#include "tsfsl/mesh/Geometry.hpp"

#include <span>
#include <vector>

namespace tsfsl::parallel {

struct RegionTree {
    std::vector<format::KdNode> nodes; // depth-first, low child first; a leaf's `low`: its region
    std::vector<BoundingBox> regions;  // per region, its box
};

// Throws std::invalid_argument for nRegions < 1 or an empty root.
RegionTree buildRegionTree(std::span<const BoundingBox> sample, const BoundingBox& root,
                           int nRegions, const PositionGrid& grid);

// The regions a cell of box `cell` belongs to, ascending.
void regionsOf(const RegionTree& tree, const BoundingBox& cell, std::vector<int>& out);

} // namespace tsfsl::parallel
