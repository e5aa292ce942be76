#include "tsfsl/mesh/MeshStats.hpp"

#include <algorithm>
#include <limits>
#include <tbb/parallel_for.h>
#include <vector>

namespace tsfsl {

MeshStats computeMeshStats(const PolyMesh& mesh, const CellFaces& cellFaces,
                           std::span<const CellGeometry> cellGeom) {
    MeshStats s;
    s.cells = mesh.nCells;
    s.faces = mesh.nFaces();
    s.internalFaces = mesh.nInternalFaces;
    s.boundaryFaces = mesh.nBoundaryFaces();
    s.points = mesh.nPoints();
    s.bounds = boundingBox(mesh.points);

    // Classify once (in parallel); the shape counts and the polyhedra breakdown share the result.
    std::vector<CellShape> shapes(static_cast<std::size_t>(mesh.nCells));
    tbb::parallel_for(tbb::blocked_range<Label>(0, mesh.nCells, 4096), [&](const auto& r) {
        for (Label c = r.begin(); c != r.end(); ++c)
            shapes[static_cast<std::size_t>(c)] = classifyCell(mesh, cellFaces, c);
    });

    if (mesh.nCells > 0) {
        s.minFacesPerCell = std::numeric_limits<int>::max();
        std::int64_t totalFaces = 0;
        for (Label c = 0; c < mesh.nCells; ++c) {
            const int n = cellFaces.count(c);
            s.minFacesPerCell = std::min(s.minFacesPerCell, n);
            s.maxFacesPerCell = std::max(s.maxFacesPerCell, n);
            totalFaces += n;
            const CellShape shape = shapes[static_cast<std::size_t>(c)];
            ++s.cellShapes[static_cast<std::size_t>(shape)];
            if (shape == CellShape::Polyhedron) ++s.polyhedraByFaceCount[n];
        }
        s.meanFacesPerCell = static_cast<double>(totalFaces) / static_cast<double>(mesh.nCells);
    }
    if (mesh.nFaces() > 0) {
        s.minVerticesPerFace = std::numeric_limits<int>::max();
        for (Label f = 0; f < mesh.nFaces(); ++f) {
            s.minVerticesPerFace = std::min(s.minVerticesPerFace, mesh.faceSize(f));
            s.maxVerticesPerFace = std::max(s.maxVerticesPerFace, mesh.faceSize(f));
        }
    }
    for (const CellGeometry& g : cellGeom)
        s.totalVolume += g.volume;
    return s;
}

} // namespace tsfsl
