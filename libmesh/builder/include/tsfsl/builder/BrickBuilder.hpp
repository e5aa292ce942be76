// The brick stage of the TSFSL build (TsfslBuilder.hpp): the cells of one kD leaf in, the brick
// of the .tsfsl file out (paper §3.2–§3.3), and the exact size such a brick will have, which the
// kD split (KdBricking.hpp) asks for when it decides whether a node is a leaf.
//
// buildBrick runs these steps, each handing plain data to the next:
//  1. the submesh (BrickSubmesh.hpp): cells numbered locally, their faces with local owner and
//     neighbour; a face to a cell of another brick becomes a submesh boundary face;
//  2. the face sequences (FaceSequences.hpp, two-phase §3.2.2) and, per cell, its sequence and the
//     faces it lies behind (the back links of §3.3);
//  3. the layout: word addresses of the records in sequence order, local vertices (points in
//     order of first use, then one centroid per fan face);
//  4. the frame: box and origin on the PositionGrid, vertex positions as grid steps from it;
//  5. the records (FaceRecord.hpp) with their links, terminators and boundary faces;
//  6. the fields and their ranges.
#pragma once

#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/builder/KdBricking.hpp"
#include "tsfsl/builder/TsfslBuilder.hpp"
#include "tsfsl/formats/TsfslFormat.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace tsfsl {

// Per-thread marks for gathering a brick's cells, faces and points without clearing arrays of
// mesh size for every brick: an entry is valid when its stamp equals the current epoch. One per
// thread serves both measureBrick and buildBrick. Sixteen-bit stamps, and marks packed into 6
// bytes: these arrays are of mesh size on every thread (at 10 M cells, 0.6 GB a thread instead
// of 0.9); the arrays are cleared once every 65,535 epochs.
struct BrickScratch {
    struct [[gnu::packed]] Mark {
        Label local = 0; // the brick-local index, valid when stamp == epoch
        std::uint16_t stamp = 0;
    };
    std::vector<Mark> cells, points;
    std::vector<std::uint16_t> faces; // stamps only
    std::uint16_t epoch = 0;

    // A new epoch (sized for `mesh` on first use): nothing is marked.
    void begin(const PolyMesh& mesh);
};

// Everything the brick stage reads, computed once for the mesh by the earlier stages.
struct BrickTables {
    const PolyMesh& mesh;
    const CellFaces& cellFaces;
    const FaceTriangulation& tri;
    std::span<const std::uint32_t> recordWords; // per face (FaceRecordSizes::words)
    const std::vector<TsfslFieldSource>& fields;
    int indexBits = 16;
    const std::vector<Label>* inputCell = nullptr; // renumbered cell -> the input's cell id
    // Every stored position and brick origin lies on this one grid, so a vertex shared by two
    // bricks comes back as the same double in both (without it the renderer saw cracks).
    PositionGrid grid;
};

struct BrickStats {
    std::int64_t faces = 0, internalFaces = 0, words = 0, repaired = 0, longestChain = 0;
};

// The size buildBrick gives a brick of `cells`: its vertices and words. The faces and points
// its cells share count once, so this is not a sum of per-cell figures (CellSizes only
// estimates it). Thread-safe for distinct scratches.
BrickSize measureBrick(const BrickTables& t, std::span<const Label> cells, BrickScratch& s);

// Brick `b` of `kd`. Throws std::runtime_error when it needs more words than 24-bit links
// address, a field value is not finite, or its face sequences cannot be made (FaceSequences.hpp).
format::Brick buildBrick(const BrickTables& t, const KdBricks& kd, std::size_t b, BrickScratch& s,
                         BrickStats& stats);

} // namespace tsfsl
