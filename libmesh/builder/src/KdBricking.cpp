// kD-tree bricking: the split rule and its reasons are in KdBricking.hpp.
#include "tsfsl/builder/KdBricking.hpp"

#include "KdNode.hpp"
#include "KdSplitPlane.hpp"
#include "RadixSort.hpp"
#include "tsfsl/math/HugePages.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <utility>

namespace tsfsl {
namespace {

using namespace kd;

// 10 bits per axis of the box centre in the root box, interleaved (enough to keep a node's cells
// together); empty boxes last.
std::uint32_t mortonKey(const BoundingBox& b, const BoundingBox& root) {
    if (isEmptyBox(b)) return ~std::uint32_t{0};
    std::uint32_t key = 0;
    for (int a = 0; a < 3; ++a) {
        const double ext = at(root.hi, a) - at(root.lo, a);
        const double t = ext > 0 ? (0.5 * (at(b.lo, a) + at(b.hi, a)) - at(root.lo, a)) / ext : 0;
        auto q = static_cast<std::uint32_t>(std::clamp(t * 1024.0, 0.0, 1023.0));
        q = (q | (q << 16)) & 0x030000ffu; // spread the 10 bits two apart
        q = (q | (q << 8)) & 0x0300f00fu;
        q = (q | (q << 4)) & 0x030c30c3u;
        q = (q | (q << 2)) & 0x09249249u;
        key |= q << a;
    }
    return key;
}

// Cell ids sorted by key, equal keys in id order.
std::vector<Label> sortByKey(std::span<const std::uint32_t> key) {
    const std::size_t n = key.size();
    std::vector<std::pair<std::uint32_t, Label>> a(n);
    for (std::size_t i = 0; i < n; ++i)
        a[i] = {key[i], static_cast<Label>(i)};
    detail::radixSortBy(
        a, [](const auto& e) { return e.first; }, 32);
    std::vector<Label> ids = hugeVector<Label>(n);
    for (std::size_t i = 0; i < n; ++i)
        ids[i] = a[i].second;
    return ids;
}

// The caller's ids of internally numbered cells, sorted (ids are non-negative 31-bit numbers).
std::vector<Label> originalIds(const Context& ctx, std::span<const Label> cells) {
    const std::size_t n = cells.size();
    std::vector<Label> a(n);
    for (std::size_t i = 0; i < n; ++i)
        a[i] = ctx.original[static_cast<std::size_t>(cells[i])];
    if (n < 256)
        std::sort(a.begin(), a.end());
    else
        detail::radixSortBy(
            a, [](Label id) { return static_cast<std::uint32_t>(id); }, 31);
    return a;
}

std::string limitsText(const BrickingOptions& o) {
    std::string t = "maxCells " + std::to_string(o.maxCells);
    if (o.maxVertices > 0) t += ", maxVertices " + std::to_string(o.maxVertices);
    if (o.maxWords > 0) t += ", maxWords " + std::to_string(o.maxWords);
    return t;
}

[[noreturn]] void throwUnsplittable(const Context& ctx, const Node& n,
                                    const std::optional<BrickSize>& measured) {
    std::string msg = "kD bricking: " + std::to_string(n.cells.size()) +
                      " cells cannot be split into bricks within the limits (" +
                      limitsText(ctx.opt) +
                      "): their boxes overlap every candidate split plane (cells ";
    const std::vector<Label> ids = originalIds(ctx, n.cells);
    for (std::size_t i = 0; i < std::min<std::size_t>(ids.size(), 8); ++i)
        msg += (i ? ", " : "") + std::to_string(ids[i]);
    msg += n.cells.size() > 8 ? ", ...)" : ")";
    if (measured)
        msg += "; together they have " + std::to_string(measured->vertices) + " vertices and " +
               std::to_string(measured->words) + " words";
    msg += ". Allow larger bricks (TsfslBuildOptions::maxBrickCells, or 32-bit brick indices: "
           "TsfslBuildOptions::indexBits 32)";
    throw std::runtime_error(msg);
}

[[noreturn]] void throwCellTooBig(const Context& ctx, Label cell, const BrickSize& s) {
    std::string msg = "kD bricking: cell " + std::to_string(cell) + " alone has " +
                      std::to_string(s.vertices) + " vertices and " + std::to_string(s.words) +
                      " words, more than a brick may hold (" + limitsText(ctx.opt) + ")";
    if (ctx.opt.maxVertices > 0 && s.vertices > ctx.opt.maxVertices)
        msg += "; bricks with more vertices need 32-bit brick indices "
               "(TsfslBuildOptions::indexBits 32)";
    throw std::runtime_error(msg);
}

struct SideSums {
    std::int64_t cells = 0;
    double weight = 0, surface = 0;
    void add(const SideSums& o) { cells += o.cells, weight += o.weight, surface += o.surface; }
};

// Splits the cells of `n` at the plan into two new nodes (the membership rule in KdBricking.hpp),
// keeping their order (sorted), with the children's sums.
std::pair<std::unique_ptr<Node>, std::unique_ptr<Node>> partition(const Context& ctx, const Node& n,
                                                                  const Plan& p) {
    auto low = std::make_unique<Node>(), high = std::make_unique<Node>();
    low->box = high->box = n.box;
    setAt(low->box.hi, p.axis, p.pos);
    setAt(high->box.lo, p.axis, p.pos);
    low->depth = high->depth = n.depth + 1;
    low->calib = high->calib = n.calib;
    const SurfaceTest lowSurface(low->box, ctx.root), highSurface(high->box, ctx.root);
    const int a = p.axis;
    const double s = p.pos;
    const auto side = [&](const BoundingBox& b) { // bit 0: low, bit 1: high
        const bool h = at(b.hi, a) > s;
        const bool l = at(b.lo, a) < s || !h;
        return static_cast<unsigned>(l) | (static_cast<unsigned>(h) << 1);
    };
    const auto account = [](SideSums& sum, const SurfaceTest& t, const BoundingBox& b, double w) {
        ++sum.cells;
        sum.weight += w;
        if (t(b)) sum.surface += w;
    };
    const std::size_t c = n.cells.size();
    SideSums sl, sh;
    if (c < kParallelPartition) {
        low->cells.reserve(c / 2 + c / 8), high->cells.reserve(c / 2 + c / 8);
        for (const Label id : n.cells) {
            const BoundingBox& b = ctx.boxes[static_cast<std::size_t>(id)];
            const double w = ctx.weight[static_cast<std::size_t>(id)];
            const unsigned f = side(b);
            if (f & 1u) low->cells.push_back(id), account(sl, lowSurface, b, w);
            if (f & 2u) high->cells.push_back(id), account(sh, highSurface, b, w);
        }
    } else {
        // count per block, then scatter at the blocks' offsets: stable, and sums in block order
        const std::size_t nBlocks = (c + kBlock - 1) / kBlock;
        std::vector<std::uint8_t> flags(c);
        std::vector<SideSums> bl(nBlocks), bh(nBlocks);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nBlocks, 1),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t blk = r.begin(); blk != r.end(); ++blk) {
                                  for (std::size_t i = blk * kBlock;
                                       i < std::min(c, (blk + 1) * kBlock); ++i) {
                                      const auto id = static_cast<std::size_t>(n.cells[i]);
                                      const BoundingBox& b = ctx.boxes[id];
                                      const unsigned f = side(b);
                                      flags[i] = static_cast<std::uint8_t>(f);
                                      if (f & 1u) account(bl[blk], lowSurface, b, ctx.weight[id]);
                                      if (f & 2u) account(bh[blk], highSurface, b, ctx.weight[id]);
                                  }
                              }
                          });
        std::vector<std::int64_t> offLow(nBlocks + 1, 0), offHigh(nBlocks + 1, 0);
        for (std::size_t blk = 0; blk < nBlocks; ++blk) {
            offLow[blk + 1] = offLow[blk] + bl[blk].cells;
            offHigh[blk + 1] = offHigh[blk] + bh[blk].cells;
            sl.add(bl[blk]), sh.add(bh[blk]);
        }
        low->cells.resize(static_cast<std::size_t>(offLow.back()));
        high->cells.resize(static_cast<std::size_t>(offHigh.back()));
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nBlocks, 1),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t blk = r.begin(); blk != r.end(); ++blk) {
                                  auto l = static_cast<std::size_t>(offLow[blk]);
                                  auto h = static_cast<std::size_t>(offHigh[blk]);
                                  for (std::size_t i = blk * kBlock;
                                       i < std::min(c, (blk + 1) * kBlock); ++i) {
                                      if (flags[i] & 1u) low->cells[l++] = n.cells[i];
                                      if (flags[i] & 2u) high->cells[h++] = n.cells[i];
                                  }
                              }
                          });
    }
    low->stats = {sl.cells, sl.weight, sl.surface};
    high->stats = {sh.cells, sh.weight, sh.surface};
    return {std::move(low), std::move(high)};
}

