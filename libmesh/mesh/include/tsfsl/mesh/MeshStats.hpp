// MeshStats: the figures `tsfsl-stats` reports, computed once from a mesh.
#pragma once

#include "tsfsl/mesh/CellShape.hpp"
#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <array>
#include <cstdint>
#include <map>

namespace tsfsl {

struct MeshStats {
    std::int64_t cells = 0, faces = 0, internalFaces = 0, boundaryFaces = 0, points = 0;
    std::array<std::int64_t, kCellShapeCount> cellShapes{};
    std::map<int, std::int64_t> polyhedraByFaceCount; // faces per cell -> polyhedra with that many
    int minFacesPerCell = 0, maxFacesPerCell = 0;
    double meanFacesPerCell = 0;
    int minVerticesPerFace = 0, maxVerticesPerFace = 0;
    double totalVolume = 0;
    BoundingBox bounds;
};

// Requires a mesh whose labels are in range (checkMesh's indexRange finding has count 0).
MeshStats computeMeshStats(const PolyMesh& mesh, const CellFaces& cellFaces,
                           std::span<const CellGeometry> cellGeom);

} // namespace tsfsl
