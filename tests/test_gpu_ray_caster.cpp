// The GPU ray caster (viewer's GpuRayCaster: raster passes for the ray setup, compute passes for
// the walk and the compositing) against the CPU reference (render's renderFrame) on the same
// rays: the generated hard-case meshes (jittered hexes, Kuhn tets, fans, polygon faces, slivers,
// a comb and a concave box that rays leave and re-enter, L-shaped cells, a 1e6 offset), in one
// brick and in many, in orthographic and perspective views, along axes (grazing faces edge-on)
// and oblique. Thickness equal to 1e-4 relative on every pixel either covers, the same rays
// entered, none lost; colour with cell and linear sampling at PSNR >= 40 dB, with early ray
// termination seen. A test that cannot get a GL context fails (runWithGlContext).
#include "GpuFrameInputs.hpp"
#include "support/BrickedFile.hpp"
#include "support/FieldIndex.hpp"
#include "support/GlslTestSupport.hpp"
#include "support/HardCaseMeshes.hpp"
#include "support/MeshGenerators.hpp"
#include "support/RenderComparison.hpp"
#include "tsfsl/render/Renderer.hpp"
#include "tsfsl/render/Scene.hpp"
#include "tsfsl/render/TransferFunction.hpp"
#include "tsfsl/viewer/GpuRayCaster.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

using namespace tsfsl;

