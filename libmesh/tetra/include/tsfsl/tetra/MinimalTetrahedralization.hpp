// The fewest tetrahedra for standard shapes, with diagonals chosen alike in neighbours by a rule on
// global point ids (Dompierre, Labbé, Vallet and Camarero, "How to subdivide pyramids, prisms and
// hexahedra into tetrahedra", IMR 1999):
//  * faces: a quad is split on the diagonal through its lowest point id, a polygon as a fan from
//    its lowest point id, where those triangles face the way the face does; other faces as the
//    .tsfsl splits them (the other diagonal, a centroid fan or a constrained triangulation). A
//    shared face sees the same ids from both sides, so neighbours agree and the result conforms;
//  * cells: coned from the cell's lowest point id v0, each of its face triangles that does not
//    touch v0 joined to v0. Every face through v0 is split through v0, so nothing is flat: a hex
//    gives 6 tets, a prism 3, a pyramid 2, a tet 1. A hex whose six diagonals meet in four points
//    (one of its two vertex classes) gives 5: the inner tet of those four and a corner tet at each
//    other vertex;
//  * a cell whose cone has a tet that is not positive (exact predicates: not star-shaped from v0,
//    a warped face) is coned from its centre as the centroid scheme does (one point added); the
//    cells for which that fails too are left for TetGen (TetgenCells.hpp).
#pragma once

#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"
#include "tsfsl/tetra/TetMesh.hpp"

#include <span>
#include <vector>

namespace tsfsl {

// The faces split by the lowest-id rule, starting from the .tsfsl's split `tsfsl`
// (triangulateFaces) for the faces the rule cannot take and for `keepTsfsl` (ascending): the
// faces of cells whose boundary the rule's split makes intersect itself (tetrahedralize() finds
// them: TetGen refuses such a cell, and the .tsfsl's split may not intersect).
[[nodiscard]] FaceTriangulation minimalFaceTriangulation(const PolyMesh& mesh,
                                                         const FaceTriangulation& tsfsl,
                                                         std::span<const Label> keepTsfsl = {});

struct MinimalTets {
    TetMesh tets;
    std::vector<Label> centredCells; // coned from their centre, ascending
    std::vector<Label> badCells;     // not positive from their centre either, ascending
};

// `triangulation` from minimalFaceTriangulation. Points: the mesh's, then one per remaining fan
// face (fanCentroidIds), then one per centred cell.
[[nodiscard]] MinimalTets minimalTetrahedralization(const PolyMesh& mesh,
                                                    const FaceTriangulation& triangulation);

} // namespace tsfsl
