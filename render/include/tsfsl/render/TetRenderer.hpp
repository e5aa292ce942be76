// One frame of the classic tetrahedral ray caster (TetTraversal.hpp), the baseline TSFSL is
// compared with: renderFrame's camera, options, modes, transfer function, compositing, early
// termination and tiles (Renderer.hpp's frame loop, shared), so that the two renderers' images
// compare pixel for pixel.
#pragma once

#include "tsfsl/render/Camera.hpp"
#include "tsfsl/render/Renderer.hpp"
#include "tsfsl/render/TetScene.hpp"

namespace tsfsl::render {

// Samples each tet segment as renderFrame samples a cell's: Cell sampling composites the tet's
// value as a constant; Linear, MeanValue and Adaptive composite one piece between the barycentric
// values at the segment's ends. Throws std::invalid_argument as renderFrame does for options the
// scene's fields cannot satisfy.
[[nodiscard]] RenderResult renderTetFrame(const TetScene& scene, const Camera& camera,
                                          const RenderOptions& options);

} // namespace tsfsl::render
