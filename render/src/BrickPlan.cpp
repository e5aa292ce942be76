#include "tsfsl/render/BrickPlan.hpp"

#include "BrickClassification.hpp"
#include "EffectKernels.hpp"
#include "tsfsl/render/BrickTraversal.hpp"
#include "tsfsl/render/Renderer.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <tbb/parallel_for.h>

namespace tsfsl::render {

namespace {

constexpr int kBins = 16;

// Brick `bi` resampled on n^3 points: rays along +x, one per (y, z) row, through this brick only.
// `doi`: the scene's, or none.
StructuredGrid resample(const Scene& scene, std::size_t bi, std::size_t field,
                        const detail::PlannedDoi* doi, int n) {
    const PreparedBrick& pb = scene.brick(bi);
    const format::TsfslFile& file = scene.file();
    StructuredGrid g;
    g.n = n, g.lo = pb.lo, g.hi = pb.hi;
    const std::size_t total = std::size_t(n) * n * n;
    g.values.assign(total, std::numeric_limits<float>::quiet_NaN());
    if (doi) g.doi.assign(total, 0.0f);
    const bool cellField = file.fields[field].centring == format::Centring::Cell;
    std::vector<bool> doiCell;
    if (doi)
        for (std::size_t f : doi->fields)
            doiCell.push_back(file.fields[f].centring == format::Centring::Cell);
    const Vec3 size = pb.hi - pb.lo;
    const std::uint32_t order[1] = {std::uint32_t(bi)};
    std::vector<double> doiValues(doiCell.size());
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j) {
            Ray ray;
            ray.origin = {pb.lo.x - size.x - 1, pb.lo.y + (j + 0.5) / n * size.y,
                          pb.lo.z + (k + 0.5) / n * size.z};
            ray.direction = {1, 0, 0};
            auto tOf = [&](int i) { return pb.lo.x + (i + 0.5) / n * size.x - ray.origin.x; };
            const SegmentVisitor visit = [&](const Segment& s) {
                const double span = s.exit.t - s.entry.t;
                const auto& values = pb.brick->fields[field];
                const double fe = cellField ? values[s.cellIndex] : faceValue(values, s.entry);
                const double fx = cellField ? fe : faceValue(values, s.exit);
                // the grid points with t in [t0, t1]
                const int i0 = std::max(0, int(std::ceil((s.t0 - tOf(0)) / size.x * n - 1e-9)));
                for (int i = i0; i < n; ++i) {
                    const double t = tOf(i);
                    if (t > s.t1) break;
                    if (t < s.t0) continue;
                    const double w = span > 0 ? (t - s.entry.t) / span : 0;
                    const std::size_t at = g.at(i, j, k);
                    g.values[at] = float(fe + (fx - fe) * w);
                    if (!doi) continue;
                    for (std::size_t q = 0; q < doiCell.size(); ++q) {
                        const auto& df = pb.brick->fields[doi->fields[q]];
                        if (doiCell[q]) {
                            doiValues[q] = df[s.cellIndex];
                        } else {
                            const double a = faceValue(df, s.entry), b = faceValue(df, s.exit);
                            doiValues[q] = a + (b - a) * w;
                        }
                    }
                    g.doi[at] =
                        float(evaluateDoi(doi->expr, [&](std::size_t q) { return doiValues[q]; }));
                }
                return true;
            };
            (void)traceRay(scene, ray, order, visit);
        }
    return g;
}

double entropy(const std::array<std::size_t, kBins>& h, std::size_t total) {
    if (total == 0) return 0;
    double e = 0;
    for (std::size_t c : h)
        if (c) {
            const double p = double(c) / double(total);
            e -= p * std::log(p);
        }
    return e / std::log(double(kBins));
}

// §3.2: mean DOI + DOI entropy + scalar entropy, over 3, from the probe grid's points inside.
double importance(const StructuredGrid& g, const TransferFunction& tf) {
    std::array<std::size_t, kBins> doiHist{}, valueHist{};
    std::size_t inside = 0;
    double doiSum = 0;
    auto bin = [](double x) { return std::clamp(int(x * kBins), 0, kBins - 1); };
    for (std::size_t i = 0; i < g.values.size(); ++i) {
        if (std::isnan(g.values[i])) continue;
        ++inside;
        const double d = g.doi.empty() ? 1.0 : double(g.doi[i]);
        doiSum += d;
        ++doiHist[std::size_t(bin(d))];
        ++valueHist[std::size_t(bin((g.values[i] - tf.lo()) / (tf.hi() - tf.lo())))];
    }
    if (inside == 0) return 0;
    return (doiSum / double(inside) + entropy(doiHist, inside) + entropy(valueHist, inside)) / 3;
}

} // namespace

