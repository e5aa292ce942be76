// tsfsl-render FILE.tsfsl -o OUT.png: the reference ray caster (paper §4) over a .tsfsl file and
// nothing else. Writes the image (PNG, or PFM for float output) and OUT.json beside it: camera,
// options, transfer function, field, the scale of thickness and cell images, warnings, time per
// frame, rays cast / entered / lost. With --legend, a colour bar with the field's name and range
// is drawn into the PNG.
//
// Exit codes (tools/common/ExitCodes.hpp): 0 rendered; 2 bad input or bad options (before
// anything is written); 3 the output could not be written (nothing is left behind); 4 rendered,
// but some rays were lost (the image is written; the JSON says how many).
#include "CommandLine.hpp"
#include "FlagNames.hpp"
#include "Stopwatch.hpp"
#include "tsfsl/formats/TsfslReader.hpp"
#include "tsfsl/render/AtomicFileSet.hpp"
#include "tsfsl/render/Camera.hpp"
#include "tsfsl/render/ColorLegend.hpp"
#include "tsfsl/render/ImageIO.hpp"
#include "tsfsl/render/Renderer.hpp"
#include "tsfsl/render/Scene.hpp"
#include "tsfsl/render/TransferFunction.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/core.h>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>
#include <optional>
#include <sys/resource.h>
#include <unistd.h>

namespace {

using namespace tsfsl;
using namespace tsfsl::render;
using nlohmann::json;
namespace fs = std::filesystem;

// The render options renderFrame's messages name (withFlagNames).
constexpr tools::OptionFlag kTheta{"RenderOptions::theta", "--theta", ""};
constexpr tools::OptionFlag kMvSamples{"RenderOptions::mvSamples", "--mv-samples", ""};
constexpr std::array<tools::OptionFlag, 2> kRenderOptionFlags = {kTheta, kMvSamples};

// A bad option or input: exit kExitBadInput with this message (nothing has been written).
struct BadInput : std::runtime_error {
    using std::runtime_error::runtime_error;
};

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}

json vec(const Vec3& v) {
    return json::array({v.x, v.y, v.z});
}

json rect(const PixelRect& r) {
    return json::array({r.x0, r.y0, r.x1, r.y1});
}

std::optional<Vec3> toVec(const std::vector<double>& v) {
    if (v.empty()) return std::nullopt;
    return Vec3{v[0], v[1], v[2]};
}

double peakRssBytes() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) * 1024.0;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

