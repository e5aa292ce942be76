// tsfsl-render FILE.tsfsl -o OUT.png: the reference ray caster (paper §4) over a .tsfsl file and
// nothing else; with --engine tets, the classic tetrahedral ray caster on the tets of the file's
// mesh (TetEngine.hpp), the baseline it is compared with. Writes the image (PNG, or PFM for float
// output) and OUT.json beside it: camera, options, transfer function, field, the scale of thickness
// and cell images, warnings, time per frame, rays cast / entered / lost. With --legend, a colour
// bar with the field's name and range is drawn into the PNG.
//
// Exit codes (tools/common/ExitCodes.hpp): 0 rendered; 2 bad input or bad options (before
// anything is written); 3 the output could not be written (nothing is left behind); 4 rendered,
// but some rays were lost (the image is written; the JSON says how many).
#include "CommandLine.hpp"
#include "RenderCommandLine.hpp"
#include "RenderOutputs.hpp"
#include "Stopwatch.hpp"
#include "TetEngine.hpp"
#include "tsfsl/formats/MeshBounds.hpp"
#include "tsfsl/formats/TsfslReader.hpp"
#include "tsfsl/parallel/MpiSession.hpp"
#include "tsfsl/parallel/SortLastCompositing.hpp"
#include "tsfsl/render/AtomicFileSet.hpp"
#include "tsfsl/render/Renderer.hpp"
#include "tsfsl/render/Scene.hpp"
#include "tsfsl/render/TetRenderer.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fmt/core.h>
#include <memory>
#include <nlohmann/json.hpp>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>
#include <optional>
#include <string_view>
#include <unistd.h>

namespace {

using namespace tsfsl;
using namespace tsfsl::render;
using nlohmann::json;
namespace fs = std::filesystem;

using tools::BadInput;

} // namespace

