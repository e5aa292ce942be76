#include "tsfsl/render/TetRenderer.hpp"

#include "tsfsl/render/EmissionAbsorption.hpp"
#include "tsfsl/render/TetTraversal.hpp"

#include <chrono>
#include <stdexcept>
#include <vector>

namespace tsfsl::render {

namespace {

// A point field at barycentric weights over a tet's points.
double valueAt(const std::vector<float>& field, const std::array<std::uint32_t, 4>& tet,
               const std::array<double, 4>& w) {
    return w[0] * field[tet[0]] + w[1] * field[tet[1]] + w[2] * field[tet[2]] +
           w[3] * field[tet[3]];
}

// Integrates one segment into `acc` (paper §4.3.3, Table 2, as Renderer.cpp's integrateSegment).
// Inside a tet, linear interpolation of the point values is exact, and mean value interpolation
// is the barycentric one (§4.3.3): the samples MeanValue and Adaptive take inside are the linear
// values, composited in the same pieces as renderFrame's on a tetrahedral brick.
void integrateSegment(const TetScene& scene, const TetSegment& s, const RenderOptions& o,
                      Radiance& acc) {
    const std::vector<float>& field = scene.fields()[o.field].values;
    const TransferFunction& tf = *o.transfer;
    const double len = s.t1 - s.t0;
    if (o.sampling == Sampling::Cell) {
        compositeConstant(acc, tf(field[s.tet]), len);
        return;
    }
    const auto& tet = scene.tet(s.tet);
    const double v0 = valueAt(field, tet, s.entryWeights), v1 = valueAt(field, tet, s.exitWeights);
    const int samples = detail::samplesInside(o, len);
    TransferSample prev = tf(v0);
    double tPrev = 0;
    for (int k = 1; k <= samples; ++k) {
        const double f = double(k) / (samples + 1), t = len * f;
        const TransferSample cur = tf(v0 + (v1 - v0) * f);
        compositePiece(acc, prev, cur, t - tPrev);
        prev = cur;
        tPrev = t;
        if (acc.a >= o.terminationOpacity) return;
    }
    compositePiece(acc, prev, tf(v1), len - tPrev);
}

} // namespace

RenderResult renderTetFrame(const TetScene& scene, const Camera& camera,
                            const RenderOptions& options) {
    detail::checkRenderOptions(scene.fieldInfos(), options);
    if (!options.effects.plain())
        throw std::invalid_argument("the tet engine renders plain DVR only: no optical model but "
                                    "dvr, no boundary, shading, DOI or clip planes");
    const auto start = std::chrono::steady_clock::now();
    return detail::renderTiles(
        camera, options,
        [&](const Ray& ray, Radiance& acc, RenderStats& stats) -> detail::TileTracer {
            TetSegmentVisitor visit;
            if (options.mode == RenderMode::Color)
                visit = [&scene, &options, &stats, &acc](const TetSegment& s) {
                    ++stats.segments;
                    integrateSegment(scene, s, options, acc);
                    return acc.a < options.terminationOpacity;
                };
            return [&scene, &ray, visit = std::move(visit)](int, int) {
                const TetRayStats rs = traceTetRay(scene, ray, visit);
                return detail::TracedRay{rs.lost, rs.steps, rs.cells, rs.length};
            };
        },
        start);
}

} // namespace tsfsl::render