bool fits(const BrickingOptions& o, const BrickSize& s) {
    return (o.maxVertices == 0 || s.vertices <= o.maxVertices) &&
           (o.maxWords == 0 || s.words <= o.maxWords);
}

// What an exact size says about the path: the vertex deficit per surface weight, words per cell.
void learn(Calib& k, const Stats& st, const BrickSize& s) {
    if (st.surface > 0)
        k.beta = std::clamp((static_cast<double>(s.vertices) - st.weight) / st.surface, 0.0, 16.0);
    if (st.cells > 0) k.omega = static_cast<double>(s.words) / static_cast<double>(st.cells);
}

void build(const Context& ctx, const Estimator& est, Node& n);

void buildChecked(const Context& ctx, const Estimator& est, Node& n) {
    if (ctx.failure->before(n.path)) {
        n.skipped = true;
        std::vector<Label>().swap(n.cells);
        return;
    }
    try {
        build(ctx, est, n);
    } catch (...) {
        // kept in the node: the first failure in depth-first order is reported, whatever the timing
        n.error = std::current_exception();
        ctx.failure->record(n.path);
    }
}

void build(const Context& ctx, const Estimator& est, Node& n) {
    const auto c = static_cast<std::int64_t>(n.cells.size());
    std::optional<BrickSize> measured;
    if (c <= ctx.opt.maxCells &&
        est.base(static_cast<double>(c), n.stats.weight, n.stats.surface, n.calib) <= kTryLeaf) {
        std::vector<Label> ids = originalIds(ctx, n.cells);
        const BrickSize s = (*ctx.measure)(ids);
        if (fits(ctx.opt, s)) {
            n.leaf = true;
            n.cells = std::move(ids); // leaves keep the caller's ids
            n.size = s;
            return;
        }
        measured = s;
        learn(n.calib, n.stats, s);
        if (c == 1) throwCellTooBig(ctx, ctx.original[static_cast<std::size_t>(n.cells[0])], s);
    }
    if (n.depth >= kMaxDepth)
        throw std::runtime_error(
            "kD bricking: the tree grew deeper than " + std::to_string(kMaxDepth) +
            " levels splitting " + std::to_string(c) + " cells (cell " +
            std::to_string(originalIds(ctx, n.cells)[0]) +
            ", ...): too many of them overlap the split planes for the limits (" +
            limitsText(ctx.opt) +
            "). Allow larger bricks (TsfslBuildOptions::maxBrickCells, or "
            "TsfslBuildOptions::indexBits 32)");
    const std::optional<Plan> plan = choosePlane(ctx, n, est);
    if (!plan) {
        // the estimate may have been pessimistic: the exact size decides
        if (!measured && c <= ctx.opt.maxCells) {
            std::vector<Label> ids = originalIds(ctx, n.cells);
            const BrickSize s = (*ctx.measure)(ids);
            if (fits(ctx.opt, s)) {
                n.leaf = true;
                n.cells = std::move(ids);
                n.size = s;
                return;
            }
            measured = s;
        }
        if (c == 1)
            throwCellTooBig(ctx, ctx.original[static_cast<std::size_t>(n.cells[0])], *measured);
        throwUnsplittable(ctx, n, measured);
    }
    auto [low, high] = partition(ctx, n, *plan);
    n.axis = plan->axis;
    n.split = plan->pos;
    std::vector<Label>().swap(n.cells);
    n.low = std::move(low);
    n.high = std::move(high);
    n.low->path = n.high->path = n.path;
    n.low->path.push_back(0);
    n.high->path.push_back(1);
    if (static_cast<std::size_t>(c) >= kParallelNode)
        tbb::parallel_invoke([&] { buildChecked(ctx, est, *n.low); },
                             [&] { buildChecked(ctx, est, *n.high); });
    else
        buildChecked(ctx, est, *n.low), buildChecked(ctx, est, *n.high);
}

