// tsfsl-stats INPUT [--json] [--format F] [--all-checks]: import a mesh and report what it is made
// of and what is wrong with it; or, for a .tsfsl file, validate it and report its TSFSL figures.
//
// Exit codes: 0 report written; 1 the mesh has fatal check findings (report still written);
// 2 bad input or bad arguments (message on stderr names file, line or byte, and what was expected).
#include "CommandLine.hpp"
#include "InputOptions.hpp"
#include "StatsReport.hpp"
#include "Stopwatch.hpp"
#include "TsfslFileReport.hpp"
#include "tsfsl/io/MeshReader.hpp"
#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/MeshCheck.hpp"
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
    CLI::App app{"Import a CFD mesh and report its statistics and mesh-check findings."};
    tools::addVersionFlag(app, "tsfsl-stats");
    std::string input;
    bool json = false;
    MeshReadOptions readOptions;
    tools::addInputOptions(app, input, readOptions);
    app.add_flag("--json", json, "print the report as JSON (keys: docs/stats-json.md)");
    MeshCheckOptions checkOptions;
    app.add_flag("--all-checks", checkOptions.allChecks,
                 "also check warped faces and concave cells (as checkMesh -allGeometry)");
    if (const auto rc = tools::parseCommandLine(app, argc, argv)) return *rc;

    try {
        if (isTsfslFile(input) || std::filesystem::path(input).extension() == ".tsfsl") {
            const std::string text = tsfslFileReport(input, json);
            std::fwrite(text.data(), 1, text.size(), stdout);
            return 0;
        }
        StatsReport report;
        auto t0 = std::chrono::steady_clock::now();
        const PolyMesh mesh = readMesh(input, readOptions, &report.source);
        report.readSeconds = secondsSince(t0);

        // The checks compute the mesh geometry; the statistics reuse it.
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
        report.patches = mesh.patches;
        for (const Field& f : mesh.fields)
            report.fields.push_back({f.name, f.centring, f.components});

        const std::string text = json ? formatStatsJson(report) : formatStatsTable(report);
        std::fwrite(text.data(), 1, text.size(), stdout);
        return report.checks.fatal() ? 1 : 0;
    } catch (const std::exception& e) { // ImportError (bad input) and anything unexpected
        fmt::print(stderr, "tsfsl-stats: error: {}\n", e.what());
        return 2;
    }
}
