// extrudeOneCellThick: a 2D mesh of edges (Fluent's 2D face records) made a volume mesh one cell
// thick in z, as fluentMeshToFoam -2D DEPTH does. A mesh operation, not parsing: the Fluent
// reader hands over what it read. Internal to converters/.
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

namespace tsfsl::detail {

// Edges a-b with the cell on their left (seen from +z) and the one on their right, 1-based with
// 0 for none: the convention of Fluent's c0 and c1.
struct EdgeMesh2D {
    std::span<const Vec3> points;        // z is ignored
    std::span<const Label> edgeVertices; // a, b for each edge
    std::span<const Label> left, right;  // per edge
    std::span<const Label> edgePatch;    // per edge: its patch where it is on the boundary
    std::int64_t nCells = 0;
};

// A 2D cell whose edges do not chain into one closed loop (so it has no front and back face).
class OpenCellLoop : public std::runtime_error {
public:
    OpenCellLoop(std::int64_t cell, std::size_t edges)
        : std::runtime_error("open cell loop"), cell(cell), edges(edges) {}
    std::int64_t cell; // 0-based
    std::size_t edges; // how many the cell has
};

// The file's points become the front plane z = +depth/2, their copies the back plane
// z = -depth/2. Edge a-b becomes the quad (a, b, b', a'), whose right-hand normal points into its
// left cell like that of any 3D face record; each cell gets a front and a back face in a patch
// "frontAndBackPlanes" (type empty) appended to `patches`. The result's points and faces must fit
// 32-bit labels (2 * points, edges + 2 * cells), which the caller checks. Faces come out in
// OpenFOAM's order. Throws OpenCellLoop.
PolyMesh extrudeOneCellThick(const EdgeMesh2D& in, double depth, std::vector<Patch> patches);

} // namespace tsfsl::detail
