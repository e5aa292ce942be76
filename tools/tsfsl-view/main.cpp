// tsfsl-view FILE.tsfsl [--screenshot OUT.png|OUT.pfm] [render options]: the GL viewer, which ray
// casts a .tsfsl file on the GPU the way the paper does (§4; viewer's GpuRayCaster) and proves
// itself against tsfsl-render: the same options (tools/render-common), the same rays, the same
// OUT.json keys. Without --screenshot it opens a window (ViewerWindow.hpp: orbit, pan, zoom, keys,
// a HUD line); with it, it renders offscreen (a hidden window; under xvfb-run -a without a
// display) and writes the image and OUT.json.
//
// Exit codes (tools/common/ExitCodes.hpp), as tsfsl-render's: 0 rendered; 2 bad input or bad
// options, or no display or no OpenGL 4.3 core context (one line saying which; nothing written);
// 3 the output could not be written (nothing is left behind); 4 rendered, but some rays were lost
// (the image is written; the JSON says how many).
#include "CommandLine.hpp"
#include "GpuFrameInputs.hpp"
#include "RenderCommandLine.hpp"
#include "RenderOutputs.hpp"
#include "Stopwatch.hpp"
#include "ViewerWindow.hpp"
#include "tsfsl/formats/MeshBounds.hpp"
#include "tsfsl/formats/TsfslReader.hpp"
#include "tsfsl/render/AtomicFileSet.hpp"
#include "tsfsl/render/ImageCompare.hpp"
#include "tsfsl/render/ImageIO.hpp"
#include "tsfsl/viewer/GlContext.hpp"
#include "tsfsl/viewer/GlError.hpp"
#include "tsfsl/viewer/GpuRayCaster.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fmt/core.h>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

namespace {

using namespace tsfsl;
using nlohmann::json;
namespace fs = std::filesystem;

render::FloatImage toImage(viewer::GpuFrame&& f) {
    render::FloatImage img;
    img.width = f.width, img.height = f.height, img.channels = f.channels;
    img.pixels = std::move(f.pixels);
    return img;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"tsfsl-view: ray cast a .tsfsl file on the GPU (paper §4), in a window or to a "
                 "screenshot"};
    tools::addVersionFlag(app, "tsfsl-view");
    std::string input;
    bool quiet = false;
    int quitAfter = 0;
    std::string windowReport, compareWith;
    tools::RenderArgs args;
    args.pointSampling = "linear";
    args.outputFlag = "--screenshot";
    args.outputOptional = true;
    app.add_option("FILE", input, ".tsfsl file to view")->required();
    app.add_option("--screenshot", args.output,
                   "render offscreen to this image (.png, or .pfm for float values) and exit");
    const tools::RenderCommandLine commandLine(app, args);
    app.add_option("--quit-after", quitAfter,
                   "window: close after this many full-quality frames (for scripted runs)")
        ->check(CLI::Range(1, 1000000));
    app.add_option("--compare", compareWith,
                   "with --screenshot: compare the image with this one (.png or .pfm, e.g. "
                   "tsfsl-render's of the same options) and print the PSNR (OUT.json \"compare\")");
    app.add_option("--window-report", windowReport,
                   "window: on closing, write the last frame's camera, options and counts to this "
                   "JSON file");
    app.add_flag("-q,--quiet", quiet, "print nothing but errors");
    app.footer(
        "Sampling: cell and linear (mean-value and adaptive are tsfsl-render's). With "
        "--screenshot, writes OUT.json beside the image with tsfsl-render's keys, and the "
        "GL renderer in \"engine\".\nWindow: drag to orbit, right-drag or shift-drag to pan, "
        "scroll to zoom; keys: f field, c colour map, s sampling, m mode, b brick boxes, w "
        "boundary wireframe, r reset, h HUD, q or Esc quit.\nExit codes: 0 rendered; 2 bad "
        "input or options, no display or no OpenGL 4.3 (nothing written); 3 the output "
        "could not be written (nothing left behind); 4 rendered, but rays were lost. "
        "Details: docs/viewer.md");
    if (const auto rc = tools::parseCommandLine(app, argc, argv)) return *rc;
    const bool screenshot = !args.output.empty();
    try {
        args.input = input;
        commandLine.check();
        if (!screenshot && !args.pfmPath.empty()) throw tools::BadInput("--pfm needs --screenshot");
    } catch (const tools::BadInput& e) {
        fmt::print(stderr, "tsfsl-view: {}\n", e.what());
        return tools::kExitBadInput;
    }
    const fs::path outPath(args.output);
    if (screenshot) try {
            render::AtomicFileSet::checkWritable(outPath);
            render::AtomicFileSet::checkWritable(fs::path(outPath).replace_extension(".json"));
            if (!args.pfmPath.empty()) render::AtomicFileSet::checkWritable(args.pfmPath);
        } catch (const std::exception& e) {
            fmt::print(stderr, "tsfsl-view: {}\n", e.what());
            return tools::kExitWriteFailed;
        }

    // ---- load, then the context and the upload --------------------------------------------------
    const auto t0 = std::chrono::steady_clock::now();
    format::TsfslFile file;
    try {
        file = format::readTsfsl(input);
    } catch (const std::exception& e) {
        fmt::print(stderr, "tsfsl-view: {}\n", e.what());
        return tools::kExitBadInput;
    }
    const double loadSeconds = tools::secondsSince(t0);
    std::optional<render::FloatImage> reference;
    if (!compareWith.empty()) try {
            reference = render::readImage(compareWith);
        } catch (const std::exception& e) {
            fmt::print(stderr, "tsfsl-view: --compare: {}\n", e.what());
            return tools::kExitBadInput;
        }
    const auto [lo, hi] = format::meshBounds(file);
    const Vec3 meshLo{lo[0], lo[1], lo[2]}, meshHi{hi[0], hi[1], hi[2]};
    tools::RenderSetup setup;
    viewer::GpuFrameOptions gpuOptions;
    try {
        setup = commandLine.setUp(file, meshLo, meshHi);
        gpuOptions = tools::gpuOptions(setup.options);
        if (setup.brickPlan)
            throw std::invalid_argument(
                "the GPU viewer renders plain DVR only: it resamples no "
                "bricks (the scene's bricks.*; render it with tsfsl-render)");
    } catch (const std::exception& e) {
        fmt::print(stderr, "tsfsl-view: {}\n", e.what());
        return tools::kExitBadInput;
    }

