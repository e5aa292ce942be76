// Small helpers shared by the tests: building meshes face by face, and scratch directories.
#pragma once

#include "ScratchDir.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <algorithm>
#include <filesystem>
#include <string>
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

// The names in a directory, sorted (to show what a tool left behind).
inline std::vector<std::string> fileNames(const std::filesystem::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

} // namespace tsfsl::test
