// Decoding VTK's cells: type names for messages, the face loops of each linear 3D cell type,
// and the checks a grid's raw cell arrays (offsets, polyhedron face streams) must pass before
// anything is indexed with them. Internal to converters/.
#pragma once

#include "NumberText.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vtkCellArray.h>
#include <vtkType.h>
#include <vtkTypeInt32Array.h>
#include <vtkTypeInt64Array.h>

namespace tsfsl::detail::vtk {

// "hexahedron", "polyhedron", ...; with the number: "hexahedron (12)".
std::string cellTypeName(int type);
std::string cellTypeLabel(int type);

// A linear 3D cell as face loops over its local vertex numbers, each loop ordered so that its
// right-hand normal points out of the cell for VTK's vertex order (checked by the tests through
// positive volumes).
struct LinearCellFaces {
    int nPoints = 0;
    int nFaces = 0;
    std::array<std::int8_t, 8> faceSize{};
    std::array<std::array<std::int8_t, 6>, 8> faces{};
    int loopVertices = 0; // sum of faceSize
};

// The face loops of a linear 3D cell type, or nullptr for any other type.
const LinearCellFaces* shapeOf(int type);

bool is2dType(int type);
// Cells below three dimensions that skip2d also drops (0D and 1D cells carry no faces at all).
bool isLowerDimType(int type);

struct StreamCount {
    Offset loops = 0;
    Offset vertices = 0;
    vtkIdType used = 0; // values of the stream, nFaces included
};

// Checks the face stream `s[0, n)` of one polyhedron, laid out as (nFaces, n0, ids.., n1, ..):
// the faces must fit in the n values, each with at least 3 vertex ids in [0, nPoints).
// `exact`: the stream must use all n values (a legacy cell holds exactly its stream). Returns
// what is wrong, for a message naming the cell.
template <class Id>
std::optional<std::string> checkFaceStream(const Id* s, vtkIdType n, vtkIdType nPoints, bool exact,
                                           StreamCount& count) {
    if (n < 1) return "its face stream is empty";
    const std::int64_t nFaces = s[0];
    if (nFaces < 4)
        return "its face stream starts with " + str(nFaces) +
               " faces (a closed polyhedron needs at least 4)";
    if (nFaces > n)
        return "its face stream claims " + str(nFaces) + " faces but holds only " + str(n - 1) +
               " values";
    vtkIdType pos = 1;
    count.loops = nFaces;
    count.vertices = 0;
    for (std::int64_t f = 0; f < nFaces; ++f) {
        if (pos >= n)
            return "its face stream claims " + str(nFaces) + " faces but ends after " + str(f);
        const std::int64_t m = s[pos++];
        if (m < 3)
            return "face " + str(f) + " of its face stream has " + str(m) +
                   " vertices (at least 3 needed)";
        if (m > n - pos)
            return "face " + str(f) + " of its face stream claims " + str(m) +
                   " vertices but only " + str(n - pos) + " values are left";
        for (const Id* v = s + pos; v != s + pos + m; ++v)
            if (*v < 0 || *v >= nPoints)
                return "face " + str(f) + " of its face stream names vertex " + str(*v) +
                       ", out of range for " + str(nPoints) + " points";
        pos += static_cast<vtkIdType>(m);
        count.vertices += m;
    }
    if (exact && pos != n)
        return "its face stream of " + str(nFaces) + " faces ends after " + str(pos) +
               " of the cell's " + str(n) + " values";
    count.used = pos;
    return std::nullopt;
}

// Calls fn(Id const* offsets, Id const* connectivity) with the cell array's raw storage.
template <class Fn> decltype(auto) withCellStorage(vtkCellArray* cells, Fn&& fn) {
    if (cells->IsStorage64Bit())
        return fn(cells->GetOffsetsArray64()->GetPointer(0),
                  cells->GetConnectivityArray64()->GetPointer(0));
    return fn(cells->GetOffsetsArray32()->GetPointer(0),
              cells->GetConnectivityArray32()->GetPointer(0));
}

// Offsets start at 0, never decrease and end at the connectivity size: otherwise a cell range
// would lie outside the connectivity array.
template <class Id>
std::optional<std::string> checkOffsets(const Id* off, vtkIdType nCells, vtkIdType nConn) {
    if (nCells > 0 && off[0] != 0) return "cell offsets start at " + str(off[0]) + ", not 0";
    for (vtkIdType c = 0; c < nCells; ++c)
        if (off[c + 1] < off[c])
            return "cell offsets decrease at cell " + str(c) + " (" + str(off[c]) + " then " +
                   str(off[c + 1]) + ")";
    if (off[nCells] != nConn)
        return "cell offsets end at " + str(off[nCells]) + " but the connectivity holds " +
               str(nConn) + " ids";
    return std::nullopt;
}

} // namespace tsfsl::detail::vtk
