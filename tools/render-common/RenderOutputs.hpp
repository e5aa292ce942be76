// What a render leaves behind, the same for tsfsl-render and tsfsl-view: the image (a PNG, with
// thickness and cell counts scaled to its white and an optional legend, or a PFM of the values),
// an optional extra PFM, and OUT.json beside it (docs/rendering.md), all written together
// atomically (AtomicFileSet). The tool adds its own keys (time, rays, memory, options, ...).
#pragma once

#include "RenderCommandLine.hpp"
#include "tsfsl/render/ImageIO.hpp"

#include <nlohmann/json.hpp>
#include <string>

namespace tsfsl::tools {

struct RenderOutputFailure : std::runtime_error {
    int exitCode; // kExitBadInput (the image could not be encoded) or kExitWriteFailed
    RenderOutputFailure(const std::string& what, int code)
        : std::runtime_error(what), exitCode(code) {}
};

// Encodes `image` as the options ask, writes it, args.pfmPath if given, and OUT.json (the
// output's name with .json): `report`'s keys and input, image, camera, background, field,
// transfer_function, scale, legend and warnings from `setup`. Throws RenderOutputFailure.
void writeRenderOutputs(const std::string& input, const RenderArgs& args,
                        const RenderCommandLine& commandLine, RenderSetup& setup,
                        const render::FloatImage& image, nlohmann::json report);

} // namespace tsfsl::tools
