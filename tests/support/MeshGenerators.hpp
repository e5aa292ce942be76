// Generated meshes for tests, benchmarks and the demo. Each generator returns a mesh in OpenFOAM
// order (internal faces in upper-triangular order, boundary faces grouped by patch), faces
// oriented out of their owner.
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <cstdint>
#include <span>
#include <string>

namespace tsfsl {

struct HexBoxOptions {
    int nx = 4, ny = 4, nz = 4;
    Vec3 lo{0, 0, 0}, hi{1, 1, 1};
    // Random displacement of interior points, as a fraction of the cell size (0 = regular grid):
    // each coordinate moves by up to jitter * (smallest cell edge). Boundary points move only
    // within their boundary plane, so the domain stays the box. Must be in [0, 0.5); up to 0.25
    // every cell stays valid (positive pyramids, flatness > 0.8).
    double jitter = 0;
    std::uint64_t seed = 1;
};

// A structured hexahedral box with six patches xMin, xMax, yMin, yMax, zMin, zMax (type "patch"),
// a cell-centred scalar field "cellId" and a point-centred vector field "position".
// Points and cells are numbered x fastest, then y, then z (blockMesh order). The same options
// give the same mesh on every platform. Throws std::invalid_argument for bad options and
// std::length_error for meshes beyond 32-bit labels.
PolyMesh makeHexBox(const HexBoxOptions& options);

// Replaces each listed face by a fan of triangles about a new point at its vertex centroid, so
// the cells on both sides become general polyhedra (as refinement's split faces make them).
// Face order, orientation and patches are kept (a split face's triangles take its place);
// point fields get the average of the face's vertices at each new point. Throws
// std::invalid_argument for a face id out of range.
PolyMesh splitFacesIntoFans(const PolyMesh& mesh, std::span<const Label> faces);

} // namespace tsfsl

namespace tsfsl {

// The submesh of the cells with keep[c] != 0 (cells and points renumbered in order, unused points
// dropped). A face between a kept and a removed cell becomes a boundary face of the new patch
// `cutPatch` (type patch), oriented out of the kept cell: removing cells from a box gives
// concave domains. Cell and point fields are carried over. Throws std::invalid_argument if
// keep.size() != nCells.
PolyMesh extractCells(const PolyMesh& mesh, std::span<const std::uint8_t> keep,
                      const std::string& cutPatch = "cut");

// Both meshes in one (b's cells and points after a's): two disconnected solids when their boxes
// do not touch. Patches of b are appended with their names prefixed by `bPrefix`; fields present in
// both (same name, centring, components) are kept.
PolyMesh mergeMeshes(const PolyMesh& a, const PolyMesh& b, const std::string& bPrefix = "b_");

// Merges cells: old cell c becomes cell cellMap[c] in [0, nNewCells); faces between two old
// cells of the same new cell disappear. Merging an L of hexahedra gives non-convex cells (with
// several faces shared by the same two cells, as OpenFOAM allows). Cell fields are dropped,
// point fields kept. Throws std::invalid_argument for a map out of range or a new cell without
// any old cell.
PolyMesh agglomerateCells(const PolyMesh& mesh, std::span<const Label> cellMap, Label nNewCells);

} // namespace tsfsl
