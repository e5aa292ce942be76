#include "GpuFrameInputs.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <tbb/parallel_for.h>

namespace tsfsl::tools {

namespace {
std::array<double, 3> array(const Vec3& v) {
    return {v.x, v.y, v.z};
}
} // namespace

viewer::GpuView gpuView(const render::Camera& camera) {
    viewer::GpuView v;
    v.perspective = camera.projection == render::Projection::Perspective;
    v.width = camera.width, v.height = camera.height;
    v.eye = array(camera.eye), v.direction = array(camera.direction);
    v.right = array(camera.right), v.up = array(camera.up);
    if (v.perspective) {
        // Camera::primaryRay's world units per pixel at distance 1
        const double h = std::tan(0.5 * camera.viewAngle * std::numbers::pi / 180);
        v.pixelWidth = v.pixelHeight = 2 * h / camera.height;
    } else {
        v.pixelWidth = camera.pixelWidth, v.pixelHeight = camera.pixelHeight;
    }
    return v;
}

std::vector<double> gpuRays(const render::Camera& camera) {
    std::vector<double> rays(6 * std::size_t(camera.width) * std::size_t(camera.height));
    tbb::parallel_for(0, camera.height, [&](int py) {
        for (int px = 0; px < camera.width; ++px) {
            const render::Ray r = camera.primaryRay(px, py);
            double* q = &rays[6 * (std::size_t(py) * std::size_t(camera.width) + std::size_t(px))];
            q[0] = r.origin.x, q[1] = r.origin.y, q[2] = r.origin.z;
            q[3] = r.direction.x, q[4] = r.direction.y, q[5] = r.direction.z;
        }
    });
    return rays;
}

viewer::GpuFrameOptions gpuOptions(const render::RenderOptions& options) {
    viewer::GpuFrameOptions g;
    switch (options.mode) {
    case render::RenderMode::Color:
        g.mode = viewer::GpuMode::Color;
        break;
    case render::RenderMode::Thickness:
        g.mode = viewer::GpuMode::Thickness;
        break;
    case render::RenderMode::Cells:
        g.mode = viewer::GpuMode::Cells;
        break;
    }
    if (!options.effects.plain())
        throw std::invalid_argument(
            "the GPU viewer renders plain DVR only (optical model dvr, no boundary, shading, DOI "
            "or clip planes): render this scene with tsfsl-render");
    if (options.mode == render::RenderMode::Color) {
        if (options.sampling != render::Sampling::Cell &&
            options.sampling != render::Sampling::Linear)
            throw std::invalid_argument(std::string(render::samplingName(options.sampling)) +
                                        " sampling is not offered on the GPU: use cell or linear "
                                        "(or tsfsl-render)");
        g.sampling = options.sampling == render::Sampling::Cell ? viewer::GpuSampling::Cell
                                                                : viewer::GpuSampling::Linear;
        if (!options.transfer) throw std::invalid_argument("color mode needs a transfer function");
        g.transferTable = options.transfer->table();
        g.transferLo = options.transfer->lo();
        g.transferScale = options.transfer->tableScale();
        g.transferDensity = options.transfer->density();
    }
    g.field = options.field;
    g.background = {options.background.r, options.background.g, options.background.b};
    g.terminationOpacity = options.terminationOpacity;
    return g;
}

} // namespace tsfsl::tools
