// vtk-tet-volume INPUT.vtu [--triangle-filter]
//
// The tetrahedralisation peers of docs/benchmarks.md ("Tetrahedralisation baselines"), as VTK
// sees them: reads a .vtu (tsfsl-convert's polyhedra or tets, foamToVTK -poly-decomp's tets and
// pyramids), optionally runs vtkDataSetTriangleFilter on it (VTK's tetrahedralisation, as
// ParaView's Tetrahedralize filter does), and measures every cell with vtkCellSizeFilter (its own
// triangulation of non-tets): the signed and the absolute volume sums, the cells of negative
// volume, the cells by type, the filter's time and the output grid's memory
// (GetActualMemorySize). Prints one JSON line.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <fmt/core.h>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vtkCellData.h>
#include <vtkCellSizeFilter.h>
#include <vtkCellTypes.h>
#include <vtkDataArray.h>
#include <vtkDataSetTriangleFilter.h>
#include <vtkNew.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

int main(int argc, char** argv) {
    CLI::App app{"vtk-tet-volume: the volume VTK measures in a .vtu, optionally after "
                 "vtkDataSetTriangleFilter"};
    std::string input;
    bool filter = false;
    app.add_option("INPUT", input, ".vtu file")->required()->check(CLI::ExistingFile);
    app.add_flag("--triangle-filter", filter, "tetrahedralise with vtkDataSetTriangleFilter first");
    CLI11_PARSE(app, argc, argv);

    auto t0 = std::chrono::steady_clock::now();
    vtkNew<vtkXMLUnstructuredGridReader> reader;
    reader->SetFileName(input.c_str());
    reader->Update();
    vtkSmartPointer<vtkUnstructuredGrid> grid = reader->GetOutput();
    const double readSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double filterSeconds = 0;
    if (filter) {
        t0 = std::chrono::steady_clock::now();
        vtkNew<vtkDataSetTriangleFilter> tf;
        tf->SetInputData(grid);
        tf->Update();
        grid = tf->GetOutput();
        filterSeconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    vtkNew<vtkCellSizeFilter> size;
    size->SetInputData(grid);
    size->ComputeVertexCountOff();
    size->ComputeLengthOff();
    size->ComputeAreaOff();
    size->ComputeVolumeOn();
    size->Update();
    vtkDataArray* volume = vtkDataSet::SafeDownCast(size->GetOutput())
                               ->GetCellData()
                               ->GetArray(size->GetVolumeArrayName());
    double sum = 0, absSum = 0;
    long long negative = 0;
    std::map<std::string, long long> types;
    for (vtkIdType c = 0; c < grid->GetNumberOfCells(); ++c) {
        const double v = volume->GetComponent(c, 0);
        sum += v;
        absSum += std::fabs(v);
        negative += v < 0;
        ++types[vtkCellTypes::GetClassNameFromTypeId(grid->GetCellType(c))];
    }
    const nlohmann::json out = {{"input", input},
                                {"triangle_filter", filter},
                                {"cells", grid->GetNumberOfCells()},
                                {"points", grid->GetNumberOfPoints()},
                                {"types", types},
                                {"volume", sum},
                                {"absolute_volume", absSum},
                                {"negative_cells", negative},
                                {"read_s", readSeconds},
                                {"filter_s", filterSeconds},
                                {"grid_bytes", double(grid->GetActualMemorySize()) * 1024}};
    fmt::print("{}\n", out.dump());
    return 0;
}
