// Sampling inside one cell of a brick (§4.3.3): the cell's boundary as a closed triangle mesh,
// gathered through the TSFSL links alone (the cell is one side of one of its faces), and mean
// value interpolation of a point-centred field over it.
#pragma once

#include "tsfsl/formats/TsfslTraversal.hpp"
#include "tsfsl/math/MeanValueCoordinates.hpp"
#include "tsfsl/math/Vec3.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace tsfsl::render {

// Reusable per thread: gatherCellBoundary overwrites every member.
struct CellBoundary {
    std::vector<std::uint32_t> vertices;                 // distinct brick vertex ids
    std::vector<Vec3> positions;                         // brick-local, per entry of `vertices`
    std::vector<std::array<std::uint32_t, 3>> triangles; // into `vertices`, oriented outward
    std::vector<double> weights;                         // scratch for the interpolation
    // The surface prepared for the samples (by sampleMeanValue, on first use).
    MeanValueSurface surface;
    bool surfaceReady = false;
    std::vector<format::FaceSide> faces;                     // scratch: the cell's cycle
    std::vector<std::array<std::uint32_t, 3>> faceTriangles; // scratch: one face's triangles
};

// The cell on side `cell`: its faces via walker.facesOfCell, each face's triangles (whose
// right-hand normals point into the cell in front of the face) flipped where the cell is in front,
// so that all point out of the cell. `positions` holds 3 doubles per brick vertex, brick-local
// (PreparedBrick::positions). Allocates only while the scratch vectors grow.
void gatherCellBoundary(const format::BrickWalker& walker, std::span<const double> positions,
                        format::FaceSide cell, CellBoundary& out);

// The mean value interpolation at brick-local point x of `pointField` (one value per brick
// vertex, centroids included). False where the weights cannot be formed (see
// meanValueWeights); `value` is then unchanged. The first sample prepares `cell.surface`.
bool sampleMeanValue(CellBoundary& cell, std::span<const float> pointField, const Vec3& x,
                     double& value);

// The cell's gradient of `pointField` by the divergence theorem over its triangulated boundary
// (Green-Gauss: the sum of mean triangle value times area vector, over the volume), exact for a
// linear field; brick-local. The zero vector for a cell of no volume.
[[nodiscard]] Vec3 cellGradient(const CellBoundary& cell, std::span<const float> pointField);

// The cells one thread gathered last, by (brick, local cell index): the rays of a tile cross the
// same cells, and gathering a cell costs about as much as a mean value sample in it. Each cell is
// gathered from its first face whichever side a ray entered by, so a sample's bits do not depend
// on what the cache held. One per thread.
class CellBoundaryCache {
public:
    CellBoundary& get(std::uint32_t brick, std::uint32_t cellIndex,
                      const format::BrickWalker& walker, std::span<const double> positions);

private:
    static constexpr unsigned kSlotBits = 9; // 512 slots, direct-mapped
    struct Slot {
        std::uint32_t brick = ~0u, cell = ~0u;
        CellBoundary boundary;
    };
    std::vector<Slot> slots_;
};

} // namespace tsfsl::render