// Calibrates beta and omega before the build on one probe leaf: the path from the root that
// alternates low and high children (towards the middle of the mesh) down to the first node that
// would be measured. One extra measure; without it the first leaves of every path would be
// planned with a guessed surface deficit, and many would end half full.
Calib calibrate(const Context& ctx, const Estimator& est, const Node& root) {
    Calib k;
    if (ctx.opt.maxVertices == 0 && ctx.opt.maxWords == 0) return k;
    const Node* cur = &root;
    std::unique_ptr<Node> held;
    while (true) {
        const auto c = static_cast<std::int64_t>(cur->cells.size());
        if (c <= ctx.opt.maxCells && est.base(static_cast<double>(c), cur->stats.weight,
                                              cur->stats.surface, k) <= kTryLeaf) {
            if (cur == &root) return k; // the build measures the root itself
            learn(k, cur->stats, (*ctx.measure)(originalIds(ctx, cur->cells)));
            return k;
        }
        if (cur->depth >= kMaxDepth) return k;
        const std::optional<Plan> plan = choosePlane(ctx, *cur, est);
        if (!plan) return k; // the build reports it
        auto [low, high] = partition(ctx, *cur, *plan);
        held = cur->depth % 2 == 0 ? std::move(low) : std::move(high);
        held->calib = k;
        cur = held.get();
    }
}

