// tsfsl-bench-import --reader READER PATH
//
// Reads one mesh once with the chosen reader and prints one JSON line: reader, wall seconds,
// cells, points, and the process's peak RSS. One read per process, so that peak RSS is the
// reader's own; bench/run-import-bench.sh runs the readers alternately and takes medians.
//
// Readers: tsfsl (ours, any format, detected from the path), and VTK's peers: vtk-openfoam
// (vtkOpenFOAMReader), vtk-fluent (vtkFLUENTReader), vtk-xml (vtkXMLUnstructuredGridReader),
// vtk-legacy (vtkUnstructuredGridReader).
#include "tsfsl/converters/MeshReader.hpp"
#include "tsfsl/converters/VtkReader.hpp"

#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <fmt/core.h>
#include <fstream>
#include <sys/resource.h>
#include <vtkFLUENTReader.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkOpenFOAMReader.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridReader.h>

namespace {

long peakRssKiB() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_maxrss; // KiB on Linux
}

struct Counts {
    long long cells = 0, points = 0;
};

Counts countBlocks(vtkMultiBlockDataSet* blocks) {
    Counts n;
    for (unsigned b = 0; blocks && b < blocks->GetNumberOfBlocks(); ++b)
        if (auto* grid = vtkUnstructuredGrid::SafeDownCast(blocks->GetBlock(b))) {
            n.cells += grid->GetNumberOfCells();
            n.points += grid->GetNumberOfPoints();
        }
    return n;
}

// vtkOpenFOAMReader, set up to read what tsfsl reads: the internal mesh, polyhedra kept whole.
Counts readVtkOpenFoam(const std::filesystem::path& caseDir) {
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
    return countBlocks(reader->GetOutput());
}

// vtkFLUENTReader: reads the whole mesh (it has no switch for the mesh part only).
Counts readVtkFluent(const std::filesystem::path& file) {
    vtkNew<vtkFLUENTReader> reader;
    reader->SetFileName(file.c_str());
    reader->Update();
    return countBlocks(reader->GetOutput());
}

template <class Reader> Counts readVtkGrid(const std::filesystem::path& file) {
    vtkNew<Reader> reader;
    reader->SetFileName(file.c_str());
    reader->Update();
    vtkUnstructuredGrid* grid = reader->GetOutput();
    return grid ? Counts{grid->GetNumberOfCells(), grid->GetNumberOfPoints()} : Counts{};
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"Time one mesh import (tsfsl or a VTK peer reader)."};
    std::string reader = "tsfsl", path;
    app.add_option("--reader", reader, "tsfsl | vtk-openfoam | vtk-fluent | vtk-xml | vtk-legacy")
        ->check(CLI::IsMember({"tsfsl", "vtk-openfoam", "vtk-fluent", "vtk-xml", "vtk-legacy"}));
    app.add_option("PATH", path, "OpenFOAM case directory, Fluent .msh, .vtu or .vtk")->required();
    CLI11_PARSE(app, argc, argv);

    const auto t0 = std::chrono::steady_clock::now();
    Counts n;
    std::string extra; // our VTK import: the time inside VTK's reader, and the face matching
    if (reader == "tsfsl") {
        tsfsl::MeshReadOptions o;
        o.time = "none";
        if (tsfsl::detectFormat(path) == tsfsl::MeshFormat::Vtk) {
            tsfsl::VtkFileInfo info;
            const tsfsl::PolyMesh mesh = tsfsl::readVtk(path, {}, &info);
            n = {mesh.nCells, mesh.nPoints()};
            extra = fmt::format(", \"vtkReadSeconds\": {:.4f}, \"matchSeconds\": {:.4f}",
                                info.vtkReadSeconds, info.matchSeconds);
        } else {
            const tsfsl::PolyMesh mesh = tsfsl::readMesh(path, o);
            n = {mesh.nCells, mesh.nPoints()};
        }
    } else if (reader == "vtk-openfoam") {
        n = readVtkOpenFoam(path);
    } else if (reader == "vtk-fluent") {
        n = readVtkFluent(path);
    } else if (reader == "vtk-xml") {
        n = readVtkGrid<vtkXMLUnstructuredGridReader>(path);
    } else {
        n = readVtkGrid<vtkUnstructuredGridReader>(path);
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fmt::print("{{\"reader\": \"{}\", \"seconds\": {:.4f}, \"cells\": {}, \"points\": {}, "
               "\"peakRssKiB\": {}{}}}\n",
               reader, seconds, n.cells, n.points, peakRssKiB(), extra);
    return 0;
}
