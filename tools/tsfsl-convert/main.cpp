// tsfsl-convert INPUT -o OUTPUT: import a mesh in any supported format and write it out again.
//
// Outputs, chosen by OUTPUT's name (or --to; OutputTarget.hpp): `NAME.tsfsl` the bricked TSFSL
// representation for ray casting (formats/tsfsl-format.md); `NAME.vtu` a VTK XML unstructured
// grid (standard cells as VTK's hexahedra, wedges, pyramids, tetrahedra, the others as
// polyhedra) with all fields (for a look in ParaView); `NAME.vtm` the same with the boundary
// patches (a multiblock as foamToVTK writes it: NAME/internal.vtu, NAME/boundary/PATCH.vtp); a
// name without extension an OpenFOAM case directory (constant/polyMesh, fields in the time they
// were read at, with their dimensions and boundary conditions), faces renumbered into OpenFOAM's
// upper-triangular order. A new case made from an OpenFOAM case takes that case's settings
// (system/, constant/ but the mesh), so that the solver runs on it. An existing output is never
// replaced without --overwrite.
//
// --cell-to-point (.tsfsl, .vtu): each cell-centred field NAME also becomes a point-centred copy
// NAME_point, the average of the cells around each point (as VTK's vtkCellDataToPointData): cell
// sampling uses NAME, linear and mean-value sampling NAME_point.
//
// Exit codes (ExitCodes.hpp): 0 written; 2 bad input (including a mesh that fails the checks no
// output can hold: labels out of range, faces under 3 vertices, cells under 4 faces) or bad
// arguments, or an existing output without --overwrite; 3 the output could not be written.
#include "CommandLine.hpp"
#include "InputOptions.hpp"
#include "OutputTarget.hpp"
#include "ParallelConvert.hpp"
#include "Stopwatch.hpp"
#include "TetStep.hpp"
#include "Version.hpp"
#include "tsfsl/assets/BoundarySurface.hpp"
#include "tsfsl/assets/IsoSurface.hpp"
#include "tsfsl/assets/SurfaceDecimation.hpp"
#include "tsfsl/assets/SurfaceFields.hpp"
#include "tsfsl/assets/SurfaceFile.hpp"
#include "tsfsl/builder/TsfslExporter.hpp"
#include "tsfsl/converters/MeshReader.hpp"
#include "tsfsl/converters/OpenFoamWriter.hpp"
#include "tsfsl/converters/VtuWriter.hpp"
#include "tsfsl/formats/OutputTemporary.hpp"
#include "tsfsl/math/ColorMaps.hpp"
#include "tsfsl/mesh/FieldInterpolation.hpp"
#include "tsfsl/mesh/MeshCheck.hpp"
#include "tsfsl/parallel/MpiSession.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fmt/core.h>
#include <fstream>
#include <new>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <unistd.h>
#include <vector>

