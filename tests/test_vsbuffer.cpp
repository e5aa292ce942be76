// The VSBUFFER engine (tsfsl-view --engine vsbuffer: viewer's VsBufferRaster, render's
// CellPolyhedra and integrateRayCells) against the TSFSL CPU reference (render's renderFrame) on
// the same cameras. On convex cells (rectilinear hexes, Kuhn tets, prisms, a concave domain of
// hexes; one brick and many) at a sufficient buffer resolution: the thickness equal to 1e-3
// relative on every pixel either covers, the colour with cell and linear sampling at PSNR >= 40
// dB, in orthographic and perspective views. The buffer split into parts and the culling tree's
// depth change no image (the tree only what is drawn); fewer rows miss more cells; the neighbour
// check misses no more. On non-convex cells (L-shaped) the engine counts them, and its error is
// there to see. A test that cannot get a GL context fails (runWithGlContext).
#include "VsBufferEngine.hpp"
#include "support/BrickedFile.hpp"
#include "support/FieldIndex.hpp"
#include "support/GlslTestSupport.hpp"
#include "support/HardCaseMeshes.hpp"
#include "support/MeshGenerators.hpp"
#include "support/RenderComparison.hpp"
#include "tsfsl/render/Renderer.hpp"
#include "tsfsl/render/Scene.hpp"
#include "tsfsl/render/TransferFunction.hpp"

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
    bool convex = true;
    std::unique_ptr<format::TsfslFile> file;
    std::unique_ptr<render::Scene> scene;
    std::unique_ptr<tools::VsBufferEngine> engine;
};

std::vector<Case> makeCases() {
    struct Source {
        std::string name;
        PolyMesh mesh;
        bool convex;
    };
    const std::vector<double> xs{0, 0.1, 0.35, 0.5, 0.8, 1}, ys{0, 0.3, 0.45, 0.7, 1},
        zs{0, 0.2, 0.25, 0.6, 1};
    std::vector<Source> sources;
    sources.push_back({"rectilinear-hexes", test::hard::rectilinearHex(xs, ys, zs), true});
    sources.push_back({"kuhn-tets", test::hard::tetGrid(xs, ys, zs), true});
    sources.push_back({"prisms", test::hard::prismGrid(xs, ys, zs), true});
    sources.push_back({"concave-domain", test::hard::concaveBox(6, 0, 5), true});
    sources.push_back({"l-cells", test::hard::lCells(3, 0, 6), false});
    std::vector<Case> cases;
    for (Source& s : sources) {
        const PolyMesh mesh = test::withRenderTestFields(std::move(s.mesh));
        for (const std::int64_t maxBrickCells : test::kOneBrickAndMany) {
            Case c;
            c.convex = s.convex;
            c.file = std::make_unique<format::TsfslFile>(test::brickedFile(mesh, maxBrickCells));
            c.name = test::brickedName(s.name, *c.file);
            c.scene = std::make_unique<render::Scene>(*c.file);
            c.engine = std::make_unique<tools::VsBufferEngine>(*c.file);
            cases.push_back(std::move(c));
        }
    }
    return cases;
}

// Built once, by the first test, and never destroyed (the GL context is gone before static
// destructors would run).
std::vector<Case>& cases() {
    static auto* all = new std::vector<Case>(makeCases());
    return *all;
}

std::vector<test::TestView> views() {
    return test::testViews({{"oblique", 30, 20}, {"from below, zoomed", -65, -35, 1.6}});
}

// Enough rows for 1e-3 (a chord shorter than the rows' spacing can be missed), in two parts;
// fewer for colour.
viewer::VsBufferSettings fine(int rows = 8192) {
    viewer::VsBufferSettings s;
    s.rows = rows;
    s.maxBufferRows = 4096;
    return s;
}

render::RenderOptions thickness() {
    render::RenderOptions o;
    o.mode = render::RenderMode::Thickness;
    return o;
}

// Pixels either image covers where the two differ by more than `relative` (and `absolute`).
std::size_t differing(const std::vector<float>& a, const std::vector<float>& b, double relative,
                      const std::string& where, std::size_t* covered = nullptr, bool report = true,
                      double absolute = 0) {
    std::size_t bad = 0;
    for (std::size_t p = 0; p < a.size(); ++p) {
        if (a[p] == 0 && b[p] == 0) continue;
        if (covered) ++*covered;
        const double d = std::fabs(double(a[p]) - b[p]);
        if (!(d <= relative * std::fabs(double(b[p])) || d <= absolute)) {
            if (report && ++bad <= 3)
                ADD_FAILURE() << where << ": pixel " << p << ": VSBUFFER " << a[p] << ", TSFSL "
                              << b[p];
            else if (!report)
                ++bad;
        }
    }
    return bad;
}

