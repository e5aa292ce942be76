// The GPU ray caster of tsfsl-view (paper §4): a .tsfsl file's bricks uploaded as stored, and
// frames cast through them with render/'s semantics, step for step. Per frame and band of rows:
// the bricks in front-to-back kD order (§4.1); per brick, the ray setup as raster passes over
// the brick's boundary faces with depth peeling on each ray's tFrom (§4.2, EntryRaster.*), the
// walk of Fig. 6 in bounded compute passes that keep each ray's state between dispatches
// (§4.3.1, RayCast.comp), cell or linear sampling composited front to back with early ray
// termination (§4.3.3). docs/viewer.md describes the passes.
//
// Plain data in and out, as the rest of the library: the rays and the projection come from the
// caller's camera (tsfsl-view uses render's Camera), the transfer function as its table. Needs a
// current GlContext; the GL objects live as long as the caster.
#pragma once

#include "tsfsl/formats/TsfslFormat.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace tsfsl::viewer {

// Where the pixels of a frame look from, for the raster passes: pixel (px, py) is the ray
// through the point x = (px + 0.5) - width / 2 pixels right and y = height / 2 - (py + 0.5)
// pixels up of the image's centre (render's Camera::primaryRay), each pixel `pixelWidth` by
// `pixelHeight` world units (orthographic: on the plane through the eye; perspective: at distance
// 1 from the eye).
struct GpuView {
    bool perspective = false;
    int width = 0, height = 0;
    std::array<double, 3> eye{}, direction{}, right{}, up{};
    double pixelWidth = 1, pixelHeight = 1;
};

enum class GpuMode : std::uint8_t { Color, Thickness, Cells };
enum class GpuSampling : std::uint8_t { Cell, Linear };

struct GpuFrameOptions {
    GpuMode mode = GpuMode::Thickness;
    GpuSampling sampling = GpuSampling::Cell;
    std::size_t field = 0; // Color: index into the file's fields
    // Color: render's TransferFunction as its table (r, g, b, opacity per entry) over [lo, ...]
    // with `scale` table entries per field unit, and its density.
    std::vector<std::array<float, 4>> transferTable;
    double transferLo = 0, transferScale = 1, transferDensity = 1;
    std::array<float, 3> background{0, 0, 0};
    double terminationOpacity = 0.99;
};

// RenderStats' counts, and how the frame ran.
struct GpuFrameStats {
    std::uint64_t raysCast = 0, raysEntered = 0, raysLost = 0, steps = 0, segments = 0;
    double seconds = 0;             // wall time of the frame, readback included
    std::uint32_t bands = 0;        // bands of rows the state buffers were split into
    std::uint64_t rasterRounds = 0; // entry searches (three raster passes each), all bricks
    std::uint64_t walkPasses = 0;   // walk dispatches, all bricks
    // Where the time went (host wall time, each phase ending in a read of the counters, which
    // waits for the GPU): the ray setup's raster passes and entry pass, the walk passes, the rest
    // (band starts, box intervals, the pixels written and read back).
    double setupSeconds = 0, walkSeconds = 0;
};

struct GpuFrame {
    int width = 0, height = 0, channels = 1; // Color: 3
    std::vector<float> pixels;               // rows from the top
    GpuFrameStats stats;
};

class GpuRayCaster {
public:
    // Uploads the bricks as stored (file must have passed readTsfsl's validation), with the
    // values of every field. Throws GlError if GL cannot hold them.
    explicit GpuRayCaster(const format::TsfslFile& file);
    ~GpuRayCaster();
    GpuRayCaster(const GpuRayCaster&) = delete;
    GpuRayCaster& operator=(const GpuRayCaster&) = delete;

    // One frame: `rays` holds 6 doubles per pixel, rows from the top (origin, unit direction,
    // as render's Camera::primaryRay gives them), `view` how they project. Throws
    // std::invalid_argument for options that do not fit the file (as renderFrame), GlError if
    // GL fails.
    [[nodiscard]] GpuFrame render(const GpuView& view, std::span<const double> rays,
                                  const GpuFrameOptions& options);

    // Bytes of GPU buffers the file took.
    [[nodiscard]] std::size_t uploadedBytes() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace tsfsl::viewer
