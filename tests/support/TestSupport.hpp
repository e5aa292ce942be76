// Small helpers shared by the tests: building meshes face by face, a patch's area (scratch
// directories: ScratchDir.hpp, included here for the tests that use both).
#pragma once

#include "ScratchDir.hpp"
#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <vector>

namespace tsfsl::test {

// Appends one face to a mesh under construction.
inline void addFace(PolyMesh& m, const std::vector<Label>& verts, Label own, Label nei) {
    m.faceVertices.insert(m.faceVertices.end(), verts.begin(), verts.end());
    m.faceOffsets.push_back(static_cast<Offset>(m.faceVertices.size()));
    m.owner.push_back(own);
    m.neighbour.push_back(nei);
}

// A one-cell mesh whose faces are all boundary faces owned by cell 0, taken as given.
inline PolyMesh singleCell(std::vector<Vec3> points, const std::vector<std::vector<Label>>& faces) {
    PolyMesh m;
    m.points = std::move(points);
    for (const auto& f : faces)
        addFace(m, f, 0, kNoCell);
    m.nCells = 1;
    m.patches.push_back({"walls", "wall", 0, m.nFaces()});
    return m;
}

// The summed areas of a patch's faces (faceGeometry's vector areas, their lengths).
inline double patchArea(const PolyMesh& m, const Patch& p) {
    double a = 0;
    for (Label f = p.start; f < p.start + p.size; ++f)
        a += norm(faceGeometry(m.points, m.face(f)).area);
    return a;
}

} // namespace tsfsl::test
