// VTU writer: PolyMesh -> VTK XML unstructured grid (`.vtu`), or a multiblock (`.vtm`) of that
// grid and one polygonal block per boundary patch, laid out as foamToVTK lays it out.
//
// Cells: those checkMesh counts as hexahedra, prisms, pyramids and tetrahedra (CellShape.hpp)
// become VTK_HEXAHEDRON, VTK_WEDGE, VTK_PYRAMID and VTK_TETRA, their points in the order VTK
// defines (hexahedron, pyramid, tetrahedron: the first face's right-hand normal points into the
// cell; wedge: (0,1,2) facing away from (3,4,5)), so a valid cell has a positive volume in VTK's
// quality and size filters. Every other cell, OpenFOAM's degenerate wedge and tet-wedge included,
// is a VTK_POLYHEDRON with its face stream (faces oriented out of the cell, its points its
// distinct face vertices). That is what foamToVTK (v1912, without -poly-decomp) writes.
// Fields: every field as cell or point data (double arrays).
//
// Patches: a `.vtu` holds volume cells only. writeVtu stores the patch names and types as field
// data (string arrays "PatchNames", "PatchTypes") and reports that the patches are not written;
// writeVtm writes them:
//     NAME.vtm                     block "internal" -> NAME/internal.vtu
//                                  block "boundary" -> one dataset per patch, in patch order
//     NAME/boundary/PATCH.vtp      the patch's faces as polygons (oriented out of the domain), its
//                                  points, the point fields on them, the cell fields of the cell
//                                  next to each face as cell data, and the patch type as field
//                                  data (string array "PatchType"; empty patches are written too)
// PATCH is the patch name with characters other than letters, digits, '.', '_', '-' replaced by
// '_' (made unique); the block keeps the real name. What a `.vtm` cannot hold is a patch's other
// OpenFOAM dictionary entries (Patch::entries: inGroups, neighbourPatch, transform, ...): the
// report names the patches that lose them.
//
// Written through VTK's XML writers (raw appended binary, zlib level 1 by default; 64-bit array
// headers), atomically: a `.vtu` to "NAME.tmp-<pid>" in the same directory, then renamed over
// NAME; a `.vtm`'s directory is written under a temporary name and swapped in, then the `.vtm`
// itself is renamed into place (an existing NAME/ is replaced only if it holds nothing but an
// earlier output's internal.vtu and boundary/). On failure the temporary files are removed.
// readVtk reads both back (patch names and types included).
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace tsfsl {

struct VtuWriteOptions {
    bool ascii = false;   // ASCII data arrays instead of appended binary
    bool compress = true; // zlib-compress binary data (ignored with ascii)
};

struct VtuWriteReport {
    // cells written per VTK type
    std::int64_t hexahedra = 0, wedges = 0, pyramids = 0, tetrahedra = 0, polyhedra = 0;
    // what the output could not hold, one line each, for the user (e.g. "patches not written
    // (...): inlet, outlet")
    std::vector<std::string> warnings;
};

// Throws std::invalid_argument for an inconsistent mesh (labels out of range, sizes that
// disagree) and std::system_error naming the file for I/O failures (missing directory, VTK's
// writer failing, rename failing).
void writeVtu(const PolyMesh& mesh, const std::filesystem::path& file,
              const VtuWriteOptions& options = {}, VtuWriteReport* report = nullptr);

// The same as a multiblock with the patches (layout above). `file` should end in ".vtm".
void writeVtm(const PolyMesh& mesh, const std::filesystem::path& file,
              const VtuWriteOptions& options = {}, VtuWriteReport* report = nullptr);

} // namespace tsfsl
