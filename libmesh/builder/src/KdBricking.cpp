// kD-tree bricking: the split rule and its reasons are in KdBricking.hpp.
#include "tsfsl/builder/KdBricking.hpp"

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

double at(const Vec3& v, int a) {
    return a == 0 ? v.x : (a == 1 ? v.y : v.z);
}
void setAt(Vec3& v, int a, double s) {
    (a == 0 ? v.x : (a == 1 ? v.y : v.z)) = s;
}
bool isEmptyBox(const BoundingBox& b) {
    return b.lo.x == kInf && b.lo.y == kInf && b.lo.z == kInf && b.hi.x == -kInf &&
           b.hi.y == -kInf && b.hi.z == -kInf;
}
std::size_t ax(int a) {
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
Dims cellUnits(const BoundingBox& b, double c) {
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
double splitArea(const Dims& d, std::int64_t k) {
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

// One candidate plane with its counts (on the sample, or exact).
struct Candidate {
    int axis = 0;
    double pos = 0;
    double low = 0, high = 0, cut = 0;    // cells
    double wLow = 0, wHigh = 0, wCut = 0; // weight
    double touchLow = 0, touchHigh = 0;   // cells with hi == pos (low side), lo == pos (high side)
    double wTouchLow = 0, wTouchHigh = 0;
    double sLow = -1, sHigh = -1; // exact surface weight of the sides (< 0: not counted)
    [[nodiscard]] double balance() const { return low / (low + high); }
    [[nodiscard]] bool inRange() const {
        const double x = balance();
        return x >= kBalanceLo && x <= kBalanceHi;
    }
};

struct Sample {
    std::vector<Label> cells;
    std::array<std::vector<double>, 3> lo,
        hi; // the cells' box coordinates per axis (sorted once used)
    std::array<std::vector<double>, 3> flat; // sorted coordinates of boxes flat on the axis
    std::array<bool, 3> sorted{};
    double scaleCells = 1, scaleWeight = 1; // node totals over sample totals
    bool all = false;
};

// The i-th of m equal strata of c sorted ids, at a hashed place inside it: spread over the node,
// deterministic, and without the aliasing of a fixed stride with the rows of a structured grid.
std::size_t stratum(std::size_t i, std::size_t c, std::size_t m) {
    std::uint64_t h = (static_cast<std::uint64_t>(i) + 1) * 0x9e3779b97f4a7c15ull; // splitmix64
    h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ull;
    h = (h ^ (h >> 27)) * 0x94d049bb133111ebull;
    h ^= h >> 31;
    const double u = static_cast<double>(h >> 11) * 0x1.0p-53;
    const auto k = static_cast<std::size_t>((static_cast<double>(i) + u) * static_cast<double>(c) /
                                            static_cast<double>(m));
    return std::min(k, c - 1);
}

Sample takeSample(const Context& ctx, const Node& n, bool all) {
    Sample s;
    const std::size_t c = n.cells.size();
    const std::size_t m = all ? c : std::min(c, kSampleCells);
    s.all = m == c;
    s.cells.reserve(m);
    double w = 0;
    for (int a = 0; a < 3; ++a)
        s.lo[ax(a)].reserve(m), s.hi[ax(a)].reserve(m);
    for (std::size_t i = 0; i < m; ++i) {
        const Label id = n.cells[s.all ? i : stratum(i, c, m)];
        const BoundingBox& b = ctx.boxes[static_cast<std::size_t>(id)];
        if (isEmptyBox(b)) continue; // always low
        s.cells.push_back(id);
        for (int a = 0; a < 3; ++a)
            s.lo[ax(a)].push_back(at(b.lo, a)), s.hi[ax(a)].push_back(at(b.hi, a));
        w += ctx.weight[static_cast<std::size_t>(id)];
    }
    for (int a = 0; a < 3; ++a)
        for (std::size_t i = 0; i < s.cells.size(); ++i)
            if (s.lo[ax(a)][i] == s.hi[ax(a)][i]) s.flat[ax(a)].push_back(s.lo[ax(a)][i]);
    if (!s.cells.empty())
        s.scaleCells = static_cast<double>(c) / static_cast<double>(s.cells.size());
    s.scaleWeight = w > 0 ? n.stats.weight / w : 0;
    return s;
}

// Candidates of one axis that leave a sample cell out of each side (so a cell out of each side on
// all cells): per balance bucket, the one cutting the fewest sample cells (the first of equals).
// Weights are taken as the sample's mean per cell here: the shortlist is recounted exactly.
void axisCandidates(const Node& n, Sample& s, int a, bool window, std::vector<Candidate>& out) {
    const std::size_t m = s.cells.size();
    if (m == 0) return;
    std::vector<double>& lo = s.lo[ax(a)];
    std::vector<double>& hi = s.hi[ax(a)];
    std::vector<double>& flat = s.flat[ax(a)];
    if (!s.sorted[ax(a)]) {
        detail::radixSortDoubles(lo);
        detail::radixSortDoubles(hi);
        std::sort(flat.begin(), flat.end());
        s.sorted[ax(a)] = true;
    }
    // With `window`, only positions that can be in the balance range: at least kBalanceLo of the
    // cells below (lo < p, so p above that many lo) and as many above (hi > p).
    double wLo = -kInf, wHi = kInf;
    if (window) {
        const auto need = [&](double f) {
            return static_cast<std::ptrdiff_t>(std::ceil(f * static_cast<double>(m)));
        };
        const std::ptrdiff_t below = need(kBalanceLo) - static_cast<std::ptrdiff_t>(flat.size());
        if (below > 0) wLo = lo[static_cast<std::size_t>(below - 1)];
        const std::ptrdiff_t above = need(1 - kBalanceHi);
        if (above > 0 && above <= static_cast<std::ptrdiff_t>(m))
            wHi = hi[m - static_cast<std::size_t>(above)];
    }

    // Positions: the midpoints of the gaps between face positions strictly inside the node box
    // (where boxes interleave, the best plane is mid-gap), and the faces where sample boxes end
    // (the planes between the cell layers of a structured grid; a face where boxes only begin
    // counts as the gap before it).
    const double bLo = at(n.box.lo, a), bHi = at(n.box.hi, a);
    std::vector<double> positions;
    positions.reserve(window ? 2 * m : 3 * m + 1);
    const auto add = [&](double p) {
        if (p > wLo && p < wHi) positions.push_back(p);
    };
    double prev = bLo;
    for (std::size_t i = 0, j = 0; (i < m || j < m) && prev < wHi;) {
        const bool fromHi = i == m || (j < m && hi[j] <= lo[i]);
        const double v = fromHi ? hi[j++] : lo[i++];
        if (!(v > prev && v < bHi)) {
            if (fromHi && v == prev && v > bLo && (positions.empty() || positions.back() != v))
                add(v); // a face that an earlier low face already opened
            continue;
        }
        if (const double mid = prev + 0.5 * (v - prev); mid > prev && mid < v) add(mid);
        if (fromHi) add(v);
        prev = v;
    }
    if (const double mid = prev + 0.5 * (bHi - prev); mid > prev && mid < bHi) add(mid);

    struct Best {
        double cut = kInf;
        std::size_t at = 0;
        double low = 0, high = 0, touchLow = 0, touchHigh = 0;
    };
    std::array<Best, kBuckets> best{};
    std::size_t iLo = 0, jLo = 0, iHi = 0, jHi = 0, iFlat = 0, jFlat = 0;
    const auto dm = static_cast<double>(m);
    for (std::size_t k = 0; k < positions.size(); ++k) {
        const double p = positions[k];
        while (iLo < m && lo[iLo] < p)
            ++iLo;
        jLo = std::max(jLo, iLo);
        while (jLo < m && lo[jLo] <= p)
            ++jLo;
        while (iHi < m && hi[iHi] < p)
            ++iHi;
        jHi = std::max(jHi, iHi);
        while (jHi < m && hi[jHi] <= p)
            ++jHi;
        while (iFlat < flat.size() && flat[iFlat] < p)
            ++iFlat;
        jFlat = std::max(jFlat, iFlat);
        while (jFlat < flat.size() && flat[jFlat] <= p)
            ++jFlat;
        const auto nFlat = static_cast<double>(jFlat - iFlat);
        const double low = static_cast<double>(iLo) + nFlat; // lo < p, or flat at p
        const double high = dm - static_cast<double>(jHi);   // hi > p
        if (low >= dm || high >= dm) continue;               // a side would keep every cell
        const double cut = low + high - dm;
        const int bucket = std::min(kBuckets - 1, static_cast<int>(low / (low + high) * kBuckets));
        Best& slot = best[static_cast<std::size_t>(bucket)];
        if (cut < slot.cut)
            slot = {cut,
                    k,
                    low,
                    high,
                    static_cast<double>(jHi - iHi),
                    static_cast<double>(jLo - iLo) - nFlat};
    }
    // a cell's weight in sample units: the node's mean, so that keys scale it back to the node's
    const double wbar = n.stats.cells > 0 ? n.stats.weight / static_cast<double>(n.stats.cells) : 0;
    const double wMean = s.scaleWeight > 0 ? wbar * s.scaleCells / s.scaleWeight : 0;
    for (const Best& b : best) {
        if (b.cut == kInf) continue;
        Candidate c;
        c.axis = a;
        c.pos = positions[b.at];
        c.low = b.low, c.high = b.high, c.cut = b.cut, c.touchLow = b.touchLow,
        c.touchHigh = b.touchHigh;
        // in sample units, like the counts (scaleWeight brings them to the node's)
        c.wLow = c.low * wMean, c.wHigh = c.high * wMean, c.wCut = c.cut * wMean;
        c.wTouchLow = c.touchLow * wMean, c.wTouchHigh = c.touchHigh * wMean;
        out.push_back(c);
    }
}

// Exact counts of a few planes over all cells of the node, in one pass: per axis, each cell's lo
// and hi are binned against the planes' positions on that axis (below, at, or above each) and
// counted in a histogram of (lo bin, hi bin, surface flags); every plane's sums follow from the
// histogram. Fixed blocks, sums in order: deterministic.
std::vector<Candidate> recount(const Context& ctx, const Node& n,
                               const std::vector<Candidate>& planes) {
    const std::size_t c = n.cells.size(), np = planes.size();
    std::array<std::vector<double>, 3> pos; // sorted distinct positions per axis
    for (const Candidate& p : planes)
        pos[ax(p.axis)].push_back(p.pos);
    std::array<std::size_t, 3> nb{}, offset{}; // bins per axis (2k + 1), histogram offsets
    std::size_t histSize = 0;
    for (int a = 0; a < 3; ++a) {
        auto& v = pos[ax(a)];
        std::sort(v.begin(), v.end());
        v.erase(std::unique(v.begin(), v.end()), v.end());
        nb[ax(a)] = v.empty() ? 0 : 2 * v.size() + 1;
        offset[ax(a)] = histSize;
        histSize += nb[ax(a)] * nb[ax(a)] * 4;
    }
    // bin of v: 2 * (positions below v), + 1 if v is at the next position
    const auto bin = [&](std::size_t a, double v) {
        const auto& ps = pos[a];
        std::size_t q = 0;
        for (const double p : ps)
            q += p < v;
        return 2 * q + (q < ps.size() && ps[q] == v ? 1 : 0);
    };
    // A cell is at a side's surface if it reaches one of the node's inner faces other than the
    // one the plane replaces (flags), or the plane itself.
    const SurfaceTest parent(n.box, ctx.root);
    const std::size_t nBlocks = (c + kBlock - 1) / kBlock;
    std::vector<double> counts(nBlocks * histSize, 0.0), weights(nBlocks * histSize, 0.0);
    const auto run = [&](std::size_t blk) {
        double* cnt = &counts[blk * histSize];
        double* wts = &weights[blk * histSize];
        for (std::size_t i = blk * kBlock; i < std::min(c, (blk + 1) * kBlock); ++i) {
            const auto id = static_cast<std::size_t>(n.cells[i]);
            const BoundingBox& b = ctx.boxes[id];
            const double w = ctx.weight[id];
            unsigned m = 0; // the node's inner faces the cell reaches: lo faces bits 0-2, hi 3-5
            for (int a = 0; a < 3; ++a) {
                m |= static_cast<unsigned>(at(b.lo, a) <= parent.lo[ax(a)]) << a;
                m |= static_cast<unsigned>(at(b.hi, a) >= parent.hi[ax(a)]) << (3 + a);
            }
            for (int a = 0; a < 3; ++a) {
                const std::size_t k = nb[ax(a)];
                if (k == 0) continue;
                const unsigned flags = static_cast<unsigned>((m & ~(8u << a)) != 0) |
                                       (static_cast<unsigned>((m & ~(1u << a)) != 0) << 1);
                const std::size_t h = offset[ax(a)] +
                                      (bin(ax(a), at(b.lo, a)) * k + bin(ax(a), at(b.hi, a))) * 4 +
                                      flags;
                cnt[h] += 1;
                wts[h] += w;
            }
        }
    };
    if (c < kParallelPartition) {
        for (std::size_t blk = 0; blk < nBlocks; ++blk)
            run(blk);
    } else {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nBlocks, 1),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t blk = r.begin(); blk != r.end(); ++blk)
                                  run(blk);
                          });
    }
    for (std::size_t blk = 1; blk < nBlocks; ++blk)
        for (std::size_t h = 0; h < histSize; ++h)
            counts[h] += counts[blk * histSize + h], weights[h] += weights[blk * histSize + h];

    std::vector<Candidate> out(np);
    for (std::size_t j = 0; j < np; ++j) {
        Candidate& o = out[j];
        o.axis = planes[j].axis, o.pos = planes[j].pos, o.sLow = o.sHigh = 0;
        const auto a = ax(o.axis);
        const std::size_t k = nb[a];
        const std::size_t e = bin(a, o.pos); // the bin of values at the plane (odd)
        for (std::size_t bl = 0; bl < k; ++bl) {
            for (std::size_t bh = 0; bh < k; ++bh) {
                for (unsigned flags = 0; flags < 4; ++flags) {
                    const std::size_t h = offset[a] + (bl * k + bh) * 4 + flags;
                    const double cn = counts[h], wt = weights[h];
                    if (cn == 0) continue;
                    const bool high = bh > e;           // hi > p
                    const bool low = bl < e || bh <= e; // lo < p, or not high
                    if (low) {
                        o.low += cn, o.wLow += wt;
                        if ((flags & 1u) || bh >= e) o.sLow += wt;
                    }
                    if (high) {
                        o.high += cn, o.wHigh += wt;
                        if ((flags & 2u) || bl <= e) o.sHigh += wt;
                        if (bl == e) o.touchHigh += cn;
                    }
                    if (bh == e) o.touchLow += cn;
                }
            }
        }
        o.cut = o.low + o.high - static_cast<double>(c);
        o.wCut = std::max(0.0, o.wLow + o.wHigh - n.stats.weight);
    }
    return out;
}

