// The three tetrahedralisations of issue 14 behind one call, each proved by checkTetMesh:
//  centroid  the papers' equivalent tets (CentroidTetrahedralization.hpp), TetGen for the cells
//            that are not star-shaped from their centre;
//  minimal   the fewest tets for standard shapes (MinimalTetrahedralization.hpp), the cell centre
//            where the lowest-id cone fails, TetGen where that fails too;
//  tetgen    TetGen for every cell's triangulated boundary (TetgenCells.hpp); a cell it refuses
//            keeps its centroid tets.
// Points TetGen leaves unused (the centres of the cells it re-made) are removed.
#pragma once

#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"
#include "tsfsl/tetra/TetMesh.hpp"
#include "tsfsl/tetra/TetMeshCheck.hpp"

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

namespace tsfsl {

enum class TetScheme : std::uint8_t { Centroid, Minimal, Tetgen };
[[nodiscard]] std::string_view tetSchemeName(TetScheme s);
[[nodiscard]] std::optional<TetScheme> parseTetScheme(std::string_view name);

struct Tetrahedralization {
    TetMesh tets;
    FaceTriangulation triangulation; // how the faces are split: the tets' boundary
    std::vector<Label> fanCentroid;  // per face: its fan centroid's point id in tets, or -1
    std::vector<Label> centredCells; // minimal: the cells coned from their centre
    std::vector<Label> tetgenCells;  // the cells TetGen made
    std::vector<Label> refusedCells; // the cells TetGen could not take (their tets are not exact)
    // those of them whose triangulated boundary intersects itself (cellBoundaryIntersectsItself)
    std::vector<Label> selfIntersectingCells;
    TetMeshCheck check; // of `tets` (when asked for)
    double seconds = 0, checkSeconds = 0;
};

// Requires a mesh with valid labels (checkMesh's index checks clean). TetrahedralizationError
// (TetgenCells.hpp) where TetGen returns what it must not.
[[nodiscard]] Tetrahedralization tetrahedralize(const PolyMesh& mesh, TetScheme scheme,
                                                bool check = true);

} // namespace tsfsl
