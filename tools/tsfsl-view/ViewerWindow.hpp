// tsfsl-view's window: the GPU ray caster's frames shown as the camera moves. Drag to orbit about
// the target, right-drag (or shift-drag) to pan, scroll to zoom; keys switch the field (f), the
// colour map (c), the sampling (s), the mode (m), the brick-box (b) and boundary-wireframe (w)
// overlays and the HUD (h), reset the view (r) and quit (q, Esc). While the camera moves the
// frames are low quality (half the size, cell sampling where the field allows: the paper's LQ,
// 512 x 384 for a 1024 x 768 window); once it rests for a moment one high-quality frame follows
// (the window's size, the sampling asked for). The HUD line says frame time, rays/s and mode.
// The frames come from either engine (--engine): the GPU ray caster or the VSBUFFER.
#pragma once

#include "RenderCommandLine.hpp"
#include "tsfsl/formats/TsfslFormat.hpp"
#include "tsfsl/math/Vec3.hpp"
#include "tsfsl/viewer/GlContext.hpp"
#include "tsfsl/viewer/GpuRayCaster.hpp"

#include <functional>
#include <string>

namespace tsfsl::tools {

// One frame of the engine shown, for the setup's camera and these options (the setup's, with
// the low-quality frames' field and sampling).
using FrameRenderer =
    std::function<viewer::GpuFrame(const RenderSetup& setup, const viewer::GpuFrameOptions& o)>;

class ViewerWindow {
public:
    // The context's window is the one shown; args and commandLine as parsed (the keys change
    // args' field, colour map, sampling and mode, and the mouse its camera).
    ViewerWindow(viewer::GlContext& context, FrameRenderer renderer, const format::TsfslFile& file,
                 const RenderCommandLine& commandLine, RenderArgs& args, const Vec3& meshLo,
                 const Vec3& meshHi);
    // Runs until the window is closed (or after quitAfter high-quality frames, when > 0), then
    // writes `report` (if not empty): the last frame's camera, options, overlays and counts.
    // Returns the exit code: 0, kExitRaysLost if the last frame lost rays, kExitWriteFailed if
    // the report could not be written.
    int run(int quitAfter, bool quiet, const std::string& report);

private:
    viewer::GlContext& context_;
    FrameRenderer renderer_;
    const format::TsfslFile& file_;
    const RenderCommandLine& commandLine_;
    RenderArgs& args_;
    Vec3 lo_, hi_;
};

} // namespace tsfsl::tools
