#include "tsfsl/render/CellPolyhedra.hpp"

#include "tsfsl/render/CellSampling.hpp"

#include <algorithm>
#include <cmath>
#include <tbb/parallel_for.h>

namespace tsfsl::render {

namespace {

struct BrickCells {
    std::vector<CellPolyhedron> cells;
    std::vector<std::array<std::uint32_t, 3>> triangles;
};

// Convex: no vertex of the cell in front of a triangle's plane by more than the tolerance.
bool isConvex(const CellBoundary& b, double tolerance) {
    for (const auto& t : b.triangles) {
        const Vec3 &p0 = b.positions[t[0]], &p1 = b.positions[t[1]], &p2 = b.positions[t[2]];
        const Vec3 n = cross(p1 - p0, p2 - p0);
        const double len = norm(n);
        if (len == 0) continue; // (a degenerate triangle bounds nothing)
        for (const Vec3& p : b.positions)
            if (dot(n, p - p0) > tolerance * len) return false;
    }
    return true;
}

BrickCells gatherBrick(const PreparedBrick& pb, std::uint32_t brickIndex) {
    BrickCells out;
    const std::uint32_t n = pb.brick->nCells;
    out.cells.reserve(n);
    CellBoundary b;
    for (std::uint32_t c = 0; c < n; ++c) {
        gatherCellBoundary(pb.walker, pb.positions, pb.walker.firstFace(c), b);
        CellPolyhedron p;
        p.brick = brickIndex, p.cell = c;
        p.firstTriangle = std::uint32_t(out.triangles.size());
        p.triangles = std::uint32_t(b.triangles.size());
        for (const auto& t : b.triangles)
            out.triangles.push_back({b.vertices[t[0]], b.vertices[t[1]], b.vertices[t[2]]});
        Vec3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
        for (const Vec3& q : b.positions) {
            lo = {std::min(lo.x, q.x), std::min(lo.y, q.y), std::min(lo.z, q.z)};
            hi = {std::max(hi.x, q.x), std::max(hi.y, q.y), std::max(hi.z, q.z)};
        }
        p.lo = pb.origin + lo, p.hi = pb.origin + hi;
        p.convex = isConvex(b, CellPolyhedra::kConvexityTolerance * norm(hi - lo));
        out.cells.push_back(p);
    }
    return out;
}

} // namespace

CellPolyhedra::CellPolyhedra(const Scene& scene) : scene_(&scene) {
    std::vector<BrickCells> bricks(scene.brickCount());
    tbb::parallel_for(std::size_t(0), bricks.size(), [&](std::size_t i) {
        bricks[i] = gatherBrick(scene.brick(i), std::uint32_t(i));
    });
    std::size_t nc = 0, nt = 0;
    for (const BrickCells& b : bricks)
        nc += b.cells.size(), nt += b.triangles.size();
    cells_.reserve(nc);
    triangles_.reserve(nt);
    for (BrickCells& b : bricks) {
        for (CellPolyhedron c : b.cells) {
            c.firstTriangle += std::uint32_t(triangles_.size());
            nonConvex_ += !c.convex;
            cells_.push_back(c);
        }
        triangles_.insert(triangles_.end(), b.triangles.begin(), b.triangles.end());
        b = {};
    }
}

} // namespace tsfsl::render
