// tsfsl-render FILE.tsfsl -o OUT.png: the reference ray caster (paper §4) over a .tsfsl file and
// nothing else. Writes the image (PNG, or PFM for float output) and OUT.json beside it: camera,
// options, transfer function, field, time per frame, rays cast / entered / lost.
//
// Exit codes: 0 rendered; 2 bad input or bad arguments; 3 the output could not be written;
// 4 rendered, but some rays were lost (the image is written; the JSON says how many).
#include "CommandLine.hpp"
#include "Stopwatch.hpp"
#include "tsfsl/format/TsfslReader.hpp"
#include "tsfsl/render/Camera.hpp"
#include "tsfsl/render/ImageIO.hpp"
#include "tsfsl/render/Renderer.hpp"
#include "tsfsl/render/Scene.hpp"
#include "tsfsl/render/TransferFunction.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/core.h>
#include <fstream>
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

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}

json vec(const Vec3& v) {
    return json::array({v.x, v.y, v.z});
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

// JSON beside the image, atomically (temporary file + rename).
void writeJsonAtomically(const std::filesystem::path& path, const json& j) {
    const std::filesystem::path tmp = path.string() + ".tmp" + std::to_string(::getpid());
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out << j.dump(2) << '\n';
        out.flush();
        if (!out) {
            std::error_code ec;
            std::filesystem::remove(tmp, ec);
            throw std::runtime_error("cannot write " + path.string());
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::filesystem::remove(tmp, ec);
        throw std::runtime_error("cannot write " + path.string() + ": " + ec.message());
    }
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"tsfsl-render: ray cast a .tsfsl file (paper §4) to an image"};
    tools::addVersionFlag(app, "tsfsl-render");
    std::string input, output, fieldName, samplingText = "auto", modeText = "color",
                                          projectionText = "orthographic", colormap = "viridis",
                                          transferPath, pfmPath;
    double theta = -1, density = -1;
    int mvSamples = 1, frames = 1, threads = 0;
    std::vector<double> window, view, eye, target, up, background;
    ViewSpec spec;
    bool quiet = false;
    app.add_option("FILE", input, ".tsfsl file to render")->required();
    app.add_option("-o,--output", output,
                   "image to write: .png, or .pfm for float values (thickness, cells, color)")
        ->required();
    app.add_option("--field", fieldName,
                   "field to render (default: the first); for linear/mean-value sampling of a "
                   "cell field NAME, NAME_point is used if present");
    app.add_option("--sampling", samplingText,
                   "cell | linear | mean-value | adaptive (default: cell for cell-centred "
                   "fields, mean-value for point-centred ones)")
        ->check(CLI::IsMember({"auto", "cell", "linear", "mean-value", "adaptive"}));
    app.add_option("--theta", theta,
                   "adaptive: a mean value sample only in segments longer than this (world "
                   "units; default: the mean cell size)");
    app.add_option("--mv-samples", mvSamples, "mean-value: samples per cell segment")
        ->check(CLI::Range(1, 1024));
    app.add_option("--colormap", colormap, "viridis | inferno | cool-warm | grayscale | jet");
    app.add_option("--window", window, "LO HI: the field window of the colour map and opacity ramp")
        ->expected(2);
    app.add_option("--density", density,
                   "extinction at full opacity, per world unit (default: 4 / mesh diagonal)");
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
    app.add_option("--view-angle", spec.viewAngle, "perspective: vertical view angle, degrees");
    app.add_option("--background", background, "R G B in [0, 1] (default black)")->expected(3);
    app.add_option("--frames", frames, "render this many frames; the median time is reported")
        ->check(CLI::Range(1, 1000));
    app.add_option("--pfm", pfmPath, "color mode: also write the float RGB image to this PFM");
    app.add_option("--threads", threads, "worker threads (default: all cores)")
        ->check(CLI::Range(0, 1024));
    app.add_flag("-q,--quiet", quiet, "print nothing but errors");
    if (const auto rc = tools::parseCommandLine(app, argc, argv)) return *rc;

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
        return 2;
    }
    const double loadSeconds = tools::secondsSince(t0);
    const auto t1 = std::chrono::steady_clock::now();
    std::unique_ptr<Scene> scene;
    try {
        scene = std::make_unique<Scene>(file);
    } catch (const std::exception& e) {
        fmt::print(stderr, "tsfsl-render: preparing {}: {}\n", input, e.what());
        return 3;
    }
    const double prepareSeconds = tools::secondsSince(t1);

    // ---- options ----------------------------------------------------------------------------
    RenderOptions options;
    std::optional<TransferFunction> transfer;
    json fieldJson = nullptr;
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
            if (s != Sampling::Cell && cellField) {
                // tsfsl-convert --cell-to-point names the copy NAME_point, and the magnitude of a
                // vector field V's copy |V_point|.
                const std::string& n = fields[fi].name;
                const bool magnitude = n.size() > 2 && n.front() == '|' && n.back() == '|';
                const std::string pointName =
                    magnitude ? "|" + n.substr(1, n.size() - 2) + "_point|" : n + "_point";
                if (const auto p = find(pointName)) fi = *p;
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
            if (!(hi > lo)) hi = lo + 1; // a constant field: any window holding it
            if (theta < 0) {
                // The mean cell size: the edge of a cube of the mean cell volume (bounding box
                // volume over cells is an upper bound; good enough for a default).
                const Vec3 e = scene->hi() - scene->lo();
                theta = std::cbrt(e.x * e.y * e.z / double(std::max<std::uint64_t>(1, cells)));
            }
            options.theta = theta;
            const double defaultDensity = density >= 0 ? density : 4 / diagonal;
            if (!transferPath.empty()) {
                transfer.emplace(
                    TransferFunction::fromJsonFile(transferPath, lo, hi, defaultDensity));
            } else {
                const double wlo = window.empty() ? lo : window[0];
                const double whi = window.empty() ? hi : window[1];
                transfer.emplace(
                    TransferFunction::fromColormap(colormap, wlo, whi, defaultDensity));
            }
            options.transfer = &*transfer;
            fieldJson = {
                {"name", fields[fi].name},
                {"centring", fields[fi].centring == format::Centring::Cell ? "cell" : "point"},
                {"range", json::array({lo, hi})}};
        }
    } catch (const std::exception& e) {
        fmt::print(stderr, "tsfsl-render: {}\n", e.what());
        return 2;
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
    } catch (const std::invalid_argument& e) {
        fmt::print(stderr, "tsfsl-render: {}\n", e.what());
        return 2;
    }
    const RenderStats& st = result.stats;
    const double frameMedian = median(frameSeconds);

    // ---- write -------------------------------------------------------------------------------
    const std::filesystem::path outPath(output);
    const std::filesystem::path jsonPath =
        std::filesystem::path(outPath).replace_extension(".json");
    try {
        const FloatImage& img = result.image;
        if (lower(outPath.extension().string()) == ".pfm") {
            writePfm(outPath, img);
        } else if (img.channels == 3) {
            writePng(outPath, img.width, img.height, 3, img.pixels);
        } else { // thickness / cells as gray, 1 = the largest value
            const float mx = *std::max_element(img.pixels.begin(), img.pixels.end());
            std::vector<float> gray(img.pixels.size());
            for (std::size_t i = 0; i < gray.size(); ++i)
                gray[i] = mx > 0 ? img.pixels[i] / mx : 0.0f;
            writePng(outPath, img.width, img.height, 1, gray);
        }
        if (!pfmPath.empty() && img.channels == 3) writePfm(pfmPath, img);

        json j;
        j["input"] = input;
        j["image"] = output;
        j["camera"] = {{"projection", camera.projection == Projection::Orthographic
                                          ? "orthographic"
                                          : "perspective"},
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
        j["memory"] = {{"peak_rss_bytes", peakRssBytes()},
                       {"file_bytes", std::filesystem::file_size(input)},
                       {"prepared_bytes", scene->preparedBytes()}};
        writeJsonAtomically(jsonPath, j);
    } catch (const std::exception& e) {
        fmt::print(stderr, "tsfsl-render: {}\n", e.what());
        return 3;
    }
    if (!quiet)
        fmt::print(stderr,
                   "tsfsl-render: {} {}x{} {}{} in {:.3f} s/frame ({:.2f} M rays/s, {} threads); "
                   "load {:.2f} s, prepare {:.2f} s; {} rays entered, {} lost\n  wrote {} and {}\n",
                   modeName(options.mode), camera.width, camera.height,
                   options.mode == RenderMode::Color ? samplingName(options.sampling) : "",
                   options.mode == RenderMode::Color ? " sampling" : "", frameMedian,
                   frameMedian > 0 ? st.raysCast / frameMedian / 1e6 : 0.0, workers, loadSeconds,
                   prepareSeconds, st.raysEntered, st.raysLost, output, jsonPath.string());
    return st.raysLost > 0 ? 4 : 0;
}
