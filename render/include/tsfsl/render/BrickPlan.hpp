// The bricks of one scene, classified as in the hybrid paper §3.2:
//  Empty         the scene shows nothing of the brick's volume (BrickClassification.hpp's rule):
//                not walked, its boundary still drawn
//  Unstructured  the full TSFSL walk
//  Structured    resampled onto a small grid (n^3 points at the centres of the brick box's grid
//                cells), ray marched with trilinear interpolation; for the bricks of least
//                importance once the unstructured ones fill the memory budget
// Importance (§3.2): the mean DOI, the entropy of the DOI's histogram and the entropy of the
// scalar's histogram (16 bins each, over [0, 1] and the transfer function's window, entropies
// over log 16), weighted equally, from the brick resampled at a probe resolution. Bricks are taken
// by importance, highest first; each stays unstructured while its bytes (TSFSL words, positions,
// fields) fit in what is left of the budget.
//
// A plan is made once per scene (its DOI, transfer function and field) and used by every frame:
// RenderOptions::plan. Resampling walks rays along +x through the brick (linear sampling of the
// face values; cell fields by cell), so a grid point outside the mesh holds NaN.
#pragma once

#include "tsfsl/math/Vec3.hpp"
#include "tsfsl/render/Effects.hpp"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace tsfsl::render {

class Scene;
struct RenderOptions;

enum class BrickClass : std::uint8_t { Unstructured = 0, Empty = 1, Structured = 2 };

struct StructuredGrid {
    int n = 0;
    Vec3 lo, hi;               // the brick's box (world)
    std::vector<float> values; // n^3, x fastest; NaN outside the mesh
    std::vector<float> doi;    // n^3 with a DOI, else empty
    [[nodiscard]] std::size_t at(int i, int j, int k) const {
        return (std::size_t(k) * n + j) * n + i;
    }
};

struct BrickPlanOptions {
    // Bytes the unstructured bricks may take; infinity: no brick is resampled.
    double unstructuredBytes = std::numeric_limits<double>::infinity();
    int resolution = 32;     // grid points per axis of a structured brick, 2..256
    int probeResolution = 8; // for the importance
};

struct BrickPlan {
    std::vector<BrickClass> classes;   // per brick
    std::vector<double> importance;    // per brick; 0 for empty ones
    std::vector<StructuredGrid> grids; // per brick; filled for structured ones
    std::size_t empty = 0, unstructured = 0, structured = 0;
    std::size_t unstructuredBytes = 0, gridBytes = 0;
    double seconds = 0; // the whole plan: classification, importance, resampling
};

// Throws std::invalid_argument for options renderFrame would refuse, or a resolution outside
// 2..256. In parallel over bricks (oneTBB).
[[nodiscard]] BrickPlan planBricks(const Scene& scene, const RenderOptions& options,
                                   const BrickPlanOptions& planOptions);

// The bytes of brick `i`'s unstructured representation (what the budget counts).
[[nodiscard]] std::size_t unstructuredBrickBytes(const Scene& scene, std::size_t i);

} // namespace tsfsl::render
