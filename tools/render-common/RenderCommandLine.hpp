// RenderCommandLine: the command line of the renderers' tools, declared, checked and turned into
// a render setup in one place, so that tsfsl-render and the GL viewer (docs/viewer.md) take the
// same options with the same defaults, messages and OUT.json keys. A tool declares its own
// input, output and engine options beside these.
#pragma once

#include "FlagNames.hpp"
#include "SceneFile.hpp"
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
#include <optional>
#include <set>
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
    // Effects (docs/scene.md): the flags, and the scene file the rest comes from.
    std::string scenePath, opticalModel = "dvr", boundary = "none", quality;
    std::string input; // the tool's FILE, set before check(): no output may replace it
    std::vector<double> isoValues;
    bool shading = false;
    std::optional<SceneFile> scene; // read by RenderCommandLine::check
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
    // The scene's bricks.unstructured_memory_mib / structured_resolution: the tool plans the
    // bricks once (render::planBricks) and hands the plan to every frame.
    std::optional<render::BrickPlanOptions> brickPlan;
};

class RenderCommandLine {
public:
    // Declares the shared options on `app`, to fill `args` when it parses (the tool sets
    // args.output from its own output option).
    RenderCommandLine(CLI::App& app, RenderArgs& args);

    // The options alone, before anything is read: each a clear error (BadInput), never a silent
    // default. Reads --scene first and takes from it every value the command line does not
    // give (a bad scene: BadInput naming the file and the key path). Call after parsing.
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
    // The option is given: on the command line, or by the scene for it.
    [[nodiscard]] bool given(const CLI::Option* o) const {
        return o->count() > 0 || fromScene_.contains(o);
    }
    // How a message names it: "--theta", or "S.json: theta" when the scene gave it.
    [[nodiscard]] std::string nameOf(const CLI::Option* o) const;
    void mergeScene() const;                                                  // SceneSetup.cpp
    void setUpEffects(const format::TsfslFile& file, RenderSetup& out) const; // SceneSetup.cpp
    void setUpSceneCamera(const Vec3& meshLo, const Vec3& meshHi, RenderSetup& out) const;

    RenderArgs& args_;
    mutable bool merged_ = false;
    mutable std::set<const CLI::Option*> fromScene_;
    mutable std::vector<std::pair<const CLI::Option*, std::string>> sceneKeys_; // option -> key
    CLI::Option *scene_ = nullptr, *opticalModel_ = nullptr, *isoValues_ = nullptr,
                *boundary_ = nullptr, *shading_ = nullptr, *quality_ = nullptr, *width_ = nullptr,
                *height_ = nullptr, *mode_ = nullptr, *projection_ = nullptr, *view_ = nullptr,
                *eye_ = nullptr, *target_ = nullptr, *up_ = nullptr;
    std::vector<const CLI::Option*> cameraOptions_; // the options that place the camera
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

// OUT.json's "effects" object (docs/scene.md).
nlohmann::json effectsJson(const render::Effects& effects);

// OUT.json's "camera" and "options" objects (docs/rendering.md).
nlohmann::json cameraJson(const render::Camera& camera);
nlohmann::json optionsJson(const render::RenderOptions& options, int threads, int frames);

} // namespace tsfsl::tools