// The largest spacing of the rows along a ray: a chord shorter than it can be missed. In a
// perspective view the rows are uniform in 1/depth over the mesh's depths, the far ones widest.
double rowSpacing(const render::Camera& camera, const render::Scene& scene, int rows) {
    double z0 = HUGE_VAL, z1 = -HUGE_VAL;
    for (int corner = 0; corner < 8; ++corner) {
        const Vec3 p{corner & 1 ? scene.hi().x : scene.lo().x,
                     corner & 2 ? scene.hi().y : scene.lo().y,
                     corner & 4 ? scene.hi().z : scene.lo().z};
        const double z = dot(p - camera.eye, camera.direction);
        z0 = std::min(z0, z), z1 = std::max(z1, z);
    }
    if (camera.projection == render::Projection::Orthographic) return (z1 - z0) / rows;
    return z1 * z1 * (1 / z0 - 1 / z1) / rows * 1.5; // (over the ray's slant)
}

TEST(VsBuffer, ThicknessEqualsTsfslOnConvexCells) {
    std::size_t covered = 0, frames = 0, withinSpacing = 0;
    for (Case& c : cases()) {
        if (!c.convex) continue;
        EXPECT_EQ(c.engine->cells().nonConvexCount(), 0u) << c.name;
        for (const test::TestView& v : views()) {
            const render::Camera camera = render::makeCamera(v.spec, c.scene->lo(), c.scene->hi());
            const render::RenderResult ref = render::renderFrame(*c.scene, camera, thickness());
            const tools::VsBufferFrame vs = c.engine->render(camera, thickness(), fine());
            const std::string where = c.name + ", " + v.name;
            ASSERT_EQ(vs.result.image.pixels.size(), ref.image.pixels.size()) << where;
            EXPECT_EQ(vs.raster.parts, 2) << where;
            EXPECT_EQ(vs.result.stats.raysEntered, ref.stats.raysEntered) << where;
            // every covered pixel to 1e-3, but those whose ray crossed a cell for less than a
            // row's spacing (in perspective), and those no more than one spacing off
            const double spacing = rowSpacing(camera, *c.scene, fine().rows);
            const std::size_t off =
                differing(vs.result.image.pixels, ref.image.pixels, 1e-3, where, &covered, false);
            EXPECT_EQ(differing(vs.result.image.pixels, ref.image.pixels, 1e-3, where, nullptr,
                                true, spacing),
                      0u)
                << where;
            if (camera.projection == render::Projection::Orthographic) {
                EXPECT_EQ(off, 0u) << where;
            }
            withinSpacing += off;
            ++frames;
        }
    }
    std::cout << frames << " frames, " << covered << " covered pixels, " << withinSpacing
              << " off by more than 1e-3 relative (and less than a row's spacing)\n";
    EXPECT_GT(covered, frames * 48 * 36 / 4);
    EXPECT_LE(withinSpacing * 1000, covered);
}

TEST(VsBuffer, ColourMatchesTsfslAtPsnr40OnConvexCells) {
    double worst = INFINITY;
    for (Case& c : cases()) {
        if (!c.convex) continue;
        for (const test::TestView& v : views())
            for (const auto sampling : {render::Sampling::Cell, render::Sampling::Linear}) {
                const render::Camera camera =
                    render::makeCamera(v.spec, c.scene->lo(), c.scene->hi());
                render::RenderOptions o;
                o.mode = render::RenderMode::Color;
                o.sampling = sampling;
                o.field = test::fieldIndex(*c.file, sampling == render::Sampling::Cell ? "c" : "q");
                double lo = INFINITY, hi = -INFINITY;
                for (const format::Brick& b : c.file->bricks)
                    lo = std::min(lo, double(b.fieldRanges[o.field].min)),
                    hi = std::max(hi, double(b.fieldRanges[o.field].max));
                const double diag = norm(c.scene->hi() - c.scene->lo());
                const render::TransferFunction tf =
                    render::TransferFunction::fromColormap("viridis", lo, hi, 4 / diag);
                o.transfer = &tf;
                o.background = {0.1f, 0.2f, 0.3f};
                const render::RenderResult ref = render::renderFrame(*c.scene, camera, o);
                const tools::VsBufferFrame vs = c.engine->render(camera, o, fine(2048));
                const std::string where =
                    c.name + ", " + v.name + ", " + std::string(render::samplingName(sampling));
                ASSERT_EQ(vs.result.image.pixels.size(), ref.image.pixels.size()) << where;
                const double db = test::psnr(vs.result.image.pixels, ref.image.pixels);
                EXPECT_GE(db, 40.0) << where;
                worst = std::min(worst, db);
            }
    }
    std::cout << "worst PSNR " << worst << " dB\n";
}