int main(int argc, char** argv) {
    // --parallel: MPI for the whole run, started before anything else (mpirun -np N ...)
    std::optional<parallel::MpiSession> mpi;
    for (int i = 1; i < argc; ++i)
        if (std::string_view(argv[i]) == "--parallel") mpi.emplace(argc, argv);
    const int rank = mpi ? mpi->rank() : 0;
    CLI::App app{"tsfsl-render: ray cast a .tsfsl file (paper §4) to an image"};
    tools::addVersionFlag(app, "tsfsl-render");
    std::string input;
    int threads = 0;
    bool quiet = false;
    tools::RenderArgs args;
    app.add_option("FILE", input, ".tsfsl file to render")->required();
    app.add_option("-o,--output", args.output,
                   "image to write: .png, or .pfm for float values (thickness, cells, color)")
        ->required();
    const tools::RenderCommandLine commandLine(app, args);
    std::string engine = "tsfsl", tetScheme = "centroid";
    app.add_option("--engine", engine,
                   "tsfsl: the TSFSL walk (paper §4); tets: the classic tetrahedral ray caster on "
                   "the tets of the file's mesh (the baseline, docs/tetrahedralization.md)")
        ->check(CLI::IsMember({"tsfsl", "tets"}))
        ->capture_default_str();
    auto* tetSchemeOpt =
        app.add_option("--tet-scheme", tetScheme,
                       "--engine tets: centroid (the papers' equivalent tets), minimal or tetgen")
            ->check(CLI::IsMember({"centroid", "minimal", "tetgen"}))
            ->capture_default_str();
    app.add_option("--threads", threads, "worker threads (default: all cores)")
        ->check(CLI::Range(0, 1024));
    app.add_flag("-q,--quiet", quiet, "print nothing but errors");
    bool parallelRender = false;
    app.add_flag("--parallel", parallelRender,
                 "under mpirun: each rank ray casts the bricks of one kD subtree, the images are "
                 "composited front to back (sort-last, direct send); rank 0 writes "
                 "(docs/parallel.md)");
    app.footer("Writes OUT.json beside the image: camera, options, field, transfer function, the "
               "scale of thickness and cell images (scale.max is the PNG's white), the legend's "
               "place, warnings (a constant field, an empty image, a window outside the field), "
               "times and ray counts.\nExit codes: 0 rendered; 2 bad input or options (nothing "
               "written); 3 the output could not be written (nothing left behind); 4 rendered, "
               "but rays were lost. Details: docs/rendering.md");
    if (const auto rc = tools::parseCommandLine(app, argc, argv)) return *rc;
    const std::string& output = args.output;
    const fs::path outPath(output);
    const fs::path jsonPath = fs::path(outPath).replace_extension(".json");
    const std::string& pfmPath = args.pfmPath;
    const int frames = args.frames;
    args.input = input;
    try {
        commandLine.check();
        if (tetSchemeOpt->count() && engine != "tets")
            throw BadInput("--tet-scheme applies to --engine tets only");
        if (parallelRender && engine != "tsfsl")
            throw BadInput("--parallel renders with --engine tsfsl only");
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
    tools::TetEngine tets;
    try {
        if (engine == "tets")
            tets = tools::prepareTetEngine(input, file, *parseTetScheme(tetScheme));
        else
            scene = std::make_unique<Scene>(file);
    } catch (const std::exception& e) {
        // (a file readTsfsl accepted that the ray setup cannot take: bad input, not a write)
        fmt::print(stderr, "tsfsl-render: preparing {}: {}\n", input, e.what());
        return tools::kExitBadInput;
    }
    const double prepareSeconds = tools::secondsSince(t1);
    const auto [boundsLo, boundsHi] = format::meshBounds(file);
    const Vec3 meshLo{boundsLo[0], boundsLo[1], boundsLo[2]},
        meshHi{boundsHi[0], boundsHi[1], boundsHi[2]};

    // ---- options against the file -----------------------------------------------------------
    tools::RenderSetup setup;
    try {
        setup = commandLine.setUp(file, meshLo, meshHi);
    } catch (const std::exception& e) {
        fmt::print(stderr, "tsfsl-render: {}\n", e.what());
        return tools::kExitBadInput;
    }
    RenderOptions& options = setup.options;
    const Camera& camera = setup.camera;
    std::vector<std::string>& warnings = setup.warnings;
    if (!tets.warning.empty()) warnings.push_back(tets.warning);

    const bool tty = !quiet && rank == 0 && ::isatty(2);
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
    BrickPlan plan;       // the scene's resampled bricks (docs/scene.md), made once for every frame
    FrameStorage storage; // (the frames' view-space copies, in one place)
    try {
        if (setup.brickPlan) {
            if (!scene) throw BadInput("--engine tets: the scene's bricks.* are the TSFSL walk's");
            plan = planBricks(*scene, options, *setup.brickPlan);
            options.plan = &plan;
        }
        // --parallel: each rank's bricks, a kD subtree of about equal cells
        std::vector<int> rankOfBrick;
        if (mpi) {
            std::vector<double> cost;
            for (const format::Brick& b : file.bricks)
                cost.push_back(b.nCells);
            rankOfBrick = parallel::shareBricks(file.nodes, cost, mpi->size());
        }
        for (int f = 0; f < frames; ++f) {
            result = mpi ? parallel::renderSortLast(*scene, camera, options, rankOfBrick, storage)
                     : scene ? renderFrame(*scene, camera, options, storage)
                             : renderTetFrame(*tets.scene, camera, options);
            frameSeconds.push_back(result.stats.seconds);
            if (tty) std::fputc('\n', stderr);
        }
    } catch (const std::exception& e) {
        fmt::print(stderr, "tsfsl-render: {}\n",
                   tools::withFlagNames(e.what(), tools::kRenderOptionFlags));
        return tools::kExitBadInput;
    }
    const RenderStats& st = result.stats;
    tools::RenderRun run;
    run.loadSeconds = loadSeconds, run.prepareSeconds = prepareSeconds;
    run.frameSeconds = frameSeconds;
    run.raysCast = st.raysCast, run.raysEntered = st.raysEntered, run.raysLost = st.raysLost;
    run.steps = st.steps, run.segments = st.segments, run.meanValueSamples = st.meanValueSamples;
    run.bricks = file.bricks.size(), run.emptyBricks = st.emptyBricks;
    run.structuredBricks = st.structuredBricks;
    run.classifySeconds = options.plan ? plan.seconds : st.classifySeconds;
    run.gridBytes = plan.gridBytes;
    const double frameMedian = run.frameMedian();

    // ---- the image, OUT.json, everything written together -----------------------------------
    json report = tools::reportRun(run, input, setup);
    report["options"] = tools::optionsJson(options, workers, frames);
    report["memory"]["prepared_bytes"] =
        scene ? scene->preparedBytes() : tets.scene->preparedBytes();
    report["engine"] = {{"name", engine}};

    if (!scene) report["engine"]["tets"] = tets.report;
    if (mpi)
        report["parallel"] = {{"ranks", mpi->size()}, {"compositing", "sort-last, direct send"}};
    if (rank != 0) return st.raysLost > 0 ? tools::kExitRaysLost : tools::kExitOk;
    try {
        tools::writeRenderOutputs(input, args, commandLine, setup, result.image, report);
    } catch (const tools::RenderOutputFailure& e) {
        fmt::print(stderr, "tsfsl-render: {}\n", e.what());
        return e.exitCode;
    }

    if (!quiet) {
        for (const std::string& w : warnings)
            fmt::print(stderr, "tsfsl-render: warning: {}\n", w);
        fmt::print(stderr,
                   "tsfsl-render: {}{} {}x{} {}{} in {:.3f} s/frame ({:.2f} M rays/s, {} threads); "
                   "load {:.2f} s, prepare {:.2f} s; {} rays entered, {} lost\n  wrote {} and {}\n",
                   scene ? "" : "tets engine: ", modeName(options.mode), camera.width,
                   camera.height,
                   options.mode == RenderMode::Color ? samplingName(options.sampling) : "",
                   options.mode == RenderMode::Color ? " sampling" : "", frameMedian,
                   frameMedian > 0 ? st.raysCast / frameMedian / 1e6 : 0.0, workers, loadSeconds,
                   prepareSeconds, st.raysEntered, st.raysLost, output, jsonPath.string());
    }
    return st.raysLost > 0 ? tools::kExitRaysLost : tools::kExitOk;
}
