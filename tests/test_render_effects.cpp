// The scene effects (render/Effects.hpp, docs/scene.md) against closed forms on generated boxes:
// the iso-surface of a linear field is its plane, the silhouette of a box is the formula at its
// entry and exit faces, shaded cell faces under an ambient light are cell sampling, a DOI of 0
// leaves the boundary alone and a DOI of 1 changes nothing, clip planes cut the optical depth,
// skipped and resampled bricks keep the picture; the default density's mean thickness.
#include "support/BrickedFile.hpp"
#include "support/FieldIndex.hpp"
#include "support/HardCaseMeshes.hpp"
#include "support/MeshGenerators.hpp"
#include "tsfsl/render/BrickPlan.hpp"
#include "tsfsl/render/CellSampling.hpp"
#include "tsfsl/render/ReadableDefaults.hpp"
#include "tsfsl/render/Renderer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <string>

namespace tsfsl::render {
namespace {

// The linear field f(x) = kGrad . x + 1/16: dyadic, so that on the unjittered box its values at
// the points and the fans' centroids are exact in float.
const Vec3 kGrad{0.25, 0.5, -0.125};
double linearField(const Vec3& p) {
    return dot(kGrad, p) + 0.0625;
}

// A box [0,2]x[0,1]x[0,1.5] of hexahedra (edges 1/4, jittered by `jitter`), a third of its faces
// split into fans (general polyhedra), with fields "f" (linear, point), "c" (cell values 0..1,
// cell) and "one" (cell).
PolyMesh fieldBox(double jitter, bool split) {
    HexBoxOptions ho;
    ho.nx = 8, ho.ny = 4, ho.nz = 6;
    ho.hi = {2, 1, 1.5};
    ho.jitter = jitter;
    PolyMesh mesh = makeHexBox(ho);
    if (split) {
        std::vector<Label> faces;
        for (Label f = 0; f < mesh.nFaces(); f += 3)
            faces.push_back(f);
        mesh = splitFacesIntoFans(mesh, faces);
    }
    mesh.fields.clear();
    Field f{"f", FieldCentring::Point, 1, {}};
    for (const Vec3& p : mesh.points)
        f.values.push_back(linearField(p));
    Field c{"c", FieldCentring::Cell, 1, {}};
    for (Label i = 0; i < mesh.nCells; ++i)
        c.values.push_back(double(i % 7) / 6);
    Field one{"one", FieldCentring::Cell, 1, std::vector<double>(std::size_t(mesh.nCells), 1.0)};
    mesh.fields.push_back(std::move(f));
    mesh.fields.push_back(std::move(c));
    mesh.fields.push_back(std::move(one));
    return mesh;
}

using test::brickedFile;

using test::fieldIndex;

Camera camera(const Scene& scene, Projection p, double azimuth, double elevation) {
    ViewSpec v;
    v.width = 80, v.height = 60, v.projection = p, v.azimuth = azimuth, v.elevation = elevation;
    return makeCamera(v, scene.lo(), scene.hi());
}

// The ray's interval in the box [lo, hi] and the axes of its entry and exit faces.
struct BoxHit {
    double t0 = -HUGE_VAL, t1 = HUGE_VAL;
    int in = -1, out = -1;
    double margin = HUGE_VAL; // how far the entry and exit are from a box edge (in t)
};
BoxHit boxHit(const Ray& r, const Vec3& lo, const Vec3& hi) {
    BoxHit h;
    std::array<double, 3> ta{}, tb{};
    for (int a = 0; a < 3; ++a) {
        if (r.direction[a] == 0) {
            ta[a] = -HUGE_VAL, tb[a] = HUGE_VAL;
            if (r.origin[a] < lo[a] || r.origin[a] > hi[a]) h.t0 = 1, h.t1 = 0;
            continue;
        }
        ta[a] = (lo[a] - r.origin[a]) / r.direction[a];
        tb[a] = (hi[a] - r.origin[a]) / r.direction[a];
        if (ta[a] > tb[a]) std::swap(ta[a], tb[a]);
        if (ta[a] > h.t0) h.t0 = ta[a], h.in = a;
        if (tb[a] < h.t1) h.t1 = tb[a], h.out = a;
    }
    for (int a = 0; a < 3; ++a) {
        if (a != h.in) h.margin = std::min(h.margin, std::fabs(h.t0 - ta[a]));
        if (a != h.out) h.margin = std::min(h.margin, std::fabs(h.t1 - tb[a]));
    }
    return h;
}

// f(ray, box hit, the pixel's RGB) for each pixel whose ray crosses the box [0,2]x[0,1]x[0,1.5]
// of fieldBox away from its edges; returns how many there were.
template <class F> int forEachBoxPixel(const Camera& cam, const FloatImage& img, F&& f) {
    int n = 0;
    for (int py = 0; py < cam.height; ++py)
        for (int px = 0; px < cam.width; ++px) {
            const Ray ray = cam.primaryRay(px, py);
            const BoxHit b = boxHit(ray, {0, 0, 0}, {2, 1, 1.5});
            if (!(b.t0 < b.t1) || b.margin < 1e-6) continue;
            f(ray, b, &img.pixels[3 * (std::size_t(py) * cam.width + px)]);
            ++n;
        }
    return n;
}

TransferFunction grayRamp(double lo, double hi, double density) {
    return TransferFunction({{0, {0.2f, 0.4f, 0.9f}}, {1, {1, 0.8f, 0.1f}}}, {{0, 0.1}, {1, 1}}, lo,
                            hi, density);
}

// The iso-surface of a linear field in a box is a plane: every hit lies on it to 1e-9 where the
// file holds the field exactly (dyadic points and values), to float rounding on jittered points;
// and every ray that crosses the plane inside the box hits it (a crossing within rounding of the
// box's boundary aside). Polyhedra, several bricks, both projections, two iso values.
TEST(RenderEffects, IsoSurfaceOfALinearFieldIsItsPlane) {
    for (const double jitter : {0.0, 0.2}) {
        const format::TsfslFile file = brickedFile(fieldBox(jitter, true), 30);
        ASSERT_GT(file.bricks.size(), 1u);
        const Scene scene(file);
        const TransferFunction tf = grayRamp(0, 1.2, 1);
        for (const double w : {0.3, 0.7})
            for (const Projection p : {Projection::Orthographic, Projection::Perspective}) {
                RenderOptions o;
                o.field = fieldIndex(file, "f");
                o.sampling = Sampling::Linear;
                o.transfer = &tf;
                o.depth = true;
                o.effects.model = OpticalModel::Iso;
                o.effects.isoValues = {w};
                const Camera cam = camera(scene, p, 35, 25);
                const RenderResult r = renderFrame(scene, cam, o);
                ASSERT_EQ(r.stats.raysLost, 0u);
                int hits = 0, expected = 0, mismatched = 0;
                double worst = 0;
                for (int py = 0; py < cam.height; ++py)
                    for (int px = 0; px < cam.width; ++px) {
                        const Ray ray = cam.primaryRay(px, py);
                        const double t = r.depth[std::size_t(py) * cam.width + px];
                        const BoxHit b = boxHit(ray, {0, 0, 0}, {2, 1, 1.5});
                        const double ts = (w - linearField(ray.origin)) / dot(kGrad, ray.direction);
                        const bool crosses = b.t0 < b.t1 && ts > b.t0 && ts < b.t1;
                        const bool nearEdge =
                            std::fabs(ts - b.t0) < 1e-6 || std::fabs(ts - b.t1) < 1e-6;
                        expected += crosses;
                        if (std::isfinite(t)) {
                            ++hits;
                            worst = std::max(
                                worst, std::fabs(linearField(ray.origin + ray.direction * t) - w) /
                                           norm(kGrad));
                        }
                        mismatched += crosses != std::isfinite(t) && !nearEdge;
                    }
                EXPECT_GT(expected, 300) << w;
                EXPECT_EQ(mismatched, 0)
                    << "iso " << w << " hits " << hits << " expected " << expected;
                // the distance to the plane, world units (the box is 2.7 across)
                EXPECT_LT(worst, jitter == 0 ? 1e-9 : 1e-6) << "iso " << w << " jitter " << jitter;
            }
    }
}

// The boundary techniques on a box, each its formula at the entry and exit faces, whose normals
// are the axes: silhouette opacity (1 - |n.d|)^e at both, composited; surface the headlight's
// Blinn-Phong colour at the entry with the surface opacity; shaded backface that colour, opaque,
// at the exit. With lambda 0 the volume is transparent and every brick empty (the boundary from
// the BVH); with the walk kept (no skipping) the walk's crossings give the same picture.
TEST(RenderEffects, BoundaryTechniquesOfABoxAreTheirFormulas) {
    const format::TsfslFile file = brickedFile(fieldBox(0.15, true), 30);
    const Scene scene(file);
    const TransferFunction tf = grayRamp(0, 1, 5);
    for (const BoundaryStyle style :
         {BoundaryStyle::Silhouette, BoundaryStyle::Surface, BoundaryStyle::ShadedBackface})
        for (const bool skip : {true, false}) {
            RenderOptions o;
            o.field = fieldIndex(file, "c");
            o.sampling = Sampling::Cell;
            o.transfer = &tf;
            o.terminationOpacity = 2;
            o.effects.boundary = style;
            o.effects.silhouetteExponent = 2;
            o.effects.focus.lambda = 0;
            o.effects.skipEmptyBricks = skip;
            const Effects& e = o.effects;
            // the headlight's colour of a face seen at |cos| = c
            auto shaded = [&](float channel, double c) {
                return std::min(1.0, channel * (e.light.ambient + e.light.diffuse * c) +
                                         e.light.specular * std::pow(c, e.light.shininess));
            };
            for (const Projection p : {Projection::Orthographic, Projection::Perspective}) {
                const Camera cam = camera(scene, p, 40, 30);
                const RenderResult r = renderFrame(scene, cam, o);
                EXPECT_EQ(r.stats.emptyBricks, skip ? file.bricks.size() : 0u);
                const Rgb c = e.boundaryColor;
                int checked = 0;
                double worst = 0;
                for (int py = 0; py < cam.height; ++py)
                    for (int px = 0; px < cam.width; ++px) {
                        const Ray ray = cam.primaryRay(px, py);
                        const BoxHit b = boxHit(ray, {0, 0, 0}, {2, 1, 1.5});
                        const float* got = &r.image.pixels[3 * (std::size_t(py) * cam.width + px)];
                        if (!(b.t0 < b.t1)) {
                            EXPECT_EQ(got[0], 0.0f) << px << "," << py;
                            continue;
                        }
                        if (b.margin < 1e-6) continue; // through an edge of the box
                        const double cIn = std::fabs(ray.direction[b.in]);
                        const double cOut = std::fabs(ray.direction[b.out]);
                        double want = 0;
                        switch (style) {
                        case BoundaryStyle::Silhouette: {
                            const double aIn = std::pow(1 - cIn, 2), aOut = std::pow(1 - cOut, 2);
                            want = c.r * (aIn + (1 - aIn) * aOut);
                            break;
                        }
                        case BoundaryStyle::Surface:
                            want = e.surfaceOpacity * shaded(c.r, cIn);
                            break;
                        default:
                            want = shaded(c.r, cOut);
                            break;
                        }
                        worst =
                            std::max({worst, std::fabs(got[0] - want), std::fabs(got[2] - want)});
                        ++checked;
                    }
                EXPECT_GT(checked, 1000);
                EXPECT_LT(worst, 2e-6) << boundaryStyleName(style) << " skip " << skip;
            }
        }
}

// smooth-iso on a constant field (cell sampling): lambda = 1 - 2|s_win - 1/2| is constant, so the
// pixel is the closed form 1 - exp(-density lambda L) of the colour lambda tf + (1 - lambda) c_l.
TEST(RenderEffects, SmoothIsoOfAConstantFieldIsItsClosedForm) {
    const format::TsfslFile file = brickedFile(fieldBox(0.2, true), 30);
    const Scene scene(file);
    const double density = 1.3;
    // "one" = 1 at 0.3 of the window [0.7, 1.7]: lambda = 1 - 2 * 0.2 = 0.6
    const TransferFunction tf({{0, {0, 0, 1}}, {1, {1, 0, 0}}}, {{0, 1}, {1, 1}}, 0.7, 1.7,
                              density);
    RenderOptions o;
    o.field = fieldIndex(file, "one");
    o.sampling = Sampling::Cell;
    o.transfer = &tf;
    o.terminationOpacity = 2;
    o.effects.model = OpticalModel::SmoothIso;
    const double lambda = 0.6;
    const TransferSample ts = tf(1.0);
    const Rgb cl = o.effects.focus.contextLuminance;
    const Camera cam = camera(scene, Projection::Perspective, 30, 20);
    const RenderResult r = renderFrame(scene, cam, o);
    double worst = 0;
    const int checked =
        forEachBoxPixel(cam, r.image, [&](const Ray&, const BoxHit& b, const float* got) {
            const double a = 1 - std::exp(-density * lambda * (b.t1 - b.t0));
            worst = std::max({worst,
                              std::fabs(got[0] - a * (lambda * ts.color.r + (1 - lambda) * cl.r)),
                              std::fabs(got[2] - a * (lambda * ts.color.b + (1 - lambda) * cl.b))});
        });
    EXPECT_GT(checked, 1000);
    EXPECT_LT(worst, 2e-6);
}

// Under a light that is all ambient, shaded cell faces are one sample per cell: cell sampling.
TEST(RenderEffects, ShadedCellFacesUnderAmbientLightAreCellSampling) {
    const format::TsfslFile file = brickedFile(fieldBox(0.2, true), 40);
    const Scene scene(file);
    const TransferFunction tf = grayRamp(0, 1, 3);
    RenderOptions plain;
    plain.field = fieldIndex(file, "c");
    plain.sampling = Sampling::Cell;
    plain.transfer = &tf;
    RenderOptions faces = plain;
    faces.effects.model = OpticalModel::ShadedCellFaces;
    faces.effects.light = {1, 0, 0, 1};
    for (const Projection p : {Projection::Orthographic, Projection::Perspective}) {
        const Camera cam = camera(scene, p, 25, 15);
        const RenderResult a = renderFrame(scene, cam, plain), b = renderFrame(scene, cam, faces);
        ASSERT_EQ(a.image.pixels.size(), b.image.pixels.size());
        double worst = 0;
        for (std::size_t i = 0; i < a.image.pixels.size(); ++i)
            worst = std::max(worst, double(std::fabs(a.image.pixels[i] - b.image.pixels[i])));
        EXPECT_LT(worst, 1e-6);
        // and a directional light changes the picture (the shading is there)
        RenderOptions lit = faces;
        lit.effects.light = {};
        const RenderResult l = renderFrame(scene, cam, lit);
        double diff = 0;
        for (std::size_t i = 0; i < a.image.pixels.size(); ++i)
            diff = std::max(diff, double(std::fabs(a.image.pixels[i] - l.image.pixels[i])));
        EXPECT_GT(diff, 0.01);
    }
}

double maxDifference(const FloatImage& a, const FloatImage& b) {
    EXPECT_EQ(a.pixels.size(), b.pixels.size());
    double worst = 0;
    for (std::size_t i = 0; i < a.pixels.size() && i < b.pixels.size(); ++i)
        worst = std::max(worst, double(std::fabs(a.pixels[i] - b.pixels[i])));
    return worst;
}

// DOI 0 everywhere draws only the boundary (the same as a transparent volume), and skips every
// brick; DOI 1 everywhere is the render without a DOI, with and without a boundary technique.
TEST(RenderEffects, DoiZeroDrawsTheBoundaryAndDoiOneChangesNothing) {
    const format::TsfslFile file = brickedFile(fieldBox(0.2, true), 30);
    const Scene scene(file);
    const TransferFunction tf = grayRamp(0, 1.2, 2), clear = grayRamp(0, 1.2, 0);
    const Camera cam = camera(scene, Projection::Perspective, 30, 20);
    for (const BoundaryStyle boundary : {BoundaryStyle::None, BoundaryStyle::Silhouette,
                                         BoundaryStyle::Surface, BoundaryStyle::ShadedBackface}) {
        RenderOptions base;
        base.field = fieldIndex(file, "f");
        base.sampling = Sampling::Linear;
        base.transfer = &tf;
        base.effects.boundary = boundary;
        const std::size_t c = fieldIndex(file, "c");
        RenderOptions zero = base, one = base, transparent = base;
        zero.effects.hasDoi = one.effects.hasDoi = true;
        zero.effects.doi.brush = {c, 2, 3, 0.5}; // c lies in [0, 1]
        one.effects.doi.op = DegreeOfInterest::Op::And;
        one.effects.doi.operands = {DegreeOfInterest{}, DegreeOfInterest{}};
        one.effects.doi.operands[0].brush = {c, -1, 2, 0};
        one.effects.doi.operands[1].brush = {fieldIndex(file, "f"), -5, 5, 1};
        transparent.transfer = &clear;
        const RenderResult rz = renderFrame(scene, cam, zero);
        const RenderResult rt = renderFrame(scene, cam, transparent);
        EXPECT_EQ(rz.stats.emptyBricks, file.bricks.size());
        EXPECT_EQ(rz.stats.segments, 0u);
        EXPECT_LT(maxDifference(rz.image, rt.image), 1e-6) << boundaryStyleName(boundary);
        const RenderResult ro = renderFrame(scene, cam, one), rb = renderFrame(scene, cam, base);
        EXPECT_LT(maxDifference(ro.image, rb.image), 1e-6) << boundaryStyleName(boundary);
        if (boundary == BoundaryStyle::None) { // nothing at all: the background
            EXPECT_EQ(*std::max_element(rz.image.pixels.begin(), rz.image.pixels.end()), 0.0f);
        }
    }
}

// Bricks the transfer function hides are skipped, and the picture stays what the walk gives.
TEST(RenderEffects, SkippedEmptyBricksKeepThePicture) {
    const format::TsfslFile file = brickedFile(fieldBox(0.2, true), 25);
    const Scene scene(file);
    // transparent below f = 0.7: the low corner of the box
    const TransferFunction tf({{0, {1, 1, 1}}, {1, {1, 0.2f, 0.2f}}}, {{0, 0}, {0.5, 0}, {1, 1}},
                              0.4, 1.0, 4);
    RenderOptions on;
    on.field = fieldIndex(file, "f");
    on.sampling = Sampling::Linear;
    on.transfer = &tf;
    RenderOptions off = on;
    off.effects.skipEmptyBricks = false;
    const Camera cam = camera(scene, Projection::Orthographic, 20, 30);
    const RenderResult a = renderFrame(scene, cam, on), b = renderFrame(scene, cam, off);
    EXPECT_GT(a.stats.emptyBricks, 0u);
    EXPECT_EQ(b.stats.emptyBricks, 0u);
    EXPECT_LT(a.stats.steps, b.stats.steps);
    EXPECT_EQ(maxDifference(a.image, b.image), 0.0);
}

// A clip plane through the middle of the box, seen along its normal: half the optical depth.
TEST(RenderEffects, ClipPlaneHalvesTheOpticalDepth) {
    const format::TsfslFile file = brickedFile(fieldBox(0.2, true), 30);
    const Scene scene(file);
    const double density = 1.7;
    const TransferFunction tf({{0, {1, 1, 1}}, {1, {1, 1, 1}}}, {{0, 1}, {1, 1}}, 0, 2, density);
    RenderOptions o;
    o.field = fieldIndex(file, "one");
    o.sampling = Sampling::Cell;
    o.transfer = &tf;
    o.terminationOpacity = 2;
    o.effects.clip.push_back({{0, 0, 0.6}, {0, 0, 1}});               // keeps z >= 0.6 of [0, 1.5]
    const Camera cam = camera(scene, Projection::Orthographic, 0, 0); // along -z
    const RenderResult r = renderFrame(scene, cam, o);
    double worst = 0;
    const int covered =
        forEachBoxPixel(cam, r.image, [&](const Ray&, const BoxHit&, const float* got) {
            worst = std::max(worst, std::fabs(got[0] - (1 - std::exp(-density * 0.9))));
        });
    EXPECT_GT(covered, 800);
    EXPECT_LT(worst, 2e-6);
}

// Resampled bricks: a linear field is resampled exactly and trilinear interpolation keeps it, so
// the grid's ray march is close to the walk; the plan counts what it did.
TEST(RenderEffects, StructuredBricksApproximateTheWalk) {
    const format::TsfslFile file = brickedFile(fieldBox(0.2, true), 30);
    const Scene scene(file);
    const TransferFunction tf = grayRamp(0, 1.2, 2);
    RenderOptions o;
    o.field = fieldIndex(file, "f");
    o.sampling = Sampling::Linear;
    o.transfer = &tf;
    const Camera cam = camera(scene, Projection::Perspective, 30, 20);
    const RenderResult walk = renderFrame(scene, cam, o);
    BrickPlanOptions po;
    po.unstructuredBytes = 0;
    po.resolution = 24;
    const BrickPlan plan = planBricks(scene, o, po);
    EXPECT_EQ(plan.structured, file.bricks.size());
    EXPECT_EQ(plan.gridBytes, file.bricks.size() * 4 * 24 * 24 * 24);
    for (const StructuredGrid& g : plan.grids)
        for (int k = 0; k < g.n; k += 5)
            for (int i = 0; i < g.n; i += 3) {
                const Vec3 p = g.lo + Vec3{(i + 0.5) / g.n * (g.hi.x - g.lo.x),
                                           (k + 0.5) / g.n * (g.hi.y - g.lo.y),
                                           (k + 0.5) / g.n * (g.hi.z - g.lo.z)};
                EXPECT_NEAR(g.values[g.at(i, k, k)], linearField(p), 2e-6); // (float storage)
            }
    o.plan = &plan;
    const RenderResult grid = renderFrame(scene, cam, o);
    EXPECT_EQ(grid.stats.structuredBricks, file.bricks.size());
    EXPECT_LT(maxDifference(walk.image, grid.image), 0.02);
    // a budget for every brick resamples none
    po.unstructuredBytes = 1e12;
    EXPECT_EQ(planBricks(scene, o, po).structured, 0u);
}

// The gradient by the divergence theorem is exact for a linear field on polyhedra: to rounding
// where the file holds the field exactly, to float rounding on jittered points.
TEST(RenderEffects, CellGradientIsExactForALinearField) {
    for (const double jitter : {0.0, 0.2}) {
        const format::TsfslFile file = brickedFile(fieldBox(jitter, true), 1 << 20);
        const Scene scene(file);
        const PreparedBrick& pb = scene.brick(0);
        const auto& f = pb.brick->fields[fieldIndex(file, "f")];
        CellBoundary cell;
        double worst = 0;
        for (std::uint32_t c = 0; c < pb.brick->nCells; ++c) {
            gatherCellBoundary(pb.walker, pb.positions, pb.walker.firstFace(c), cell);
            worst = std::max(worst, norm(cellGradient(cell, f) - kGrad));
        }
        EXPECT_LT(worst, jitter == 0 ? 1e-12 : 1e-5) << "jitter " << jitter;
    }
}

// The default density's thickness: the box's depth seen along an axis, V / projected area
// obliquely.
TEST(RenderEffects, MeanThicknessOfABox) {
    const format::TsfslFile file = brickedFile(fieldBox(0.2, true), 30);
    EXPECT_NEAR(meanThickness(file, {0, 0, -1}), 1.5, 1e-9);
    EXPECT_NEAR(meanThickness(file, {1, 0, 0}), 2.0, 1e-9);
    const Vec3 d = normalized(Vec3{1, 2, -3});
    const double projected =
        std::fabs(d.x) * 1 * 1.5 + std::fabs(d.y) * 2 * 1.5 + std::fabs(d.z) * 2;
    EXPECT_NEAR(meanThickness(file, d), 3.0 / projected, 1e-9);
}

// The default density does not depend on the bricking: on an L-shaped domain, whose inner walls
// lie on split planes of small bricks (a rule by position counted no face there), and with cells
// stored in several bricks.
TEST(RenderEffects, DefaultDensityIgnoresTheBricks) {
    PolyMesh mesh = test::hard::concaveBox(8, 0, 1);
    Field f;
    f.name = "f";
    for (Label c = 0; c < mesh.nCells; ++c)
        f.values.push_back(0.01 * (c % 37));
    mesh.fields.push_back(f);
    const format::TsfslFile one = brickedFile(mesh, 1 << 20);
    ASSERT_EQ(one.bricks.size(), 1u);
    // an L of volume 3/4: along z every ray crosses the whole depth
    EXPECT_NEAR(meanThickness(one, {0, 0, -1}), 1.0, 1e-12);
    const TransferFunction tf = grayRamp(0, 0.36, 1);
    for (const std::int64_t cells : {8, 16, 24, 48, 96, 192}) {
        const format::TsfslFile many = brickedFile(mesh, cells);
        ASSERT_GT(many.bricks.size(), 1u);
        for (const Vec3& d :
             {Vec3{0, 0, -1}, Vec3{-1, 0, 0}, Vec3{0, -1, 0}, normalized(Vec3{1, 2, -3})})
            EXPECT_NEAR(meanThickness(many, d), meanThickness(one, d), 1e-12)
                << cells << " cells a brick, along " << d.x << " " << d.y << " " << d.z;
        EXPECT_NEAR(meanOpacity(tf, many, 0), meanOpacity(tf, one, 0), 1e-12) << cells;
    }
}

// What the effects cannot do is refused, naming it.
TEST(RenderEffects, EffectsThatDoNotFitAreRefused) {
    const format::TsfslFile file = brickedFile(fieldBox(0, false), 1 << 20);
    const Scene scene(file);
    const TransferFunction tf = grayRamp(0, 1, 1);
    const Camera cam = camera(scene, Projection::Orthographic, 0, 0);
    auto refused = [&](RenderOptions o, const std::string& needle) {
        o.transfer = &tf;
        try {
            (void)renderFrame(scene, cam, o);
            ADD_FAILURE() << "accepted: " << needle;
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    RenderOptions iso;
    iso.field = fieldIndex(file, "f");
    iso.sampling = Sampling::Linear;
    iso.effects.model = OpticalModel::Iso;
    refused(iso, "at least one iso value");
    RenderOptions isoCell = iso;
    isoCell.field = fieldIndex(file, "c");
    isoCell.sampling = Sampling::Cell;
    isoCell.effects.isoValues = {0.5};
    refused(isoCell, "point-centred");
    RenderOptions dvrIso;
    dvrIso.field = fieldIndex(file, "f");
    dvrIso.sampling = Sampling::Linear;
    dvrIso.effects.isoValues = {0.5};
    refused(dvrIso, "iso optical model only");
    RenderOptions doi = dvrIso;
    doi.effects.isoValues.clear();
    doi.effects.hasDoi = true;
    doi.effects.doi.brush = {99, 0, 1, 0};
    refused(doi, "field index");
    RenderOptions clip = doi;
    clip.effects.hasDoi = false;
    clip.effects.clip.push_back({{0, 0, 0}, {0, 0, 0}});
    refused(clip, "non-zero normal");
}

} // namespace
} // namespace tsfsl::render
