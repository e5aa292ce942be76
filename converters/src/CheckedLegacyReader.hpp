// The VTK legacy reader, checked: cell sections validated before they reach the grid.
// Internal to converters/.
#pragma once

#include <ios>
#include <string>
#include <vector>
#include <vtkCellArray.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridReader.h>

namespace tsfsl::detail::vtk {

// vtkUnstructuredGridReader with the cell sections checked before they reach the grid (VTK 9.1
// decomposes polyhedron face streams without bounds checks: a stream that claims more faces
// than its cell holds reads past the buffer; this reader reads the sections itself through
// vtkDataReader's parsing routines and validates every polyhedron first). Problems VTK itself
// reports go through its messages as usual; the ones only we see are kept in `problem`.
class CheckedLegacyReader : public vtkUnstructuredGridReader {
public:
    static CheckedLegacyReader* New();
    int ReadMeshSimple(const std::string& fname, vtkDataObject* output) override;

    std::string problem;
    bool binary = false;

private:
    // Closes the file however ReadMeshSimple returns.
    struct FileCloser {
        vtkDataReader* r;
        ~FileCloser() { r->CloseVTKFile(); }
    };

    bool fail(std::string what) {
        if (problem.empty()) problem = std::move(what);
        return false;
    }
    // For ReadMeshSimple: VTK's pipeline takes 1 as "done", and the problem is ours to report.
    int stop(std::string what) {
        fail(std::move(what));
        return 1;
    }
    // Whether `count` values of at least `bytesEach` bytes can still follow in the file: counts
    // read from the file size our arrays, and a garbled count must not allocate terabytes.
    bool fits(vtkIdType count, int bytesEach) {
        const std::streamoff here = GetIStream()->tellg();
        if (here < 0 || fileSize_ < 0) return true;
        return count <= (fileSize_ - here + 1) / bytesEach;
    }
    std::streamoff fileSize_ = -1;

    bool readLegacyCells(vtkSmartPointer<vtkCellArray>& cells);
    bool readCellTypes(std::vector<int>& types);
    bool setCells(vtkUnstructuredGrid* grid, vtkCellArray* cells, std::vector<int>& types);

public:
    // VTK's type boilerplate; last, as it ends without a ';'.
    vtkTypeMacro(CheckedLegacyReader, vtkUnstructuredGridReader)
};

} // namespace tsfsl::detail::vtk
