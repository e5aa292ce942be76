// The ray setup's acceleration structure (paper §4.2): an Embree BVH over one brick's submesh
// boundary faces, each face one user-defined primitive whose intersection is our own watertight
// face test (RayFaceIntersection.hpp). Embree only culls by bounding boxes (padded for its float
// arithmetic); every hit it reports was decided in double by the same code the traversal uses, so
// the setup and the walk agree exactly on which face a ray enters by.
#pragma once

#include "RayFaceIntersection.hpp"
#include "tsfsl/render/BrickTraversal.hpp"

#include <cstdint>
#include <embree3/rtcore.h>
#include <span>
#include <vector>

namespace tsfsl::render {

struct BoundaryIndex {
    RTCScene scene = nullptr;
    std::vector<std::uint32_t> faces; // header addresses, one per primitive
    std::vector<float> bounds;        // 6 per primitive: lo xyz, hi xyz (padded, brick-local)
    detail::BrickArrays arrays;
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0}; // bounds of all boundary faces (local)

    BoundaryIndex() = default;
    BoundaryIndex(const BoundaryIndex&) = delete;
    BoundaryIndex& operator=(const BoundaryIndex&) = delete;
    ~BoundaryIndex();
};

// Builds the index over `faces` of a brick (arrays must stay valid); `pad` is added to every box.
void buildBoundaryIndex(BoundaryIndex& index, const detail::BrickArrays& arrays,
                        std::span<const std::uint32_t> faces, double pad);

// The first face of the index the ray enters the submesh by (a crossing with the face's normal
// along the ray: into the cell in front) at t in [tMin, tMax]; the faces in `exclude` count only
// where they are crossed beyond excludeBefore. False if there is none.
bool firstEntry(const BoundaryIndex& index, const detail::RayFrame& ray, double tMin, double tMax,
                std::span<const std::uint32_t> exclude, double excludeBefore, FaceHit& hit);

// The first crossing of a face of the mesh boundary (a back link outside the mesh, not merely
// outside the brick) at t in [tMin, tMax], either way: `entering` when the ray goes into the
// face's cell. The faces in `exclude` are skipped. False if there is none.
bool nextMeshBoundaryCrossing(const BoundaryIndex& index, const detail::RayFrame& ray, double tMin,
                              double tMax, std::span<const std::uint32_t> exclude, FaceHit& hit,
                              bool& entering);

namespace detail {
// The mesh boundary crossings of brick `brickIndex` in [tb0, tb1] (within rounding, as the walk
// reports them), in ray order, from its BVH: for a brick whose volume is not walked. A crossing
// through an edge or a vertex of several faces is reported once. False when the visitor asked to
// stop.
bool boundaryCrossings(const PreparedBrick& pb, std::uint32_t brickIndex,
                       const detail::RayFrame& ray, double tb0, double tb1,
                       const BoundaryVisitor& onBoundary);
} // namespace detail

} // namespace tsfsl::render
