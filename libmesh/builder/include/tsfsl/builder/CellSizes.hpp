// The sizes the kD split needs (paper §3.3, §4.1), two stages of the TSFSL build
// (TsfslBuilder.hpp) between the face triangulation and the kD tree:
//  * measureFaceRecords: per face, the words of its TSFSL record (header + geometry), which the
//    brick builder lays out and measureBrick adds up; with the report's per-face counts.
//  * measureCells: per cell, its bounding box and its vertex weight, the additive estimate of the
//    vertices it adds to a brick that buildKdBricks sums over a node's cells.
#pragma once

#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <cstdint>
#include <vector>

namespace tsfsl {

struct FaceRecordSizes {
    std::vector<std::uint32_t> words;      // per face: 1 header word + its geometry words
    std::int64_t equivalentTetrahedra = 0; // §5.2: 2 per sub-triangle of an internal face, else 1
    std::int64_t faceVertexRefs = 0;       // sum of face sizes (the standard representation's)
};

// `counted`: the faces the sums count, 1 per face (null: every face). Throws std::runtime_error
// for a face of fewer than 3 or more than 65,535 vertices (naming it).
FaceRecordSizes measureFaceRecords(const PolyMesh& mesh, const FaceTriangulation& tri,
                                   int indexBits,
                                   const std::vector<std::uint8_t>* counted = nullptr);

struct CellSizes {
    std::vector<BoundingBox> boxes; // per cell: the box of its vertices
    // Per cell: its share of the vertices of any brick holding it. A face-vertex reference of a
    // point used by r cell-sides counts 1/r, a fan centroid 1/(cells of its face); summed over all
    // cells this is the vertex count of the whole mesh as one brick.
    std::vector<double> vertexWeight;
};

CellSizes measureCells(const PolyMesh& mesh, const CellFaces& cellFaces,
                       const FaceTriangulation& tri);

} // namespace tsfsl
