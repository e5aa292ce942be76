// A .tsfsl file prepared for ray casting (paper §4): per brick, the vertex positions widened to
// double (still relative to the brick origin: the float32 storage keeps its precision relative to
// the brick, not to the world origin, see formats/tsfsl-format.md "Precision"), the traversal
// walker, and an Embree BVH over the submesh boundary faces, which the ray setup (§4.2) queries
// for the face where a ray enters the brick's submesh.
#pragma once

#include "tsfsl/formats/TsfslFormat.hpp"
#include "tsfsl/formats/TsfslTraversal.hpp"
#include "tsfsl/math/Vec3.hpp"

#include <cstddef>
#include <memory>
#include <vector>

namespace tsfsl::render {

struct BoundaryIndex; // the Embree scene of a brick's boundary faces (Scene.cpp)

struct PreparedBrick {
    const format::Brick* brick = nullptr;
    format::BrickWalker walker;
    std::vector<double> positions; // 3 * nVertices, the stored floats, brick-local
    Vec3 origin;                   // world = origin + local
    Vec3 lo, hi;                   // the brick's box (world)
    double scale = 1;              // the box's diagonal: the length scale of tolerances
    std::unique_ptr<BoundaryIndex> boundary;

    explicit PreparedBrick(const format::Brick& b);
    PreparedBrick(PreparedBrick&&) noexcept;
    ~PreparedBrick();
    [[nodiscard]] Vec3 local(const Vec3& world) const { return world - origin; }
    [[nodiscard]] Vec3 position(std::uint32_t v) const {
        return {positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]};
    }
};

class Scene {
public:
    // Keeps a reference to `file` (which must outlive the scene); prepares the bricks in
    // parallel (oneTBB).
    explicit Scene(const format::TsfslFile& file);
    ~Scene();
    Scene(const Scene&) = delete;
    Scene& operator=(const Scene&) = delete;

    [[nodiscard]] const format::TsfslFile& file() const { return *file_; }
    [[nodiscard]] std::size_t brickCount() const { return bricks_.size(); }
    [[nodiscard]] const PreparedBrick& brick(std::size_t i) const { return bricks_[i]; }
    // The bounds of the mesh's vertices (world), for framing the view.
    [[nodiscard]] Vec3 lo() const { return lo_; }
    [[nodiscard]] Vec3 hi() const { return hi_; }
    // The upper corner of the union of the brick boxes (the kD tree's root box).
    [[nodiscard]] Vec3 boxTop() const { return boxTop_; }
    // The box of kD node n: the union of the boxes of the bricks beneath it (traceRay skips a
    // subtree whose box the ray misses).
    [[nodiscard]] const Vec3& nodeLo(std::size_t n) const { return nodeLo_[n]; }
    [[nodiscard]] const Vec3& nodeHi(std::size_t n) const { return nodeHi_[n]; }
    // Bytes held by the prepared data (positions, BVHs), not counting the file itself.
    [[nodiscard]] std::size_t preparedBytes() const { return preparedBytes_; }

private:
    const format::TsfslFile* file_;
    std::vector<PreparedBrick> bricks_;
    Vec3 lo_, hi_, boxTop_;
    std::vector<Vec3> nodeLo_, nodeHi_;
    std::size_t preparedBytes_ = 0;
};

} // namespace tsfsl::render