namespace {

constexpr const char* kPointSuffix = "_point";

// The build options the bricking and field selection messages tell a user to set (withFlagNames).
constexpr tsfsl::tools::OptionFlag kMaxBrickCells{"TsfslBuildOptions::maxBrickCells",
                                                  "--max-brick-cells", ""};
constexpr tsfsl::tools::OptionFlag kBrickIndexBits{"TsfslBuildOptions::indexBits",
                                                   "--brick-index-bits", ""};
constexpr tsfsl::tools::OptionFlag kMagnitude{"TsfslBuildOptions::magnitudes", "--magnitude", ""};
constexpr std::array<tsfsl::tools::OptionFlag, 3> kBuildOptionFlags = {kMaxBrickCells,
                                                                       kBrickIndexBits, kMagnitude};

// Appends NAME_point for each cell field NAME (the average over the cells around each point).
// An existing point field of that name and shape is kept (a file written with --cell-to-point,
// read again); any other field of that name is a clash. Returns the names of the cell fields
// that have a point copy.
std::vector<std::string> addPointCopies(tsfsl::PolyMesh& mesh, bool quiet) {
    using namespace tsfsl;
    std::vector<const Field*> todo;
    std::vector<std::string> covered;
    for (const Field& f : mesh.fields) {
        if (f.centring != FieldCentring::Cell) continue;
        const std::string name = f.name + kPointSuffix;
        bool kept = false;
        for (const Field& g : mesh.fields) {
            if (g.name != name) continue;
            if (g.centring != FieldCentring::Point || g.components != f.components)
                throw std::invalid_argument("--cell-to-point: the mesh has a field " + name +
                                            " already, not a point copy of " + f.name);
            kept = true;
        }
        if (kept && !quiet)
            fmt::print(stderr, "tsfsl-convert: keeping the mesh's point field {}\n", name);
        if (!kept) todo.push_back(&f);
        covered.push_back(f.name);
    }
    std::vector<Field> points = cellToPointAverage(mesh, todo); // before mesh.fields grows
    for (Field& p : points) {
        p.name += kPointSuffix;
        mesh.fields.push_back(std::move(p));
    }
    return covered;
}

// Runs a write and maps what it throws to the exit convention: an I/O failure (std::system_error)
// is a write failure (3); anything else means the mesh or the options cannot be written as asked
// (a field that is missing, bricks too small for a cell, ...): bad input (2), named after the
// input, since that is what the user has to look at.
template <class Write>
int reportingErrors(const std::filesystem::path& input, const std::string& output, Write&& write,
                    bool afterProgress = false) {
    const char* nl = afterProgress ? "\n" : ""; // end the progress line first
    try {
        write();
        return tsfsl::tools::kExitOk;
    } catch (const std::system_error& e) {
        fmt::print(stderr, "{}tsfsl-convert: error writing {}: {}\n", nl, output, e.what());
        return tsfsl::tools::kExitWriteFailed;
    } catch (const std::bad_alloc&) {
        fmt::print(stderr, "{}tsfsl-convert: error writing {}: out of memory\n", nl, output);
        return tsfsl::tools::kExitWriteFailed;
    } catch (const std::exception& e) {
        fmt::print(stderr, "{}tsfsl-convert: error: {}: {}\n", nl, input.string(),
                   tsfsl::tools::withFlagNames(e.what(), kBuildOptionFlags));
        return tsfsl::tools::kExitBadInput;
    }
}

// The checks without which no output can hold the mesh (labels in range, faces of 3 or more
// vertices, cells of 4 or more faces), before anything is written. Returns the message, or "".
std::string unwritableMesh(const tsfsl::PolyMesh& mesh) {
    using namespace tsfsl;
    MeshCheckOptions o;
    o.fatalOnly = true;
    const MeshCheckReport report = checkMesh(mesh, o);
    std::string why;
    for (const CheckFinding& f : report.findings) {
        if (f.severity != CheckSeverity::Fatal || f.count == 0) continue;
        std::string ids;
        for (const std::int64_t id : f.firstIds) {
            if (!ids.empty()) ids += ' ';
            ids += std::to_string(id);
        }
        why += fmt::format(
            "{}{} {}{} ({}){}", why.empty() ? "" : "; ", f.count, f.description,
            ids.empty() ? "" : ": " + f.entity + " " + ids, f.name,
            f.count > static_cast<std::int64_t>(f.firstIds.size()) && !f.firstIds.empty() ? " ..."
                                                                                          : "");
    }
    return why;
}

// Progress on the terminal only (a log file gets the summary alone).
void showProgress(const char* stage, std::int64_t done, std::int64_t total) {
    static std::string lastStage;
    if (lastStage != stage && !lastStage.empty()) std::fputc('\n', stderr);
    lastStage = stage;
    fmt::print(stderr, "\r  {:<20} {:>6}/{:<6}", stage, done, total);
    std::fflush(stderr);
}

// The report, as every output: a temporary file renamed into place, nothing left on failure.
int writeReport(const std::string& reportPath, const nlohmann::json& report) {
    const std::string tmp = tsfsl::format::outputTemporary(reportPath).string();
    std::ofstream out(tmp);
    out << report.dump(2) << '\n';
    out.close();
    std::error_code ec;
    if (out) std::filesystem::rename(tmp, reportPath, ec);
    if (!out || ec) {
        const std::string why = out ? ec.message() : "cannot write the file";
        std::filesystem::remove(tmp, ec);
        fmt::print(stderr, "tsfsl-convert: error writing {}: {}\n", reportPath, why);
        return tsfsl::tools::kExitWriteFailed;
    }
    return tsfsl::tools::kExitOk;
}

int writeTsfslOutput(tsfsl::PolyMesh&& mesh, const tsfsl::MeshSource& source,
                     const std::string& output, tsfsl::TsfslBuildOptions options,
                     const tsfsl::MeshReadOptions& read, const std::vector<std::string>& withPoint,
                     const std::string& reportPath, nlohmann::json report, bool quiet,
                     double readSeconds) {
    using namespace tsfsl;
    // --field names what is read and what is stored, the NAME_point copies of the named fields
    // included (no --field: every scalar field, the copies among them)
    for (const std::string& name : read.fields) {
        options.fields.push_back(name);
        if (std::find(withPoint.begin(), withPoint.end(), name) != withPoint.end())
            options.fields.push_back(name + kPointSuffix);
    }
    if (!quiet && ::isatty(2)) options.progress = showProgress;
    TsfslExportResult r;
    const bool progress = static_cast<bool>(options.progress);
    const int rc = reportingErrors(
        source.path, output,
        [&] {
            const TsfslSourceInfo info{source.path.string(), std::string(formatName(source.format)),
                                       source.detail};
            // (consumed: the build's renumbered copy replaces it instead of standing beside it)
            r = exportTsfsl(std::move(mesh), info, output, options);
        },
        progress);
    if (rc != tools::kExitOk) return rc;
    if (progress) std::fputc('\n', stderr);
    if (!reportPath.empty()) {
        report.update(nlohmann::json::parse(tsfslReportJson(r)));
        if (const int w = writeReport(reportPath, report); w != tools::kExitOk) return w;
    }
    if (quiet) return tools::kExitOk;
    const TsfslBuildReport& b = r.build;
    std::string names;
    for (const std::string& n : r.fieldNames)
        names += (names.empty() ? "" : " ") + n;
    fmt::print("{} ({}, {}): {} cells, {} faces, {} points; fields stored: {}\n",
               source.path.string(), formatName(source.format), source.detail, b.cells, b.faces,
               b.points, names.empty() ? "none" : names);
    // a .tsfsl holds cells and fields for rendering: say what it leaves out (TsfslImporter.hpp)
    if (!mesh.patches.empty())
        fmt::print("  not stored: the {} patches (a .tsfsl keeps the boundary faces, not their "
                   "patches; -o NAME.vtm or a case keeps them)\n",
                   mesh.patches.size());
    fmt::print("  read                 {:>10.3f} s\n", readSeconds);
    fmt::print("  TSFSL creation       {:>10.3f} s   ({:.2f} M faces/s)\n", r.creationSeconds,
               static_cast<double>(b.faces) / r.creationSeconds * 1e-6);
    fmt::print("  bricks               {:>10}     cell overhead {:.1f} %, kD depth {}\n", b.bricks,
               100.0 * b.cellOverhead, b.kdDepth);
    fmt::print(
        "  sequences            {:>10}     repaired by phase 2: {} cells, longest chain {}\n",
        b.brickCells, b.repairedCells, b.longestChain);
    fmt::print("  equivalent tets      {:>10}\n", b.equivalentTetrahedra);
    fmt::print("  wrote {} ({:.1f} MB, {:.2f} bytes/tet)\n", output,
               static_cast<double>(r.fileBytes) * 1e-6,
               b.equivalentTetrahedra > 0
                   ? static_cast<double>(r.fileBytes) / static_cast<double>(b.equivalentTetrahedra)
                   : 0.0);
    return tools::kExitOk;
}

} // namespace

