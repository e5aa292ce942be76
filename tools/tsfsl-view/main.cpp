// tsfsl-view FILE [--screenshot OUT.png|OUT.pfm] [render options]: the GL viewer, which ray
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
//
// --engine vsbuffer renders with the connectivity-free sweep-plane baseline instead
// (VsBufferEngine.hpp, the vsbuffer paper): convex cells only, its buffer's rows and culling tree
// set by the --vsbuffer-* options.
#include "CommandLine.hpp"
#include "GpuFrameInputs.hpp"
#include "RenderCommandLine.hpp"
#include "RenderOutputs.hpp"
#include "Stopwatch.hpp"
#include "ViewerWindow.hpp"
#include "VsBufferEngine.hpp"
#include "tsfsl/builder/TsfslBuilder.hpp"
#include "tsfsl/converters/MeshReader.hpp"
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

// A VSBUFFER frame as the window shows the GPU ray caster's.
viewer::GpuFrame toGpuFrame(render::RenderResult&& r) {
    viewer::GpuFrame f;
    f.width = r.image.width, f.height = r.image.height, f.channels = r.image.channels;
    f.pixels = std::move(r.image.pixels);
    const render::RenderStats& s = r.stats;
    f.stats.raysCast = s.raysCast, f.stats.raysEntered = s.raysEntered;
    f.stats.raysLost = s.raysLost, f.stats.steps = s.steps, f.stats.segments = s.segments;
    f.stats.seconds = s.seconds;
    return f;
}