bool allFinite(const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// The units the converter recorded in the file's metadata (formats/tsfsl-format.md): of length
// ("units": {"length": "m"}), or of field `field` ("fields": [{"name", "units"}], where the
// source gave them); "" where the file does not say.
std::string metadataUnits(const std::string& metadata, const std::string* field = nullptr) {
    try {
        const json m = json::parse(metadata);
        if (!field) {
            if (m.contains("units") && m["units"].is_object() && m["units"].contains("length") &&
                m["units"]["length"].is_string())
                return m["units"]["length"].get<std::string>();
        } else if (m.contains("fields") && m["fields"].is_array()) {
            for (const json& f : m["fields"])
                if (f.is_object() && f.value("name", "") == *field && f.contains("units") &&
                    f["units"].is_string())
                    return f["units"].get<std::string>();
        }
    } catch (const json::exception&) {
    }
    return "";
}

std::vector<std::string> legendPlacementNames() {
    std::vector<std::string> names;
    for (LegendPlacement p : kLegendPlacements)
        names.emplace_back(placementName(p));
    return names;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"tsfsl-render: ray cast a .tsfsl file (paper §4) to an image"};
    tools::addVersionFlag(app, "tsfsl-render");
    std::string input, output, fieldName, samplingText = "auto", modeText = "color",
                                          projectionText = "orthographic", colormap = "viridis",
                                          transferPath, pfmPath, legendSide = "right";
    double theta = 0, density = 0;
    int mvSamples = 1, frames = 1, threads = 0;
    std::vector<double> window, view, eye, target, up, background;
    ViewSpec spec;
    bool quiet = false, legend = false;
    app.add_option("FILE", input, ".tsfsl file to render")->required();
    app.add_option("-o,--output", output,
                   "image to write: .png, or .pfm for float values (thickness, cells, color)")
        ->required();
    auto* fieldOpt = app.add_option("--field", fieldName,
                                    "field to render (default: the first); for linear/mean-value "
                                    "sampling of a cell field NAME, NAME_point is used if present");
    auto* samplingOpt =
        app.add_option("--sampling", samplingText,
                       "cell | linear | mean-value | adaptive (default: cell for cell-centred "
                       "fields, mean-value for point-centred ones)")
            ->check(CLI::IsMember({"auto", "cell", "linear", "mean-value", "adaptive"}));
    auto* thetaOpt = app.add_option(std::string(kTheta.flag), theta,
                                    "adaptive: a mean value sample only in segments longer than "
                                    "this (world units, >= 0; default: the mean cell size)");
    auto* mvSamplesOpt = app.add_option(std::string(kMvSamples.flag), mvSamples,
                                        "mean-value: samples per cell segment")
                             ->check(CLI::Range(1, 1024));
    auto* colormapOpt =
        app.add_option("--colormap", colormap, "viridis | inferno | cool-warm | grayscale | jet");
    auto* windowOpt =
        app.add_option("--window", window,
                       "LO HI (LO < HI): the field window of the colour map and opacity ramp")
            ->expected(2);
    auto* densityOpt = app.add_option("--density", density,
                                      "extinction at full opacity, per world unit (>= 0; "
                                      "default: 4 / mesh diagonal)");
    auto* transferOpt =
        app.add_option("--transfer", transferPath, "transfer function JSON (docs/rendering.md)");
    app.add_option("--mode", modeText, "color | thickness | cells")
        ->check(CLI::IsMember({"color", "thickness", "cells"}));
    app.add_option("--projection", projectionText, "orthographic | perspective")
        ->check(CLI::IsMember({"orthographic", "perspective"}));
    app.add_option("--view", view, "AZIMUTH ELEVATION ZOOM (degrees, degrees, factor)")
        ->expected(3);
    app.add_option("--eye", eye, "X Y Z: explicit eye position")->expected(3);
    app.add_option("--target", target, "X Y Z: point looked at (default: mesh centre)")
        ->expected(3);
    app.add_option("--up", up, "X Y Z: up direction (default: +y)")->expected(3);
    app.add_option("--width", spec.width, "image width in pixels (default 1024)")
        ->check(CLI::Range(1, 16384));
    app.add_option("--height", spec.height, "image height in pixels (default 768)")
        ->check(CLI::Range(1, 16384));
    auto* viewAngleOpt = app.add_option("--view-angle", spec.viewAngle,
                                        "perspective: vertical view angle, degrees (0, 180)");
    auto* backgroundOpt =
        app.add_option("--background", background, "color mode: R G B in [0, 1] (default black)")
            ->expected(3);
    app.add_option("--frames", frames, "render this many frames; the median time is reported")
        ->check(CLI::Range(1, 1000));
    auto* pfmOpt =
        app.add_option("--pfm", pfmPath, "color mode: also write the float RGB image to this .pfm");
    app.add_flag("--legend", legend,
                 "draw a colour bar with the field name, its window and units into the PNG");
    auto* legendSideOpt =
        app.add_option("--legend-position", legendSide,
                       "right | left | bottom | top: where the legend goes (implies --legend)")
            ->check(CLI::IsMember(legendPlacementNames()));
    app.add_option("--threads", threads, "worker threads (default: all cores)")
        ->check(CLI::Range(0, 1024));
    app.add_flag("-q,--quiet", quiet, "print nothing but errors");
    app.footer("Writes OUT.json beside the image: camera, options, field, transfer function, the "
               "scale of thickness and cell images (scale.max is the PNG's white), the legend's "
               "place, warnings (a constant field, an empty image, a window outside the field), "
               "times and ray counts.\nExit codes: 0 rendered; 2 bad input or options (nothing "
               "written); 3 the output could not be written (nothing left behind); 4 rendered, "
               "but rays were lost. Details: docs/rendering.md");
    if (const auto rc = tools::parseCommandLine(app, argc, argv)) return *rc;
    legend = legend || legendSideOpt->count() > 0;

    const fs::path outPath(output);
    const fs::path jsonPath = fs::path(outPath).replace_extension(".json");
    const bool pfmOutput = lower(outPath.extension().string()) == ".pfm";
    // ---- options alone, before anything is read: each a clear error, never a silent default --
    try {
        const std::string ext = lower(outPath.extension().string());
        if (ext != ".png" && ext != ".pfm")
            throw BadInput("-o " + output + ": the image format is chosen by the extension, " +
                           ".png (8-bit) or .pfm (float); '" + outPath.extension().string() +
                           "' is neither");
        const bool color = modeText == "color";
        if (!color)
            for (const CLI::Option* o : {fieldOpt, samplingOpt, thetaOpt, mvSamplesOpt, colormapOpt,
                                         windowOpt, densityOpt, transferOpt, pfmOpt, backgroundOpt})
                if (o->count())
                    throw BadInput(o->get_name() + " applies to --mode color only (not --mode " +
                                   modeText + ")");
        if (densityOpt->count() && !(std::isfinite(density) && density >= 0))
            throw BadInput(fmt::format("--density {}: the density must be a finite number >= 0 "
                                       "(0: transparent); leave it out for 4 / mesh diagonal",
                                       density));
        if (thetaOpt->count() && !(std::isfinite(theta) && theta >= 0))
            throw BadInput(fmt::format("--theta {}: the threshold must be a finite length >= 0; "
                                       "leave it out for the mean cell size",
                                       theta));
        if (!window.empty() && !(allFinite(window) && window[0] < window[1]))
            throw BadInput(fmt::format("--window {} {}: LO and HI must be finite with LO < HI",
                                       window[0], window[1]));
        if (transferOpt->count())
            for (const CLI::Option* o : {windowOpt, colormapOpt})
                if (o->count())
                    throw BadInput(o->get_name() + " and --transfer: give the " +
                                   (o == windowOpt ? "window" : "colour map") +
                                   " in the transfer function's JSON (docs/rendering.md)");
        if (background.size() == 3 && !std::all_of(background.begin(), background.end(),
                                                   [](double c) { return c >= 0 && c <= 1; }))
            throw BadInput(fmt::format("--background {} {} {}: each channel must be in [0, 1]",
                                       background[0], background[1], background[2]));
        for (const auto* v : {&view, &eye, &target, &up})
            if (!allFinite(*v))
                throw BadInput("--view, --eye, --target and --up take finite numbers");
        if (viewAngleOpt->count() && projectionText != "perspective")
            throw BadInput("--view-angle applies to --projection perspective only");
        if (pfmOpt->count()) {
            if (lower(fs::path(pfmPath).extension().string()) != ".pfm")
                throw BadInput("--pfm " + pfmPath + ": the name must end in .pfm");
            if (fs::path(pfmPath).lexically_normal() == outPath.lexically_normal())
                throw BadInput("--pfm " + pfmPath + " is the image of -o as well");
        }
        if (legend && pfmOutput)
            throw BadInput("--legend draws into a PNG; -o " + output +
                           " is a PFM (values, kept as rendered): write a .png for a legend");
    } catch (const BadInput& e) {
        fmt::print(stderr, "tsfsl-render: {}\n", e.what());
        return tools::kExitBadInput;
    }
    // Where the results go must take a file, before the (possibly long) render.
    try {
        AtomicFileSet::checkWritable(outPath);
        AtomicFileSet::checkWritable(jsonPath);
        if (!pfmPath.empty()) AtomicFileSet::checkWritable(pfmPath);
    } catch (const std::exception& e) {
        fmt::print(stderr, "tsfsl-render: {}\n", e.what());
        return tools::kExitWriteFailed;
    }

    std::unique_ptr<tbb::global_control> threadLimit;
    if (threads > 0)
        threadLimit = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    const int workers = threads > 0 ? threads : tbb::info::default_concurrency();

    // ---- load and prepare -----------------------------------------------------------------
    const auto t0 = std::chrono::steady_clock::now();
    format::TsfslFile file;
    try {
        file = format::readTsfsl(input);
    } catch (const std::exception& e) {
        fmt::print(stderr, "tsfsl-render: {}\n", e.what());
        return tools::kExitBadInput;
    }
    const double loadSeconds = tools::secondsSince(t0);
    const auto t1 = std::chrono::steady_clock::now();
    std::unique_ptr<Scene> scene;
    try {
        scene = std::make_unique<Scene>(file);
    } catch (const std::exception& e) {
        // (a file readTsfsl accepted that the ray setup cannot take: bad input, not a write)
        fmt::print(stderr, "tsfsl-render: preparing {}: {}\n", input, e.what());
        return tools::kExitBadInput;
    }
    const double prepareSeconds = tools::secondsSince(t1);

    // ---- options against the file -----------------------------------------------------------
    RenderOptions options;
    std::optional<TransferFunction> transfer;
    json fieldJson = nullptr;
    std::vector<std::string> warnings;
    LegendSpec legendSpec;
    legendSpec.placement = *placementFromName(legendSide); // (checked by CLI11)
    Camera camera;
    try {
        options.mode = modeText == "color"       ? RenderMode::Color
                       : modeText == "thickness" ? RenderMode::Thickness
                                                 : RenderMode::Cells;
        spec.projection =
            projectionText == "perspective" ? Projection::Perspective : Projection::Orthographic;
        if (!view.empty()) spec.azimuth = view[0], spec.elevation = view[1], spec.zoom = view[2];
        spec.eye = toVec(eye), spec.target = toVec(target), spec.up = toVec(up);
        camera = makeCamera(spec, scene->lo(), scene->hi());
        if (background.size() == 3)
            options.background = {float(background[0]), float(background[1]), float(background[2])};
        const double diagonal = norm(scene->hi() - scene->lo());

        if (options.mode == RenderMode::Color) {
            const auto& fields = file.fields;
            if (fields.empty())
                throw std::invalid_argument(
                    "the file has no fields: render --mode thickness or --mode cells, or convert "
                    "with fields (tsfsl-convert --field NAME)");
            auto find = [&](const std::string& name) -> std::optional<std::size_t> {
                for (std::size_t i = 0; i < fields.size(); ++i)
                    if (fields[i].name == name) return i;
                return std::nullopt;
            };
            std::size_t fi = 0;
            if (!fieldName.empty()) {
                const auto f = find(fieldName);
                if (!f) {
                    std::string names;
                    for (const auto& f2 : fields)
                        names += (names.empty() ? "" : ", ") + f2.name;
                    throw std::invalid_argument("no field '" + fieldName + "' (the file has " +
                                                names + ")");
                }
                fi = *f;
            }
            const bool cellField = fields[fi].centring == format::Centring::Cell;
            Sampling s;
            if (samplingText == "auto")
                s = cellField ? Sampling::Cell : Sampling::MeanValue;
            else if (samplingText == "cell")
                s = Sampling::Cell;
            else if (samplingText == "linear")
                s = Sampling::Linear;
            else if (samplingText == "mean-value")
                s = Sampling::MeanValue;
            else
                s = Sampling::Adaptive;
            if (mvSamplesOpt->count() && s != Sampling::MeanValue)
                throw std::invalid_argument(
                    "--mv-samples applies to mean-value sampling only (this render samples " +
                    std::string(samplingName(s)) + ")");
            if (thetaOpt->count() && s != Sampling::Adaptive)
                throw std::invalid_argument(
                    "--theta applies to adaptive sampling only (this render samples " +
                    std::string(samplingName(s)) + ")");
            if (s != Sampling::Cell && cellField) {
                // tsfsl-convert --cell-to-point names the copy NAME_point, and the magnitude of a
                // vector field V's copy |V_point|.
                const std::string& n = fields[fi].name;
                const bool magnitude = n.size() > 2 && n.front() == '|' && n.back() == '|';
                const std::string pointName =
                    magnitude ? "|" + n.substr(1, n.size() - 2) + "_point|" : n + "_point";
                const auto p = find(pointName);
                if (!p)
                    throw std::invalid_argument(
                        std::string(samplingName(s)) + " sampling needs a point-centred field; '" +
                        n + "' is cell-centred (tsfsl-convert --cell-to-point adds '" + pointName +
                        "')");
                fi = *p;
            }
            options.sampling = s;
            options.field = fi;
            options.mvSamples = mvSamples;
            // The field's range over all bricks.
            double lo = std::numeric_limits<double>::infinity(), hi = -lo;
            std::uint64_t cells = 0;
            for (const auto& b : file.bricks) {
                lo = std::min(lo, double(b.fieldRanges[fi].min));
                hi = std::max(hi, double(b.fieldRanges[fi].max));
                cells += b.nCells;
            }
            double defaultLo = lo, defaultHi = hi;
            if (!(hi > lo)) {
                // A constant field: the default window is centred on its value, so that it shows
                // in the middle of the colour map at half opacity (at a window's low end it
                // would be transparent with the default ramp).
                const double half = 0.5 * std::max(1.0, std::fabs(lo));
                defaultLo = lo - half, defaultHi = lo + half;
                if (window.empty() && transferPath.empty())
                    warnings.push_back(fmt::format(
                        "field '{}' is constant ({}) over the mesh: the image has one "
                        "colour; the window is [{}, {}] (give --window to place the value)",
                        fields[fi].name, lo, defaultLo, defaultHi));
                else
                    warnings.push_back(
                        fmt::format("field '{}' is constant ({}) over the mesh: the image has one "
                                    "colour",
                                    fields[fi].name, lo));
            }
            if (!thetaOpt->count()) {
                // The mean cell size: the edge of a cube of the mean cell volume (bounding box
                // volume over cells is an upper bound; good enough for a default).
                const Vec3 e = scene->hi() - scene->lo();
                theta = std::cbrt(e.x * e.y * e.z / double(std::max<std::uint64_t>(1, cells)));
            }
            options.theta = theta;
            const double defaultDensity = densityOpt->count() ? density : 4 / diagonal;
            if (!transferPath.empty()) {
                transfer.emplace(TransferFunction::fromJsonFile(transferPath, defaultLo, defaultHi,
                                                                defaultDensity));
            } else {
                const double wlo = window.empty() ? defaultLo : window[0];
                const double whi = window.empty() ? defaultHi : window[1];
                transfer.emplace(
                    TransferFunction::fromColormap(colormap, wlo, whi, defaultDensity));
            }
            if (hi >= lo && (hi < transfer->lo() || lo > transfer->hi()))
                warnings.push_back(fmt::format(
                    "the window [{}, {}] does not overlap the range [{}, {}] of field '{}': the "
                    "image holds only the colour map's end colours",
                    transfer->lo(), transfer->hi(), lo, hi, fields[fi].name));
            options.transfer = &*transfer;
            fieldJson = {
                {"name", fields[fi].name},
                {"centring", fields[fi].centring == format::Centring::Cell ? "cell" : "point"},
                {"range", json::array({lo, hi})}};
            legendSpec.units = metadataUnits(file.metadata, &fields[fi].name);
            fieldJson["units"] = legendSpec.units.empty() ? json(nullptr) : json(legendSpec.units);
            legendSpec.title = fields[fi].name;
            legendSpec.lo = transfer->lo(), legendSpec.hi = transfer->hi();
        } else {
            legendSpec.title = options.mode == RenderMode::Thickness ? "thickness" : "cells";
            legendSpec.units =
                options.mode == RenderMode::Thickness ? metadataUnits(file.metadata) : "";
            // (the scale is known after the render; a wide stand-in label checks the fit now)
            legendSpec.lo = 0, legendSpec.hi = -8.888e88;
        }
        if (legend) (void)layoutLegend(camera.width, camera.height, legendSpec);
    } catch (const std::exception& e) {
        fmt::print(stderr, "tsfsl-render: {}\n", e.what());
        return tools::kExitBadInput;
    }

    const bool tty = !quiet && ::isatty(2);
    if (tty)
        options.progress = [](std::size_t done, std::size_t total) {
            if (done == total || done % std::max<std::size_t>(1, total / 100) == 0) {
                fmt::print(stderr, "\r  rendering {:3}%", done * 100 / total);
                std::fflush(stderr);
            }
        };

    // ---- render ------------------------------------------------------------------------------
    RenderResult result;
    std::vector<double> frameSeconds;
    try {
        for (int f = 0; f < frames; ++f) {
            result = renderFrame(*scene, camera, options);
            frameSeconds.push_back(result.stats.seconds);
            if (tty) std::fputc('\n', stderr);
        }
    } catch (const std::exception& e) {
        fmt::print(stderr, "tsfsl-render: {}\n",
                   tools::withFlagNames(e.what(), kRenderOptionFlags));
        return tools::kExitBadInput;
    }
    const RenderStats& st = result.stats;
    const double frameMedian = median(frameSeconds);
    if (st.raysEntered == 0)
        warnings.push_back("the image is empty: no ray entered the mesh (check --view, --eye, "
                           "--target and the zoom)");

    // ---- the image, its scale and legend ------------------------------------------------------
    const FloatImage& img = result.image;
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
        if (legend) {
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
        if (!pfmPath.empty()) outputs.add(pfmPath, encodePfm(img));
    } catch (const std::exception& e) {
        fmt::print(stderr, "tsfsl-render: {}\n", e.what());
        return tools::kExitBadInput;
    }

    // ---- the JSON, then everything written together -------------------------------------------
    json j;
    j["input"] = input;
    j["image"] = output;
    j["camera"] = {{"projection",
                    camera.projection == Projection::Orthographic ? "orthographic" : "perspective"},
                   {"eye", vec(camera.eye)},
                   {"target", vec(camera.target)},
                   {"direction", vec(camera.direction)},
                   {"up", vec(camera.up)},
                   {"right", vec(camera.right)},
                   {"width", camera.width},
                   {"height", camera.height},
                   {"pixel_width", camera.pixelWidth},
                   {"pixel_height", camera.pixelHeight},
                   {"parallel_scale", camera.parallelScale},
                   {"view_angle", camera.viewAngle}};
    j["options"] = {{"mode", modeName(options.mode)},
                    {"sampling", samplingName(options.sampling)},
                    {"theta", options.theta},
                    {"mv_samples", options.mvSamples},
                    {"early_termination", options.terminationOpacity},
                    {"threads", workers},
                    {"frames", frames}};
    j["background"] =
        json::array({options.background.r, options.background.g, options.background.b});
    j["field"] = fieldJson;
    j["transfer_function"] = transfer ? json::parse(transfer->json()) : json(nullptr);
    j["scale"] = scaleJson;
    j["legend"] = legendJson;
    j["warnings"] = warnings;
    j["time"] = {{"load_s", loadSeconds},
                 {"prepare_s", prepareSeconds},
                 {"frame_s", frameMedian},
                 {"frames_s", frameSeconds}};
    j["rays"] = {{"cast", st.raysCast},
                 {"entered", st.raysEntered},
                 {"lost", st.raysLost},
                 {"steps", st.steps},
                 {"segments", st.segments},
                 {"mean_value_samples", st.meanValueSamples},
                 {"per_s", frameMedian > 0 ? double(st.raysCast) / frameMedian : 0.0}};
    std::error_code sizeError;
    const std::uintmax_t fileBytes = fs::file_size(input, sizeError);
    j["memory"] = {{"peak_rss_bytes", peakRssBytes()},
                   {"file_bytes", sizeError ? json(nullptr) : json(fileBytes)},
                   {"prepared_bytes", scene->preparedBytes()}};
    const std::string jsonText = j.dump(2) + '\n';
    outputs.add(jsonPath, std::vector<unsigned char>(jsonText.begin(), jsonText.end()));
    try {
        outputs.write();
    } catch (const std::exception& e) {
        fmt::print(stderr, "tsfsl-render: {}\n", e.what());
        return tools::kExitWriteFailed;
    }

    if (!quiet) {
        for (const std::string& w : warnings)
            fmt::print(stderr, "tsfsl-render: warning: {}\n", w);
        fmt::print(stderr,
                   "tsfsl-render: {} {}x{} {}{} in {:.3f} s/frame ({:.2f} M rays/s, {} threads); "
                   "load {:.2f} s, prepare {:.2f} s; {} rays entered, {} lost\n  wrote {} and {}\n",
                   modeName(options.mode), camera.width, camera.height,
                   options.mode == RenderMode::Color ? samplingName(options.sampling) : "",
                   options.mode == RenderMode::Color ? " sampling" : "", frameMedian,
                   frameMedian > 0 ? st.raysCast / frameMedian / 1e6 : 0.0, workers, loadSeconds,
                   prepareSeconds, st.raysEntered, st.raysLost, output, jsonPath.string());
    }
    return st.raysLost > 0 ? tools::kExitRaysLost : tools::kExitOk;
}
