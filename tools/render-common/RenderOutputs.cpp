#include "RenderOutputs.hpp"

#include "ExitCodes.hpp"
#include "PeakMemory.hpp"
#include "tsfsl/render/AtomicFileSet.hpp"
#include "tsfsl/render/ColorLegend.hpp"

#include <algorithm>
#include <filesystem>

namespace tsfsl::tools {

using namespace tsfsl::render;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {
json rect(const PixelRect& r) {
    return json::array({r.x0, r.y0, r.x1, r.y1});
}
} // namespace

double RenderRun::frameMedian() const {
    std::vector<double> v = frameSeconds;
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

json reportRun(const RenderRun& run, const std::string& input, RenderSetup& setup) {
    if (run.raysEntered == 0)
        setup.warnings.push_back("the image is empty: no ray entered the mesh (check --view, "
                                 "--eye, --target and the zoom)");
    const double frame = run.frameMedian();
    json j;
    j["time"] = {{"load_s", run.loadSeconds},
                 {"prepare_s", run.prepareSeconds},
                 {"frame_s", frame},
                 {"frames_s", run.frameSeconds}};
    j["rays"] = {{"cast", run.raysCast},
                 {"entered", run.raysEntered},
                 {"lost", run.raysLost},
                 {"steps", run.steps},
                 {"segments", run.segments},
                 {"mean_value_samples", run.meanValueSamples},
                 {"per_s", frame > 0 ? double(run.raysCast) / frame : 0.0}};
    std::error_code sizeError;
    const std::uintmax_t fileBytes = fs::file_size(input, sizeError);
    j["bricks"] = {{"total", run.bricks},
                   {"empty", run.emptyBricks},
                   {"structured", run.structuredBricks},
                   {"unstructured", run.bricks - run.emptyBricks - run.structuredBricks},
                   {"grid_bytes", run.gridBytes},
                   {"classify_s", run.classifySeconds}};
    j["memory"] = {{"peak_rss_bytes", peakRssBytes()},
                   {"file_bytes", sizeError ? json(nullptr) : json(fileBytes)}};
    return j;
}

void writeRenderOutputs(const std::string& input, const RenderArgs& args,
                        const RenderCommandLine& commandLine, RenderSetup& setup,
                        const FloatImage& img, json report) {
    const fs::path outPath(args.output);
    const fs::path jsonPath = fs::path(outPath).replace_extension(".json");
    const bool pfmOutput = commandLine.pfmOutput();
    const RenderOptions& options = setup.options;
    const std::unique_ptr<TransferFunction>& transfer = setup.transfer;
    LegendSpec& legendSpec = setup.legend;
    json scaleJson = nullptr, legendJson = nullptr;
    AtomicFileSet outputs;
    try {
        FloatImage png; // what goes into a PNG: colours, or values over their maximum as gray
        if (img.channels == 3) {
            if (!pfmOutput) png = img;
        } else {
            // thickness and cells: the PNG's white is the largest value (recorded as the scale)
            const float mx = *std::max_element(img.pixels.begin(), img.pixels.end());
            scaleJson = {
                {"quantity", legendSpec.title},
                {"min", 0.0},
                {"max", mx},
                {"units", options.mode == RenderMode::Thickness
                              ? (legendSpec.units.empty() ? json(nullptr) : json(legendSpec.units))
                              : json("cells")}};
            if (!pfmOutput) {
                png = img;
                for (float& v : png.pixels)
                    v = mx > 0 ? v / mx : 0.0f;
            }
            legendSpec.hi = mx;
        }
        if (commandLine.legendRequested()) {
            const LegendLayout layout = layoutLegend(png.width, png.height, legendSpec);
            const std::vector<Rgb> ramp =
                transfer ? legendRamp(*transfer) : std::vector<Rgb>{{0, 0, 0}, {1, 1, 1}};
            // (thickness and cell images are black where no ray entered)
            drawLegend(png, layout, ramp, transfer ? options.background : Rgb{0, 0, 0});
            legendJson = {
                {"placement", placementName(legendSpec.placement)},
                {"title", legendSpec.title},
                {"units", legendSpec.units.empty() ? json(nullptr) : json(legendSpec.units)},
                {"lo", legendSpec.lo},
                {"hi", legendSpec.hi},
                {"orientation", layout.vertical ? "vertical" : "horizontal"},
                {"panel", rect(layout.panel)},
                {"bar", rect(layout.bar)}};
        }
        outputs.add(outPath, pfmOutput
                                 ? encodePfm(img)
                                 : encodePng(png.width, png.height, png.channels, png.pixels));
        if (!args.pfmPath.empty()) outputs.add(args.pfmPath, encodePfm(img));
    } catch (const std::exception& e) {
        throw RenderOutputFailure(e.what(), kExitBadInput);
    }

    json& j = report;
    j["input"] = input;
    j["image"] = args.output;
    j["camera"] = cameraJson(setup.camera);
    j["background"] =
        json::array({options.background.r, options.background.g, options.background.b});
    j["field"] = setup.field;
    j["scene"] = args.scenePath.empty() ? json(nullptr) : json(args.scenePath);
    j["effects"] = options.mode == RenderMode::Color ? effectsJson(options.effects) : json(nullptr);
    j["transfer_function"] = transfer ? json::parse(transfer->json()) : json(nullptr);
    j["scale"] = scaleJson;
    j["legend"] = legendJson;
    j["warnings"] = setup.warnings;
    const std::string jsonText = j.dump(2) + '\n';
    outputs.add(jsonPath, std::vector<unsigned char>(jsonText.begin(), jsonText.end()));
    try {
        outputs.write();
    } catch (const std::exception& e) {
        throw RenderOutputFailure(e.what(), kExitWriteFailed);
    }
}

} // namespace tsfsl::tools
