// kD-tree bricking (paper §4.1; hybrid paper §3.1): the mesh's bounding box is split by axis-
// aligned planes until every leaf (a brick) holds at most `maxCells` cells and its cells use at
// most `maxVertices` vertices (and `maxWords` TSFSL words). A cell is in every brick its bounding
// box overlaps (not clipped): a cell straddling a split plane goes to both children, so planes are
// chosen to cut few cells (among candidate planes near the middle, the one cutting the fewest).
//
// Membership rule at a split (axis a, position s): a cell goes to the high child if its box has
// hi[a] > s, to the low child if lo[a] < s or if it does not go high. So a cell touching s from one
// side goes only to that side, and a cell of zero extent at s (or an empty box) goes low.
// Equivalently, a cell is in brick b iff on every axis a: hi[a] > b.lo[a] unless b.lo[a] is the
// root's face, and (lo[a] < b.hi[a] or hi[a] <= b.hi[a]) unless b.hi[a] is the root's face.
//
// Split rule (per node; all three axes):
//  * Candidate planes, on a deterministic subsample of the node's cells (<= 2048, one per stratum
//    of the cells in Morton order of their centres): the midpoint of every gap between consecutive
//    cell-box face positions strictly inside the node box, and every position where a box ends
//    (hi). Box ends give the exact splits between the cell layers of a structured grid (no cut);
//    gap midpoints give the best planes where boxes interleave (a jittered or unstructured mesh:
//    the plane through the middle of one layer of cells).
//  * Only planes that leave a sample cell out of each child (so a cell out of each child) and put
//    30-70% of the cells on the low side are considered (all planes with progress if none does);
//    of each axis, the fewest-cut plane of every 1/256 of that balance range.
//  * The plane minimising the estimated final cell overhead of the subtree wins:
//        cut cells + kappa * (A(low child, k_low) + A(high child, k_high)),
//    where A(box, k) is the summed cross-section (in cells) of the planes that split the child's
//    box into k leaves (halving the longest side each time), kappa the node's fewest cut cells per
//    cell of cross-section, and k the leaves the child will need: its size grown by those future
//    cuts and their new surface, over the limits (margins on the estimated parts only). A plane
//    cutting a few more cells thus wins when it saves a leaf (a leaf costs about one leaf face of
//    cut cells), and sides end near multiples of the leaf size; ties go to fewer leaves, then to
//    the more balanced split.
//  * In nodes needing <= 16 leaves, where a sampling error can cost a leaf, the 8 best planes by
//    sampled counts (as they are, and with a two-standard-error margin) and the fewest-cut one
//    are recounted exactly on all cells (one pass) and ranked again; higher up the best by the
//    sampled counts with their margin is taken (the children plan again on their own cells).
//  * Vertices are estimated as sum(vertexWeight) + beta * (weight of the cells reaching the node's
//    inner faces), words as omega * cells; beta and omega come from the last `measure` on the
//    node's path (the first from one probe leaf measured before the build). A node is measured
//    (about once per leaf) when it has <= maxCells cells and its estimate is within 3% of the
//    limits; if the exact size fits it is a leaf, else it is split further.
// Big nodes are partitioned in parallel (fixed blocks) and subtrees built as parallel tasks; the
// result does not depend on the thread count or timing (nodes and bricks numbered depth-first,
// low child first; all decisions depend only on the node's own cells and its path). A failure
// stops the build of the subtrees after it depth-first; the first failure depth-first is thrown.
#pragma once

#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

namespace tsfsl {

struct BrickingOptions {
    std::int64_t maxCells = 65536;    // >= 1
    std::int64_t maxVertices = 65536; // 0: no limit
    std::int64_t maxWords = 0;        // 0: no limit
    // The root box: a node of a larger tree (one MPI rank's region, TsfslBuilder.hpp's
    // TsfslPart), which every cell box must lie in. Empty: the union of the cell boxes.
    std::optional<BoundingBox> root;
};

// The exact size of a candidate brick holding `cells` (sorted global cell ids).
struct BrickSize {
    std::int64_t vertices = 0;
    std::int64_t words = 0;
    bool operator==(const BrickSize&) const = default;
};
// Must be thread-safe: it is called concurrently for different subtrees.
using BrickMeasure = std::function<BrickSize(std::span<const Label> cells)>;

struct KdTreeNode {
    static constexpr std::uint8_t kLeaf = 3;
    std::uint8_t axis = kLeaf; // 0, 1, 2: inner node; kLeaf: `low` is the brick index
    double split = 0;
    std::uint32_t low = 0, high = 0; // child node indices
    bool operator==(const KdTreeNode&) const = default;
};

struct KdBricks {
    std::vector<KdTreeNode> nodes;      // nodes[0] is the root; depth-first, low child first
    std::vector<BoundingBox> boxes;     // per brick: its kD leaf box (bricks in leaf order)
    std::vector<Offset> cellOffsets{0}; // per brick: cells [cellOffsets[b], cellOffsets[b+1])
    std::vector<Label> cells;           // sorted global cell ids of each brick
    std::vector<BrickSize> sizes;       // per brick: as measured
    BoundingBox bounds;                 // the root box: the union of all cell boxes
    int depth = 0;                      // levels below the root of the deepest leaf
    [[nodiscard]] std::size_t nBricks() const { return boxes.size(); }
    [[nodiscard]] std::span<const Label> cellsOf(std::size_t b) const {
        return {cells.data() + cellOffsets[b],
                static_cast<std::size_t>(cellOffsets[b + 1] - cellOffsets[b])};
    }
    // (sum of brick cell counts - nCells) / nCells
    [[nodiscard]] double cellOverhead(Label nCells) const {
        return nCells > 0
                   ? static_cast<double>(static_cast<std::int64_t>(cells.size()) - nCells) / nCells
                   : 0;
    }
};

// cellBoxes: the bounding box of each cell's vertices (finite, or the default empty box for a
// cell without vertices, which goes low at every split). vertexWeight: an estimate of the
// vertices each cell adds to a brick (the sum over a brick's cells estimates its vertex count;
// `measure` gives the exact size of a candidate leaf). No cells: one empty brick.
// Throws std::invalid_argument for inconsistent input (sizes, NaN boxes, maxCells < 1, no
// measure), and std::runtime_error, naming the cells, when a set of cells cannot be split below
// the limits (one cell with more than maxVertices, or cells whose boxes overlap every candidate
// plane); exceptions from `measure` are passed on. With several failures, the first in the
// depth-first order is reported.
KdBricks buildKdBricks(std::span<const BoundingBox> cellBoxes, std::span<const double> vertexWeight,
                       const BrickingOptions& options, const BrickMeasure& measure);
// The same, consuming the boxes and weights: they are freed once copied in the tree's own order,
// which saves a copy of them (a box and a weight per cell) at the build's peak.
KdBricks buildKdBricksConsuming(std::vector<BoundingBox>&& cellBoxes,
                                std::vector<double>&& vertexWeight, const BrickingOptions& options,
                                const BrickMeasure& measure);

} // namespace tsfsl
