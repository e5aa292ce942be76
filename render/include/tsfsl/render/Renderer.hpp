// One frame of tsfsl-render: a ray per pixel, traced through the bricks in front-to-back kD
// order (§4.1), sampled per cell segment as §4.3.3 and Table 2 describe, composited front to back
// with early ray termination, in parallel over image tiles (oneTBB).
#pragma once

#include "tsfsl/render/BrickPlan.hpp"
#include "tsfsl/render/BrickTraversal.hpp"
#include "tsfsl/render/Camera.hpp"
#include "tsfsl/render/Effects.hpp"
#include "tsfsl/render/EmissionAbsorption.hpp"
#include "tsfsl/render/ImageIO.hpp"
#include "tsfsl/render/Scene.hpp"
#include "tsfsl/render/TransferFunction.hpp"

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string_view>

namespace tsfsl::render {

// How a field is sampled along a ray segment through a cell (entry face to exit face):
//  Cell      the cell's value, constant over the segment (cell-centred fields)
//  Linear    barycentric values on the entry and exit faces, linear in between
//  MeanValue mvSamples mean value samples inside the segment (evenly spaced; one: at the
//            midpoint), linear between them and the face values
//  Adaptive  MeanValue with one sample where the segment is longer than theta, else Linear
enum class Sampling : std::uint8_t { Cell, Linear, MeanValue, Adaptive };
enum class RenderMode : std::uint8_t {
    Color,     // emission-absorption image, RGB over the background
    Thickness, // the length of each ray inside the mesh (world units)
    Cells,     // the number of cells each ray crossed
};

[[nodiscard]] std::string_view samplingName(Sampling s);
[[nodiscard]] std::string_view modeName(RenderMode m);

struct RenderOptions {
    RenderMode mode = RenderMode::Color;
    Sampling sampling = Sampling::Cell;
    std::size_t field = 0;                      // index into the file's fields (Color mode)
    const TransferFunction* transfer = nullptr; // Color mode: required
    double theta = 0;                           // Adaptive: segment length threshold (world units)
    int mvSamples = 1;                          // MeanValue: samples per segment, >= 1
    Rgb background{0, 0, 0};
    // Color mode: what the scene shows beyond plain DVR (Effects.hpp, docs/scene.md); each
    // effect costs only where it is set.
    render::Effects effects;
    // Also return RenderResult::depth: per pixel the ray parameter (world length from the ray's
    // origin) of the first surface drawn (an iso-surface or the boundary).
    bool depth = false;
    // The brick classes and grids planBricks made for this scene and these options (kept
    // across frames); without one the frame classifies empty bricks itself, and resamples none.
    const BrickPlan* plan = nullptr;
    // Sort-last rendering (parallel/SortLastCompositing.hpp): not empty, per brick 1 where this
    // renderer draws it; the other bricks add nothing to the image (no volume, no boundary).
    std::span<const std::uint8_t> bricks;
    // Color mode: the image holds 4 channels, premultiplied RGB and opacity, without the
    // background, so that partial images of disjoint brick sets composite front to back.
    bool partial = false;
    double terminationOpacity = 0.99; // early ray termination
    int tileSize = 16;
    // Called after each finished tile with (tiles done, tiles total), from worker threads but
    // never concurrently.
    std::function<void(std::size_t, std::size_t)> progress;
};

struct RenderStats {
    std::uint64_t raysCast = 0;
    std::uint64_t raysEntered = 0; // rays that crossed at least one cell
    std::uint64_t raysLost = 0;    // rays whose traversal failed somewhere (RayStats::lost)
    std::uint64_t steps = 0;       // cells visited, all rays
    std::uint64_t segments = 0;    // segments sampled (inside a brick's box)
    std::uint64_t meanValueSamples = 0;
    std::uint64_t emptyBricks = 0;      // bricks classified empty for the frame (not walked)
    std::uint64_t structuredBricks = 0; // bricks ray marched on their resampled grid
    double classifySeconds = 0;         // brick classification's share of `seconds`
    double seconds = 0;                 // wall time of the frame
};

struct RenderResult {
    FloatImage image; // Color: 3 channels; Thickness and Cells: 1
    // With RenderOptions::depth: per pixel (rows from the top) the ray parameter of the first
    // surface drawn, +inf where none; double, so that surface positions can be checked exactly.
    std::vector<double> depth;
    RenderStats stats;
};

// Throws std::invalid_argument when the options do not fit the file: a field index out of
// range, Cell sampling of a point-centred field or the other samplings of a cell-centred one,
// Color mode without a transfer function, mvSamples < 1, theta < 0, effects that do not fit
// (checkEffects).
[[nodiscard]] RenderResult renderFrame(const Scene& scene, const Camera& camera,
                                       const RenderOptions& options);

// What consecutive frames of one scene can share (a render loop, a camera path): the storage of
// the view-space copy of the vertices, whose first touch (a page fault per page) is much of its
// cost on a large mesh (docs/benchmarks.md, "Render speed"). The frames are those renderFrame
// renders without it. One per loop, not shared between threads.
struct FrameStorage {
    ViewSpace view;
};
[[nodiscard]] RenderResult renderFrame(const Scene& scene, const Camera& camera,
                                       const RenderOptions& options, FrameStorage& storage);

// What renderFrame shares with the tetrahedral ray caster (TetRenderer.hpp), so that their images
// compare pixel for pixel.
namespace detail {

// What the frame loop needs of one traced ray (both ray casters' ray stats have it).
struct TracedRay {
    bool lost = false;
    std::uint64_t steps = 0;
    std::uint32_t cells = 0;
    double length = 0;
};
// Traces the tile's current ray, that of pixel (px, py) (rows from the top).
using TileTracer = std::function<TracedRay(int px, int py)>;
// Called once per tile, on the thread that renders it, with the tile's ray (set per pixel), its
// radiance (cleared per pixel; a Color mode tracer composites into it) and the thread's stats (for
// segments and mean value samples). One tracer per tile: a std::function per pixel would allocate.
using MakeTileTracer =
    std::function<TileTracer(const Ray& ray, Radiance& acc, RenderStats& threadStats)>;

// The frame loop: the camera's rays, in tiles in parallel (oneTBB), each pixel written as
// options.mode asks (Color over options.background), options.progress called, the threads' stats
// merged, stats.seconds counted from `start`.
[[nodiscard]] RenderResult renderTiles(const Camera& camera, const RenderOptions& options,
                                       const MakeTileTracer& makeTracer,
                                       std::chrono::steady_clock::time_point start);

// The samples a segment of length `length` takes inside (Sampling's rule): mvSamples for
// MeanValue, one for Adaptive above theta, none otherwise.
[[nodiscard]] int samplesInside(const RenderOptions& options, double length);

// renderFrame's option checks against a scene's fields (std::invalid_argument, as renderFrame).
void checkRenderOptions(std::span<const format::FieldInfo> fields, const RenderOptions& options);
// Its checks of options.effects: iso values for the iso model only (finite, at least one, a
// point-centred field), opacities in (0, 1], DOI brushes on existing fields with lo <= hi,
// non-zero clip normals, finite non-negative lighting; effects need color mode.
void checkEffects(std::span<const format::FieldInfo> fields, const RenderOptions& options);

} // namespace detail

} // namespace tsfsl::render