TEST(VsBuffer, PartsAndTreeDepthChangeNoImage) {
    for (Case& c : cases()) {
        if (!c.convex || c.file->bricks.size() == 1) continue;
        const render::Camera camera =
            render::makeCamera(views()[0].spec, c.scene->lo(), c.scene->hi());
        viewer::VsBufferSettings s;
        s.rows = 2000;
        s.treeDepth = 0; // every cell on every scanline
        const tools::VsBufferFrame whole = c.engine->render(camera, thickness(), s);
        EXPECT_EQ(whole.raster.parts, 1) << c.name;
        // (all cells on each scanline that cuts the mesh's box)
        std::uint64_t drawn = whole.raster.drawnCells;
        EXPECT_EQ(drawn % c.engine->cells().size(), 0u) << c.name;
        EXPECT_LE(drawn, std::uint64_t(camera.height) * c.engine->cells().size()) << c.name;
        EXPECT_GT(drawn, std::uint64_t(camera.height) / 2 * c.engine->cells().size()) << c.name;
        for (const int depth : {2, 5}) {
            s.treeDepth = depth;
            s.maxBufferRows = 2000 / (depth + 1) + 7; // 3 and 6 parts
            const tools::VsBufferFrame f = c.engine->render(camera, thickness(), s);
            const std::string where = c.name + ", depth " + std::to_string(depth);
            EXPECT_EQ(f.raster.parts, depth + 1) << where;
            EXPECT_EQ(f.raster.treeDepth, depth) << where;
            // a deeper tree draws fewer cells per scanline (each part draws them again)
            EXPECT_LT(f.raster.drawnCells / std::uint64_t(f.raster.parts), drawn) << where;
            drawn = f.raster.drawnCells / std::uint64_t(f.raster.parts);
            EXPECT_EQ(differing(f.result.image.pixels, whole.result.image.pixels, 1e-12, where), 0u)
                << where;
        }
    }
}

// Cells the VSBUFFER missed against the TSFSL walk: the cells mode's counts.
std::uint64_t missedCells(const std::vector<float>& vs, const std::vector<float>& ref) {
    std::uint64_t missed = 0;
    for (std::size_t p = 0; p < vs.size(); ++p)
        missed += std::uint64_t(std::max(0.0f, ref[p] - vs[p]));
    return missed;
}

TEST(VsBuffer, FewerRowsMissMoreCellsAndTheNeighbourCheckMissesNoMore) {
    Case& c = cases()[2]; // Kuhn tets, one brick: thin cells along any view
    ASSERT_EQ(c.file->bricks.size(), 1u);
    render::ViewSpec spec = views()[0].spec;
    const render::Camera camera = render::makeCamera(spec, c.scene->lo(), c.scene->hi());
    render::RenderOptions o;
    o.mode = render::RenderMode::Cells;
    const render::RenderResult ref = render::renderFrame(*c.scene, camera, o);
    std::uint64_t previous = ~std::uint64_t(0);
    for (const int rows : {16, 64, 1024}) {
        std::uint64_t missed[2];
        for (const bool neighbours : {false, true}) {
            viewer::VsBufferSettings s;
            s.rows = rows;
            s.neighbourCheck = neighbours;
            const tools::VsBufferFrame f = c.engine->render(camera, o, s);
            missed[neighbours] = missedCells(f.result.image.pixels, ref.image.pixels);
            EXPECT_EQ(f.raster.rows, rows);
        }
        std::cout << rows << " rows: " << missed[0] << " cells missed without the neighbour "
                  << "check, " << missed[1] << " with it\n";
        EXPECT_LE(missed[1], missed[0]) << rows << " rows";
        EXPECT_LT(missed[1], previous) << rows << " rows";
        previous = missed[1];
        if (rows == 16) {
            EXPECT_GT(missed[1], 0u);
        }
    }
    // the adapted rows: enough to miss less than the coarsest
    const tools::VsBufferFrame adapted = c.engine->render(camera, o, {});
    EXPECT_GT(adapted.raster.rows, 16);
    EXPECT_LT(missedCells(adapted.result.image.pixels, ref.image.pixels), previous * 100 + 1);
}