namespace {

struct Case {
    std::string name;
    std::unique_ptr<format::TsfslFile> file;
    std::unique_ptr<render::Scene> scene;
    std::unique_ptr<viewer::GpuRayCaster> gpu;
};

std::vector<Case> makeCases() {
    struct Source {
        std::string name;
        PolyMesh mesh;
    };
    const std::vector<double> slivers{0, 0.25, 0.5, 0.5 + 1e-5, 0.75, 1};
    PolyMesh fans = test::hard::hexBox(5, 5, 5, 0.24, 5);
    fans = splitFacesIntoFans(fans, test::hard::everyKthFace(fans, 3, 1));
    std::vector<Source> sources;
    sources.push_back({"hex-jittered", test::hard::hexBox(6, 6, 6, 0.25, 7)});
    sources.push_back({"kuhn-tets", test::hard::tetGrid(test::hard::uniformCoords(4),
                                                        test::hard::uniformCoords(4),
                                                        test::hard::uniformCoords(4))});
    sources.push_back({"hex-fans", std::move(fans)});
    sources.push_back({"polygon-faces", test::hard::subdivideEdges(
                                            test::hard::hexBox(4, 4, 4, 0.15, 12), 0.6, 0.5, 12)});
    sources.push_back({"slivers", test::hard::tetGrid(slivers, slivers, slivers)});
    sources.push_back({"comb", test::hard::comb(6, 0.1, 4)});
    sources.push_back({"concave-box", test::hard::concaveBox(6, 0.1, 5)});
    sources.push_back({"l-cells", test::hard::lCells(4, 0.1, 6)});
    sources.push_back(
        {"translated-1e6",
         test::hard::translated(
             test::hard::subdivideEdges(test::hard::hexBox(3, 3, 3, 0.2, 21), 0.5, 0.25, 21),
             {1e6, -1e6, 1e6})});
    std::vector<Case> cases;
    for (Source& s : sources) {
        const PolyMesh mesh = test::withRenderTestFields(std::move(s.mesh));
        for (const std::int64_t maxBrickCells : test::kOneBrickAndMany) {
            Case c;
            c.file = std::make_unique<format::TsfslFile>(test::brickedFile(mesh, maxBrickCells));
            c.name = test::brickedName(s.name, *c.file);
            c.scene = std::make_unique<render::Scene>(*c.file);
            c.gpu = std::make_unique<viewer::GpuRayCaster>(*c.file);
            cases.push_back(std::move(c));
        }
    }
    return cases;
}

// Built once, by the first test (an exception fails that test), and never destroyed: the GL
// context is gone before static destructors would run.
std::vector<Case>& cases() {
    static auto* all = new std::vector<Case>(makeCases());
    return *all;
}

// oblique; along -z (faces edge-on, rays through edges); along x, zoomed
std::vector<test::TestView> views() {
    return test::testViews(
        {{"oblique", 30, 20}, {"along z", 0, 0}, {"along x, zoomed", 90, 0, 1.7}});
}

using tsfsl::test::fieldIndex;

viewer::GpuFrame renderGpu(Case& c, const render::Camera& camera, const render::RenderOptions& o) {
    return c.gpu->render(tools::gpuView(camera), tools::gpuRays(camera), tools::gpuOptions(o));
}

TEST(GpuRayCaster, ThicknessEqualsTheCpuOnEveryPixel) {
    std::size_t pixels = 0, covered = 0, identical = 0;
    for (Case& c : cases())
        for (const test::TestView& v : views()) {
            const render::Camera camera = render::makeCamera(v.spec, c.scene->lo(), c.scene->hi());
            render::RenderOptions o;
            o.mode = render::RenderMode::Thickness;
            const render::RenderResult cpu = render::renderFrame(*c.scene, camera, o);
            const viewer::GpuFrame gpu = renderGpu(c, camera, o);
            const std::string where = c.name + ", " + v.name;
            ASSERT_EQ(gpu.pixels.size(), cpu.image.pixels.size()) << where;
            EXPECT_EQ(gpu.stats.raysCast, cpu.stats.raysCast) << where;
            EXPECT_EQ(gpu.stats.raysEntered, cpu.stats.raysEntered) << where;
            EXPECT_EQ(gpu.stats.raysLost, 0u) << where;
            EXPECT_EQ(cpu.stats.raysLost, 0u) << where;
            EXPECT_GT(cpu.stats.raysEntered, 0u) << where;
            std::size_t bad = 0;
            for (std::size_t p = 0; p < gpu.pixels.size(); ++p) {
                const double g = gpu.pixels[p], r = cpu.image.pixels[p];
                ++pixels;
                if (g == 0 && r == 0) continue;
                ++covered;
                identical += g == r;
                if (!(std::fabs(g - r) <= 1e-4 * std::fabs(r))) {
                    if (++bad <= 3)
                        ADD_FAILURE()
                            << where << ": pixel " << p % std::size_t(camera.width) << ", "
                            << p / std::size_t(camera.width) << ": GPU " << g << ", CPU " << r;
                }
            }
            EXPECT_EQ(bad, 0u) << where;
        }
    std::cout << pixels << " pixels, " << covered << " covered, " << identical
              << " of them identical to the last bit\n";
    EXPECT_GT(covered, pixels / 4);
}

TEST(GpuRayCaster, ColourMatchesTheCpuAtPsnr40) {
    double worst = INFINITY;
    std::size_t terminated = 0;
    for (Case& c : cases())
        for (const test::TestView& v : views())
            for (const auto sampling : {render::Sampling::Cell, render::Sampling::Linear})
                for (const double opacity : {2.0, 40.0}) {
                    const render::Camera camera =
                        render::makeCamera(v.spec, c.scene->lo(), c.scene->hi());
                    render::RenderOptions o;
                    o.mode = render::RenderMode::Color;
                    o.sampling = sampling;
                    o.field = fieldIndex(*c.file, sampling == render::Sampling::Cell ? "c" : "q");
                    double lo = INFINITY, hi = -INFINITY;
                    for (const format::Brick& b : c.file->bricks)
                        lo = std::min(lo, double(b.fieldRanges[o.field].min)),
                        hi = std::max(hi, double(b.fieldRanges[o.field].max));
                    const double diag = norm(c.scene->hi() - c.scene->lo());
                    const render::TransferFunction tf =
                        render::TransferFunction::fromColormap("viridis", lo, hi, opacity / diag);
                    o.transfer = &tf;
                    o.background = {0.1f, 0.2f, 0.3f};
                    const render::RenderResult cpu = render::renderFrame(*c.scene, camera, o);
                    const viewer::GpuFrame gpu = renderGpu(c, camera, o);
                    const std::string where = c.name + ", " + v.name + ", " +
                                              std::string(render::samplingName(sampling)) +
                                              ", opacity " + std::to_string(opacity);
                    ASSERT_EQ(gpu.pixels.size(), cpu.image.pixels.size()) << where;
                    const double db = test::psnr(gpu.pixels, cpu.image.pixels);
                    EXPECT_GE(db, 40.0) << where;
                    worst = std::min(worst, db);
                    EXPECT_EQ(gpu.stats.raysEntered, cpu.stats.raysEntered) << where;
                    EXPECT_EQ(gpu.stats.raysLost, 0u) << where;
                    // early termination leaves segments out: fewer than the thickness walk's
                    if (opacity > 10 && gpu.stats.segments < cpu.stats.steps) ++terminated;
                }
    std::cout << "worst PSNR " << worst << " dB; " << terminated
              << " opaque frames ended rays early\n";
    EXPECT_GT(terminated, 0u);
}

} // namespace

int main(int argc, char** argv) {
    return tsfsl::test::glsl::runWithGlContext(argc, argv, "test_gpu_ray_caster");
}
