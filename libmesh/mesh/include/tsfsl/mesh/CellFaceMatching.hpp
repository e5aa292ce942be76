// CellFaceMatching: builds the face-based PolyMesh from cells given as lists of faces, as
// cell-based formats (VTK, and polyhedra in general) store them.
//
// Each cell lists its faces as vertex loops. Faces shared by two cells are found by their sorted
// vertex ids (hashed), so the same face written twice, once from each side and in any rotation or
// direction, becomes one internal face; a face met once is a boundary face. Each face is oriented
// out of its owner (the lower cell index), and the result is in upper-triangular order (see
// FaceOrdering.hpp).
//
// Orientation: a cell's loops should point out of the cell (VTK's convention for polyhedra), but
// writers do not always manage that. Each cell's loops are checked for consistency across their
// shared edges (every edge must be used once in each direction) and for a positive signed
// volume; a cell that fails is re-oriented by walking its faces across edges, and the count is
// reported. A cell whose faces do not form a closed surface cannot be oriented and keeps its
// loops as given (checkMesh() reports such a cell as open).
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <span>
#include <string>
#include <vector>

namespace tsfsl {

// Cells as face loops (CSR twice): cell c has the faces [cellFaceOffsets[c], cellFaceOffsets[c+1])
// of the loop list; loop i has the vertices [loopOffsets[i], loopOffsets[i+1]) of loopVertices.
struct CellFaceLoops {
    std::vector<Offset> cellFaceOffsets{0};
    std::vector<Offset> loopOffsets{0};
    std::vector<Label> loopVertices;

    [[nodiscard]] Label nCells() const { return static_cast<Label>(cellFaceOffsets.size() - 1); }
    [[nodiscard]] Offset nLoops() const { return static_cast<Offset>(loopOffsets.size() - 1); }
    void addLoop(std::span<const Label> vertices) {
        loopVertices.insert(loopVertices.end(), vertices.begin(), vertices.end());
        loopOffsets.push_back(static_cast<Offset>(loopVertices.size()));
    }
    void endCell() { cellFaceOffsets.push_back(static_cast<Offset>(loopOffsets.size() - 1)); }
};

// Boundary faces that a file labels with a patch (e.g. 2D cells with a patch-id array, or the
// patch pieces of a foamToVTK multiblock). Matched to boundary faces by their sorted vertex ids.
struct BoundaryFaceLabels {
    std::vector<Offset> faceOffsets{0};
    std::vector<Label> faceVertices;
    std::vector<Label> facePatch; // index into `patches`
    std::vector<Patch> patches;   // name and type (start/size ignored)
};

struct CellFaceMatchOptions {
    bool orientCells = true; // check and repair each cell's loop orientation
    // Patch for boundary faces no label covers (OpenFOAM's converters call it defaultFaces).
    std::string defaultPatchName = "defaultFaces";
    std::string defaultPatchType = "patch";
};

struct CellFaceMatchReport {
    Label reorientedCells = 0;   // cells whose loops had to be flipped (some or all)
    Label unorientableCells = 0; // cells whose loops do not form a closed two-manifold surface
    Label overSharedFaces = 0;   // face keys met more than twice (left as boundary faces)
    Label unmatchedLabels = 0;   // labelled faces that are not boundary faces of any cell
    Label defaultPatchFaces = 0; // boundary faces put into the default patch
};

// Builds the mesh; `points` are moved in. Throws std::invalid_argument for vertex ids out of range
// or loops with fewer than 3 vertices, naming the cell.
PolyMesh matchCellFaces(std::vector<Vec3> points, const CellFaceLoops& cells,
                        const BoundaryFaceLabels* labels = nullptr,
                        const CellFaceMatchOptions& options = {},
                        CellFaceMatchReport* report = nullptr);

} // namespace tsfsl