TEST(VsBuffer, NonConvexCellsAreCountedAndTheirErrorShows) {
    for (Case& c : cases()) {
        if (c.convex) continue;
        // the L-shaped cells: a third of the 2 x 2 blocks' cells... every L, not the cells kept
        const std::size_t cells = c.engine->cells().size();
        EXPECT_EQ(c.engine->cells().nonConvexCount(), cells / 2) << c.name;
        const render::Camera camera =
            render::makeCamera(views()[0].spec, c.scene->lo(), c.scene->hi());
        const render::RenderResult ref = render::renderFrame(*c.scene, camera, thickness());
        const tools::VsBufferFrame vs = c.engine->render(camera, thickness(), fine());
        EXPECT_GT(vs.clipping.nonConvexSegments, 0u) << c.name;
        const std::size_t bad =
            differing(vs.result.image.pixels, ref.image.pixels, 1e-3, c.name, nullptr, false);
        std::cout << c.name << ": " << c.engine->cells().nonConvexCount() << " of " << cells
                  << " cells not convex; " << bad << " pixels off by more than 1e-3\n";
        EXPECT_GT(bad, 0u) << c.name;
    }
}

// A ray lying in the face two cells share (a pixel centre on it, the view along it) is in one of
// them, not both, whichever of them the polygon passes listed: here the lists name both cells for
// every pixel, and the middle pixel's ray runs in the face x = 1 between two unit cubes.
TEST(VsBuffer, ARayInASharedFaceCrossesOneCell) {
    const PolyMesh mesh = test::hard::hexBox(2, 1, 1, 0, 1, {0, 0, 0}, {2, 1, 1});
    const format::TsfslFile file = test::brickedFile(mesh, 1 << 20);
    const render::Scene scene(file);
    const render::CellPolyhedra cells(scene);
    ASSERT_EQ(cells.size(), 2u);
    render::ViewSpec spec;
    spec.azimuth = 0, spec.elevation = 0; // along -z
    spec.width = 3, spec.height = 3;
    const render::Camera camera = render::makeCamera(spec, scene.lo(), scene.hi());
    ASSERT_EQ(camera.primaryRay(1, 1).origin.x, 1.0);
    render::RayCellLists lists;
    lists.width = lists.height = 3;
    for (int p = 0; p < 9; ++p) {
        lists.offsets.push_back(lists.cells.size());
        lists.cells.insert(lists.cells.end(), {0u, 1u});
    }
    lists.offsets.push_back(lists.cells.size());
    const render::RenderResult vs = render::integrateRayCells(cells, camera, thickness(), lists);
    const render::RenderResult ref = render::renderFrame(scene, camera, thickness());
    EXPECT_DOUBLE_EQ(ref.image.pixels[4], 1.0);
    EXPECT_DOUBLE_EQ(vs.image.pixels[4], 1.0);
    for (int p = 0; p < 9; ++p)
        EXPECT_FLOAT_EQ(vs.image.pixels[std::size_t(p)], ref.image.pixels[std::size_t(p)]) << p;
}

TEST(VsBuffer, RefusesWhatItCannotSample) {
    Case& c = cases()[0];
    const render::Camera camera = render::makeCamera(views()[0].spec, c.scene->lo(), c.scene->hi());
    render::RenderOptions o;
    o.mode = render::RenderMode::Color;
    o.sampling = render::Sampling::MeanValue;
    o.field = test::fieldIndex(*c.file, "q");
    const render::TransferFunction tf = render::TransferFunction::fromColormap("viridis", 0, 1, 1);
    o.transfer = &tf;
    EXPECT_THROW((void)c.engine->render(camera, o, {}), std::invalid_argument);
}

} // namespace

int main(int argc, char** argv) {
    return tsfsl::test::glsl::runWithGlContext(argc, argv, "test_vsbuffer");
}
