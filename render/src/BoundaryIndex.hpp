// The ray setup's acceleration structure (paper §4.2): an Embree BVH over one brick's submesh
// boundary faces, each face one user-defined primitive whose intersection is our own watertight
// face test (RayFaceIntersection.hpp). Embree only culls by bounding boxes (padded for its float
// arithmetic); every hit it reports was decided in double by the same code the traversal uses, so
// the setup and the walk agree exactly on which face a ray enters by.
#pragma once

#include "RayFaceIntersection.hpp"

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

} // namespace tsfsl::render
