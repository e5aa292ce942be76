// Two-phase face sequence generation (paper §3.2.2).
//
// Every face is assigned to the sequence of one of its cells, the cell it will face toward (its
// stored orientation puts that cell in front). Phase 1 visits the faces in order and gives each
// to the adjacent cell whose sequence is shorter so far; outside the (sub)mesh counts as
// infinitely long, so a boundary face always faces into the domain. Ties go to the neighbour
// (the cell the face's normal already points into), so such a face keeps its orientation.
// Phase 2 removes the empty sequences phase 1 may leave: for an empty cell c_i it picks, among the
// neighbours c_j reached through a face not flagged as used, the one with the most faces, moves
// that face from s_j to s_i and flags it used; while this leaves n_j = 0 it repeats from c_j;
// then all used flags are cleared. Each chain removes one empty sequence.
// Where the paper leaves a choice: faces are visited in index order; empty cells are repaired in
// increasing cell order; among neighbours with equally many faces the face of lowest index wins.
// A chain never re-enters a cell, so it moves at most nCells - 1 faces, and it cannot get stuck
// unless it reaches a cell with a single face: with two or more faces per cell (any mesh) phase 2
// always succeeds. It is greedy, as in the paper, and does not back out of a dead end.
// Phase 1 leaves a cell empty exactly when all its faces are internal faces it owns (a neighbour
// with n = 0 always gets the face) and each comes while its other cell is still empty. With
// OpenFOAM's orientation (owner < neighbour) that needs a cell numbered below all its neighbours
// and with no boundary face, in any face order; reoriented faces make it possible but rare.
//
// Result: exactly one non-empty sequence per cell, each face in exactly one sequence.
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <span>
#include <stdexcept>
#include <vector>

namespace tsfsl {

struct FaceSequences {
    std::vector<Label> frontCell; // per face: the cell whose sequence holds it
    Label repairedCells = 0;      // empty sequences after phase 1 (each repaired by one chain)
    Label longestChain = 0;       // most faces moved by one phase-2 chain
};

// owner[f] in [0, nCells); neighbour[f] in [0, nCells) or kNoCell (boundary of the (sub)mesh),
// never equal to owner[f]. In a submesh a face to a cell outside is given as a boundary face of
// the cell inside (owner = that cell, neighbour = kNoCell).
// Throws std::invalid_argument for mismatched sizes or labels out of range (naming the face), and
// std::runtime_error when a cell has no face or phase 2 cannot fill a sequence (a cell all of
// whose faces are needed elsewhere), naming the cell. Single-threaded: the caller runs bricks in
// parallel.
FaceSequences buildFaceSequences(Label nCells, std::span<const Label> owner,
                                 std::span<const Label> neighbour);

} // namespace tsfsl
