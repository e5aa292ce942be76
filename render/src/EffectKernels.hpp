// The per-segment work of a frame with effects (Effects.hpp, hybrid paper §4): one kernel per
// optical model, with the DOI and gradient shading compiled in or out, so that a scene pays for
// what it asks and nothing else. Plain DVR does not come here: renderFrame keeps its own kernel.
#pragma once

#include "tsfsl/render/BrickTraversal.hpp"
#include "tsfsl/render/CellSampling.hpp"
#include "tsfsl/render/Renderer.hpp"

#include <cstdint>
#include <span>
#include <tbb/enumerable_thread_specific.h>
#include <vector>

namespace tsfsl::render::detail {

// A DOI with its brushes' fields renumbered 0..n-1 into `fields` (file field indices), so that a
// segment gathers each field once.
struct PlannedDoi {
    DegreeOfInterest expr;
    std::vector<std::size_t> fields;
};
[[nodiscard]] PlannedDoi planDoi(const DegreeOfInterest& doi);

// What every tile's kernel of one frame shares.
struct EffectsFrame {
    const Scene* scene = nullptr;
    const RenderOptions* options = nullptr;
    const ViewSpace* view = nullptr;
    std::span<const std::uint8_t> skipVolume; // per brick (classification)
    tbb::enumerable_thread_specific<CellBoundaryCache>* cells = nullptr;
    const BrickPlan* plan = nullptr; // its structured bricks' grids
    // Shading and iso-surfaces of a point field: per brick, the gradient of each cell (3 floats
    // per local cell, cellGradients), computed once per frame rather than once per segment.
    std::vector<std::vector<float>> gradients;
    PlannedDoi doi; // (with effects.hasDoi)
};

// renderTiles' tracer for the frame's effects.
[[nodiscard]] MakeTileTracer effectsTracer(const EffectsFrame& frame);

// Per brick, the Green-Gauss gradient of point field `field` in each cell (CellSampling.hpp), in
// parallel over bricks.
[[nodiscard]] std::vector<std::vector<float>> cellGradients(const Scene& scene, std::size_t field);
// The frame needs them: shading or iso-surfaces of a point-centred field.
[[nodiscard]] bool needsGradients(const Scene& scene, const RenderOptions& options);

} // namespace tsfsl::render::detail
