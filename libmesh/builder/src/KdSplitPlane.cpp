// The choice of a kD node's split plane: KdSplitPlane.hpp.
#include "KdSplitPlane.hpp"

#include "RadixSort.hpp"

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

namespace tsfsl::kd {
namespace {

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

} // namespace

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

} // namespace tsfsl::kd
