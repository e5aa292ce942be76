// tsfsl-convert INPUT -o OUTPUT: import a mesh in any supported format and write it out again.
//
// Outputs, chosen by OUTPUT's name (or --to): `NAME.tsfsl` the bricked TSFSL representation for
// ray casting (formats/tsfsl-format.md); `NAME.vtu` a VTK XML unstructured grid (standard cells
// as VTK's hexahedra, wedges, pyramids, tetrahedra, the others as polyhedra) with all fields (for
// a look in ParaView); `NAME.vtm` the same with the boundary patches (a multiblock as foamToVTK
// writes it: NAME/internal.vtu, NAME/boundary/PATCH.vtp); anything else an OpenFOAM case directory
// (constant/polyMesh, fields in 0/), faces renumbered into OpenFOAM's upper-triangular order, so
// that OpenFOAM's checkMesh can judge what was read.
//
// --cell-to-point (.tsfsl, .vtu): each cell-centred field NAME also becomes a point-centred copy
// NAME_point, the average of the cells around each point (as VTK's vtkCellDataToPointData): cell
// sampling uses NAME, linear and mean-value sampling NAME_point.
//
// Exit codes: 0 written; 2 bad input or bad arguments; 3 the output could not be written.
#include "CommandLine.hpp"
#include "InputOptions.hpp"
#include "Stopwatch.hpp"
#include "tsfsl/io/MeshReader.hpp"
#include "tsfsl/io/OpenFoamWriter.hpp"
#include "tsfsl/io/TsfslExporter.hpp"
#include "tsfsl/io/VtuWriter.hpp"
#include "tsfsl/mesh/FieldInterpolation.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>
#include <fmt/core.h>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

constexpr const char* kPointSuffix = "_point";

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

// Progress on the terminal only (a log file gets the summary alone).
void showProgress(const char* stage, std::int64_t done, std::int64_t total) {
    static std::string lastStage;
    if (lastStage != stage && !lastStage.empty()) std::fputc('\n', stderr);
    lastStage = stage;
    fmt::print(stderr, "\r  {:<20} {:>6}/{:<6}", stage, done, total);
    std::fflush(stderr);
}

