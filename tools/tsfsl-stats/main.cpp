// tsfsl-stats INPUT [--json] [--format F] [--all-checks]: import a mesh and report what it is made
// of and what is wrong with it: counts, cell types, shape figures, the mesh-check findings, and
// checkMesh's quality report (non-orthogonality, skewness, aspect ratio, face areas, cell
// volumes, face flatness, cell determinant, regions, ..., with OpenFOAM v1912's formulas and
// thresholds, and its verdict "Mesh OK." / "Failed N mesh checks."; docs/mesh-quality.md); or,
// for a .tsfsl file, validate it and report its TSFSL figures.
//
// --all-checks runs what checkMesh -allGeometry adds (face tets, warped faces, concave cells,
// cell determinant, face weights, volume ratio), and counts them in the verdict as it does.
//
// Exit codes (tools/common/ExitCodes.hpp): 0 report written, the mesh passes checkMesh's checks;
// 1 report written, the verdict is "Failed N mesh checks." (or the mesh has fatal findings);
// 2 bad input or bad arguments (message on stderr names file, line or byte, and what was
// expected).
#include "CommandLine.hpp"
#include "ExitCodes.hpp"
#include "InputOptions.hpp"
#include "StatsReport.hpp"
#include "Stopwatch.hpp"
#include "TsfslFileReport.hpp"
#include "tsfsl/converters/MeshReader.hpp"
#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/MeshCheck.hpp"
#include "tsfsl/mesh/MeshQuality.hpp"
#include "tsfsl/mesh/MeshStats.hpp"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fmt/core.h>

int main(int argc, char** argv) {
    using namespace tsfsl;
    using tools::secondsSince;
    CLI::App app{"Import a CFD mesh and report its statistics, mesh-check findings and checkMesh's "
                 "quality report (non-orthogonality, skewness, aspect ratio, areas, volumes, "
                 "flatness, determinant, regions) with its verdict."};
    tools::addVersionFlag(app, "tsfsl-stats");
    std::string input;
    bool json = false;
    MeshReadOptions readOptions;
    tools::addInputOptions(app, input, readOptions);
    app.add_flag("--json", json, "print the report as JSON (keys: docs/stats-json.md)");
    MeshCheckOptions checkOptions;
    app.add_flag("--all-checks", checkOptions.allChecks,
                 "as checkMesh -allGeometry: also check face tets, warped faces, cell determinant, "
                 "concave cells, face weights and volume ratios, and count them in the verdict");
    app.footer("Exit codes: 0 report written, mesh OK; 1 report written, the mesh failed checks "
               "(checkMesh's verdict, or fatal findings); 2 bad input or options. Report keys: "
               "docs/stats-json.md, formulas: docs/mesh-quality.md");
    if (const auto rc = tools::parseCommandLine(app, argc, argv)) return *rc;

    try {
        if (isTsfslFile(input) || std::filesystem::path(input).extension() == ".tsfsl") {
            const std::string text = tsfslFileReport(input, json);
            std::fwrite(text.data(), 1, text.size(), stdout);
            return tools::kExitOk;
        }
        StatsReport report;
        auto t0 = std::chrono::steady_clock::now();
        const PolyMesh mesh = readMesh(input, readOptions, &report.source);
        report.readSeconds = secondsSince(t0);

        // The checks compute the mesh geometry; the statistics and the quality pass reuse it.
        t0 = std::chrono::steady_clock::now();
        MeshGeometry geometry;
        report.checks = checkMesh(mesh, checkOptions, &geometry);
        report.checkSeconds = secondsSince(t0);

        // Statistics need labels in range; a mesh failing the index checks gets the checks only.
        const CheckFinding* range = report.checks.find("indexRange");
        if (range && range->count == 0) {
            t0 = std::chrono::steady_clock::now();
            if (geometry.cells.size() != static_cast<std::size_t>(mesh.nCells))
                geometry = computeMeshGeometry(mesh); // geometric checks were skipped
            report.stats = computeMeshStats(mesh, geometry.cellFaces, geometry.cells);
            report.statsSeconds = secondsSince(t0);
        }
        // checkMesh's quality report (only the topology checks after fatal findings). The face
        // order is OpenFOAM's to keep only in OpenFOAM input: elsewhere it is a warning.
        report.allGeometry = checkOptions.allChecks;
        report.quality =
            computeMeshQuality(mesh, geometry, report.checks,
                               {.allGeometry = checkOptions.allChecks,
                                .countFaceOrder = report.source.format == MeshFormat::OpenFoam});
        report.patches = mesh.patches;
        for (const Field& f : mesh.fields)
            report.fields.push_back({f.name, f.centring, f.components});

        const std::string text = json ? formatStatsJson(report) : formatStatsTable(report);
        std::fwrite(text.data(), 1, text.size(), stdout);
        return report.checks.fatal() || !report.quality.meshOk() ? tools::kExitMeshFindings
                                                                 : tools::kExitOk;
    } catch (const std::exception& e) { // ImportError (bad input) and anything unexpected
        fmt::print(stderr, "tsfsl-stats: error: {}\n",
                   tools::withFlagNames(e.what(), tools::kReadOptionFlags));
        return tools::kExitBadInput;
    }
}
