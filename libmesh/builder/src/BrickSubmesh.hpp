// Steps 1 and 2 of buildBrick (BrickBuilder.hpp): a brick's submesh, and its face sequences
// (§3.2.2) arranged per cell as the records and back links of §3.3 need them.
#pragma once

#include "tsfsl/builder/BrickBuilder.hpp"
#include "tsfsl/builder/FaceSequences.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace tsfsl::detail {

// The submesh's faces in order of first use by the brick's cells: local owner = a cell of the
// brick, local neighbour = the other cell if it is in the brick (else kNoCell: mesh boundary or
// another brick's cell).
struct BrickSubmesh {
    std::vector<Label> faceGlobal, owner, neighbour; // per local face
    std::vector<std::uint8_t> outsideBrick;          // the missing cell exists, in another brick
};

// Starts a new epoch of `s` and marks the brick's cells (with their local numbers) and faces in
// it; the later steps mark the brick's points in the same epoch.
BrickSubmesh gatherBrickSubmesh(const PolyMesh& mesh, const CellFaces& cellFaces,
                                std::span<const Label> cells, BrickScratch& s);

// Per local cell, in local face order: the faces of its sequence (those it lies in front of)
// and the faces it lies behind; the cycle of a cell runs through both (§3.3).
struct SequenceOrder {
    std::vector<Label> behind;          // per local face: the cell behind it, or kNoCell
    std::vector<Offset> seqOff, behOff; // per local cell: offsets into seqFaces, behFaces
    std::vector<Label> seqFaces, behFaces;
    std::vector<Label> behIndex; // per local face: its position in its behind cell's list
};

SequenceOrder orderSequences(const BrickSubmesh& sub, const FaceSequences& seq, Label nLocalCells);

} // namespace tsfsl::detail
