// The checked VTK legacy reader (see CheckedLegacyReader.hpp).
#include "CheckedLegacyReader.hpp"

#include "NumberText.hpp"
#include "VtkCells.hpp"

#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <vtkByteSwap.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkIdTypeArray.h>
#include <vtkObjectFactory.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnsignedCharArray.h>

namespace tsfsl::detail::vtk {

namespace fs = std::filesystem;

namespace {
// The legacy format's number types, as VTK's reader names them (lowercased).
bool isNumberType(std::string_view type) {
    for (const std::string_view t : {"bit",
                                     "unsigned_char",
                                     "char",
                                     "signed_char",
                                     "unsigned_short",
                                     "short",
                                     "unsigned_int",
                                     "int",
                                     "unsigned_long",
                                     "long",
                                     "unsigned_long_long",
                                     "long_long",
                                     "float",
                                     "double",
                                     "vtkidtype",
                                     "vtktypeint64",
                                     "vtktypeuint64",
                                     "vtktypeint32",
                                     "vtktypeuint32",
                                     "vtktypeint16",
                                     "vtktypeuint16",
                                     "vtktypeint8",
                                     "vtktypeuint8",
                                     "vtktypefloat32",
                                     "vtktypefloat64"})
        if (type == t) return true;
    return false;
}
} // namespace

vtkStandardNewMacro(CheckedLegacyReader);

int CheckedLegacyReader::ReadMeshSimple(const std::string& fname, vtkDataObject* output) {
    auto* grid = vtkUnstructuredGrid::SafeDownCast(output);
    if (!grid) return 0;
    problem.clear();
    if (!OpenVTKFile(fname.c_str())) return 1; // VTK has said why
    FileCloser closer{this};
    std::error_code ec;
    const auto size = fs::file_size(fname, ec);
    fileSize_ = ec ? -1 : static_cast<std::streamoff>(size);
    if (!ReadHeader(fname.c_str())) return 1;
    binary = GetFileType() == VTK_BINARY;

    char word[256];
    if (!ReadString(word)) return stop("the file ends after its header");
    if (std::strcmp(LowerCase(word), "dataset") != 0)
        return stop(std::string("expected DATASET after the header, found '") + word + "'");
    if (!ReadString(word)) return stop("the file ends after DATASET");
    if (std::strcmp(LowerCase(word), "unstructured_grid") != 0) {
        std::string type = word;
        for (char& c : type)
            c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
        return stop("the dataset is " + type +
                    ", not UNSTRUCTURED_GRID: only unstructured grids hold volume cells");
    }

    vtkSmartPointer<vtkCellArray> cells;
    std::vector<int> types;
    bool haveTypes = false;
    vtkIdType nPoints = -1;
    while (ReadString(word)) {
        LowerCase(word);
        if (std::strcmp(word, "field") == 0) {
            vtkFieldData* fd = ReadFieldData();
            if (!fd) return stop("cannot read the FIELD section");
            grid->SetFieldData(fd);
            fd->Delete();
        } else if (std::strcmp(word, "points") == 0) {
            if (!Read(&nPoints) || nPoints < 0) return stop("cannot read the number of POINTS");
            if (nPoints > std::numeric_limits<vtkIdType>::max() / 3 ||
                !fits(3 * nPoints, binary ? 4 : 2))
                return stop("POINTS claims " + str(nPoints) +
                            " points, more than the rest of the file holds");
            // VTK 9.1 reads points of any array type, "variant" and "string" too, whose values
            // it decodes past their buffer (found by fuzzing): numbers only.
            const std::streampos typeAt = GetIStream()->tellg();
            char type[256];
            if (!ReadString(type)) return stop("the file ends after POINTS " + str(nPoints));
            if (!isNumberType(LowerCase(type)))
                return stop(std::string("POINTS has type '") + type +
                            "', expected a number type (float, double, int, ...)");
            GetIStream()->seekg(typeAt);
            if (!ReadPointCoordinates(grid, nPoints)) return stop("cannot read the POINTS");
        } else if (std::strcmp(word, "cells") == 0) {
            if (!readLegacyCells(cells)) return 1;
        } else if (std::strcmp(word, "cell_types") == 0) {
            if (!readCellTypes(types)) return 1;
            haveTypes = true;
        } else if (std::strcmp(word, "cell_data") == 0 || std::strcmp(word, "point_data") == 0) {
            const bool cellData = word[0] == 'c';
            // The grid must have its cells before arrays are attached to them.
            if (!cells || !haveTypes)
                return stop(std::string(cellData ? "CELL_DATA" : "POINT_DATA") +
                            " comes before CELLS and CELL_TYPES");
            if (!setCells(grid, cells, types)) return 1;
            vtkIdType n = 0;
            if (!Read(&n)) return stop("cannot read the size of the data section");
            const vtkIdType expected = cellData ? grid->GetNumberOfCells() : nPoints;
            if (n != expected)
                return stop(std::string(cellData ? "CELL_DATA" : "POINT_DATA") + " is for " +
                            str(n) + (cellData ? " cells" : " points") + ", the grid has " +
                            str(expected));
            // Reads every following section too (POINT_DATA after CELL_DATA).
            if (cellData)
                ReadCellData(grid, n);
            else
                ReadPointData(grid, n);
            return 1;
        } else {
            return stop(std::string("unexpected keyword '") + word + "'");
        }
    }
    if (nPoints < 0) return stop("the file has no POINTS section");
    if (!cells) return stop("the file has no CELLS section");
    if (!haveTypes) return stop("the file has no CELL_TYPES section");
    setCells(grid, cells, types);
    return 1;
}

bool CheckedLegacyReader::readLegacyCells(vtkSmartPointer<vtkCellArray>& cells) {
    if (FileMajorVersion >= 5) {
        // "CELLS nOffsets nConnectivity", then OFFSETS and CONNECTIVITY arrays, read by VTK
        // after a look at the two sizes.
        const std::streampos start = GetIStream()->tellg();
        vtkIdType nOffsets = 0, nIds = 0;
        if (!Read(&nOffsets) || !Read(&nIds) || nOffsets < 0 || nIds < 0)
            return fail("cannot read the two sizes after CELLS");
        if (nOffsets > std::numeric_limits<vtkIdType>::max() - nIds ||
            !fits(nOffsets + nIds, binary ? 4 : 2))
            return fail("CELLS claims " + str(nOffsets) + " offsets and " + str(nIds) +
                        " ids, more than the rest of the file holds");
        GetIStream()->seekg(start);
        if (!ReadCells(cells) || !cells) return fail("cannot read the CELLS section");
        const vtkIdType nCells = cells->GetNumberOfCells();
        const vtkIdType nConn = cells->GetNumberOfConnectivityIds();
        if (auto bad = withCellStorage(cells, [&](const auto* off, const auto*) {
                return checkOffsets(off, nCells, nConn);
            }))
            return fail("CELLS: " + *bad);
        return true;
    }
    // Before 5.0: "CELLS nCells size" and then size ints, each cell as (n, ids...).
    vtkIdType nCells = 0, size = 0;
    if (!Read(&nCells) || !Read(&size) || nCells < 0 || size < 0)
        return fail("cannot read the two sizes after CELLS");
    if (!fits(size, binary ? 4 : 2))
        return fail("CELLS claims " + str(size) + " values, more than the rest of the file holds");
    std::vector<int> raw(static_cast<std::size_t>(size));
    if (!ReadCellsLegacy(size, raw.data()))
        return fail("cannot read the " + str(size) + " values of CELLS");
    // (before sizing anything by nCells, which only `size` bounds: found by fuzzing)
    if (size < nCells)
        return fail("CELLS has " + str(size) + " values for " + str(nCells) + " cells");
    auto offsets = vtkSmartPointer<vtkIdTypeArray>::New();
    auto conn = vtkSmartPointer<vtkIdTypeArray>::New();
    offsets->SetNumberOfValues(nCells + 1);
    conn->SetNumberOfValues(size - nCells);
    vtkIdType* off = offsets->GetPointer(0);
    vtkIdType* ids = conn->GetPointer(0);
    vtkIdType pos = 0, out = 0;
    for (vtkIdType c = 0; c < nCells; ++c) {
        if (pos >= size)
            return fail("CELLS ends after " + str(c) + " of its " + str(nCells) + " cells");
        const vtkIdType n = raw[static_cast<std::size_t>(pos++)];
        if (n < 0 || n > size - pos)
            return fail("cell " + str(c) + " in CELLS claims " + str(n) + " values, " +
                        str(size - pos) + " are left");
        // (ids has room for size - nCells: one count per cell, the rest ids)
        if (n > size - nCells - out)
            return fail("cell " + str(c) + " in CELLS claims " + str(n) + " values, but " +
                        str(size) + " values leave room for " + str(size - nCells - out) +
                        " more ids in " + str(nCells) + " cells");
        off[c] = out;
        for (vtkIdType k = 0; k < n; ++k)
            ids[out++] = raw[static_cast<std::size_t>(pos++)];
    }
    off[nCells] = out;
    if (pos != size)
        return fail("CELLS holds " + str(size) + " values but its " + str(nCells) + " cells use " +
                    str(pos));
    cells = vtkSmartPointer<vtkCellArray>::New();
    cells->SetData(offsets, conn);
    return true;
}

bool CheckedLegacyReader::readCellTypes(std::vector<int>& types) {
    vtkIdType n = 0;
    if (!Read(&n) || n < 0) return fail("cannot read the number of CELL_TYPES");
    if (!fits(n, binary ? 4 : 2))
        return fail("CELL_TYPES claims " + str(n) + " types, more than the rest of the file holds");
    types.assign(static_cast<std::size_t>(n), 0);
    if (binary) {
        char line[256];
        GetIStream()->getline(line, 256); // the rest of the CELL_TYPES line
        GetIStream()->read(reinterpret_cast<char*>(types.data()),
                           static_cast<std::streamsize>(sizeof(int) * types.size()));
        if (GetIStream()->gcount() != static_cast<std::streamsize>(sizeof(int) * types.size()))
            return fail("the file ends inside the " + str(n) + " binary CELL_TYPES");
        vtkByteSwap::Swap4BERange(types.data(), static_cast<std::size_t>(n));
    } else {
        for (vtkIdType i = 0; i < n; ++i)
            if (!Read(&types[static_cast<std::size_t>(i)]))
                return fail("cannot read cell type " + str(i) + " of " + str(n) + " in CELL_TYPES");
    }
    return true;
}

bool CheckedLegacyReader::setCells(vtkUnstructuredGrid* grid, vtkCellArray* cells,
                                   std::vector<int>& types) {
    if (grid->GetCells() && grid->GetNumberOfCells() > 0) return true; // already set
    const vtkIdType nCells = cells->GetNumberOfCells();
    if (static_cast<vtkIdType>(types.size()) != nCells)
        return fail("CELLS lists " + str(nCells) + " cells but CELL_TYPES " + str(types.size()));
    const vtkIdType nPoints = grid->GetNumberOfPoints();
    // Polyhedra carry their face stream in place of their points; VTK decomposes it unchecked.
    const auto bad = withCellStorage(cells, [&](const auto* off, const auto* conn) {
        std::optional<std::string> what;
        StreamCount count;
        for (vtkIdType c = 0; c < nCells && !what; ++c)
            if (types[static_cast<std::size_t>(c)] == VTK_POLYHEDRON)
                if ((what =
                         checkFaceStream(conn + off[c], off[c + 1] - off[c], nPoints, true, count)))
                    *what = "cell " + str(c) + " (" + cellTypeLabel(VTK_POLYHEDRON) + "): " + *what;
        return what;
    });
    if (bad) return fail(*bad);
    grid->SetCells(types.data(), cells);
    return true;
}

} // namespace tsfsl::detail::vtk