    std::unique_ptr<viewer::GlContext> context;
    std::unique_ptr<viewer::GpuRayCaster> caster;
    const auto t1 = std::chrono::steady_clock::now();
    try {
        viewer::GlContextOptions co;
        co.visible = !screenshot;
        co.width = setup.camera.width, co.height = setup.camera.height;
        co.title = "tsfsl-view";
        context = std::make_unique<viewer::GlContext>(co);
        caster = std::make_unique<viewer::GpuRayCaster>(file);
    } catch (const viewer::GlError& e) {
        fmt::print(stderr, "tsfsl-view: {}\n", e.what());
        return tools::kExitBadInput;
    }
    const double prepareSeconds = tools::secondsSince(t1);

    if (!screenshot) {
        tools::ViewerWindow window(*context, *caster, file, commandLine, args, meshLo, meshHi);
        return window.run(quitAfter, quiet, windowReport);
    }

    // ---- the screenshot
    // ---------------------------------------------------------------------------
    const render::Camera& camera = setup.camera;
    const std::vector<double> rays = tools::gpuRays(camera);
    const viewer::GpuView view = tools::gpuView(camera);
    viewer::GpuFrame frame;
    std::vector<double> frameSeconds;
    try {
        for (int f = 0; f < args.frames; ++f) {
            frame = caster->render(view, rays, gpuOptions);
            frameSeconds.push_back(frame.stats.seconds);
        }
    } catch (const std::exception& e) {
        fmt::print(stderr, "tsfsl-view: {}\n", e.what());
        return tools::kExitBadInput;
    }
    const viewer::GpuFrameStats st = frame.stats;
    tools::RenderRun run;
    run.loadSeconds = loadSeconds, run.prepareSeconds = prepareSeconds;
    run.frameSeconds = frameSeconds;
    run.raysCast = st.raysCast, run.raysEntered = st.raysEntered, run.raysLost = st.raysLost;
    run.steps = st.steps, run.segments = st.segments;
    run.bricks = file.bricks.size(); // (the GPU walks every brick: none classified empty)
    const double frameMedian = run.frameMedian();
    json report = tools::reportRun(run, input, setup);
    report["options"] = tools::optionsJson(setup.options, 0, args.frames);
    report["options"]["threads"] = nullptr; // (the GPU's, not the CPU's)
    report["engine"] = {{"renderer", context->renderer()},
                        {"version", context->version()},
                        {"bands", st.bands},
                        {"raster_rounds", st.rasterRounds},
                        {"walk_passes", st.walkPasses},
                        {"setup_s", st.setupSeconds},
                        {"walk_s", st.walkSeconds}};
    report["memory"]["gpu_bytes"] = caster->uploadedBytes();
    const render::FloatImage image = toImage(std::move(frame));
    std::optional<render::ImageDifference> difference;
    if (reference) try {
            difference = render::compareImages(image, *reference);
            report["compare"] = {{"reference", compareWith},
                                 {"psnr_db", difference->psnrDb},
                                 {"rmse", difference->rmseAll},
                                 {"max_abs", difference->maxAbsAll},
                                 {"pixels_differing", difference->pixelsDiffering}};
        } catch (const std::exception& e) {
            fmt::print(stderr, "tsfsl-view: --compare {}: {}\n", compareWith, e.what());
            return tools::kExitBadInput;
        }
    try {
        tools::writeRenderOutputs(input, args, commandLine, setup, image, report);
    } catch (const tools::RenderOutputFailure& e) {
        fmt::print(stderr, "tsfsl-view: {}\n", e.what());
        return e.exitCode;
    }
    if (!quiet) {
        for (const std::string& w : setup.warnings)
            fmt::print(stderr, "tsfsl-view: warning: {}\n", w);
        const render::RenderOptions& o = setup.options;
        fmt::print(stderr,
                   "tsfsl-view: {} {}x{} {}{} in {:.3f} s/frame ({:.2f} M rays/s, {}); load "
                   "{:.2f} s, prepare {:.2f} s; {} rays entered, {} lost\n  wrote {} and {}\n",
                   render::modeName(o.mode), camera.width, camera.height,
                   o.mode == render::RenderMode::Color ? render::samplingName(o.sampling) : "",
                   o.mode == render::RenderMode::Color ? " sampling" : "", frameMedian,
                   frameMedian > 0 ? st.raysCast / frameMedian / 1e6 : 0.0, context->renderer(),
                   loadSeconds, prepareSeconds, st.raysEntered, st.raysLost, args.output,
                   fs::path(outPath).replace_extension(".json").string());
        if (difference)
            fmt::print(stderr,
                       "tsfsl-view: against {}: PSNR {:.1f} dB, RMSE {:.3g}, max {:.3g}, {} "
                       "pixels differ by more than 1/255\n",
                       compareWith, difference->psnrDb, difference->rmseAll, difference->maxAbsAll,
                       difference->pixelsDiffering);
    }
    return st.raysLost > 0 ? tools::kExitRaysLost : tools::kExitOk;
}
