// The integration half of the VSBUFFER engine (vsbuffer paper §3): each ray's cells, as the
// polygon passes found them in its pixel column (viewer's VsBufferRaster), clipped against
// the cells' triangles and integrated with the ray caster's sampling and compositing, so that its
// images compare with renderFrame's pixel for pixel.
//
// Clipping (§3): the entry is the farthest crossing of the planes of the triangles facing the ray,
// the exit the nearest of those facing away; a cell whose entry is not before its exit is not on
// the ray (a neighbouring column's cell, or a pixel of a cell drawn by the wrong one of two cells
// sharing a vertex, §4 "OpenGL issues"). A cell met twice is integrated once (the paper's list of
// cells already visited). The segments are integrated in the order of their entries. Exact for
// convex cells only: on a non-convex cell the clip is that of the intersection of its triangles'
// half-spaces, which is how the paper's engine goes wrong there.
#pragma once

#include "tsfsl/render/Camera.hpp"
#include "tsfsl/render/CellPolyhedra.hpp"
#include "tsfsl/render/Renderer.hpp"

#include <cstdint>
#include <vector>

namespace tsfsl::render {

// Per pixel (rows from the top), the candidate cells (indices into CellPolyhedra) of its ray:
// pixel i's are cells[offsets[i], offsets[i + 1]).
struct RayCellLists {
    int width = 0, height = 0;
    std::vector<std::uint64_t> offsets; // width * height + 1
    std::vector<std::uint32_t> cells;
};

struct RayCellStats {
    std::uint64_t candidates = 0;        // list entries, all rays
    std::uint64_t repeated = 0;          // entries of a cell already on the ray's list
    std::uint64_t notCrossed = 0;        // entries whose clip is empty (or of zero length)
    std::uint64_t nonConvexSegments = 0; // segments through cells that are not convex
};

// Throws std::invalid_argument for options renderFrame refuses, for mean-value and adaptive
// sampling (the engine interpolates on the faces it clips, §3), for effects beyond plain DVR, and
// for lists of another size than the camera's image.
[[nodiscard]] RenderResult integrateRayCells(const CellPolyhedra& cells, const Camera& camera,
                                             const RenderOptions& options,
                                             const RayCellLists& lists,
                                             RayCellStats* stats = nullptr);

} // namespace tsfsl::render