std::uint32_t flatten(const Node& n, KdBricks& out) {
    if (n.error) std::rethrow_exception(n.error);
    if (n.skipped) throw std::logic_error("kD bricking: a node skipped before any failure");
    const auto index = static_cast<std::uint32_t>(out.nodes.size());
    out.nodes.emplace_back();
    if (n.leaf) {
        out.nodes[index].low = static_cast<std::uint32_t>(out.boxes.size());
        out.boxes.push_back(n.box);
        out.cells.insert(out.cells.end(), n.cells.begin(), n.cells.end());
        out.cellOffsets.push_back(static_cast<Offset>(out.cells.size()));
        out.sizes.push_back(n.size);
        out.depth = std::max(out.depth, n.depth);
        return index;
    }
    const std::uint32_t low = flatten(*n.low, out);
    const std::uint32_t high = flatten(*n.high, out);
    KdTreeNode& t = out.nodes[index];
    t.axis = static_cast<std::uint8_t>(n.axis);
    t.split = n.split;
    t.low = low;
    t.high = high;
    return index;
}

} // namespace

namespace {

// buildKdBricks; `releaseInput` is called once the boxes and weights are copied in the tree's
// own order (after it they are not read).
KdBricks build(std::span<const BoundingBox> cellBoxes, std::span<const double> vertexWeight,
               const BrickingOptions& options, const BrickMeasure& measure,
               const std::function<void()>& releaseInput) {
    if (vertexWeight.size() != cellBoxes.size())
        throw std::invalid_argument("kD bricking: " + std::to_string(vertexWeight.size()) +
                                    " vertex weights for " + std::to_string(cellBoxes.size()) +
                                    " cells");
    if (cellBoxes.size() > static_cast<std::size_t>(kMaxLabel))
        throw std::invalid_argument("kD bricking: more cells than 32-bit labels address");
    if (options.maxCells < 1 || options.maxVertices < 0 || options.maxWords < 0)
        throw std::invalid_argument("kD bricking: maxCells must be at least 1, maxVertices and "
                                    "maxWords at least 0");
    if (!measure) throw std::invalid_argument("kD bricking: no measure");

    const std::size_t n = cellBoxes.size();
    Context ctx;
    ctx.opt = options;
    ctx.measure = &measure;
    FirstFailure failure;
    ctx.failure = &failure;
    auto root = std::make_unique<Node>();
    root->cells = hugeVector<Label>(n);
    std::iota(root->cells.begin(), root->cells.end(), Label{0});

    // the root box and sums, in fixed blocks (the same sums whatever the thread count)
    const std::size_t nBlocks = (n + kBlock - 1) / kBlock;
    std::vector<BoundingBox> blockBox(nBlocks);
    std::vector<double> blockWeight(nBlocks, 0.0);
    std::vector<std::int64_t> blockBad(nBlocks, -1);
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, nBlocks, 1),
        [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t blk = r.begin(); blk != r.end(); ++blk) {
                for (std::size_t i = blk * kBlock; i < std::min(n, (blk + 1) * kBlock); ++i) {
                    const BoundingBox& b = cellBoxes[i];
                    const bool finite = std::isfinite(b.lo.x) && std::isfinite(b.lo.y) &&
                                        std::isfinite(b.lo.z) && std::isfinite(b.hi.x) &&
                                        std::isfinite(b.hi.y) && std::isfinite(b.hi.z);
                    const bool ok =
                        finite && b.lo.x <= b.hi.x && b.lo.y <= b.hi.y && b.lo.z <= b.hi.z;
                    if (ok) blockBox[blk].add(b.lo), blockBox[blk].add(b.hi);
                    if (((!ok && !isEmptyBox(b)) || !std::isfinite(vertexWeight[i]) ||
                         vertexWeight[i] < 0) &&
                        blockBad[blk] < 0)
                        blockBad[blk] = static_cast<std::int64_t>(i);
                    blockWeight[blk] += vertexWeight[i];
                }
            }
        });
    for (std::size_t blk = 0; blk < nBlocks; ++blk) {
        if (blockBad[blk] >= 0)
            throw std::invalid_argument("kD bricking: cell " + std::to_string(blockBad[blk]) +
                                        " has a malformed box or vertex weight (NaN, infinite, "
                                        "inverted or negative)");
        if (!blockBox[blk].empty()) ctx.root.add(blockBox[blk].lo), ctx.root.add(blockBox[blk].hi);
        root->stats.weight += blockWeight[blk];
    }
    if (options.root) {
        const BoundingBox& r = *options.root;
        if (!ctx.root.empty() &&
            !(r.lo.x <= ctx.root.lo.x && r.lo.y <= ctx.root.lo.y && r.lo.z <= ctx.root.lo.z &&
              ctx.root.hi.x <= r.hi.x && ctx.root.hi.y <= r.hi.y && ctx.root.hi.z <= r.hi.z))
            throw std::invalid_argument("kD bricking: the cell boxes reach beyond the given root");
        ctx.root = r;
    }
    root->stats.cells = static_cast<std::int64_t>(n);
    root->box = ctx.root;

    // internal numbering: Morton order of the box centres (empty boxes last), ties by id
    std::vector<std::uint32_t> keys(n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kBlock),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i)
                              keys[i] = mortonKey(cellBoxes[i], ctx.root);
                      });
    const std::vector<Label> original = sortByKey(keys);
    std::vector<std::uint32_t>().swap(keys);
    std::vector<BoundingBox> boxes = hugeVector<BoundingBox>(n);
    std::vector<double> weight = hugeVector<double>(n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kBlock),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                              const auto id = static_cast<std::size_t>(original[i]);
                              boxes[i] = cellBoxes[id];
                              weight[i] = vertexWeight[id];
                          }
                      });
    if (releaseInput) releaseInput();
    ctx.boxes = boxes;
    ctx.weight = weight;
    ctx.original = original;

    KdBricks out;
    out.bounds = ctx.root;
    if (n == 0) { // one empty brick, so that there is a root
        out.nodes.push_back({KdTreeNode::kLeaf, 0, 0, 0});
        out.boxes.push_back(ctx.root);
        out.cellOffsets.push_back(0);
        out.sizes.push_back({});
        return out;
    }
    const Estimator est(ctx.opt);
    root->calib = calibrate(ctx, est, *root);
    buildChecked(ctx, est, *root);
    out.cells.reserve(n + n / 4);
    flatten(*root, out);
    return out;
}

} // namespace

KdBricks buildKdBricks(std::span<const BoundingBox> cellBoxes, std::span<const double> vertexWeight,
                       const BrickingOptions& options, const BrickMeasure& measure) {
    return build(cellBoxes, vertexWeight, options, measure, {});
}

KdBricks buildKdBricksConsuming(std::vector<BoundingBox>&& cellBoxes,
                                std::vector<double>&& vertexWeight, const BrickingOptions& options,
                                const BrickMeasure& measure) {
    return build(cellBoxes, vertexWeight, options, measure, [&] {
        std::vector<BoundingBox>().swap(cellBoxes);
        std::vector<double>().swap(vertexWeight);
    });
}

} // namespace tsfsl