struct Plan {
    int axis = 0;
    double pos = 0;
};

// Ranks the candidate planes of a node by the estimated final cell overhead of its subtree.
class Ranking {
public:
    struct Key {
        double cost = 0;         // cut cells + the children's estimated future cuts
        std::int64_t leaves = 0; // the children's estimated leaves
        double imbalance = 0;    // |low fraction - 1/2|
        bool operator<(const Key& o) const {
            if (cost != o.cost) return cost < o.cost;
            if (leaves != o.leaves) return leaves < o.leaves;
            return imbalance < o.imbalance;
        }
    };

    Ranking(const Node& n, const Estimator& est) : n_(n), est_(est) {
        c_ = static_cast<double>(n.stats.cells);
        dims_ = cellUnits(n.box, c_);
    }

    // The leaves the node itself needs (with the rates set).
    [[nodiscard]] std::int64_t nodeLeaves() const {
        return est_.leaves(c_, n_.stats.weight, n_.stats.surface, dims_, n_.calib, r_, 0);
    }

    // Rates from the candidate cutting the fewest cells per cell of its cross-section.
    void setRates(const std::vector<Candidate>& v, double scaleCells) {
        bool first = true;
        for (const Candidate& cd : v) {
            const double section = dims_[ax((cd.axis + 1) % 3)] * dims_[ax((cd.axis + 2) % 3)];
            if (!(section > 0)) continue;
            const double kappa = cd.cut * scaleCells / section;
            if (first || kappa < r_.kappa) {
                r_.kappa = kappa;
                r_.sigma = (2 * cd.cut + cd.touchLow + cd.touchHigh) * scaleCells / section;
                first = false;
            }
        }
    }

