// The polygon half of the VSBUFFER engine (vsbuffer paper §2, §4): for every scanline of the
// image, the cells are drawn twice into an off-screen buffer orthogonal to the view plane, with
// their ids as colours (a 32-bit integer render target: 2^32 - 1 cells), and the two buffers are
// compared: where both hold the same id, that cell covers the sweep plane there, and the buffer's
// pixel columns list, in order, the cells each ray of the scanline meets. The cells come as plain
// triangles (no connectivity); render's VsBufferIntegration clips and integrates the lists.
//
// Per scanline (Fig. 7), looking down onto the sweep plane from above (view +y):
//   pass 1: the triangles facing down (back faces), depth test LESS, near at the plane and far
//           one largest cell's height below it: what is nearest below the plane;
//   pass 2: the triangles facing up (front faces), depth test GREATER, far at the plane and near
//           one largest cell's height above it: what is nearest above.
// Near and far are set in the projection, not by clip planes (§4 "Performance tuning"). The
// facing is computed once per frame: after the perspective division every sweep plane is seen
// along the same direction (the view's y), so the paper's per-scanline rotation of the planes in
// a perspective view (§4 "Perspective projection") changes no triangle's facing.
//
// The buffer's columns are the image's; its rows sample depth along the rays (uniformly in depth
// for an orthographic view, in 1/depth for a perspective one). Their number is adapted to the
// smallest cells (§4 "Buffer resolution": four rows across the thinnest cell's depth, up to a
// bound), and a buffer taller than maxBufferRows is drawn in several parts. The cells that touch
// a scanline are found by a kD tree over the cells' boxes (§4: at each leaf whose box the sweep
// plane cuts, the leaf's cells are drawn). The neighbour check (§4, Fig. 9) adds to a column the
// cells its two neighbouring columns hold at the same rows; the integration drops those its ray
// does not cross.
#pragma once

#include "tsfsl/viewer/GpuRayCaster.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace tsfsl::viewer {

// The cells as triangle soup, relative to `origin` (float32, as a GPU draws them).
struct VsBufferGeometry {
    std::array<double, 3> origin{};
    std::vector<float> corners;               // 9 per triangle
    std::vector<float> normals;               // 3 per triangle, out of its cell (any length)
    std::vector<std::uint32_t> cellTriangles; // cell c's triangles: [cellTriangles[c], [c + 1])
    std::vector<double> cellBoxes;            // 6 per cell: lo, hi (world)
};

struct VsBufferSettings {
    int rows = 0;             // rows of the whole buffer; 0: adapted to the smallest cells
    int maxRows = 8192;       // the adapted rows' bound
    int rowsPerCell = 4;      // the adapted rows: this many across the thinnest cell's depth
    int maxBufferRows = 4096; // rows of one part (and at most the GL's framebuffer height)
    int treeDepth = -1;       // the culling tree's depth; -1: about one cell per leaf
    bool neighbourCheck = true;
    int batchScanlines = 32; // scanlines between two reads of the lists
};

struct VsBufferStats {
    int rows = 0, parts = 0; // buffer rows, parts per scanline
    int treeDepth = 0, treeLeaves = 0;
    std::uint64_t drawnCells = 0;     // cells drawn, all scanlines and parts
    std::uint64_t drawnTriangles = 0; // triangles drawn, both passes, all scanlines and parts
    std::uint64_t listEntries = 0;    // cells in the lists, all columns
    std::uint32_t longestList = 0;
    std::uint32_t rereads = 0; // batches drawn again for longer lists
    double seconds = 0;        // wall time, the reads of the lists included (GrOps)
};

// Per pixel (rows from the top) its ray's candidate cells: those its column of the VSBUFFER held
// (and, with the neighbour check, its neighbours'), each at least once, not in order (the
// comparison shares a column's rows among invocations; the integration orders the clipped
// cells along the ray).
struct VsBufferLists {
    int width = 0, height = 0;
    std::vector<std::uint64_t> offsets; // width * height + 1
    std::vector<std::uint32_t> cells;
    VsBufferStats stats;
};

class VsBufferRaster {
public:
    // Uploads the triangles (needs a current GlContext). Throws GlError if GL cannot hold them,
    // std::invalid_argument for inconsistent geometry.
    explicit VsBufferRaster(VsBufferGeometry geometry);
    ~VsBufferRaster();
    VsBufferRaster(const VsBufferRaster&) = delete;
    VsBufferRaster& operator=(const VsBufferRaster&) = delete;

    // The lists of one frame (the view as the GPU ray caster takes it).
    [[nodiscard]] VsBufferLists build(const GpuView& view, const VsBufferSettings& settings);

    [[nodiscard]] std::size_t uploadedBytes() const;
    [[nodiscard]] std::size_t cellCount() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace tsfsl::viewer
