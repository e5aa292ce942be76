// What the GPU ray caster takes for a frame, from what tsfsl-render takes: the rays of render's
// Camera (the very doubles of Camera::primaryRay, so that both renderers cast the same rays), the
// projection of the raster passes, and RenderOptions with its TransferFunction as plain data.
#pragma once

#include "tsfsl/render/Camera.hpp"
#include "tsfsl/render/Renderer.hpp"
#include "tsfsl/viewer/GpuRayCaster.hpp"

#include <vector>

namespace tsfsl::tools {

[[nodiscard]] viewer::GpuView gpuView(const render::Camera& camera);
// 6 doubles per pixel, rows from the top (in parallel over rows).
[[nodiscard]] std::vector<double> gpuRays(const render::Camera& camera);
// Throws std::invalid_argument for what the GPU does not offer: mean-value and adaptive sampling,
// effects beyond plain DVR (docs/scene.md).
[[nodiscard]] viewer::GpuFrameOptions gpuOptions(const render::RenderOptions& options);

} // namespace tsfsl::tools
