// tsfsl-view --engine vsbuffer: the connectivity-free sweep-plane baseline of the vsbuffer paper.
// The file's cells as separate polyhedra (render's CellPolyhedra: the build's triangles of each
// cell, no links), their cell lists per pixel column drawn scanline by scanline on the GPU
// (viewer's VsBufferRaster: the paper's "GrOps"), the rays clipped and integrated on the CPU
// with the ray caster's sampling and compositing (render's integrateRayCells: "Int"). The same
// camera, transfer function and options as the TSFSL renderers; convex cells only (the
// non-convex ones are counted, and render wrong). docs/viewer.md, "The VSBUFFER engine".
#pragma once

#include "tsfsl/formats/TsfslFormat.hpp"
#include "tsfsl/render/CellPolyhedra.hpp"
#include "tsfsl/render/Renderer.hpp"
#include "tsfsl/render/Scene.hpp"
#include "tsfsl/render/VsBufferIntegration.hpp"
#include "tsfsl/viewer/VsBufferRaster.hpp"

#include <memory>

namespace tsfsl::tools {

struct VsBufferFrame {
    render::RenderResult result;
    viewer::VsBufferStats raster;  // the polygon passes (seconds: GrOps)
    render::RayCellStats clipping; // the integration's candidates
    double integrationSeconds = 0; // Int
};

class VsBufferEngine {
public:
    // Gathers the cells and uploads their triangles (needs a current GlContext; GlError if GL
    // cannot hold them). The file must outlive the engine.
    explicit VsBufferEngine(const format::TsfslFile& file);

    // One frame. Throws std::invalid_argument for options the engine does not take (mean-value
    // and adaptive sampling, effects), as integrateRayCells.
    [[nodiscard]] VsBufferFrame render(const render::Camera& camera,
                                       const render::RenderOptions& options,
                                       const viewer::VsBufferSettings& settings);

    [[nodiscard]] const render::CellPolyhedra& cells() const { return cells_; }
    [[nodiscard]] std::size_t uploadedBytes() const { return raster_->uploadedBytes(); }

private:
    render::Scene scene_;
    render::CellPolyhedra cells_;
    std::unique_ptr<viewer::VsBufferRaster> raster_;
};

} // namespace tsfsl::tools
