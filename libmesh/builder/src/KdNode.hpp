// What the kD bricking's build (KdBricking.cpp) and its choice of a node's split plane
// (KdSplitPlane.cpp) share: the tuning constants, a node of the tree under construction, the
// build's context, the surface test and the size estimator. The rule itself is in KdBricking.hpp.
#pragma once

#include "tsfsl/builder/KdBricking.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <span>
#include <vector>

namespace tsfsl::kd {

constexpr double kInf = std::numeric_limits<double>::infinity();

constexpr std::size_t kSampleCells = 2048; // planes are ranked on at most this many cells
constexpr int kBuckets = 256; // per axis: the fewest-cut plane of each 1/256 of balance
constexpr double kBalanceLo = 0.3, kBalanceHi = 0.7;
// In nodes that need at most kRecountLeaves leaves (where a sampling error can cost a leaf), the
// best kShortlist ranked planes are recounted on all cells and the best by exact counts wins.
constexpr int kShortlist = 8;
constexpr std::int64_t kRecountLeaves = 16;
// Planning margins, only on what is estimated (exact cell counts get none, so that a structured
// grid's layers can fill leaves exactly): the future cuts may be 30% more than modelled (smaller
// nodes cut relatively more), the calibrated surface deficit 10% and the words 3% more.
constexpr double kCutMargin = 0.3;
constexpr double kSurfaceMargin = 0.1;
constexpr double kWordsMargin = 0.03;
constexpr double kRounding = 1e-9; // floating-point noise of exact counts
constexpr double kTryLeaf = 1.03;  // measure a node estimated up to 3% over the limits
constexpr int kExactSplits = 16;   // future cuts simulated plane by plane up to this many leaves
constexpr int kMaxDepth = 200;     // each split drops a cell from each side: this only stops crawls
constexpr double kDefaultBeta = 0.5; // a hex grid's surface points are half missing from weights
constexpr std::size_t kParallelNode = std::size_t{1} << 15;      // subtrees run as tasks above
constexpr std::size_t kParallelPartition = std::size_t{1} << 17; // cells counted in blocks above
constexpr std::size_t kBlock = std::size_t{1} << 14; // fixed: the sums do not depend on threads

using Dims = std::array<double, 3>;

inline double at(const Vec3& v, int a) {
    return a == 0 ? v.x : (a == 1 ? v.y : v.z);
}
inline void setAt(Vec3& v, int a, double s) {
    (a == 0 ? v.x : (a == 1 ? v.y : v.z)) = s;
}
inline bool isEmptyBox(const BoundingBox& b) {
    return b.lo.x == kInf && b.lo.y == kInf && b.lo.z == kInf && b.hi.x == -kInf &&
           b.hi.y == -kInf && b.hi.z == -kInf;
}
inline std::size_t ax(int a) {
    return static_cast<std::size_t>(a);
}

// What `measure` taught on the node's path.
struct Calib {
    double beta = kDefaultBeta; // vertices missing from the weight sum per surface-cell weight
    double omega = -1;          // words per cell (< 0: not measured yet)
};

struct Stats {
    std::int64_t cells = 0;
    double weight = 0;
    double surface = 0; // weight of the cells reaching an inner face of the node box
};

struct Node {
    BoundingBox box;
    int depth = 0;
    std::vector<Label> cells; // internal numbers, sorted (a leaf's: the caller's ids, sorted)
    Stats stats;
    Calib calib;
    bool leaf = false;
    BrickSize size;
    int axis = 0;
    double split = 0;
    std::unique_ptr<Node> low, high;
    std::exception_ptr error;
    std::vector<std::uint8_t> path; // 0: low, 1: high, from the root (depth-first order)
    bool skipped = false;           // not built: a failure comes earlier depth-first
};

// The depth-first-first failing node's path: nodes after it need not be built (the build fails
// with that node's error, the same whatever the timing), nodes before it still are (one of them
// may fail too, and come first).
class FirstFailure {
public:
    // True if a failure is recorded that comes before `path` depth-first.
    [[nodiscard]] bool before(const std::vector<std::uint8_t>& path) const {
        const std::lock_guard lock(mutex_);
        return failed_ && precedes(failure_, path);
    }
    void record(const std::vector<std::uint8_t>& path) {
        const std::lock_guard lock(mutex_);
        if (!failed_ || precedes(path, failure_)) failure_ = path, failed_ = true;
    }

private:
    // Depth-first (pre-order): an ancestor (a prefix) precedes its subtree; else the lower branch.
    static bool precedes(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
        return std::lexicographical_compare(a.begin(), a.end(), b.begin(), b.end());
    }
    mutable std::mutex mutex_;
    bool failed_ = false;
    std::vector<std::uint8_t> failure_;
};

// Cells are numbered internally in Morton order of their box centres, boxes and weights copied in
// that order: a node's cells then lie together in memory (a solver's numbering may scatter them:
// every pass over a node would miss the cache on each cell).
struct Context {
    std::span<const BoundingBox> boxes; // by internal number
    std::span<const double> weight;
    std::span<const Label> original; // internal number -> caller's cell id
    BrickingOptions opt;
    const BrickMeasure* measure = nullptr;
    BoundingBox root;
    FirstFailure* failure = nullptr;
};

// A cell is at the surface of a node when its box reaches an inner face (not the root's) of the
// node box: the points beyond that face are shared with cells outside, so its weight undercounts.
struct SurfaceTest {
    Dims lo{}, hi{};
    SurfaceTest(const BoundingBox& b, const BoundingBox& root) {
        for (int a = 0; a < 3; ++a) {
            lo[ax(a)] = at(b.lo, a) > at(root.lo, a) ? at(b.lo, a) : -kInf;
            hi[ax(a)] = at(b.hi, a) < at(root.hi, a) ? at(b.hi, a) : kInf;
        }
    }
    [[nodiscard]] bool operator()(const BoundingBox& c) const {
        return c.lo.x <= lo[0] || c.lo.y <= lo[1] || c.lo.z <= lo[2] || c.hi.x >= hi[0] ||
               c.hi.y >= hi[1] || c.hi.z >= hi[2];
    }
};

// The sides of a box measured in cells (so that their product is the cell count); a cube when the
// box is flat.
inline Dims cellUnits(const BoundingBox& b, double c) {
    const Vec3 s = b.size();
    const double v = s.x * s.y * s.z;
    if (!(v > 0) || !(c > 0)) {
        const double e = std::cbrt(std::max(c, 0.0));
        return {e, e, e};
    }
    const double f = std::cbrt(c / v);
    return {s.x * f, s.y * f, s.z * f};
}

// The summed cross-sections (in cells) of the planes that split a box into k leaves, each plane
// across the longest side in leaf proportion: plane by plane up to kExactSplits leaves, beyond
// that (cube-like leaves) the leaves' surface minus the box's, halved.
inline double splitArea(const Dims& d, std::int64_t k) {
    if (k <= 1) return 0;
    if (k > kExactSplits) {
        const double v = d[0] * d[1] * d[2];
        return std::max(0.0, 3 * std::cbrt(v * v * static_cast<double>(k)) -
                                 (d[0] * d[1] + d[1] * d[2] + d[0] * d[2]));
    }
    const int a = d[0] >= d[1] ? (d[0] >= d[2] ? 0 : 2) : (d[1] >= d[2] ? 1 : 2);
    const std::int64_t kl = k / 2, kh = k - kl;
    Dims dl = d, dh = d;
    dl[ax(a)] *= static_cast<double>(kl) / static_cast<double>(k);
    dh[ax(a)] *= static_cast<double>(kh) / static_cast<double>(k);
    const double section = d[ax((a + 1) % 3)] * d[ax((a + 2) % 3)];
    const double lowArea = splitArea(dl, kl);
    return section + lowArea + (kl == kh ? lowArea : splitArea(dh, kh));
}

// Cells cut, and surface cells made, per cell of cross-section: the node's fewest-cut plane.
struct Rates {
    double kappa = 0;
    double sigma = 0;
};

// Size estimates relative to the limits (1 = a full leaf).
class Estimator {
public:
    explicit Estimator(const BrickingOptions& o) : o_(o) {}

