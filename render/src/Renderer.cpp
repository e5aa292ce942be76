#include "tsfsl/render/Renderer.hpp"

#include "BrickClassification.hpp"
#include "EffectKernels.hpp"
#include "tsfsl/render/BrickTraversal.hpp"
#include "tsfsl/render/CellSampling.hpp"
#include "tsfsl/render/EmissionAbsorption.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <tbb/blocked_range2d.h>
#include <tbb/combinable.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

namespace tsfsl::render {

std::string_view samplingName(Sampling s) {
    switch (s) {
    case Sampling::Cell:
        return "cell";
    case Sampling::Linear:
        return "linear";
    case Sampling::MeanValue:
        return "mean-value";
    case Sampling::Adaptive:
        return "adaptive";
    }
    return "?";
}

std::string_view modeName(RenderMode m) {
    switch (m) {
    case RenderMode::Color:
        return "color";
    case RenderMode::Thickness:
        return "thickness";
    case RenderMode::Cells:
        return "cells";
    }
    return "?";
}

namespace {

// Integrates one segment into `acc` with the requested sampling (paper §4.3.3, Table 2).
void integrateSegment(const Scene& scene, const Ray& ray, const Segment& s, const RenderOptions& o,
                      CellBoundaryCache& cells, RenderStats& stats, Radiance& acc) {
    const PreparedBrick& pb = scene.brick(s.brick);
    const std::vector<float>& field = pb.brick->fields[o.field];
    const TransferFunction& tf = *o.transfer;
    const double len = s.t1 - s.t0;
    if (o.sampling == Sampling::Cell) {
        compositeConstant(acc, tf(field[s.cellIndex]), len);
        return;
    }
    // Face values, then the values at the clipped ends by linear interpolation between them.
    const double fe = faceValue(field, s.entry), fx = faceValue(field, s.exit);
    const double span = s.exit.t - s.entry.t;
    auto linearAt = [&](double t) {
        return span > 0 ? fe + (fx - fe) * ((t - s.entry.t) / span) : fe;
    };
    const double v0 = linearAt(s.t0), v1 = linearAt(s.t1);
    const int samples = detail::samplesInside(o, len);
    if (samples == 0) {
        compositePiece(acc, tf(v0), tf(v1), len);
        return;
    }
    // In a purely tetrahedral brick mean value interpolation is the barycentric one, linear along
    // the segment (§4.3.3: "barycentric interpolation in purely tetrahedral cells"): the samples
    // are taken, the weights not computed.
    const bool tetrahedral = pb.brick->kind == format::GeometryKind::Triangles;
    CellBoundary* cell =
        tetrahedral ? nullptr : &cells.get(s.brick, s.cellIndex, pb.walker, pb.positions);
    const Vec3 localOrigin = pb.local(ray.origin);
    TransferSample prev = tf(v0);
    double tPrev = s.t0;
    for (int k = 1; k <= samples; ++k) {
        const double t = s.t0 + len * (double(k) / (samples + 1));
        double v = linearAt(t); // kept where the weights cannot be formed
        if (!tetrahedral) {
            sampleMeanValue(*cell, field, localOrigin + ray.direction * t, v);
            ++stats.meanValueSamples;
        }
        const TransferSample cur = tf(v);
        compositePiece(acc, prev, cur, t - tPrev);
        prev = cur;
        tPrev = t;
        if (acc.a >= o.terminationOpacity) return;
    }
    compositePiece(acc, prev, tf(v1), s.t1 - tPrev);
}

} // namespace

int detail::samplesInside(const RenderOptions& o, double length) {
    if (o.sampling == Sampling::MeanValue) return o.mvSamples;
    return o.sampling == Sampling::Adaptive && length > o.theta ? 1 : 0;
}

void detail::checkRenderOptions(std::span<const format::FieldInfo> fields, const RenderOptions& o) {
    if (o.mode != RenderMode::Color) return;
    if (o.field >= fields.size())
        throw std::invalid_argument(fields.empty()
                                        ? "the file has no fields to render in color mode"
                                        : "field index out of range");
    if (!o.transfer) throw std::invalid_argument("color mode needs a transfer function");
    const bool cellField = fields[o.field].centring == format::Centring::Cell;
    if (o.sampling == Sampling::Cell && !cellField)
        throw std::invalid_argument("cell sampling needs a cell-centred field; '" +
                                    fields[o.field].name + "' is point-centred");
    if (o.sampling != Sampling::Cell && cellField)
        throw std::invalid_argument(std::string(samplingName(o.sampling)) +
                                    " sampling needs a point-centred field; '" +
                                    fields[o.field].name + "' is cell-centred");
    if (o.mvSamples < 1) throw std::invalid_argument("RenderOptions::mvSamples must be >= 1");
    if (!(o.theta >= 0)) throw std::invalid_argument("RenderOptions::theta must be >= 0");
    checkEffects(fields, o);
}

void detail::checkEffects(std::span<const format::FieldInfo> fields, const RenderOptions& o) {
    const Effects& e = o.effects;
    auto fail = [](const std::string& what) { throw std::invalid_argument(what); };
    if (o.mode != RenderMode::Color) {
        if (!e.plain())
            fail("effects (optical model, boundary, shading, DOI, clip) need color mode");
        return;
    }
    const bool cellField = fields[o.field].centring == format::Centring::Cell;
    if (e.model == OpticalModel::Iso) {
        if (e.isoValues.empty()) fail("the iso optical model needs at least one iso value");
        for (double w : e.isoValues)
            if (!std::isfinite(w)) fail("iso values must be finite");
        if (cellField)
            fail("the iso optical model needs a point-centred field (the crossing inside a cell); "
                 "'" +
                 fields[o.field].name + "' is cell-centred (tsfsl-convert --cell-to-point)");
    } else if (!e.isoValues.empty()) {
        fail("iso values apply to the iso optical model only");
    }
    if (!(e.isoOpacity > 0 && e.isoOpacity <= 1)) fail("the iso opacity must be in (0, 1]");
    if (!(e.surfaceOpacity > 0 && e.surfaceOpacity <= 1))
        fail("the surface opacity must be in (0, 1]");
    if (!(e.silhouetteExponent > 0 && std::isfinite(e.silhouetteExponent)))
        fail("the silhouette exponent must be finite and > 0");
    const Lighting& l = e.light;
    for (double v : {l.ambient, l.diffuse, l.specular, l.shininess})
        if (!(v >= 0 && std::isfinite(v))) fail("lighting terms must be finite and >= 0");
    if (!(e.focus.focusAlpha >= 0 && e.focus.focusAlpha <= 1))
        fail("the focus alpha must be in [0, 1]");
    if (e.focus.lambda > 1) fail("a constant lambda must be in [0, 1]");
    for (const ClipPlane& p : e.clip)
        if (!(norm(p.normal) > 0) || !std::isfinite(norm(p.normal)) ||
            !std::isfinite(norm(p.origin)))
            fail("a clip plane needs a finite origin and a finite, non-zero normal");
    if (e.hasDoi) {
        std::vector<const DegreeOfInterest*> stack{&e.doi};
        while (!stack.empty()) {
            const DegreeOfInterest* d = stack.back();
            stack.pop_back();
            if (d->op == DegreeOfInterest::Op::Brush) {
                const Brush& b = d->brush;
                if (b.field >= fields.size()) fail("a DOI brush's field index is out of range");
                if (!(b.lo <= b.hi) || !std::isfinite(b.lo) || !std::isfinite(b.hi) ||
                    !(b.smooth >= 0) || !std::isfinite(b.smooth))
                    fail("a DOI brush needs a finite range lo <= hi and a smooth width >= 0");
            } else {
                if (d->operands.empty()) fail("a DOI and/or needs at least one operand");
                for (const DegreeOfInterest& c : d->operands)
                    stack.push_back(&c);
            }
        }
    }
}

RenderResult detail::renderTiles(const Camera& camera, const RenderOptions& options,
                                 const MakeTileTracer& makeTracer,
                                 std::chrono::steady_clock::time_point start) {
    RenderResult result;
    FloatImage& img = result.image;
    img.width = camera.width;
    img.height = camera.height;
    img.channels = options.mode == RenderMode::Color ? (options.partial ? 4 : 3) : 1;
    img.pixels.assign(std::size_t(img.width) * img.height * img.channels, 0.0f);
    if (options.depth)
        result.depth.assign(std::size_t(img.width) * img.height,
                            std::numeric_limits<double>::infinity());

    const int tile = std::max(1, options.tileSize);
    const std::size_t tilesX = (img.width + tile - 1) / tile,
                      tilesY = (img.height + tile - 1) / tile;
    const std::size_t tilesTotal = tilesX * tilesY;
    std::atomic<std::size_t> tilesDone{0};
    std::mutex progressMutex;
    tbb::enumerable_thread_specific<RenderStats> threadStats;

    tbb::parallel_for(
        tbb::blocked_range2d<std::size_t>(0, tilesY, 1, 0, tilesX, 1),
        [&](const tbb::blocked_range2d<std::size_t>& r) {
            RenderStats& stats = threadStats.local();
            for (std::size_t ty = r.rows().begin(); ty != r.rows().end(); ++ty)
                for (std::size_t tx = r.cols().begin(); tx != r.cols().end(); ++tx) {
                    const int y0 = int(ty) * tile, x0 = int(tx) * tile;
                    const int y1 = std::min(img.height, y0 + tile);
                    const int x1 = std::min(img.width, x0 + tile);
                    Ray ray;
                    Radiance acc;
                    const TileTracer trace = makeTracer(ray, acc, stats);
                    for (int py = y0; py < y1; ++py)
                        for (int px = x0; px < x1; ++px) {
                            ray = camera.primaryRay(px, py);
                            acc = {};
                            const TracedRay rs = trace(px, py);
                            if (options.depth)
                                result.depth[std::size_t(py) * img.width + px] = acc.depth;
                            ++stats.raysCast;
                            stats.raysEntered += rs.cells > 0;
                            stats.raysLost += rs.lost;
                            stats.steps += rs.steps;
                            const std::size_t at =
                                (std::size_t(py) * img.width + px) * img.channels;
                            switch (options.mode) {
                            case RenderMode::Color: {
                                if (options.partial) {
                                    img.pixels[at] = float(acc.r);
                                    img.pixels[at + 1] = float(acc.g);
                                    img.pixels[at + 2] = float(acc.b);
                                    img.pixels[at + 3] = float(acc.a);
                                    break;
                                }
                                const Rgb& bg = options.background;
                                img.pixels[at] = float(acc.r + (1 - acc.a) * bg.r);
                                img.pixels[at + 1] = float(acc.g + (1 - acc.a) * bg.g);
                                img.pixels[at + 2] = float(acc.b + (1 - acc.a) * bg.b);
                                break;
                            }
                            case RenderMode::Thickness:
                                img.pixels[at] = float(rs.length);
                                break;
                            case RenderMode::Cells:
                                img.pixels[at] = float(rs.cells);
                                break;
                            }
                        }
                    const std::size_t done = ++tilesDone;
                    if (options.progress) {
                        const std::lock_guard lock(progressMutex);
                        options.progress(done, tilesTotal);
                    }
                }
        });

    for (const RenderStats& ts : threadStats) {
        RenderStats& s = result.stats;
        s.raysCast += ts.raysCast;
        s.raysEntered += ts.raysEntered;
        s.raysLost += ts.raysLost;
        s.steps += ts.steps;
        s.segments += ts.segments;
        s.meanValueSamples += ts.meanValueSamples;
    }
    result.stats.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

RenderResult renderFrame(const Scene& scene, const Camera& camera, const RenderOptions& options) {
    FrameStorage storage;
    return renderFrame(scene, camera, options, storage);
}

RenderResult renderFrame(const Scene& scene, const Camera& camera, const RenderOptions& options,
                         FrameStorage& storage) {
    detail::checkRenderOptions(scene.file().fields, options);
    const auto start = std::chrono::steady_clock::now();
    // Orthographic: every ray has the camera's direction, so the walk runs in view space.
    const ViewSpace* viewSpace = nullptr;
    if (camera.projection == Projection::Orthographic) {
        makeViewSpace(scene, camera.right, camera.direction, storage.view);
        viewSpace = &storage.view;
    }

    // Brick classification (§3.2): the bricks the scene shows nothing of are not walked.
    const auto tClassify = std::chrono::steady_clock::now();
    std::vector<std::uint8_t> skip;
    if (options.plan) {
        if (options.plan->classes.size() != scene.brickCount())
            throw std::invalid_argument("RenderOptions::plan was made for another scene");
        for (BrickClass c : options.plan->classes)
            skip.push_back(std::uint8_t(c));
    } else {
        skip = detail::emptyBricks(scene, options);
    }
    const double classifySeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - tClassify).count();
    if (!options.bricks.empty()) {
        if (options.bricks.size() != scene.brickCount())
            throw std::invalid_argument(
                "RenderOptions::bricks names " + std::to_string(options.bricks.size()) +
                " bricks, the scene has " + std::to_string(scene.brickCount()));
        skip.resize(scene.brickCount(), 0);
        for (std::size_t i = 0; i < skip.size(); ++i)
            if (!options.bricks[i]) skip[i] = kBrickElsewhere;
    }
    const auto emptyCount = std::uint64_t(std::count(skip.begin(), skip.end(), 1));
    const auto structuredCount = std::uint64_t(std::count(skip.begin(), skip.end(), 2));
    TraceExtras extras;
    if (!skip.empty()) extras.skipVolume = skip;

    tbb::enumerable_thread_specific<CellBoundaryCache> cells;
    RenderResult result;
    if (options.mode == RenderMode::Color && (!options.effects.plain() || structuredCount > 0)) {
        detail::EffectsFrame frame;
        frame.scene = &scene;
        frame.options = &options;
        frame.view = viewSpace;
        frame.skipVolume = extras.skipVolume;
        frame.cells = &cells;
        frame.plan = options.plan;
        if (detail::needsGradients(scene, options))
            frame.gradients = detail::cellGradients(scene, options.field);
        if (options.effects.hasDoi) frame.doi = detail::planDoi(options.effects.doi);
        result = detail::renderTiles(camera, options, detail::effectsTracer(frame), start);
    } else {
        result = detail::renderTiles(
            camera, options,
            [&](const Ray& ray, Radiance& acc, RenderStats& stats) -> detail::TileTracer {
                SegmentVisitor visit;
                if (options.mode == RenderMode::Color)
                    visit = [&scene, &ray, &options, &cellCache = cells.local(), &stats,
                             &acc](const Segment& s) {
                        ++stats.segments;
                        integrateSegment(scene, ray, s, options, cellCache, stats, acc);
                        return acc.a < options.terminationOpacity;
                    };
                return [&scene, &ray, viewSpace, &extras, visit = std::move(visit)](int, int) {
                    const RayStats rs = traceRay(scene, ray, visit, viewSpace, extras);
                    return detail::TracedRay{rs.lost, rs.steps, rs.cells, rs.length};
                };
            },
            start);
    }
    result.stats.emptyBricks = emptyCount;
    result.stats.structuredBricks = structuredCount;
    result.stats.classifySeconds = classifySeconds;
    return result;
}

} // namespace tsfsl::render
