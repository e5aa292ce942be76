#include "VsBufferEngine.hpp"

#include "GpuFrameInputs.hpp"

#include <chrono>

namespace tsfsl::tools {

namespace {

// The cells' triangles as the GPU draws them: float32 about the mesh's centre.
viewer::VsBufferGeometry geometryOf(const render::CellPolyhedra& cells) {
    const render::Scene& scene = cells.scene();
    const Vec3 origin = (scene.lo() + scene.hi()) * 0.5;
    viewer::VsBufferGeometry g;
    g.origin = {origin.x, origin.y, origin.z};
    g.corners.reserve(9 * cells.triangles().size());
    g.normals.reserve(3 * cells.triangles().size());
    g.cellTriangles.reserve(cells.size() + 1);
    g.cellBoxes.reserve(6 * cells.size());
    for (const render::CellPolyhedron& c : cells.cells()) {
        g.cellTriangles.push_back(c.firstTriangle);
        g.cellBoxes.insert(g.cellBoxes.end(), {c.lo.x, c.lo.y, c.lo.z, c.hi.x, c.hi.y, c.hi.z});
        const render::PreparedBrick& pb = scene.brick(c.brick);
        const Vec3 shift = pb.origin - origin;
        for (const auto& t : cells.triangles(c)) {
            const Vec3 a = pb.position(t[0]), b = pb.position(t[1]), e = pb.position(t[2]);
            for (const Vec3& p : {a, b, e}) {
                const Vec3 q = p + shift;
                g.corners.insert(g.corners.end(), {float(q.x), float(q.y), float(q.z)});
            }
            Vec3 n = cross(b - a, e - a);
            const double len = norm(n);
            if (len > 0) n = n / len;
            g.normals.insert(g.normals.end(), {float(n.x), float(n.y), float(n.z)});
        }
    }
    g.cellTriangles.push_back(std::uint32_t(cells.triangles().size()));
    return g;
}

} // namespace

VsBufferEngine::VsBufferEngine(const format::TsfslFile& file)
    : scene_(file), cells_(scene_),
      raster_(std::make_unique<viewer::VsBufferRaster>(geometryOf(cells_))) {}

VsBufferFrame VsBufferEngine::render(const render::Camera& camera,
                                     const render::RenderOptions& options,
                                     const viewer::VsBufferSettings& settings) {
    VsBufferFrame f;
    const auto start = std::chrono::steady_clock::now();
    viewer::VsBufferLists lists = raster_->build(gpuView(camera), settings);
    f.raster = lists.stats;
    render::RayCellLists rayCells;
    rayCells.width = lists.width, rayCells.height = lists.height;
    rayCells.offsets = std::move(lists.offsets);
    rayCells.cells = std::move(lists.cells);
    const auto t1 = std::chrono::steady_clock::now();
    f.result = render::integrateRayCells(cells_, camera, options, rayCells, &f.clipping);
    const auto t2 = std::chrono::steady_clock::now();
    f.integrationSeconds = std::chrono::duration<double>(t2 - t1).count();
    f.result.stats.seconds = std::chrono::duration<double>(t2 - start).count();
    return f;
}

} // namespace tsfsl::tools
