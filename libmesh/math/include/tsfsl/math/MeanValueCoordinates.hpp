// Mean value coordinates of a point with respect to a closed triangle mesh: the interpolation
// §4.3.3 of the TSFSL paper uses inside general polyhedra, after Ju, Schaefer and Warren, "Mean
// value coordinates for closed triangular meshes" (SIGGRAPH 2005), in a reformulation that keeps
// full precision near faces, edges and vertices (see MeanValueCoordinates.cpp).
//
// Properties (tested): the weights sum to 1, reproduce linear functions exactly for any closed
// polyhedron, convex or not, and are non-negative inside a convex one; on a tetrahedron they are
// the barycentric coordinates.
#pragma once

#include "tsfsl/math/Vec3.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace tsfsl {

// weights[i] belongs to vertices[i]; `triangles` index into `vertices` and form a closed surface,
// consistently oriented (either way round). Give x and the vertices in one frame near the cell
// (brick-local coordinates), not in world coordinates far from the origin.
// A point on a triangle (to rounding) gets that triangle's barycentric coordinates; at a vertex,
// weight 1 there. Returns false, with every weight 0, when no weights can be formed (a degenerate
// cell, a point outside where the raw weights cancel, non-finite input, weights.size() !=
// vertices.size()). Tolerances are relative to the cell's extent as seen from x, so scaling the
// cell and x by a power of two scales nothing in the result. No allocation.
bool meanValueWeights(const Vec3& x, std::span<const Vec3> vertices,
                      std::span<const std::array<std::uint32_t, 3>> triangles,
                      std::span<double> weights);

// The same weights, bit for bit, for many points against one surface (the renderer's samples in
// one cell): the surface's edges are found once (assign), and each evaluation computes each
// vertex's direction once and each edge's angle once, where the one-call form above computes
// them once per triangle (three and two times over). Not thread-safe: it keeps its scratch.
class MeanValueSurface {
public:
    // Copies the surface (the contract of meanValueWeights); allocates only while it grows.
    void assign(std::span<const Vec3> vertices,
                std::span<const std::array<std::uint32_t, 3>> triangles);
    [[nodiscard]] std::size_t vertexCount() const { return vertices_.size(); }
    [[nodiscard]] std::span<const Vec3> vertices() const { return vertices_; }
    [[nodiscard]] std::span<const std::array<std::uint32_t, 3>> triangles() const {
        return triangles_;
    }
    // meanValueWeights(x, vertices(), triangles(), weights).
    bool weights(const Vec3& x, std::span<double> weights);

    // What an evaluation keeps per edge (a, b) of unit directions from x: the angle θ, a × b,
    // its length and direction, and whether x lies on the segment.
    struct EdgeView {
        Vec3 e, nrm, eNeg, nrmNeg; // (and negated: how a triangle running (b, a) reads them)
        double len = 0, theta = 0;
        bool onEdge = false;
    };

private:
    std::vector<Vec3> vertices_;
    std::vector<std::array<std::uint32_t, 3>> triangles_;
    std::vector<std::array<std::uint32_t, 2>> edges_; // vertex pairs, each edge once
    std::vector<std::uint32_t> triangleEdges_;        // 3 per triangle: edge << 1 | reversed
    std::vector<Vec3> v_, u_;                         // scratch per vertex: p − x, its direction
    std::vector<double> d_;                           // scratch per vertex: |p − x|
    std::vector<EdgeView> edgeViews_;                 // scratch per edge
};

} // namespace tsfsl