int writeTsfslOutput(const tsfsl::PolyMesh& mesh, const tsfsl::MeshSource& source,
                     const std::string& output, tsfsl::TsfslBuildOptions options,
                     const tsfsl::MeshReadOptions& read, const std::vector<std::string>& withPoint,
                     const std::string& reportPath, bool quiet, double readSeconds) {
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
    try {
        r = exportTsfsl(mesh, source, output, options);
    } catch (const std::invalid_argument& e) { // a field or option the mesh cannot satisfy
        if (options.progress) std::fputc('\n', stderr);
        fmt::print(stderr, "tsfsl-convert: error: {}\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        if (options.progress) std::fputc('\n', stderr);
        fmt::print(stderr, "tsfsl-convert: error writing {}: {}\n", output, e.what());
        return 3;
    }
    if (options.progress) std::fputc('\n', stderr);
    if (!reportPath.empty()) {
        // temporary file + rename, as every output; a failed write leaves nothing behind
        const std::string tmp = reportPath + ".tmp-" + std::to_string(::getpid());
        std::ofstream out(tmp);
        out << tsfslReportJson(r);
        out.close();
        std::error_code ec;
        if (out) std::filesystem::rename(tmp, reportPath, ec);
        if (!out || ec) {
            const std::string why = out ? ec.message() : "cannot write the file";
            std::filesystem::remove(tmp, ec);
            fmt::print(stderr, "tsfsl-convert: error writing {}: {}\n", reportPath, why);
            return 3;
        }
    }
    if (quiet) return 0;
    const TsfslBuildReport& b = r.build;
    std::string names;
    for (const std::string& n : r.fieldNames)
        names += (names.empty() ? "" : " ") + n;
    fmt::print("{} ({}, {}): {} cells, {} faces, {} points; fields stored: {}\n",
               source.path.string(), formatName(source.format), source.detail, b.cells, b.faces,
               b.points, names.empty() ? "none" : names);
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
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    using namespace tsfsl;
    using tools::secondsSince;
    CLI::App app{"Convert a CFD mesh between formats (OpenFOAM, VTK, Fluent, TSFSL in; TSFSL, "
                 "VTU, VTM, OpenFOAM out)."};
    std::string input, output, to;
    MeshReadOptions readOptions;
    OpenFoamWriteOptions foam;
    bool ascii = false, quiet = false, cellToPoint = false;
    tools::addInputOptions(app, input, readOptions);
    app.add_option("-o,--output", output,
                   "file (.tsfsl, .vtu, .vtm) or OpenFOAM case directory to write")
        ->required();
    app.add_option("--to", to, "output format (default: from the output name)")
        ->check(CLI::IsMember({"tsfsl", "vtu", "vtm", "openfoam"}));
    TsfslBuildOptions tsfsl;
    std::string reportPath;
    app.add_option("--max-brick-cells", tsfsl.maxBrickCells,
                   "TSFSL: at most this many cells per brick (default 65536)")
        ->check(CLI::Range(std::int64_t{1}, std::int64_t{1} << 30));
    app.add_option("--brick-index-bits", tsfsl.indexBits,
                   "TSFSL: brick-local vertex indices of 16 bits (at most 65,536 vertices per "
                   "brick, the default) or 32")
        ->check(CLI::IsMember({16, 32}));
    app.add_flag("--magnitude", tsfsl.magnitudes,
                 "TSFSL: store |v| of vector fields as scalars (named |U|)");
    app.add_option("--report", reportPath, "TSFSL: write the creation report as JSON to this file");
    app.add_flag("--cell-to-point", cellToPoint,
                 "TSFSL, VTU: also store each cell field NAME as a point field NAME_point, the "
                 "average of the cells around each point (as VTK's vtkCellDataToPointData), for "
                 "linear and mean-value sampling");
    app.add_flag("--binary", foam.binary, "OpenFOAM output: binary instead of ASCII");
    app.add_flag("--ascii", ascii, "VTU output: ASCII data arrays instead of compressed binary");
    app.add_flag("-q,--quiet", quiet, "print nothing on success");
    if (const auto rc = tools::parseCommandLine(app, argc, argv)) return *rc;
    if (to.empty()) {
        const auto ext = std::filesystem::path(output).extension();
        to = ext == ".tsfsl" ? "tsfsl" : ext == ".vtu" ? "vtu" : ext == ".vtm" ? "vtm" : "openfoam";
    }

    if (cellToPoint && to == "openfoam") {
        fmt::print(stderr, "tsfsl-convert: error: --cell-to-point needs .tsfsl or .vtu output (an "
                           "OpenFOAM case holds cell fields only)\n");
        return 2;
    }

    PolyMesh mesh;
    MeshSource source;
    auto t0 = std::chrono::steady_clock::now();
    try {
        mesh = readMesh(input, readOptions, &source);
    } catch (const std::exception& e) {
        fmt::print(stderr, "tsfsl-convert: error: {}\n", e.what());
        return 2;
    }
    const double readSeconds = secondsSince(t0);
    std::vector<std::string> withPoint;
    if (cellToPoint) {
        try {
            withPoint = addPointCopies(mesh, quiet);
        } catch (const std::invalid_argument& e) {
            fmt::print(stderr, "tsfsl-convert: error: {}\n", e.what());
            return 2;
        }
    }
    t0 = std::chrono::steady_clock::now();
    if (to == "tsfsl")
        return writeTsfslOutput(mesh, source, output, tsfsl, readOptions, withPoint, reportPath,
                                quiet, readSeconds);
    try {
        if (to == "vtu" || to == "vtm") {
            VtuWriteOptions o;
            o.ascii = ascii;
            VtuWriteReport report;
            (to == "vtu" ? writeVtu : writeVtm)(mesh, output, o, &report);
            for (const std::string& w : report.warnings)
                if (!quiet) fmt::print(stderr, "tsfsl-convert: warning: {}\n", w);
        } else {
            writeOpenFoam(mesh, output, foam);
        }
    } catch (const std::exception& e) {
        fmt::print(stderr, "tsfsl-convert: error writing {}: {}\n", output, e.what());
        return 3;
    }
    if (!quiet)
        fmt::print("{} ({}, {}): {} cells, {} faces, {} points, {} patches, {} fields\n"
                   "  read {:.3f} s, wrote {} ({}) in {:.3f} s\n",
                   input, formatName(source.format), source.detail, mesh.nCells, mesh.nFaces(),
                   mesh.nPoints(), mesh.patches.size(), mesh.fields.size(), readSeconds, output, to,
                   secondsSince(t0));
    return 0;
}
