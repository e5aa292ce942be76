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

} // namespace tsfsl
