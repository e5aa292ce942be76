// A tetrahedral mesh prepared for the classic tetrahedral ray caster, the baseline TSFSL is
// compared with (TetTraversal.hpp, TetRenderer.hpp): the points in double relative to a local
// origin (the centre of the bounds, so that a mesh far from the world origin keeps its precision,
// as the TSFSL renderer keeps its per brick), four point ids per tet, the four neighbours of each
// tet found by matching the tets' sorted face triples, and an Embree BVH over the boundary
// triangles for the ray setup: where a ray enters the mesh, and re-enters a non-convex or
// disconnected one. Plain data in, so that render/ stays off the mesh model.
#pragma once

#include "tsfsl/formats/TsfslFormat.hpp"
#include "tsfsl/math/Vec3.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace tsfsl::render {

// A scalar field on the tets: one value per tet (Cell) or per point (Point).
struct TetField {
    std::string name;
    format::Centring centring = format::Centring::Point;
    std::vector<float> values;
};

// Tests one boundary face for TetScene::nearestBoundaryFace (the traversal's exact crossing test;
// the BVH itself only culls by padded boxes).
class BoundaryFaceTest {
public:
    // Whether the ray crosses boundary face `face` (4 * tet + k: the face of tet opposite its
    // vertex k) as the test wants it at a t below `tBest`; if so, sets tBest to that t.
    virtual bool cross(std::uint32_t face, double& tBest) = 0;

protected:
    ~BoundaryFaceTest() = default;
};

class TetScene {
public:
    static constexpr std::uint32_t kBoundary = 0xFFFFFFFFu; // the neighbour across a boundary face
    // The face opposite each vertex k as local vertex indices, wound so that its right-hand normal
    // points out of a positively oriented tet.
    static constexpr std::uint8_t kFaceVertices[4][3] = {
        {1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

    // Each tet positively oriented, det(b - a, c - a, d - a) > 0 (the caller's promise; nothing
    // here rounds an orientation). Builds the neighbours and the BVH in parallel (oneTBB). Throws
    // std::invalid_argument for a non-finite point, a point id out of range or repeated within a
    // tet, a face shared by more than two tets or by two on the same side of it (named by tets),
    // and a field whose size is not the tet (Cell) or point (Point) count; std::length_error for
    // 2^30 tets or more.
    TetScene(std::span<const Vec3> points, std::span<const std::array<std::uint32_t, 4>> tets,
             std::vector<TetField> fields);
    ~TetScene();
    TetScene(const TetScene&) = delete;
    TetScene& operator=(const TetScene&) = delete;

    [[nodiscard]] std::size_t pointCount() const { return positions_.size() / 3; }
    [[nodiscard]] std::size_t tetCount() const { return tets_.size(); }
    [[nodiscard]] const std::array<std::uint32_t, 4>& tet(std::uint32_t t) const {
        return tets_[t];
    }
    // Neighbour k of tet t: the tet across the face opposite vertex k, or kBoundary.
    [[nodiscard]] const std::array<std::uint32_t, 4>& neighbours(std::uint32_t t) const {
        return neighbours_[t];
    }
    // The boundary faces, 4 * tet + k, in tet order.
    [[nodiscard]] std::span<const std::uint32_t> boundaryFaces() const { return boundary_; }

    // Positions relative to origin(): 3 doubles per point.
    [[nodiscard]] const double* localPosition(std::uint32_t v) const {
        return positions_.data() + 3 * std::size_t(v);
    }
    [[nodiscard]] Vec3 origin() const { return origin_; }
    [[nodiscard]] Vec3 local(const Vec3& world) const { return world - origin_; }
    // The bounds of the points (world), for framing the view; the diagonal: the length scale of
    // tolerances (1 for an empty or flat mesh).
    [[nodiscard]] Vec3 lo() const { return lo_; }
    [[nodiscard]] Vec3 hi() const { return hi_; }
    [[nodiscard]] double scale() const { return scale_; }

    [[nodiscard]] const std::vector<TetField>& fields() const { return fields_; }
    // The fields' names and centrings, as a .tsfsl lists them (the renderers' option checks).
    [[nodiscard]] std::span<const format::FieldInfo> fieldInfos() const { return fieldInfos_; }

    // Bytes held: points, tets, neighbours, fields, the boundary list and the BVH (estimated as
    // the TSFSL Scene estimates its own: boxes plus ~64 B per primitive).
    [[nodiscard]] std::size_t preparedBytes() const;
    // Bytes of the plain standard representation: 3 doubles per point, 4 point ids and 4
    // neighbour ids (uint32) per tet, 4 bytes per field value.
    [[nodiscard]] std::size_t standardBytes() const;

    // The ray setup's BVH query on the line o + t d (o relative to origin(), d the ray's unit
    // direction), t in [tLo, tHi] (tLo may be -infinity): offers `test` every boundary face whose
    // padded box the line meets within [tLo, tBest], tBest shrinking with each face it accepts.
    // True if it accepted one.
    bool nearestBoundaryFace(const Vec3& o, const Vec3& d, double tLo, double tHi,
                             BoundaryFaceTest& test) const;

private:
    struct Bvh; // the Embree scene (TetScene.cpp)

    std::vector<double> positions_;
    std::vector<std::array<std::uint32_t, 4>> tets_, neighbours_;
    std::vector<std::uint32_t> boundary_;
    std::vector<TetField> fields_;
    std::vector<format::FieldInfo> fieldInfos_;
    Vec3 origin_, lo_, hi_;
    double scale_ = 1;
    std::unique_ptr<Bvh> bvh_;
};

} // namespace tsfsl::render
