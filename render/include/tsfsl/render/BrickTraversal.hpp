// Ray traversal of a prepared .tsfsl scene: ray setup per brick (§4.2, Fig. 5), the cell-to-cell
// walk of Fig. 6 using only the stored links and flags, and the ray-face intersection of §4.3.2.
// Bricks are visited in the given front-to-back order; each brick contributes only the part of
// the ray inside its box, so straddling cells (stored in several bricks) are counted once.
#pragma once

#include "tsfsl/formats/TsfslTraversal.hpp"
#include "tsfsl/render/Camera.hpp"
#include "tsfsl/render/FaceHit.hpp"
#include "tsfsl/render/Scene.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

namespace tsfsl::render {

// One cell crossed by a ray within one brick.
struct Segment {
    std::uint32_t brick = 0;
    format::FaceSide cell;       // the cell, named as its side of the entry face
    std::uint32_t cellIndex = 0; // local cell index (cell-centred fields, cellIds)
    FaceHit entry, exit;         // entry.t <= exit.t
    // The part inside the brick's box, which is what a renderer integrates:
    // entry.t <= t0 <= t1 <= exit.t, and t0 == t1 for a cell the ray crosses only outside the box.
    double t0 = 0, t1 = 0;
};

struct RayStats {
    bool lost = false;             // a traversal failed somewhere along the ray (see lostEvents)
    std::uint32_t lostEvents = 0;  // walks that found no exit or exceeded the step bound
    std::uint32_t foldedCells = 0; // cells left backwards: a folded (tangled) cell boundary
    std::uint64_t steps = 0;       // cells visited (Fig. 6 outer iterations), all bricks
    std::uint32_t cells = 0;       // segments with t1 > t0
    double length = 0;             // sum of t1 - t0: the length of the ray inside the mesh
};

// Called for each segment, front to back; return false to stop the ray (early termination).
using SegmentVisitor = std::function<bool(const Segment&)>;

// Where the ray enters or leaves the mesh inside a brick's box: a crossing of a face whose back
// link is outside the mesh (not merely outside the brick), for the boundary techniques.
struct BoundaryCrossing {
    std::uint32_t brick = 0;
    FaceHit hit;
    bool entering = false; // into the mesh: the face's cell lies beyond the crossing
};
// Called for each crossing in ray order with the segments; return false to stop the ray. A
// crossing exactly on a plane between two bricks may be reported by both (the caller merges
// crossings at one t).
using BoundaryVisitor = std::function<bool(const BoundaryCrossing&)>;

// Called for a brick the walk leaves to the caller (a resampled brick, BrickPlan.hpp) with the
// ray's interval in its box; return false to stop the ray.
using BrickVisitor = std::function<bool(std::uint32_t brick, double tb0, double tb1)>;

// What a trace does beyond handing segments on (brick classification, docs/scene.md).
// TraceExtras::skipVolume's value for a brick another renderer draws (RenderOptions::bricks).
inline constexpr std::uint8_t kBrickElsewhere = 3;

struct TraceExtras {
    const BoundaryVisitor* onBoundary = nullptr;
    // Per brick, a BrickClass: 0 walked; 1 (empty) no volume walk, its boundary crossings still
    // found (through the ray setup's BVH) when onBoundary is set; 2 (structured) handed to
    // onStructured instead of the walk; kBrickElsewhere: another renderer's (sort-last), passed
    // over entirely.
    std::span<const std::uint8_t> skipVolume;
    const BrickVisitor* onStructured = nullptr;
};

// Orthographic rays share one direction, so the renderer rotates each brick's vertices into view
// space once per frame (paper §4.3.2: "transforming all vertices of a brick from world space to
// view space"); each ray's walk is then the same watertight test with the shear left out. The
// rotation's rows are e0 = right, e1 = direction x right, e2 = direction (a proper rotation, so
// orientations are kept). The ray setup keeps using the world-frame BVH. The bricks' copies lie
// in one array, in huge pages where the system has them (on a large mesh the copy is hundreds of
// MB, and the first touch of each 4 KiB page is a page fault), left uninitialised until each
// brick's thread writes its part.
struct ViewSpace {
    Vec3 e0, e1, e2;
    std::unique_ptr<double[]> positions; // every brick's vertices: 3 per vertex, R * (brick-local)
    std::size_t capacity = 0;            // positions' length
    std::vector<std::size_t> starts;     // brick i's first position: positions[starts[i]]
    [[nodiscard]] const double* brickPositions(std::size_t i) const {
        return positions.get() + starts[i];
    }
};
// Builds the view space for rays along `direction` (unit), in parallel over bricks.
[[nodiscard]] ViewSpace makeViewSpace(const Scene& scene, const Vec3& right, const Vec3& direction);
// The same into `view`, whose arrays are reused where they fit: frame after frame, the copy then
// costs the rotation alone, not the first touch of fresh memory (on flange-poly-1500k, 216 MB).
void makeViewSpace(const Scene& scene, const Vec3& right, const Vec3& direction, ViewSpace& view);

// Traces `ray` through the bricks of `order` (a front-to-back order valid for the ray's
// direction, e.g. from format::bricksFrontToBack, or some of its bricks; each costs a box test).
// With `view` (from makeViewSpace for exactly this ray direction) the walk runs in view space.
RayStats traceRay(const Scene& scene, const Ray& ray, std::span<const std::uint32_t> order,
                  const SegmentVisitor& onSegment, const ViewSpace* view = nullptr,
                  const TraceExtras& extras = {});

// The same through every brick the ray crosses, front to back: the kD tree walked along the ray,
// a subtree whose box the ray misses skipped whole (a ray costs a box test per brick it nearly
// meets, not per brick of the file). The segments are those of the ordered form with any
// front-to-back order.
RayStats traceRay(const Scene& scene, const Ray& ray, const SegmentVisitor& onSegment,
                  const ViewSpace* view = nullptr, const TraceExtras& extras = {});

// The same with no visitor: thickness and counts only.
RayStats traceRay(const Scene& scene, const Ray& ray);

} // namespace tsfsl::render
