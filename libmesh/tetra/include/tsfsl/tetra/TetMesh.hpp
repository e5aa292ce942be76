// A tetrahedral mesh made from a polyhedral one (the baselines of issue 14): the points (the
// mesh's, then the points a scheme adds: face centroids, cell centroids), four point ids per
// tetrahedron, positively oriented (det(b - a, c - a, d - a) > 0), the cell each came from, so
// that cell fields go with the tets, and where each added point comes from, so that point fields
// get values there (TetFields.hpp).
#pragma once

#include "tsfsl/math/Vec3.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace tsfsl {

// What an added point is: a fan face's centroid (the vertex mean, as the .tsfsl's), a cell's
// centre, or a point TetGen put inside a cell.
enum class AddedPointKind : std::uint8_t { FaceCentroid, CellCentre, CellInterior };
struct AddedPoint {
    AddedPointKind kind = AddedPointKind::FaceCentroid;
    Label of = 0; // the face (FaceCentroid) or the cell
};

struct TetMesh {
    std::vector<Vec3> points;
    std::vector<std::array<Label, 4>> tets;
    std::vector<Label> tetCell;    // per tet: the source mesh's cell
    Label nSourcePoints = 0;       // points [0, nSourcePoints) are the source mesh's
    std::vector<AddedPoint> added; // per point from nSourcePoints on

    // Appends an added point.
    Label addPoint(const Vec3& p, AddedPoint origin) {
        points.push_back(p);
        added.push_back(origin);
        return static_cast<Label>(points.size() - 1);
    }

    [[nodiscard]] std::size_t size() const { return tets.size(); }
};

} // namespace tsfsl