int main(int argc, char** argv) {
    using namespace tsfsl;
    using tools::secondsSince;
    // --parallel: MPI for the whole run, started before anything else (mpirun -np N ...)
    std::optional<parallel::MpiSession> mpi;
    for (int i = 1; i < argc; ++i)
        if (std::string_view(argv[i]) == "--parallel") mpi.emplace(argc, argv);
    CLI::App app{"Convert a CFD mesh between formats (OpenFOAM, VTK, Fluent, TSFSL in; TSFSL, "
                 "VTU, VTM, OpenFOAM, and the boundary as OBJ, PLY, STL, OFF or glTF out)."};
    tools::addVersionFlag(app, "tsfsl-convert");
    std::string input, output, to;
    MeshReadOptions readOptions;
    OpenFoamWriteOptions foam;
    bool ascii = false, quiet = false, cellToPoint = false;
    tools::addInputOptions(app, input, readOptions);
    app.add_option("-o,--output", output,
                   "file (.tsfsl, .vtu, .vtm; .obj, .ply, .stl, .off, .glb, .gltf: the "
                   "boundary's triangles) or OpenFOAM case directory to write")
        ->required();
    std::vector<std::string> patches;
    app.add_option(
        "--patch", patches,
        "surface output (.obj, .ply, .stl, .off, .glb, .gltf): this boundary patch (repeat for "
        "more; default: every patch)");
    SurfaceFileOptions surface;
    app.add_flag("--draco,!--no-draco", surface.draco,
                 "glTF output (.glb, .gltf): compress each patch's mesh with Draco "
                 "(KHR_draco_mesh_compression; the default) or not");
    app.add_option("--quantize-position", surface.positionBits,
                   "glTF with Draco: bits per position coordinate over the patch's extent "
                   "(default 14)")
        ->check(CLI::Range(1, SurfaceFileOptions::kMaxQuantizationBits));
    app.add_option("--quantize-normal", surface.normalBits,
                   "glTF with Draco: bits per normal (default 10)")
        ->check(CLI::Range(1, SurfaceFileOptions::kMaxQuantizationBits));
    app.add_option("--quantize-field", surface.fieldBits,
                   "glTF with Draco: bits per field value over its range (default 0: exact)")
        ->check(CLI::Range(0, SurfaceFileOptions::kMaxQuantizationBits));
    app.add_option("--colormap", surface.colormap,
                   "glTF output: the fields named by --field go on the surfaces as attributes "
                   "_NAME (their values; a cell field averaged to the points), the first also as "
                   "vertex colours (COLOR_0; a vector by its magnitude) through this colour map "
                   "(default viridis)")
        ->check(CLI::IsMember(colormapNames()));
    std::vector<double> window;
    app.add_option("--window", window,
                   "glTF with --field: the values the colour map spans, LO HI (default: the "
                   "field's range on the surfaces written)")
        ->expected(2);
    std::vector<std::string> isoTexts;
    app.add_option("--iso", isoTexts,
                   "surface output: also the iso-surface FIELD=VALUE of a scalar field, "
                   "through the centroid tetrahedralisation (a cell field averaged to the "
                   "points; repeat for more)");
    double decimate = 1;
    app.add_option("--decimate", decimate,
                   "surface output: keep this fraction of the surfaces' triangles, (0, 1] "
                   "(OpenMesh's quadric decimater; patch borders kept)")
        ->check(CLI::Range(0.0, 1.0));
    app.add_option("--to", to, "output format (default: from the output name)")
        ->check(CLI::IsMember({"tsfsl", "vtu", "vtm", "openfoam"}));
    bool overwrite = false;
    app.add_flag("--overwrite", overwrite,
                 "write into an existing output: replace a file, or the mesh and fields of an "
                 "OpenFOAM case (its system/ files and all it holds besides are kept)");
    TsfslBuildOptions tsfsl;
    std::string reportPath;
    app.add_option(std::string(kMaxBrickCells.flag), tsfsl.maxBrickCells,
                   "TSFSL: at most this many cells per brick (default 65536)")
        ->check(CLI::Range(std::int64_t{1}, std::int64_t{1} << 30));
    app.add_option(std::string(kBrickIndexBits.flag), tsfsl.indexBits,
                   "TSFSL: brick-local vertex indices of 16 bits (at most 65,536 vertices per "
                   "brick, the default) or 32")
        ->check(CLI::IsMember({16, 32}));
    app.add_flag(std::string(kMagnitude.flag), tsfsl.magnitudes,
                 "TSFSL: store |v| of vector fields as scalars (named |U|)");
    app.add_option("--report", reportPath,
                   "write the report as JSON to this file: the TSFSL creation (.tsfsl output) "
                   "and the tetrahedralisation (--tetrahedralize)");
    std::string tetScheme;
    app.add_option("--tetrahedralize", tetScheme,
                   "write the mesh's tetrahedralisation instead of its cells (docs/"
                   "tetrahedralization.md): centroid (the papers' equivalent tets, TetGen for the "
                   "cells not star-shaped from their centre), minimal (the fewest tets: hex 5-6, "
                   "prism 3, pyramid 2) or tetgen (TetGen for every cell); proved exact before "
                   "anything is written; fields go with the tets")
        ->check(CLI::IsMember({"centroid", "minimal", "tetgen"}));
    bool allowInexactCells = false;
    app.add_flag("--allow-inexact-cells", allowInexactCells,
                 "--tetrahedralize: write the cells no tetrahedralisation can keep exact (a "
                 "triangulated boundary that intersects itself) with their centroid tets, "
                 "which overlap, instead of refusing the mesh");
    app.add_flag("--cell-to-point", cellToPoint,
                 "TSFSL, VTU: also store each cell field NAME as a point field NAME_point, the "
                 "average of the cells around each point (as VTK's vtkCellDataToPointData), for "
                 "linear and mean-value sampling");
    app.add_flag("--binary", foam.binary, "OpenFOAM output: binary instead of ASCII");
    app.add_flag("--ascii", ascii, "VTU output: ASCII data arrays instead of compressed binary");
    app.add_flag("-q,--quiet", quiet, "print nothing on success");
    bool parallelBuild = false;
    app.add_flag("--parallel", parallelBuild,
                 "under mpirun: read a case decomposed by decomposePar (CASE/processor*/) on all "
                 "ranks, brick each rank's region there, and write one .tsfsl (docs/parallel.md)");
    app.footer("An existing output (file, .vtm block directory, non-empty case) is never replaced "
               "without --overwrite; a case's own system/ files are never replaced.\nExit codes: "
               "0 written; 2 bad input or options, or an existing output without --overwrite "
               "(nothing written); 3 the output could not be written (nothing left behind).");
    if (const auto rc = tools::parseCommandLine(app, argc, argv)) return *rc;
    tools::OutputKind kind{};
    try {
        kind = tools::outputKind(output, to);
        tools::checkOutputTarget(output, kind, overwrite);
    } catch (const tools::OutputRefused& e) {
        fmt::print(stderr, "tsfsl-convert: error: {}\n", e.what());
        return e.code;
    }

    if (cellToPoint && kind == tools::OutputKind::OpenFoam) {
        fmt::print(stderr, "tsfsl-convert: error: --cell-to-point needs .tsfsl or .vtu output (an "
                           "OpenFOAM case holds cell fields only)\n");
        return tools::kExitBadInput;
    }

    if (!patches.empty() && kind != tools::OutputKind::Surface) {
        fmt::print(stderr, "tsfsl-convert: error: --patch applies to surface output (.obj, .ply, "
                           ".stl, .off, .glb, .gltf) only\n");
        return tools::kExitBadInput;
    }
    const bool gltf = kind == tools::OutputKind::Surface &&
                      (output.ends_with(".glb") || output.ends_with(".gltf"));
    if (!gltf && app.count("--draco") + app.count("--quantize-position") +
                         app.count("--quantize-normal") + app.count("--quantize-field") +
                         app.count("--colormap") + app.count("--window") >
                     0) {
        fmt::print(stderr, "tsfsl-convert: error: --draco, --no-draco, --quantize-*, --colormap "
                           "and --window apply to glTF output (.glb, .gltf) only (the other "
                           "surface formats hold geometry only)\n");
        return tools::kExitBadInput;
    }
    // glTF: the fields read (--field) go on the surfaces; the other formats take none.
    const std::vector<std::string> surfaceFields =
        gltf ? readOptions.fields : std::vector<std::string>{};
    if (surfaceFields.empty() && app.count("--colormap") + app.count("--window") > 0) {
        fmt::print(stderr, "tsfsl-convert: error: --colormap and --window need --field\n");
        return tools::kExitBadInput;
    }
    if (kind != tools::OutputKind::Surface && app.count("--iso") + app.count("--decimate") > 0) {
        fmt::print(stderr, "tsfsl-convert: error: --iso and --decimate apply to surface output "
                           "(.obj, .ply, .stl, .off, .glb, .gltf) only\n");
        return tools::kExitBadInput;
    }
    if (!(decimate > 0)) {
        fmt::print(stderr,
                   "tsfsl-convert: error: --decimate: the fraction of triangles to keep "
                   "must be in (0, 1], not {}\n",
                   decimate);
        return tools::kExitBadInput;
    }
    if (!window.empty()) {
        if (!(window[0] < window[1]) || !std::isfinite(window[0]) || !std::isfinite(window[1])) {
            fmt::print(stderr, "tsfsl-convert: error: --window {} {}: LO < HI, both finite\n",
                       window[0], window[1]);
            return tools::kExitBadInput;
        }
        surface.window = std::array<double, 2>{window[0], window[1]};
    }
    if (!surfaceFields.empty()) surface.colorField = surfaceFields.front();
    std::vector<IsoValue> isos;
    for (const std::string& text : isoTexts) {
        const std::optional<IsoValue> iso = parseIsoValue(text);
        if (!iso) {
            fmt::print(stderr,
                       "tsfsl-convert: error: --iso {}: expected FIELD=VALUE, VALUE a "
                       "finite number\n",
                       text);
            return tools::kExitBadInput;
        }
        isos.push_back(*iso);
        // (a field an iso-surface is of is read too, when --field names which to read)
        if (!readOptions.fields.empty() &&
            std::find(readOptions.fields.begin(), readOptions.fields.end(), iso->field) ==
                readOptions.fields.end())
            readOptions.fields.push_back(iso->field);
    }
    if (cellToPoint && kind == tools::OutputKind::Surface) {
        fmt::print(stderr, "tsfsl-convert: error: --cell-to-point needs .tsfsl or .vtu output\n");
        return tools::kExitBadInput;
    }

    if (allowInexactCells && tetScheme.empty()) {
        fmt::print(stderr, "tsfsl-convert: error: --allow-inexact-cells applies to "
                           "--tetrahedralize only\n");
        return tools::kExitBadInput;
    }
    if (!reportPath.empty() && kind != tools::OutputKind::Tsfsl && tetScheme.empty()) {
        fmt::print(stderr, "tsfsl-convert: error: --report needs .tsfsl output or "
                           "--tetrahedralize (the report is of the TSFSL creation and of the "
                           "tetrahedralisation)\n");
        return tools::kExitBadInput;
    }

    if (parallelBuild) {
        if (kind != tools::OutputKind::Tsfsl || !tetScheme.empty() || cellToPoint) {
            if (mpi->rank() == 0)
                fmt::print(stderr, "tsfsl-convert: error: --parallel writes .tsfsl output only, "
                                   "without --tetrahedralize or --cell-to-point\n");
            return tools::kExitBadInput;
        }
        if (!quiet && mpi->rank() == 0 && ::isatty(2)) tsfsl.progress = showProgress;
        return tools::convertInParallel(
            input, output, tsfsl, readOptions,
            [&](const nlohmann::json& r) {
                return reportPath.empty() ? tools::kExitOk : writeReport(reportPath, r);
            },
            quiet, mpi->rank());
    }

    PolyMesh mesh;
    MeshSource source;
    auto t0 = std::chrono::steady_clock::now();
    try {
        mesh = readMesh(input, readOptions, &source);
    } catch (const std::exception& e) {
        fmt::print(stderr, "tsfsl-convert: error: {}\n",
                   tools::withFlagNames(e.what(), tools::kReadOptionFlags));
        return tools::kExitBadInput;
    }
    const double readSeconds = secondsSince(t0);
    if (const std::string why = unwritableMesh(mesh); !why.empty()) {
        fmt::print(stderr, "tsfsl-convert: error: {}: the mesh cannot be converted: {}\n", input,
                   why);
        return tools::kExitBadInput;
    }
    std::vector<std::string> withPoint;
    if (cellToPoint) {
        try {
            withPoint = addPointCopies(mesh, quiet);
        } catch (const std::invalid_argument& e) {
            fmt::print(stderr, "tsfsl-convert: error: {}\n", e.what());
            return tools::kExitBadInput;
        }
    }
    nlohmann::json report = nlohmann::json::object();
    std::string tetSummary;
    if (!tetScheme.empty()) {
        try {
            tools::TetStepResult r =
                tools::tetrahedralizeStep(mesh, *parseTetScheme(tetScheme), allowInexactCells);
            mesh = std::move(r.tets);
            report["tetrahedralization"] = std::move(r.report);
            tetSummary = std::move(r.summary);
        } catch (const std::exception& e) {
            fmt::print(stderr, "tsfsl-convert: error: {}: {}\n", input, e.what());
            return tools::kExitBadInput;
        }
    }
    t0 = std::chrono::steady_clock::now();
    if (kind == tools::OutputKind::Tsfsl) {
        if (!quiet) fmt::print("{}", tetSummary);
        return writeTsfslOutput(std::move(mesh), source, output, tsfsl, readOptions, withPoint,
                                reportPath, std::move(report), quiet, readSeconds);
    }
    // A new case made from an OpenFOAM case takes its settings, so that its solver runs on it.
    if (source.format == MeshFormat::OpenFoam) foam.settingsFrom = source.caseDir;
    const int rc = reportingErrors(source.path, output, [&] {
        if (kind == tools::OutputKind::Surface) {
            // The boundary as the .tsfsl splits its faces (assets/BoundarySurface.hpp).
            const FaceTriangulation tri = triangulateFaces(mesh);
            const std::string version = tools::versionText("tsfsl-convert");
            surface.generator = version.substr(0, version.find('\n'));
            surface.source = source.path.string();
            const std::vector<Field> atPoints = fieldsAtPoints(mesh, surfaceFields);
            std::vector<SurfacePatch> surfaces = boundarySurfaces(mesh, tri, patches, atPoints);
            for (SurfacePatch& iso : isoSurfaces(mesh, isos, atPoints)) {
                if (iso.triangles.empty() && !quiet)
                    fmt::print(stderr,
                               "tsfsl-convert: warning: the iso-surface {} is empty (the "
                               "field does not take that value)\n",
                               iso.name);
                surfaces.push_back(std::move(iso));
            }
            decimateSurfaces(surfaces, decimate);
            writeSurfaceFile(surfaces, output, surface);
        } else if (kind == tools::OutputKind::Vtu || kind == tools::OutputKind::Vtm) {
            VtuWriteOptions o;
            o.ascii = ascii;
            VtuWriteReport report;
            (kind == tools::OutputKind::Vtu ? writeVtu : writeVtm)(mesh, output, o, &report);
            for (const std::string& w : report.warnings)
                if (!quiet) fmt::print(stderr, "tsfsl-convert: warning: {}\n", w);
        } else {
            writeOpenFoam(mesh, output, foam);
        }
    });
    if (rc != tools::kExitOk) return rc;
    if (!reportPath.empty())
        if (const int w = writeReport(reportPath, report); w != tools::kExitOk) return w;
    if (!quiet) fmt::print("{}", tetSummary);
    if (!quiet)
        fmt::print("{} ({}, {}): {} cells, {} faces, {} points, {} patches, {} fields\n"
                   "  read {:.3f} s, wrote {} ({}) in {:.3f} s\n",
                   input, formatName(source.format), source.detail, mesh.nCells, mesh.nFaces(),
                   mesh.nPoints(), mesh.patches.size(), mesh.fields.size(), readSeconds, output,
                   tools::outputKindName(kind), secondsSince(t0));
    return tools::kExitOk;
}
