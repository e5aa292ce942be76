// tsfsl-bench-import --reader tsfsl|vtk-openfoam PATH
//
// Reads one mesh once with the chosen reader and prints one JSON line: reader, wall seconds,
// cells, points, and the process's peak RSS. One read per process, so that peak RSS is the
// reader's own; bench/run-import-bench.sh runs the readers alternately and takes medians.
#include "tsfsl/io/OpenFoamReader.hpp"

#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <fmt/core.h>
#include <fstream>
#include <sys/resource.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkOpenFOAMReader.h>
#include <vtkUnstructuredGrid.h>

namespace {

long peakRssKiB() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_maxrss; // KiB on Linux
}

// vtkOpenFOAMReader, set up to read what tsfsl reads: the internal mesh, polyhedra kept whole.
std::pair<long long, long long> readWithVtk(const std::filesystem::path& caseDir) {
    const std::filesystem::path foam = caseDir / (caseDir.filename().string() + ".foam");
    if (!std::filesystem::exists(foam)) std::ofstream{foam};
    vtkNew<vtkOpenFOAMReader> reader;
    reader->SetFileName(foam.c_str());
    reader->SetDecomposePolyhedra(0);
    reader->SetCreateCellToPoint(0);
    reader->SetReadZones(0);
    reader->UpdateInformation();
    reader->DisableAllPatchArrays();
    reader->SetPatchArrayStatus("internalMesh", 1);
    reader->DisableAllCellArrays();
    reader->DisableAllPointArrays();
    reader->Update();
    auto* blocks = reader->GetOutput();
    long long cells = 0, points = 0;
    for (unsigned b = 0; blocks && b < blocks->GetNumberOfBlocks(); ++b)
        if (auto* grid = vtkUnstructuredGrid::SafeDownCast(blocks->GetBlock(b))) {
            cells += grid->GetNumberOfCells();
            points += grid->GetNumberOfPoints();
        }
    return {cells, points};
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"Time one mesh import (tsfsl or a VTK peer reader)."};
    std::string reader = "tsfsl", path;
    app.add_option("--reader", reader, "tsfsl | vtk-openfoam")
        ->check(CLI::IsMember({"tsfsl", "vtk-openfoam"}));
    app.add_option("PATH", path, "OpenFOAM case directory")->required();
    CLI11_PARSE(app, argc, argv);

    const auto t0 = std::chrono::steady_clock::now();
    long long cells = 0, points = 0;
    if (reader == "tsfsl") {
        const tsfsl::PolyMesh mesh = tsfsl::readOpenFoam(path, {.time = "none", .fields = {}});
        cells = mesh.nCells;
        points = mesh.nPoints();
    } else {
        std::tie(cells, points) = readWithVtk(path);
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fmt::print("{{\"reader\": \"{}\", \"seconds\": {:.4f}, \"cells\": {}, \"points\": {}, "
               "\"peakRssKiB\": {}}}\n",
               reader, seconds, cells, points, peakRssKiB());
    return 0;
}
