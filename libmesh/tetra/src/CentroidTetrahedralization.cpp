#include "tsfsl/tetra/CentroidTetrahedralization.hpp"

#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/tetra/TetMeshCheck.hpp"

#include <utility>

namespace tsfsl {

std::vector<Label> fanCentroidIds(const PolyMesh& mesh, const FaceTriangulation& triangulation) {
    std::vector<Label> ids(static_cast<std::size_t>(mesh.nFaces()), -1);
    Label next = mesh.nPoints();
    for (Label f = 0; f < mesh.nFaces(); ++f) {
        const FaceSplit s = triangulation.split[static_cast<std::size_t>(f)];
        if (s == FaceSplit::Fan || s == FaceSplit::Unresolved)
            ids[static_cast<std::size_t>(f)] = next++;
    }
    return ids;
}

TetMesh centroidTetrahedralization(const PolyMesh& mesh, const FaceTriangulation& triangulation) {
    TetMesh out;
    out.nSourcePoints = mesh.nPoints();
    out.points = mesh.points;
    const std::vector<Label> fanIds = fanCentroidIds(mesh, triangulation);
    for (Label f = 0; f < mesh.nFaces(); ++f)
        if (fanIds[static_cast<std::size_t>(f)] >= 0)
            out.addPoint(faceFan(mesh.points, mesh.face(f)).centroid,
                         {AddedPointKind::FaceCentroid, f});
    const MeshGeometry geometry = computeMeshGeometry(mesh);
    const Label firstCentre = static_cast<Label>(out.points.size());
    for (Label c = 0; c < mesh.nCells; ++c)
        out.addPoint(geometry.cells[static_cast<std::size_t>(c)].centre,
                     {AddedPointKind::CellCentre, c});

    std::vector<std::array<Label, 3>> triangles;
    for (Label c = 0; c < mesh.nCells; ++c)
        for (const Label f : geometry.cellFaces.of(c)) {
            triangles.clear();
            appendFaceTriangles(mesh, triangulation, f, fanIds[static_cast<std::size_t>(f)],
                                triangles);
            // A face's triangles point out of its owner (OpenFOAM's area vector), so the owner's
            // tets take them reversed to be positive, the neighbour's as they are.
            const bool owned = mesh.owner[static_cast<std::size_t>(f)] == c;
            for (std::array<Label, 3> t : triangles) {
                if (owned) std::swap(t[1], t[2]);
                out.tets.push_back({t[0], t[1], t[2], firstCentre + c});
                out.tetCell.push_back(c);
            }
        }
    return out;
}

} // namespace tsfsl
