// What the tests comparing a renderer with tsfsl-render's reference share: the two fields their
// generated meshes carry (a cell field "c" of scattered values, a smooth point field "q"), and the
// PSNR of two float images (peak 1).
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <cmath>
#include <span>

namespace tsfsl::test {

// The mesh with its fields replaced by "c" (cell) and "q" (point).
inline PolyMesh withRenderTestFields(PolyMesh mesh) {
    mesh.fields.clear();
    Field c{"c", FieldCentring::Cell, 1, {}};
    for (Label i = 0; i < mesh.nCells; ++i)
        c.values.push_back(double((i * 7919) % 101) / 100.0);
    Field q{"q", FieldCentring::Point, 1, {}};
    for (const Vec3& p : mesh.points)
        q.values.push_back(std::sin(3 * p.x) + p.y * p.z);
    mesh.fields.push_back(std::move(c));
    mesh.fields.push_back(std::move(q));
    return mesh;
}

// 10 log10(1 / MSE) over all values; +inf for equal images.
inline double psnr(std::span<const float> a, std::span<const float> b) {
    double se = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        se += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
    const double mse = se / double(a.size());
    return mse > 0 ? 10 * std::log10(1 / mse) : INFINITY;
}

} // namespace tsfsl::test
