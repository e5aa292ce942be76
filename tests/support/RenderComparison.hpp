// What the tests comparing a renderer with tsfsl-render's reference share: the two fields their
// generated meshes carry (a cell field "c" of scattered values, a smooth point field "q"), their
// small frames in both projections, and the PSNR of two float images (peak 1).
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"
#include "tsfsl/render/Camera.hpp"

#include <cmath>
#include <initializer_list>
#include <span>
#include <string>
#include <vector>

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

struct TestView {
    std::string name; // e.g. "perspective oblique"
    render::ViewSpec spec;
};
// A camera pose of the test frames: VTK's azimuth and elevation (degrees) and zoom.
struct TestPose {
    const char* name;
    double azimuth, elevation, zoom = 1;
};
// 48 x 36 frames: every pose orthographic, then every pose in perspective.
inline std::vector<TestView> testViews(std::initializer_list<TestPose> poses) {
    std::vector<TestView> v;
    for (const auto projection :
         {render::Projection::Orthographic, render::Projection::Perspective}) {
        const bool ortho = projection == render::Projection::Orthographic;
        for (const TestPose& p : poses) {
            render::ViewSpec s;
            s.projection = projection;
            s.width = 48, s.height = 36;
            s.azimuth = p.azimuth, s.elevation = p.elevation, s.zoom = p.zoom;
            v.push_back({std::string(ortho ? "orthographic " : "perspective ") + p.name, s});
        }
    }
    return v;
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
