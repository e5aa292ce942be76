// What a render leaves behind, the same for tsfsl-render and tsfsl-view: the image (a PNG, with
// thickness and cell counts scaled to its white and an optional legend, or a PFM of the values),
// an optional extra PFM, and OUT.json beside it (docs/rendering.md), all written together
// atomically (AtomicFileSet). The tool adds its own keys (time, rays, memory, options, ...).
#pragma once

#include "RenderCommandLine.hpp"
#include "tsfsl/render/ImageIO.hpp"

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace tsfsl::tools {

struct RenderOutputFailure : std::runtime_error {
    int exitCode; // kExitBadInput (the image could not be encoded) or kExitWriteFailed
    RenderOutputFailure(const std::string& what, int code)
        : std::runtime_error(what), exitCode(code) {}
};

// What a tool measured of its render: OUT.json's "time", "rays" and "memory".
struct RenderRun {
    double loadSeconds = 0, prepareSeconds = 0;
    std::vector<double> frameSeconds; // each frame's
    std::uint64_t raysCast = 0, raysEntered = 0, raysLost = 0, steps = 0, segments = 0,
                  meanValueSamples = 0;
    // the brick classification (docs/scene.md): counts, the time to classify (and resample, once
    // for all frames), the resampled grids' bytes
    std::uint64_t bricks = 0, emptyBricks = 0, structuredBricks = 0, gridBytes = 0;
    double classifySeconds = 0;
    [[nodiscard]] double frameMedian() const;
};

// OUT.json's "time" (load, prepare, the median frame and every frame), "rays" (the counts and
// rays/s at the median frame), "bricks" (total, empty, classify_s) and "memory" (peak RSS, the
// input's size; the tool adds its own keys); adds the warning of an empty image to setup.warnings
// when no ray entered the mesh.
[[nodiscard]] nlohmann::json reportRun(const RenderRun& run, const std::string& input,
                                       RenderSetup& setup);

// Encodes `image` as the options ask, writes it, args.pfmPath if given, and OUT.json (the
// output's name with .json): `report`'s keys and input, image, camera, background, field, scene,
// effects,
// transfer_function, scale, legend and warnings from `setup`. Throws RenderOutputFailure.
void writeRenderOutputs(const std::string& input, const RenderArgs& args,
                        const RenderCommandLine& commandLine, RenderSetup& setup,
                        const render::FloatImage& image, nlohmann::json report);

} // namespace tsfsl::tools