    // The node as one leaf (no margins: a node this small is measured).
    [[nodiscard]] double base(double c, double w, double sw, const Calib& k) const {
        return size(c, w, sw, k, 0, 0, false);
    }

    // The leaves a node (c cells of weight w, surface weight sw, box sides d in cells) will need:
    // the fewest k such that its size, grown by the cuts and new surface of splitting it into k
    // leaves, fits k leaves. `sampling`: the relative error margin of sampled counts.
    [[nodiscard]] std::int64_t leaves(double c, double w, double sw, const Dims& d, const Calib& k,
                                      const Rates& r, double sampling) const {
        const double grow = 1 + kRounding + sampling;
        const auto need = [&](double nu) {
            return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(nu * grow)));
        };
        std::int64_t n = need(size(c, w, sw, k, 0, 0, true));
        for (int it = 0; it < 64 && n > 1; ++it) {
            const double area = splitArea(d, n) * (1 + kCutMargin);
            const std::int64_t m = need(size(c, w, sw, k, r.kappa * area, r.sigma * area, true));
            if (m <= n) break;
            n = m;
        }
        return n;
    }

private:
    // c cells of weight w and surface weight sw, grown by d cut cells and `fresh` new surface
    // cells, relative to the limits; with `margins`, the calibrated parts made larger.
    [[nodiscard]] double size(double c, double w, double sw, const Calib& k, double d, double fresh,
                              bool margins) const {
        const double wbar = c > 0 ? w / c : 0;
        double nu = (c + d) / static_cast<double>(o_.maxCells);
        if (o_.maxVertices > 0) {
            const double deficit =
                (margins ? 1 + kSurfaceMargin : 1) * k.beta * (sw + wbar * fresh);
            nu = std::max(nu, (w + wbar * d + deficit) / static_cast<double>(o_.maxVertices));
        }
        if (o_.maxWords > 0 && k.omega >= 0)
            nu = std::max(nu, (margins ? 1 + kWordsMargin : 1) * k.omega * (c + d) /
                                  static_cast<double>(o_.maxWords));
        return nu;
    }

    const BrickingOptions& o_;
};

} // namespace tsfsl::kd
