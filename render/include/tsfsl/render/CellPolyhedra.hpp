// The cells of a .tsfsl as separate closed triangle polyhedra, with no connectivity between them:
// what the VSBUFFER engine (the sweep-plane baseline of the vsbuffer paper, §2-§3; tsfsl-view
// --engine vsbuffer) draws in its polygon passes and clips its rays against. Each cell is its
// boundary as the ray caster's sampling gathers it (CellSampling.hpp: the build's triangles of
// its faces, fans around their centroids included, oriented outward), with its box and whether
// it is convex: the paper renders convex cells only, so the engine reports how many are not.
#pragma once

#include "tsfsl/math/Vec3.hpp"
#include "tsfsl/render/Scene.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace tsfsl::render {

struct CellPolyhedron {
    std::uint32_t brick = 0, cell = 0;              // the scene's brick, the cell's local index
    std::uint32_t firstTriangle = 0, triangles = 0; // into CellPolyhedra::triangles()
    Vec3 lo, hi;                                    // the box of its vertices (world)
    // Every vertex of the cell lies behind or on the plane of each of its triangles, within
    // kConvexityTolerance of the cell's box diagonal.
    bool convex = true;
};

class CellPolyhedra {
public:
    static constexpr double kConvexityTolerance = 1e-6;

    // Keeps a reference to the scene (which must outlive this); gathers the bricks in parallel.
    // Cells are numbered brick by brick, in each brick by local index.
    explicit CellPolyhedra(const Scene& scene);

    [[nodiscard]] const Scene& scene() const { return *scene_; }
    [[nodiscard]] std::size_t size() const { return cells_.size(); }
    [[nodiscard]] const CellPolyhedron& operator[](std::size_t i) const { return cells_[i]; }
    [[nodiscard]] std::span<const CellPolyhedron> cells() const { return cells_; }
    // Per triangle, its brick vertex ids (into the brick's positions and point fields), oriented
    // so that the right-hand normal points out of its cell.
    [[nodiscard]] std::span<const std::array<std::uint32_t, 3>> triangles() const {
        return triangles_;
    }
    [[nodiscard]] std::span<const std::array<std::uint32_t, 3>>
    triangles(const CellPolyhedron& c) const {
        return std::span(triangles_).subspan(c.firstTriangle, c.triangles);
    }
    [[nodiscard]] std::size_t nonConvexCount() const { return nonConvex_; }

private:
    const Scene* scene_;
    std::vector<CellPolyhedron> cells_;
    std::vector<std::array<std::uint32_t, 3>> triangles_;
    std::size_t nonConvex_ = 0;
};

} // namespace tsfsl::render
