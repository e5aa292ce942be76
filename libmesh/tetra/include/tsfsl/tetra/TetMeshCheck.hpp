// Proof that a tetrahedralisation is right, with exact predicates (CGAL's
// Exact_predicates_inexact_constructions_kernel): every tet positively oriented, every triangle
// inside the mesh shared by exactly two tets, the triangles on the boundary exactly the boundary
// faces' triangles (as FaceTriangulation splits them), and the tets' volumes summing to the
// volume the triangulated boundary encloses.
#pragma once

#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"
#include "tsfsl/tetra/TetMesh.hpp"

#include <cstdint>
#include <vector>

namespace tsfsl {

struct TetMeshCheck {
    std::int64_t negativeTets = 0, flatTets = 0; // exact orientation < 0, == 0
    // Triangles in more than two tets, in two tets on the same side (overlap), or in one tet but
    // not on the boundary: the result does not conform.
    std::int64_t nonConformingTriangles = 0;
    // Boundary-face triangles in no tet, and single-tet triangles that are no boundary triangle.
    std::int64_t missingBoundaryTriangles = 0, extraBoundaryTriangles = 0;
    double tetVolume = 0; // the sum of the tets' volumes
    // The sum of their absolute volumes: above tetVolume where tets overlap (negative tets of a
    // cell not star-shaped from its centre cancel in tetVolume, not here), the measure of the
    // +12% VTK's triangle filter gives on such cells.
    double absoluteTetVolume = 0;
    double enclosedVolume = 0;   // the volume the triangulated boundary encloses
    std::vector<Label> badCells; // cells with a negative or flat tet, ascending, each once

    [[nodiscard]] double volumeError() const; // |tetVolume - enclosedVolume| / enclosedVolume
    // (absoluteTetVolume - enclosedVolume) / enclosedVolume: 0 for a valid tetrahedralisation
    [[nodiscard]] double overlapError() const;
    [[nodiscard]] bool exact(double volumeTolerance = 1e-12) const;
};

// `tets` made from `mesh`, its boundary split as `triangulation` splits it, the fan faces'
// centroids at the points TetMesh holds for them (fanCentroid(face): the point id, or -1 for a
// face without one).
[[nodiscard]] TetMeshCheck checkTetMesh(const PolyMesh& mesh,
                                        const FaceTriangulation& triangulation, const TetMesh& tets,
                                        std::span<const Label> fanCentroid);

// The cells with a tet that is not positive (exact orientation), ascending: checkTetMesh's
// badCells without the rest of the check (parallel).
[[nodiscard]] std::vector<Label> cellsWithBadTets(const TetMesh& tets);

// Whether the cell's triangulated boundary (its faces split as `triangulation` says) intersects
// itself: two of its triangles that share no point meet (CGAL's exact do_intersect). Such a cell
// has no tetrahedralisation with that boundary; TetGen refuses it. (Triangles that share a point
// are not tested, so a fold at a shared vertex or edge goes unseen: false does not prove the
// boundary is simple.)
[[nodiscard]] bool cellBoundaryIntersectsItself(const PolyMesh& mesh,
                                                const FaceTriangulation& triangulation,
                                                std::span<const Label> fanCentroid,
                                                const TetMesh& tets, const CellFaces& cellFaces,
                                                Label cell);

// The point id of each face's fan centroid in a centroid tetrahedralisation (-1: no fan).
[[nodiscard]] std::vector<Label> fanCentroidIds(const PolyMesh& mesh,
                                                const FaceTriangulation& triangulation);

} // namespace tsfsl