json vsBufferJson(const tools::VsBufferFrame& f, const tools::VsBufferEngine& e,
                  const viewer::VsBufferSettings& s) {
    const viewer::VsBufferStats& r = f.raster;
    return {{"name", "vsbuffer"},
            {"rows", r.rows},
            {"rows_adapted", s.rows == 0},
            {"parts", r.parts},
            {"tree_depth", r.treeDepth},
            {"tree_leaves", r.treeLeaves},
            {"neighbour_check", s.neighbourCheck},
            {"cells", e.cells().size()},
            {"non_convex_cells", e.cells().nonConvexCount()},
            {"drawn_cells", r.drawnCells},
            {"drawn_triangles", r.drawnTriangles},
            {"list_entries", r.listEntries},
            {"longest_list", r.longestList},
            {"rereads", r.rereads},
            {"candidates_not_crossed", f.clipping.notCrossed},
            {"candidates_repeated", f.clipping.repeated},
            {"non_convex_segments", f.clipping.nonConvexSegments},
            {"graphics_s", r.seconds},
            {"integration_s", f.integrationSeconds}};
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
    app.add_option("FILE", input,
                   ".tsfsl file to view, or any mesh tsfsl-convert reads (an OpenFOAM case, "
                   ".vtu/.vtk/.vtm, Fluent .msh/.cas, with all its fields), built into TSFSL in "
                   "memory with tsfsl-convert's defaults")
        ->required();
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
    std::string engine = "tsfsl", neighbours = "on";
    viewer::VsBufferSettings vsSettings;
    app.add_option("--engine", engine,
                   "tsfsl: the GPU ray caster walking the TSFSL links (default); vsbuffer: the "
                   "sweep-plane baseline without connectivity (convex cells only)")
        ->check(CLI::IsMember({"tsfsl", "vsbuffer"}));
    CLI::Option_group* vs = app.add_option_group("VSBUFFER", "with --engine vsbuffer");
    vs->add_option("--vsbuffer-rows", vsSettings.rows,
                   "rows of the VSBUFFER (depth samples along each ray); 0: adapted to the "
                   "thinnest cell: four rows across its box's shortest side (default)")
        ->check(CLI::Range(0, 1 << 20));
    vs->add_option("--vsbuffer-max-rows", vsSettings.maxRows, "the adapted rows' bound")
        ->check(CLI::Range(16, 1 << 20))
        ->capture_default_str();
    vs->add_option("--vsbuffer-buffer-rows", vsSettings.maxBufferRows,
                   "rows of one off-screen buffer (at most the GL's framebuffer height); a "
                   "taller VSBUFFER is drawn in parts")
        ->check(CLI::Range(1, 1 << 16))
        ->capture_default_str();
    vs->add_option("--vsbuffer-tree-depth", vsSettings.treeDepth,
                   "depth of the kD tree culling the cells per scanline; -1: about one cell per "
                   "leaf (default)")
        ->check(CLI::Range(-1, 20));
    vs->add_option("--vsbuffer-neighbours", neighbours,
                   "on: each column also takes its neighbours' cells, for cells the raster "
                   "missed (default); off")
        ->check(CLI::IsMember({"on", "off"}));
    app.footer(
        "Sampling: cell and linear (mean-value and adaptive are tsfsl-render's). With "
        "--screenshot, writes OUT.json beside the image with tsfsl-render's keys, and the "
        "GL renderer in \"engine\".\nWindow: drag to orbit, right-drag or shift-drag to pan, "
        "scroll to zoom; keys: f field, c colour map, s sampling, m mode, b brick boxes, w "
        "boundary wireframe, r reset, h HUD, q or Esc quit.\n--engine vsbuffer: the "
        "sweep-plane baseline of the VSBUFFER paper (convex cells only; OUT.json \"engine\" "
        "splits its time into graphics_s and integration_s).\nExit codes: 0 rendered; 2 bad "
        "input or options, no display or no OpenGL 4.3 (nothing written); 3 the output "
        "could not be written (nothing left behind); 4 rendered, but rays were lost. "
        "Details: docs/viewer.md");
    if (const auto rc = tools::parseCommandLine(app, argc, argv)) return *rc;
    const bool screenshot = !args.output.empty();
    try {
        args.input = input;
        commandLine.check();
        if (!screenshot && !args.pfmPath.empty()) throw tools::BadInput("--pfm needs --screenshot");
        for (const CLI::Option* o : vs->get_options())
            if (o->count() > 0 && engine != "vsbuffer")
                throw tools::BadInput(o->get_name() + " needs --engine vsbuffer");
        vsSettings.neighbourCheck = neighbours == "on";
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
        // (a .tsfsl as stored; another mesh through the model and the build, as tsfsl-convert
        // would write it)
        if (detectFormat(input) == MeshFormat::Tsfsl)
            file = format::readTsfsl(input);
        else
            file = buildTsfslFile(readMesh(input), TsfslBuildOptions{});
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
    std::unique_ptr<tools::VsBufferEngine> vsEngine;
    const auto t1 = std::chrono::steady_clock::now();
    try {
        viewer::GlContextOptions co;
        co.visible = !screenshot;
        co.width = setup.camera.width, co.height = setup.camera.height;
        co.title = "tsfsl-view";
        context = std::make_unique<viewer::GlContext>(co);
        if (engine == "vsbuffer")
            vsEngine = std::make_unique<tools::VsBufferEngine>(file);
        else
            caster = std::make_unique<viewer::GpuRayCaster>(file);
    } catch (const viewer::GlError& e) {
        fmt::print(stderr, "tsfsl-view: {}\n", e.what());
        return tools::kExitBadInput;
    }
    const double prepareSeconds = tools::secondsSince(t1);

    if (vsEngine && vsEngine->cells().nonConvexCount() > 0)
        setup.warnings.push_back(fmt::format(
            "{} of the {} cells are not convex: the VSBUFFER engine renders them wrong (it clips "
            "each ray against the planes of the cell's triangles)",
            vsEngine->cells().nonConvexCount(), vsEngine->cells().size()));

    if (!screenshot) {
        tools::FrameRenderer renderer;
        if (vsEngine)
            renderer = [&](const tools::RenderSetup& s, const viewer::GpuFrameOptions& o) {
                render::RenderOptions ro = s.options;
                ro.field = o.field;
                ro.sampling = o.sampling == viewer::GpuSampling::Cell ? render::Sampling::Cell
                                                                      : render::Sampling::Linear;
                return toGpuFrame(vsEngine->render(s.camera, ro, vsSettings).result);
            };
        else
            renderer = [&](const tools::RenderSetup& s, const viewer::GpuFrameOptions& o) {
                return caster->render(tools::gpuView(s.camera), tools::gpuRays(s.camera), o);
            };
        if (!quiet)
            for (const std::string& w : setup.warnings)
                fmt::print(stderr, "tsfsl-view: warning: {}\n", w);
        tools::ViewerWindow window(*context, renderer, file, commandLine, args, meshLo, meshHi);
        return window.run(quitAfter, quiet, windowReport);
    }

    // ---- the screenshot
    // ---------------------------------------------------------------------------
    const render::Camera& camera = setup.camera;
    viewer::GpuFrame frame;
    std::vector<double> frameSeconds;
    json engineReport;
    try {
        if (vsEngine) {
            for (int f = 0; f < args.frames; ++f) {
                tools::VsBufferFrame vf = vsEngine->render(camera, setup.options, vsSettings);
                engineReport = vsBufferJson(vf, *vsEngine, vsSettings);
                frame = toGpuFrame(std::move(vf.result));
                frameSeconds.push_back(frame.stats.seconds);
            }
        } else {
            const std::vector<double> rays = tools::gpuRays(camera);
            const viewer::GpuView view = tools::gpuView(camera);
            for (int f = 0; f < args.frames; ++f) {
                frame = caster->render(view, rays, gpuOptions);
                frameSeconds.push_back(frame.stats.seconds);
            }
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
    if (vsEngine) {
        report["engine"] = engineReport;
    } else {
        report["engine"] = {{"name", "tsfsl"},
                            {"bands", st.bands},
                            {"raster_rounds", st.rasterRounds},
                            {"walk_passes", st.walkPasses},
                            {"setup_s", st.setupSeconds},
                            {"walk_s", st.walkSeconds}};
    }
    report["engine"]["renderer"] = context->renderer();
    report["engine"]["version"] = context->version();
    report["memory"]["gpu_bytes"] = vsEngine ? vsEngine->uploadedBytes() : caster->uploadedBytes();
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
        if (vsEngine)
            fmt::print(stderr,
                       "tsfsl-view: VSBUFFER of {} rows in {} part(s), {} cells drawn: graphics "
                       "{:.3f} s, integration {:.3f} s; {} of {} cells not convex\n",
                       engineReport["rows"].get<int>(), engineReport["parts"].get<int>(),
                       engineReport["drawn_cells"].get<std::uint64_t>(),
                       engineReport["graphics_s"].get<double>(),
                       engineReport["integration_s"].get<double>(),
                       vsEngine->cells().nonConvexCount(), vsEngine->cells().size());
        if (difference)
            fmt::print(stderr,
                       "tsfsl-view: against {}: PSNR {:.1f} dB, RMSE {:.3g}, max {:.3g}, {} "
                       "pixels differ by more than 1/255\n",
                       compareWith, difference->psnrDb, difference->rmseAll, difference->maxAbsAll,
                       difference->pixelsDiffering);
    }
    return st.raysLost > 0 ? tools::kExitRaysLost : tools::kExitOk;
}
