// RenderCommandLine: the command line of the renderers' tools, declared, checked and turned into
// a render setup in one place, so that tsfsl-render and the GL viewer (docs/viewer.md) take the
// same options with the same defaults, messages and OUT.json keys. A tool declares its own
// input, output and engine options beside these.
#pragma once

#include "FlagNames.hpp"
#include "tsfsl/formats/TsfslFormat.hpp"
#include "tsfsl/math/Vec3.hpp"
#include "tsfsl/render/Camera.hpp"
#include "tsfsl/render/ColorLegend.hpp"
#include "tsfsl/render/Renderer.hpp"
#include "tsfsl/render/TransferFunction.hpp"

#include <CLI/CLI.hpp>
#include <array>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace tsfsl::tools {

// A bad option or input: the tool exits kExitBadInput with this message (nothing written).
struct BadInput : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// The render options renderFrame's messages name (withFlagNames).
inline constexpr OptionFlag kThetaFlag{"RenderOptions::theta", "--theta", ""};
inline constexpr OptionFlag kMvSamplesFlag{"RenderOptions::mvSamples", "--mv-samples", ""};
inline constexpr std::array<OptionFlag, 2> kRenderOptionFlags = {kThetaFlag, kMvSamplesFlag};

// What the options say, as given.
struct RenderArgs {
    std::string output, fieldName, sampling = "auto", mode = "color", projection = "orthographic",
                                   colormap = "viridis", transferPath, pfmPath,
                                   legendSide = "right";
    double theta = 0, density = 0;
    int mvSamples = 1, frames = 1;
    std::vector<double> window, view, eye, target, up, background;
    render::ViewSpec spec;
    bool legend = false;
    // What --sampling auto means for a point-centred field: "mean-value" (tsfsl-render) or
    // "linear" (tsfsl-view, which offers cell and linear sampling only). Set before parsing.
    std::string pointSampling = "mean-value";
    // The tool's output option, for messages, and whether it may be left out (tsfsl-view's
    // --screenshot: without it the viewer opens a window).
    std::string outputFlag = "-o";
    bool outputOptional = false;
};

// The render the options ask for, for one file: what renderFrame takes, and what the report and
// the legend say of it.
struct RenderSetup {
    render::RenderOptions options;                      // options.transfer points into transfer
    std::unique_ptr<render::TransferFunction> transfer; // color mode
    render::Camera camera;
    nlohmann::json field = nullptr; // OUT.json "field": name, centring, range, units
    std::vector<std::string> warnings;
    render::LegendSpec legend;
};

class RenderCommandLine {
public:
    // Declares the shared options on `app`, to fill `args` when it parses (the tool sets
    // args.output from its own output option).
    RenderCommandLine(CLI::App& app, RenderArgs& args);

    // The options alone, before anything is read: each a clear error (BadInput), never a silent
    // default. Call after parsing.
    void check() const;
    // The options against the file whose mesh spans [meshLo, meshHi]: the field and its
    // sampling, the transfer function, the camera. Throws std::invalid_argument (or the transfer
    // function's error) with the message to print.
    [[nodiscard]] RenderSetup setUp(const format::TsfslFile& file, const Vec3& meshLo,
                                    const Vec3& meshHi) const;
    // The image is a PFM (by its extension); a legend is drawn (--legend or --legend-position).
    [[nodiscard]] bool pfmOutput() const;
    [[nodiscard]] bool legendRequested() const;

private:
    RenderArgs& args_;
    CLI::Option *field_ = nullptr, *sampling_ = nullptr, *theta_ = nullptr, *mvSamples_ = nullptr,
                *colormap_ = nullptr, *window_ = nullptr, *density_ = nullptr, *transfer_ = nullptr,
                *viewAngle_ = nullptr, *background_ = nullptr, *pfm_ = nullptr,
                *legendSide_ = nullptr;
};

// The units the converter recorded in the file's metadata (formats/tsfsl-format.md): of length
// ("units": {"length": "m"}), or of field `field`; "" where the file does not say.
std::string metadataUnits(const std::string& metadata, const std::string* field = nullptr);

// The point-centred copy of cell field `cellField` that tsfsl-convert --cell-to-point writes:
// NAME_point, and for the magnitude |V| of a vector field |V_point|.
std::string pointFieldName(const std::string& cellField);

// OUT.json's "camera" and "options" objects (docs/rendering.md).
nlohmann::json cameraJson(const render::Camera& camera);
nlohmann::json optionsJson(const render::RenderOptions& options, int threads, int frames);

} // namespace tsfsl::tools
