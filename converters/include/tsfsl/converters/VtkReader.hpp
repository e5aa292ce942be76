// VTK importer: unstructured grids from legacy `.vtk` (ASCII or binary, file versions 4.2 and
// 5.1), XML `.vtu` (ASCII, inline binary, appended, compressed) and XML multiblock `.vtm` (as
// foamToVTK writes: an internal `.vtu` plus one polydata block per boundary patch), read through
// VTK 9's own readers. VTK's complaints (which it prints rather than throws) become ImportErrors,
// and nothing of them reaches stderr.
//
// Cell types taken: tetra, hexahedron, wedge, pyramid, voxel, pentagonal and hexagonal prism
// (each by its own outward face table; wedges in VTK's documented order, (0,1,2) facing away from
// (3,4,5), as foamToVTK writes them) and VTK_POLYHEDRON (with its face stream). Any other type is
// refused with a message naming the type and its count, e.g. "VTK_QUADRATIC_TETRA (24): 10 cells".
// 2D cells (triangle, quad, polygon, pixel) are refused too, unless
//  * the cell data holds an integer, single-component patch-id array, by the first of these
//    (case-sensitive) names present: patchID, patch, patchId, boundary_id, CellEntityIds,
//    gmsh:physical. Then the 2D cells label boundary faces: patch "patch<ID>" (type "patch") per
//    distinct id, in increasing id order; that array is no field;
//  * or `skip2d` is set: they are ignored and counted. skip2d also drops 0D and 1D cells
//    (vertices, lines, triangle strips), which are refused otherwise.
// Shared faces are matched by CellFaceMatching.hpp (which also re-orients cells whose faces are
// written inward). Boundary faces go into patches where the file says so: the polydata blocks of
// a `.vtm` (named by the block; type "patch", or the block's field-data string "PatchType" as
// writeVtm stores it; their points are matched to the internal mesh's by exact coordinates;
// blocks without polygons are ignored, unless they have a PatchType: then an empty patch), or 2D
// cells with a patch-id array; all others into one patch "defaultFaces". Points and cells keep the
// file's numbering (unused points stay; polyhedra are taken as the file writes them). Cell-data and
// point-data arrays with 1 or 3 components become fields (doubles; cell data of the 3D cells only;
// a cell and a point array may share a name, as foamToVTK writes them); arrays with other component
// counts, non-numeric arrays and VTK's own vtkGhostType / vtkOriginal*Ids are skipped. For a
// `.vtm`, fields come from the internal mesh.
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace tsfsl {

struct VtkReadOptions {
    bool skip2d = false;             // ignore 2D (and 0D/1D) cells instead of refusing them
    std::vector<std::string> fields; // fields to keep (empty = all; a missing one is an error)
};

struct VtkFileInfo {
    std::string kind;          // "legacy ascii", "legacy binary", "xml", "xml multiblock"
    Label skipped2dCells = 0;  // 2D (and 0D/1D) cells ignored (skip2d)
    Label reorientedCells = 0; // cells whose faces had to be re-oriented
    double vtkReadSeconds = 0; // time spent inside VTK's reader (Update())
    // Time spent turning cells into faces: checking the grid and building face loops (points
    // copied alongside), mapping patch points, and matchCellFaces; fields are not counted.
    double matchSeconds = 0;
};

// Throws ImportError (file, and what was expected) on bad input: missing, empty or truncated
// files, garbled XML, unsupported cells, polyhedron face streams that run past their cell or name
// vertices out of range (the cell is named), patch points not in the mesh.
PolyMesh readVtk(const std::filesystem::path& file, const VtkReadOptions& options = {},
                 VtkFileInfo* info = nullptr);

// True if the path names a VTK file: by extension (.vtk, .vtu, .vtm, any case), or for other
// names an existing file that starts with the legacy header "# vtk DataFile Version". (A `.vtk`
// that holds polydata passes: readVtk then says what it holds.)
bool isVtkPath(const std::filesystem::path& path);

} // namespace tsfsl
