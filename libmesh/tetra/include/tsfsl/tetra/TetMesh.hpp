// A tetrahedral mesh made from a polyhedral one (the baselines of issue 14): the points (the
// mesh's, then the points a scheme adds: face centroids, cell centroids), four point ids per
// tetrahedron, positively oriented (det(b - a, c - a, d - a) > 0), and the cell each came from,
// so that cell fields go with the tets.
#pragma once

#include "tsfsl/math/Vec3.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <array>
#include <vector>

namespace tsfsl {

struct TetMesh {
    std::vector<Vec3> points;
    std::vector<std::array<Label, 4>> tets;
    std::vector<Label> tetCell; // per tet: the source mesh's cell
    Label nSourcePoints = 0;    // points [0, nSourcePoints) are the source mesh's

    [[nodiscard]] std::size_t size() const { return tets.size(); }
};

} // namespace tsfsl