    // sampleSize > 0: the counts are from a sample of that many cells, with their error margin.
    [[nodiscard]] Key key(const Candidate& cd, double scaleCells, double scaleWeight,
                          double sampleSize) const {
        const double x = cd.balance();
        const auto side = [&](double cells, double w, double sw, double fraction, bool low) {
            BoundingBox box = n_.box;
            setAt(low ? box.hi : box.lo, cd.axis, cd.pos);
            double err = 0;
            if (sampleSize > 0 && fraction > 0) // two standard errors of a sampled fraction
                err = 2 * std::sqrt((1 - fraction) / (fraction * sampleSize) *
                                    std::max(0.0, 1 - sampleSize / c_));
            const double cl = cells * scaleCells;
            const std::int64_t k =
                est_.leaves(cl, w * scaleWeight, sw, cellUnits(box, cl), n_.calib, r_, err);
            return std::pair{k, r_.kappa * splitArea(cellUnits(box, cl), k)};
        };
        const double m = cd.low + cd.high - cd.cut;
        // the sides' surface: counted, or the node's shared by cell count plus the cut and touching
        const double swl =
            cd.sLow >= 0 ? cd.sLow : n_.stats.surface * x + (cd.wCut + cd.wTouchLow) * scaleWeight;
        const double swh =
            cd.sHigh >= 0 ? cd.sHigh
                          : n_.stats.surface * (1 - x) + (cd.wCut + cd.wTouchHigh) * scaleWeight;
        const auto [kl, dl] = side(cd.low, cd.wLow, swl, cd.low / m, true);
        const auto [kh, dh] = side(cd.high, cd.wHigh, swh, cd.high / m, false);
        return Key{cd.cut * scaleCells + dl + dh, kl + kh, std::abs(x - 0.5)};
    }