std::size_t unstructuredBrickBytes(const Scene& scene, std::size_t i) {
    const format::Brick& b = scene.file().bricks[i];
    std::size_t bytes = 4 * (b.words.size() + b.positions.size() + b.boundaryFaces.size());
    for (const auto& f : b.fields)
        bytes += 4 * f.size();
    return bytes;
}

BrickPlan planBricks(const Scene& scene, const RenderOptions& options, const BrickPlanOptions& po) {
    detail::checkRenderOptions(scene.file().fields, options);
    if (po.resolution < 2 || po.resolution > 256 || po.probeResolution < 2 ||
        po.probeResolution > 256)
        throw std::invalid_argument("a structured brick's resolution must be in 2..256");
    if (!(po.unstructuredBytes >= 0))
        throw std::invalid_argument("the unstructured memory budget must be >= 0");
    const auto start = std::chrono::steady_clock::now();
    const std::size_t nb = scene.brickCount();
    BrickPlan plan;
    plan.classes.assign(nb, BrickClass::Unstructured);
    plan.importance.assign(nb, 0);
    plan.grids.resize(nb);
    const std::vector<std::uint8_t> empty = detail::emptyBricks(scene, options);
    for (std::size_t i = 0; i < nb; ++i)
        if (empty[i]) plan.classes[i] = BrickClass::Empty;

    if (options.mode == RenderMode::Color && std::isfinite(po.unstructuredBytes)) {
        std::optional<detail::PlannedDoi> planned;
        if (options.effects.hasDoi) planned = detail::planDoi(options.effects.doi);
        const detail::PlannedDoi* doi = planned ? &*planned : nullptr;
        tbb::parallel_for(std::size_t(0), nb, [&](std::size_t i) {
            if (plan.classes[i] == BrickClass::Empty) return;
            plan.importance[i] = importance(
                resample(scene, i, options.field, doi, po.probeResolution), *options.transfer);
        });
        std::vector<std::size_t> byImportance;
        for (std::size_t i = 0; i < nb; ++i)
            if (plan.classes[i] != BrickClass::Empty) byImportance.push_back(i);
        std::stable_sort(
            byImportance.begin(), byImportance.end(),
            [&](std::size_t a, std::size_t b) { return plan.importance[a] > plan.importance[b]; });
        double left = po.unstructuredBytes;
        bool full = false; // once a brick does not fit, the rest are resampled (the paper's order)
        for (std::size_t i : byImportance) {
            const double bytes = double(unstructuredBrickBytes(scene, i));
            if (!full && bytes <= left)
                left -= bytes;
            else
                full = true, plan.classes[i] = BrickClass::Structured;
        }
        tbb::parallel_for(std::size_t(0), nb, [&](std::size_t i) {
            if (plan.classes[i] == BrickClass::Structured)
                plan.grids[i] = resample(scene, i, options.field, doi, po.resolution);
        });
    }
    for (std::size_t i = 0; i < nb; ++i) {
        switch (plan.classes[i]) {
        case BrickClass::Empty:
            ++plan.empty;
            break;
        case BrickClass::Unstructured:
            ++plan.unstructured;
            plan.unstructuredBytes += unstructuredBrickBytes(scene, i);
            break;
        case BrickClass::Structured:
            ++plan.structured;
            plan.gridBytes += 4 * (plan.grids[i].values.size() + plan.grids[i].doi.size());
            break;
        }
    }
    plan.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return plan;
}

} // namespace tsfsl::render
