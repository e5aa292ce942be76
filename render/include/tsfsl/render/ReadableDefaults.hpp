// The default extinction of a render with no density given: a typical ray's optical depth about
// one (as ParaView scales its opacity unit distance to the data), so that the default picture
// shows the mesh instead of a near-black or opaque one. Typical ray: the mean thickness of the
// mesh seen along the view direction, V / A (V the mesh volume, A its projected boundary area,
// both from the boundary faces by the divergence theorem); opacity: the transfer function's mean
// over the field's stored values. density = 1 / (mean opacity * thickness).
#pragma once

#include "tsfsl/formats/TsfslFormat.hpp"
#include "tsfsl/math/Vec3.hpp"
#include "tsfsl/render/TransferFunction.hpp"

#include <cstddef>

namespace tsfsl::render {

// V / A along unit `direction`: the mean length of the rays that cross the mesh, per crossing
// of its boundary (so for a non-convex mesh per layer); 0 for a file with no boundary.
[[nodiscard]] double meanThickness(const format::TsfslFile& file, const Vec3& direction);

// The mean of tf's opacity curve (not scaled by its density) over the values of `field`: a cell
// field's value once per cell, a point field's once per brick vertex.
[[nodiscard]] double meanOpacity(const TransferFunction& tf, const format::TsfslFile& file,
                                 std::size_t field);

// 1 / (max(meanOpacity, 0.05) * thickness); `fallback` where the thickness is 0.
[[nodiscard]] double readableDensity(const TransferFunction& tf, const format::TsfslFile& file,
                                     std::size_t field, const Vec3& direction, double fallback);

} // namespace tsfsl::render
