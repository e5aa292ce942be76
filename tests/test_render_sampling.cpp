// Whole frames of the renderer checked against closed forms: cell sampling of a constant field
// with an opacity-only transfer function gives 1 - exp(-sigma * thickness) per pixel; on
// tetrahedra the mean value samples equal linear interpolation; the option checks refuse what a
// file cannot give.
#include "support/BrickedFile.hpp"
#include "support/FieldIndex.hpp"
#include "support/HardCaseMeshes.hpp"
#include "support/MeshGenerators.hpp"
#include "tsfsl/formats/KdOrder.hpp"
#include "tsfsl/render/BrickTraversal.hpp"
#include "tsfsl/render/CellSampling.hpp"
#include "tsfsl/render/Renderer.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <random>
#include <string>

namespace tsfsl::render {
namespace {

PolyMesh withFields(PolyMesh mesh) {
    mesh.fields.clear();
    Field one{"one", FieldCentring::Cell, 1, std::vector<double>(std::size_t(mesh.nCells), 1.0)};
    Field q{"q", FieldCentring::Point, 1, {}};
    for (const Vec3& p : mesh.points)
        q.values.push_back(p.x * p.x + 0.5 * p.y - p.z * p.y);
    mesh.fields.push_back(std::move(one));
    mesh.fields.push_back(std::move(q));
    return mesh;
}

using test::brickedFile;

using test::fieldIndex;

// Kuhn's six tetrahedra per cube of an n^3 grid (HardCaseMeshes.hpp), graded so that the
// tetrahedra differ in shape.
PolyMesh tetBox(int n) {
    const std::vector<double> c = test::hard::gradedCoords(n, 3);
    return test::hard::tetGrid(c, c, c);
}

// A white, opacity-only transfer function: sigma = density wherever the value is in the window.
TransferFunction opacityOnly(double density) {
    return TransferFunction({{0, {1, 1, 1}}, {1, {1, 1, 1}}}, {{0, 1}, {1, 1}}, 0, 2, density);
}

struct Frame {
    RenderResult color, thickness;
};

Frame renderBoth(const Scene& scene, RenderOptions o, Projection p) {
    ViewSpec v;
    v.width = 96, v.height = 72, v.projection = p, v.azimuth = 37, v.elevation = 23;
    const Camera cam = makeCamera(v, scene.lo(), scene.hi());
    Frame f;
    f.color = renderFrame(scene, cam, o);
    o.mode = RenderMode::Thickness;
    f.thickness = renderFrame(scene, cam, o);
    return f;
}

// Cell sampling of a constant field: per pixel 1 - exp(-sigma * thickness), exactly (the rule
// integrates constant pieces exactly, and the product of the per-cell transmittances is the
// transmittance of the sum) — on hexahedra, perturbed hexahedra, fan-split polyhedra, several
// bricks, both projections.
TEST(RenderSampling, ConstantFieldGivesTheAnalyticOpacity) {
    HexBoxOptions ho;
    ho.nx = 5, ho.ny = 4, ho.nz = 6;
    ho.jitter = 0.2;
    ho.hi = {2, 1, 1.5};
    PolyMesh mesh = makeHexBox(ho);
    std::vector<Label> split;
    for (Label f = 0; f < mesh.nFaces(); f += 3)
        split.push_back(f);
    const PolyMesh poly = withFields(splitFacesIntoFans(mesh, split));
    for (std::int64_t bricks : {std::int64_t(1) << 20, std::int64_t(25)}) {
        const format::TsfslFile file = brickedFile(poly, bricks);
        const Scene scene(file);
        const double density = 1.3;
        const TransferFunction tf = opacityOnly(density);
        RenderOptions o;
        o.sampling = Sampling::Cell;
        o.field = fieldIndex(file, "one");
        o.transfer = &tf;
        o.terminationOpacity = 2; // no early termination: the closed form is for the whole ray
        for (Projection p : {Projection::Orthographic, Projection::Perspective}) {
            const Frame f = renderBoth(scene, o, p);
            ASSERT_EQ(f.color.stats.raysLost, 0u);
            int covered = 0;
            double worst = 0;
            for (std::size_t i = 0; i < f.thickness.image.pixels.size(); ++i) {
                const double L = f.thickness.image.pixels[i];
                const double expected = 1 - std::exp(-density * L);
                covered += L > 0;
                for (int c = 0; c < 3; ++c)
                    worst = std::max(
                        worst, std::fabs(f.color.image.pixels[3 * i + std::size_t(c)] - expected));
            }
            EXPECT_GT(covered, 500);
            EXPECT_LT(worst, 2e-6) << "bricks " << bricks; // float32 pixels
        }
    }
}

// On tetrahedra a mean value sample is the barycentric interpolation, so at every segment the
// midpoint sample equals the linear interpolation of the two face values.
TEST(RenderSampling, MeanValueEqualsLinearOnTetrahedra) {
    const PolyMesh mesh = withFields(tetBox(4));
    const format::TsfslFile file = brickedFile(mesh, 40);
    ASSERT_GT(file.bricks.size(), 1u);
    const Scene scene(file);
    const std::size_t q = fieldIndex(file, "q");
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0, 1);
    CellBoundary cb;
    std::size_t segments = 0;
    double worst = 0;
    for (int i = 0; i < 3000; ++i) {
        Ray r;
        const Vec3 d{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5};
        r.direction = d / norm(d);
        r.origin = Vec3{u(rng), u(rng), u(rng)} - r.direction * 4;
        const auto order =
            format::bricksFrontToBack(file.nodes, {r.direction.x, r.direction.y, r.direction.z});
        (void)traceRay(scene, r, order, [&](const Segment& s) {
            const PreparedBrick& pb = scene.brick(s.brick);
            const auto& field = pb.brick->fields[q];
            auto faceValue = [&](const FaceHit& h) {
                return h.weights[0] * field[h.vertices[0]] + h.weights[1] * field[h.vertices[1]] +
                       h.weights[2] * field[h.vertices[2]];
            };
            const double tm = 0.5 * (s.entry.t + s.exit.t);
            if (s.exit.t - s.entry.t < 1e-6) return true;
            gatherCellBoundary(pb.walker, pb.positions, s.cell, cb);
            EXPECT_EQ(cb.vertices.size(), 4u);
            double mv = std::nan("");
            EXPECT_TRUE(sampleMeanValue(cb, field, pb.local(r.origin) + r.direction * tm, mv));
            const double lin = 0.5 * (faceValue(s.entry) + faceValue(s.exit));
            worst = std::max(worst, std::fabs(mv - lin));
            ++segments;
            return true;
        });
    }
    EXPECT_GT(segments, 10000u);
    EXPECT_LT(worst, 1e-10);
}

// Frames rendered with one FrameStorage, from several directions and of two scenes (bricks of
// other sizes), are the frames rendered without it, pixel for pixel.
TEST(RenderSampling, FrameStorageKeepsTheFrames) {
    HexBoxOptions ho;
    ho.nx = ho.ny = ho.nz = 5;
    ho.jitter = 0.15;
    const PolyMesh mesh = withFields(makeHexBox(ho));
    const format::TsfslFile many = brickedFile(mesh, 20), one = brickedFile(mesh, 1 << 20);
    ASSERT_GT(many.bricks.size(), 3u);
    const Scene a(many), b(one);
    const TransferFunction tf = TransferFunction::fromColormap("viridis", -0.5, 1.5, 3);
    RenderOptions o;
    o.field = fieldIndex(many, "q");
    o.transfer = &tf;
    o.sampling = Sampling::Linear;
    FrameStorage storage;
    int compared = 0;
    for (const Scene* scene : {&a, &b, &a})
        for (const double azimuth : {0.0, 37.0, 151.0}) {
            ViewSpec v;
            v.width = 48, v.height = 36, v.azimuth = azimuth, v.elevation = 23;
            const Camera cam = makeCamera(v, scene->lo(), scene->hi());
            const RenderResult kept = renderFrame(*scene, cam, o, storage);
            const RenderResult fresh = renderFrame(*scene, cam, o);
            ASSERT_EQ(kept.image.pixels, fresh.image.pixels) << "azimuth " << azimuth;
            ASSERT_GT(kept.stats.steps, 0u);
            ++compared;
        }
    EXPECT_EQ(compared, 9);
}

// Adaptive sampling is linear below theta and mean-value above it: with theta larger than every
// segment it renders the linear image, with theta 0 the one-sample mean-value image.
TEST(RenderSampling, AdaptiveBetweenLinearAndMeanValue) {
    HexBoxOptions ho;
    ho.nx = ho.ny = ho.nz = 4;
    ho.jitter = 0.15;
    const PolyMesh mesh = withFields(makeHexBox(ho));
    const format::TsfslFile file = brickedFile(mesh, 1 << 20);
    const Scene scene(file);
    const TransferFunction tf = TransferFunction::fromColormap("viridis", -0.5, 1.5, 3);
    RenderOptions o;
    o.field = fieldIndex(file, "q");
    o.transfer = &tf;
    ViewSpec v;
    v.width = 64, v.height = 48;
    const Camera cam = makeCamera(v, scene.lo(), scene.hi());
    auto render = [&](Sampling s, double theta) {
        o.sampling = s;
        o.theta = theta;
        return renderFrame(scene, cam, o).image.pixels;
    };
    const auto linear = render(Sampling::Linear, 0), mv = render(Sampling::MeanValue, 0);
    EXPECT_EQ(render(Sampling::Adaptive, 1e9), linear);
    EXPECT_EQ(render(Sampling::Adaptive, 0), mv);
    EXPECT_NE(linear, mv); // hexahedra: mean value interpolation is not linear inside
}

TEST(RenderSampling, OptionsTheFileCannotSatisfyAreRefused) {
    HexBoxOptions ho;
    const PolyMesh mesh = withFields(makeHexBox(ho));
    const format::TsfslFile file = brickedFile(mesh, 1 << 20);
    const Scene scene(file);
    const Camera cam = makeCamera(ViewSpec{}, scene.lo(), scene.hi());
    const TransferFunction tf = opacityOnly(1);
    RenderOptions o;
    o.transfer = &tf;
    o.field = fieldIndex(file, "q"); // point field
    o.sampling = Sampling::Cell;
    EXPECT_THROW((void)renderFrame(scene, cam, o), std::invalid_argument);
    o.field = fieldIndex(file, "one"); // cell field
    o.sampling = Sampling::Linear;
    EXPECT_THROW((void)renderFrame(scene, cam, o), std::invalid_argument);
    o.field = 99;
    EXPECT_THROW((void)renderFrame(scene, cam, o), std::invalid_argument);
    o.field = fieldIndex(file, "q");
    o.sampling = Sampling::MeanValue;
    // a bad option value: the message names the option field (the tool maps it to its flag)
    const auto expectRefusalNaming = [&](const std::string& field) {
        try {
            (void)renderFrame(scene, cam, o);
            ADD_FAILURE() << "no error for " << field;
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
        }
    };
    o.mvSamples = 0;
    expectRefusalNaming("RenderOptions::mvSamples");
    o.mvSamples = 1;
    o.sampling = Sampling::Adaptive;
    o.theta = -1;
    expectRefusalNaming("RenderOptions::theta");
    o.theta = 0;
    o.sampling = Sampling::MeanValue;
    o.transfer = nullptr;
    EXPECT_THROW((void)renderFrame(scene, cam, o), std::invalid_argument);
}

} // namespace
} // namespace tsfsl::render
