#include "tsfsl/tetra/TetPolyMesh.hpp"

#include "tsfsl/mesh/CellFaceMatching.hpp"
#include "tsfsl/tetra/TetFields.hpp"

#include <stdexcept>
#include <string>

namespace tsfsl {

PolyMesh tetPolyMesh(const PolyMesh& mesh, const Tetrahedralization& t) {
    const TetMesh& tm = t.tets;
    CellFaceLoops cells;
    cells.cellFaceOffsets.reserve(tm.size() + 1);
    cells.loopOffsets.reserve(4 * tm.size() + 1);
    cells.loopVertices.reserve(12 * tm.size());
    for (const auto& q : tm.tets) {
        // out of the tet (positive: d sees (a, b, c) counter-clockwise from inside)
        const std::array<std::array<Label, 3>, 4> faces{
            {{q[0], q[2], q[1]}, {q[0], q[1], q[3]}, {q[1], q[2], q[3]}, {q[0], q[3], q[2]}}};
        for (const auto& f : faces)
            cells.addLoop(f);
        cells.endCell();
    }
    BoundaryFaceLabels labels;
    std::vector<std::array<Label, 3>> triangles;
    for (std::size_t p = 0; p < mesh.patches.size(); ++p) {
        const Patch& patch = mesh.patches[p];
        labels.patches.push_back({patch.name, patch.type, 0, 0, patch.entries});
        for (Label f = patch.start; f < patch.start + patch.size; ++f) {
            triangles.clear();
            appendFaceTriangles(mesh, t.triangulation, f, t.fanCentroid[std::size_t(f)], triangles);
            for (const auto& tri : triangles) {
                labels.faceVertices.insert(labels.faceVertices.end(), tri.begin(), tri.end());
                labels.faceOffsets.push_back(static_cast<Offset>(labels.faceVertices.size()));
                labels.facePatch.push_back(static_cast<Label>(p));
            }
        }
    }
    CellFaceMatchOptions options;
    options.orientCells = false; // positive by construction, and proved
    CellFaceMatchReport report;
    PolyMesh out = matchCellFaces(tm.points, cells, &labels, options, &report);
    if (report.overSharedFaces > 0 || report.unmatchedLabels > 0)
        throw std::invalid_argument(
            "the tets do not form a mesh: " + std::to_string(report.overSharedFaces) +
            " triangles in more than two tets, " + std::to_string(report.unmatchedLabels) +
            " boundary triangles that are no tet's boundary");
    for (const Field& f : mesh.fields)
        out.fields.push_back(tetField(mesh, t.triangulation, t.fanCentroid, tm, f));
    return out;
}

} // namespace tsfsl
