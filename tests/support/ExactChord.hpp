// ExactChord: the oracle of the numerical stability suite (test_render_hard_cases). For a line
// o + t d it computes the measure of {t : o + t d inside a closed triangle surface} exactly,
// independently of the renderer: every decision (which triangles the line crosses, in which
// order) is an exact sign, computed with CGAL (an interval kernel as filter, then a kernel over
// CGAL's exact number type Mpzf: exact sums and products of the input doubles), on the surface
// as doubles. (Epeck's lazy rationals give the same answers but allocate per number, which is
// 50 times slower under ASan; no division is needed, so Mpzf suffices.)
//
// Degenerate lines (through a vertex or along an edge of the surface, the classic leak) are
// resolved by symbolic perturbation: the line is moved to o + eps u + eps^2 w + eps^3 z for an
// infinitesimal eps and three fixed, linearly independent directions u, w, z. The side of an edge
// the perturbed line passes is the sign of the first nonzero coefficient of
//     det(d, a - o', b - o') = det(d, a - o, b - o) - eps det(d, u, b - a) - ... ,
// which is decided for every edge not parallel to d (and a triangle with an edge parallel to d is
// parallel to d: never crossed). A shared edge gets opposite signs in its two triangles, so the
// perturbed line, a real line, crosses the surface consistently; crossings are sorted by their
// exact ray parameter (of the unperturbed line: eps -> 0), and the chord is the total length of
// the parameter intervals with nonzero winding number. The perturbation changes nothing in the
// limit, except for a line lying in the plane of a surface triangle it touches: there the chord
// is ambiguous (inside or outside the face) and the result says so (`ambiguous`).
//
// The surfaces: `ofMesh`, a PolyMesh's boundary faces split into triangles exactly as the .tsfsl
// stores them (FaceTriangulation; fan centroids where the builder puts them), in double, so the
// renderer's surface differs only by the float32 rounding of stored positions; `ofBrick`, one
// stored brick's submesh boundary in brick-local float positions (for diagnosing failures).
#pragma once

#include "tsfsl/formats/TsfslFormat.hpp"
#include "tsfsl/math/Vec3.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace tsfsl::test {

struct Box3 {
    Vec3 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
            std::numeric_limits<double>::infinity()};
    Vec3 hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
            -std::numeric_limits<double>::infinity()};
    void add(const Vec3& p) { lo = min(lo, p), hi = max(hi, p); }
    void add(const Box3& b) { lo = min(lo, b.lo), hi = max(hi, b.hi); }
    [[nodiscard]] double diagonal() const { return norm(hi - lo); }
};

// Whether the line o + t d, t in [tMin, tMax], meets the box grown by `pad` on every side
// (slab test in double; conservative for pad above the round-off of the slab parameters).
[[nodiscard]] bool lineMeetsBox(const Box3& box, double pad, const Vec3& o, const Vec3& d,
                                double tMin, double tMax);

// A bounding volume hierarchy over boxes, for the lines-through-many-boxes queries of the
// oracle (candidate triangles) and of the step bound (cells a ray may visit).
class BoxTree {
public:
    BoxTree() = default;
    explicit BoxTree(std::vector<Box3> boxes);
    // Indices of the boxes (grown by pad) that the line meets, appended to out in no order.
    void onLine(const Vec3& o, const Vec3& d, double tMin, double tMax, double pad,
                std::vector<std::uint32_t>& out) const;
    [[nodiscard]] std::size_t size() const { return boxes_.size(); }
    [[nodiscard]] const Box3& box(std::size_t i) const { return boxes_[i]; }
    [[nodiscard]] Box3 bounds() const { return nodes_.empty() ? Box3{} : nodes_[0].box; }

private:
    struct Node {
        Box3 box;
        std::uint32_t first = 0, count = 0; // leaf: items [first, first + count)
        std::uint32_t left = 0, right = 0;  // inner (count == 0)
    };
    std::uint32_t build(std::uint32_t first, std::uint32_t count);
    std::vector<Box3> boxes_;
    std::vector<std::uint32_t> items_; // box indices in leaf order
    std::vector<Node> nodes_;
};

struct ChordResult {
    double length = 0;                         // |d| * measure{t in [tMin, tMax] : o + t d inside}
    std::vector<std::array<double, 2>> inside; // the inside parameter intervals, clipped, ascending
    bool ambiguous = false; // the line lies in the plane of a surface triangle and touches it
    int crossings = 0;      // surface crossings of the perturbed line (all t)
    int perturbed = 0;      // edge tests decided by the perturbation (line through an edge/vertex)
};

class ExactChord {
public:
    // A closed, consistently oriented triangle surface (either orientation).
    ExactChord(std::vector<Vec3> vertices, std::vector<std::array<std::uint32_t, 3>> triangles);

    // The boundary of the mesh's domain, triangulated as the .tsfsl file stores it.
    [[nodiscard]] static ExactChord ofMesh(const PolyMesh& mesh);
    // The boundary of one stored brick's submesh (its boundary faces: to outside the mesh and to
    // other bricks), in brick-local coordinates: the stored float positions.
    [[nodiscard]] static ExactChord ofBrick(const format::Brick& brick);

    // The chord of the line o + t d (d need not be unit; lengths are scaled by |d|) within
    // [tMin, tMax]. Thread-safe.
    [[nodiscard]] ChordResult chord(const Vec3& o, const Vec3& d,
                                    double tMin = -std::numeric_limits<double>::infinity(),
                                    double tMax = std::numeric_limits<double>::infinity()) const;

    [[nodiscard]] Box3 bounds() const { return bounds_; }
    [[nodiscard]] std::size_t triangleCount() const { return triangles_.size(); }
    [[nodiscard]] const std::vector<Vec3>& vertices() const { return vertices_; }
    [[nodiscard]] const std::vector<std::array<std::uint32_t, 3>>& triangles() const {
        return triangles_;
    }

private:
    std::vector<Vec3> vertices_;
    std::vector<std::array<std::uint32_t, 3>> triangles_;
    Box3 bounds_;
    double pad_ = 0; // box padding of the candidate search
    BoxTree tree_;
};

} // namespace tsfsl::test