    // The best of `v` (candidates come axis by axis in position order: the first of equals).
    [[nodiscard]] std::size_t best(const std::vector<Candidate>& v, double scaleCells,
                                   double scaleWeight, double sampleSize) const {
        std::size_t bi = 0;
        Key bk = key(v[0], scaleCells, scaleWeight, sampleSize);
        for (std::size_t i = 1; i < v.size(); ++i)
            if (const Key k = key(v[i], scaleCells, scaleWeight, sampleSize); k < bk)
                bi = i, bk = k;
        return bi;
    }

private:
    const Node& n_;
    const Estimator& est_;
    double c_ = 0;
    Dims dims_{};
    Rates r_;
};

// Chooses the split plane of a node (the rule in the header); none if no plane leaves a cell out
// of each side.
std::optional<Plan> choosePlane(const Context& ctx, const Node& n, const Estimator& est) {
    std::vector<Candidate> cands;
    Sample s = takeSample(ctx, n, false);
    const auto collect = [&](bool window) {
        for (int a = 0; a < 3; ++a)
            axisCandidates(n, s, a, window, cands);
    };
    collect(true);
    if (std::none_of(cands.begin(), cands.end(), [](const Candidate& c) { return c.inRange(); })) {
        cands.clear();
        collect(false); // then the best of those out of balance
        if (cands.empty() && !s.all) {
            // the sample may have missed the cells that make a split possible
            s = takeSample(ctx, n, true);
            collect(false);
        }
    }
    if (cands.empty()) return std::nullopt;
    if (std::any_of(cands.begin(), cands.end(), [](const Candidate& c) { return c.inRange(); }))
        std::erase_if(cands, [](const Candidate& c) { return !c.inRange(); });

    Ranking rank(n, est);
    rank.setRates(cands, s.scaleCells);
    const double sampleSize = s.all ? 0 : static_cast<double>(s.cells.size());
    if (rank.nodeLeaves() > kRecountLeaves) {
        // far from the leaves the children plan again: the sampled counts with their error margin
        const Candidate& c = cands[rank.best(cands, s.scaleCells, s.scaleWeight, sampleSize)];
        return Plan{c.axis, c.pos};
    }
    // Near the leaves, recount a shortlist exactly: on a sample a side that fits its leaves just
    // may not, the fewest cut is found too low (gaps between sampled faces are wider than between
    // all), and weights are taken as the mean. The shortlist: the best planes by the sampled counts
    // as they are, the best by those counts with their error margin (safe choices), and the
    // fewest-cut plane for the rates.
    std::vector<std::pair<Ranking::Key, std::size_t>> bare, safe;
    std::size_t fewest = 0;
    for (std::size_t i = 0; i < cands.size(); ++i) {
        bare.emplace_back(rank.key(cands[i], s.scaleCells, s.scaleWeight, 0), i);
        if (sampleSize > 0)
            safe.emplace_back(rank.key(cands[i], s.scaleCells, s.scaleWeight, sampleSize), i);
        if (cands[i].cut < cands[fewest].cut) fewest = i;
    }
    const auto byKey = [](const auto& x, const auto& y) {
        return x.first < y.first || (!(y.first < x.first) && x.second < y.second);
    };
    std::sort(bare.begin(), bare.end(), byKey);
    std::sort(safe.begin(), safe.end(), byKey);
    std::vector<std::size_t> shortlist{fewest};
    const auto add = [&](const std::vector<std::pair<Ranking::Key, std::size_t>>& v,
                         std::size_t upTo) {
        for (std::size_t i = 0; i < v.size() && shortlist.size() < upTo; ++i)
            if (std::find(shortlist.begin(), shortlist.end(), v[i].second) == shortlist.end())
                shortlist.push_back(v[i].second);
    };
    add(bare, sampleSize > 0 ? 1 + kShortlist * 2 / 3 : 1 + kShortlist);
    add(safe, 1 + kShortlist);
    std::sort(shortlist.begin(), shortlist.end());
    std::vector<Candidate> planes;
    for (const std::size_t i : shortlist)
        planes.push_back(cands[i]);
    const std::vector<Candidate> exact = recount(ctx, n, planes);
    rank.setRates(exact, 1);
    const Candidate& c = exact[rank.best(exact, 1, 1, 0)];
    return Plan{c.axis, c.pos};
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

// Splits the cells of `n` at the plan into two new nodes (the membership rule in the header),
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
