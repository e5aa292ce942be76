// The classic tetrahedral ray traversal, the baseline TSFSL is compared with: the ray setup finds
// the boundary face a ray enters the mesh by (TetScene's BVH), the walk steps from tet to tet
// through the neighbour array, leaving each tet by the face its exit test picks (Marmitt and
// Slusallek, "Fast ray traversal of tetrahedral and hexahedral meshes for direct volume
// rendering", EuroVis 2006), and on leaving the mesh asks the BVH for the next entry (non-convex
// and disconnected domains). The exit test is topological, so no ray is lost and no tet visited
// twice (TetTraversal.cpp says how).
#pragma once

#include "tsfsl/render/Camera.hpp"
#include "tsfsl/render/TetScene.hpp"

#include <array>
#include <cstdint>
#include <functional>

namespace tsfsl::render {

// One tet crossed by a ray, within [ray.tMin, ray.tMax]: t0 < t1, and the barycentric weights of
// the tet's four points (TetScene::tet order) at t0 and at t1 (non-negative, summing to 1).
struct TetSegment {
    std::uint32_t tet = 0;
    double t0 = 0, t1 = 0;
    std::array<double, 4> entryWeights{}, exitWeights{};
};

// As BrickTraversal.hpp's RayStats.
struct TetRayStats {
    bool lost = false;            // a walk failed somewhere along the ray (see lostEvents)
    std::uint32_t lostEvents = 0; // walks that found no exit or exceeded the step bound
    std::uint64_t steps = 0;      // tets visited, those crossed at one point included
    std::uint32_t cells = 0;      // segments (t1 > t0)
    double length = 0;            // sum of t1 - t0: the length of the ray inside the mesh
};

// Called for each segment, front to back; return false to stop the ray (early termination).
using TetSegmentVisitor = std::function<bool(const TetSegment&)>;

// Traces `ray` (|direction| = 1) through the mesh, the part in [ray.tMin, ray.tMax]. The walk
// starts where the ray's line first enters the mesh, so a ray starting inside it is handled.
TetRayStats traceTetRay(const TetScene& scene, const Ray& ray, const TetSegmentVisitor& onSegment);

// The same without a visitor: thickness and counts only.
TetRayStats traceTetRay(const TetScene& scene, const Ray& ray);

} // namespace tsfsl::render
