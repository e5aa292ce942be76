// The ray caster's traversal on simple domains whose chords are known in closed form (boxes), the
// camera, and the segment bookkeeping. The numerical stability suite with exact chords of hard
// cases is test_render_hard_cases.
#include "support/BrickedFile.hpp"
#include "support/HardCaseMeshes.hpp"
#include "support/MeshGenerators.hpp"
#include "tsfsl/formats/KdOrder.hpp"
#include "tsfsl/render/BrickTraversal.hpp"
#include "tsfsl/render/Camera.hpp"
#include "tsfsl/render/Scene.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <random>
#include <set>
#include <vector>

namespace tsfsl::render {
namespace {

using test::brickedFile;

// Chord of the ray's line through the box [lo, hi] (slab test).
double boxChord(const Ray& r, const Vec3& lo, const Vec3& hi) {
    double t0 = -1e300, t1 = 1e300;
    for (int a = 0; a < 3; ++a) {
        const double o = r.origin[a], d = r.direction[a];
        if (d == 0) {
            if (o < lo[a] || o > hi[a]) return 0;
            continue;
        }
        double ta = (lo[a] - o) / d, tb = (hi[a] - o) / d;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta), t1 = std::min(t1, tb);
    }
    t0 = std::max(t0, r.tMin);
    t1 = std::min(t1, r.tMax);
    return std::max(0.0, t1 - t0);
}

Vec3 unit(Vec3 v) {
    return v / norm(v);
}

struct BoxCase {
    int n;
    double jitter;
    std::int64_t maxBrickCells;
};

class BoxChords : public ::testing::TestWithParam<BoxCase> {};

// Random rays through a (perturbed) hex box, one brick or many: the in-mesh length is the box's
// chord, no ray is lost, and segments are contiguous and inside each brick's box.
TEST_P(BoxChords, RandomRaysMatchTheBoxChord) {
    const BoxCase c = GetParam();
    HexBoxOptions ho;
    ho.nx = ho.ny = ho.nz = c.n;
    ho.jitter = c.jitter;
    ho.lo = {-1, 2, 0.5};
    ho.hi = {3, 4, 1.5};
    const PolyMesh mesh = makeHexBox(ho);
    const format::TsfslFile file = brickedFile(mesh, c.maxBrickCells);
    const Scene scene(file);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    const Vec3 centre{1, 3, 1};
    int lost = 0, bad = 0;
    for (int i = 0; i < 3000; ++i) {
        Ray r;
        r.direction = unit({u(rng), u(rng), u(rng)});
        const Vec3 aim = centre + Vec3{2.2 * u(rng), 1.2 * u(rng), 0.6 * u(rng)};
        r.origin = aim - r.direction * 10;
        const auto order =
            format::bricksFrontToBack(file.nodes, {r.direction.x, r.direction.y, r.direction.z});
        double last = -1;
        std::uint32_t lastBrick = ~0u;
        bool contiguous = true;
        const RayStats s = traceRay(scene, r, order, [&](const Segment& seg) {
            const PreparedBrick& pb = scene.brick(seg.brick);
            if (seg.brick == lastBrick && std::fabs(seg.t0 - last) > 1e-9) contiguous = false;
            if (!(seg.entry.t <= seg.t0 && seg.t0 < seg.t1 && seg.t1 <= seg.exit.t))
                contiguous = false;
            const Vec3 mid = r.origin + r.direction * (0.5 * (seg.t0 + seg.t1));
            for (int a = 0; a < 3; ++a)
                if (mid[a] < pb.lo[a] - 1e-9 || mid[a] > pb.hi[a] + 1e-9) contiguous = false;
            double sum = 0;
            for (double w : seg.exit.weights)
                sum += w;
            if (std::fabs(sum - 1) > 1e-9) contiguous = false;
            last = seg.t1;
            lastBrick = seg.brick;
            return true;
        });
        const double expected = boxChord(r, ho.lo, ho.hi);
        lost += s.lost;
        if (std::fabs(s.length - expected) > 1e-6 * norm(ho.hi - ho.lo) || !contiguous) {
            if (++bad <= 5)
                ADD_FAILURE() << "ray " << i << ": length " << s.length << ", chord " << expected
                              << (contiguous ? "" : ", segments inconsistent");
        }
    }
    EXPECT_EQ(lost, 0);
    EXPECT_EQ(bad, 0);
}

INSTANTIATE_TEST_SUITE_P(Boxes, BoxChords,
                         ::testing::Values(BoxCase{4, 0, 1 << 20}, BoxCase{6, 0, 20},
                                           BoxCase{5, 0.2, 1 << 20}, BoxCase{7, 0.2, 30}));

// The renderer's walk of the kD tree (traceRay without an order, skipping subtrees the ray
// misses) must hand over the very segments of the walk over a whole front-to-back order, whether
// that order was made from the view direction or from the eye: random rays, rays along the axes
// (direction components exactly 0) and rays lying in split planes.
TEST(RayTraversal, TreeWalkGivesTheSegmentsOfEveryFrontToBackOrder) {
    HexBoxOptions ho;
    ho.nx = ho.ny = ho.nz = 7;
    ho.jitter = 0.2;
    ho.lo = {-1, 2, 0.5};
    ho.hi = {3, 4, 1.5};
    const PolyMesh mesh = makeHexBox(ho);
    const format::TsfslFile file = brickedFile(mesh, 25);
    ASSERT_GT(file.bricks.size(), 8u);
    const Scene scene(file);
    struct Seg {
        std::uint32_t brick, cell;
        double t0, t1;
        bool operator==(const Seg&) const = default;
    };
    auto collect = [&](std::vector<Seg>& out) {
        out.clear();
        return [&out](const Segment& s) {
            out.push_back({s.brick, s.cellIndex, s.t0, s.t1});
            return true;
        };
    };
    std::mt19937_64 rng(8);
    std::uniform_real_distribution<double> u(-1, 1);
    std::vector<Seg> tree, byDirection, fromEye;
    int rays = 0, crossingSeveral = 0;
    auto check = [&](const Ray& r) {
        const RayStats a = traceRay(scene, r, collect(tree));
        const auto o1 =
            format::bricksFrontToBack(file.nodes, {r.direction.x, r.direction.y, r.direction.z});
        const auto o2 =
            format::bricksFrontToBackFromEye(file.nodes, {r.origin.x, r.origin.y, r.origin.z});
        const RayStats b = traceRay(scene, r, o1, collect(byDirection));
        (void)traceRay(scene, r, o2, collect(fromEye));
        ASSERT_TRUE(tree == byDirection) << "ray " << rays << ": " << tree.size() << " segments, "
                                         << byDirection.size() << " by the direction's order";
        ASSERT_TRUE(tree == fromEye) << "ray " << rays;
        EXPECT_EQ(a.steps, b.steps);
        EXPECT_EQ(a.length, b.length);
        std::set<std::uint32_t> bricks;
        for (const Seg& s : tree)
            bricks.insert(s.brick);
        crossingSeveral += bricks.size() > 2;
        ++rays;
    };
    const Vec3 centre{1, 3, 1};
    for (int i = 0; i < 1500; ++i) {
        Ray r;
        r.direction = unit({u(rng), u(rng), u(rng)});
        r.origin = centre + Vec3{2.2 * u(rng), 1.2 * u(rng), 0.6 * u(rng)} - r.direction * 10;
        check(r);
    }
    // Along each axis, through the middle of cells and through the box's split planes (the
    // planes of the node boxes: every brick face coordinate).
    std::vector<std::vector<double>> planes(3);
    for (const format::Brick& b : file.bricks)
        for (int a = 0; a < 3; ++a)
            planes[a].push_back(b.lo[a]), planes[a].push_back(b.hi[a]);
    for (int axis = 0; axis < 3; ++axis)
        for (int sign : {1, -1})
            for (int i = 0; i < 60; ++i) {
                Ray r;
                Vec3 d;
                (axis == 0 ? d.x : axis == 1 ? d.y : d.z) = sign;
                r.direction = d;
                Vec3 o = centre + Vec3{2.2 * u(rng), 1.2 * u(rng), 0.6 * u(rng)};
                const int b = (axis + 1) % 3; // one coordinate across the ray on a brick face
                const auto& p = planes[b];
                (b == 0 ? o.x : b == 1 ? o.y : o.z) = p[std::size_t(i) % p.size()];
                r.origin = o - d * 10;
                check(r);
            }
    EXPECT_GT(crossingSeveral, rays / 4);
}

// A planted fault: the brick walker must fail (lose rays or miss length) when the links lie.
TEST(RayTraversal, CorruptedLinkIsNoticed) {
    HexBoxOptions ho;
    ho.nx = ho.ny = ho.nz = 3;
    const PolyMesh mesh = makeHexBox(ho);
    format::TsfslFile file = brickedFile(mesh, 1 << 20);
    // Redirect every interior face's back link to one boundary face: a walk stepping backwards
    // through an interior face lands in the wrong cell.
    format::Brick& b = file.bricks[0];
    const format::BrickWalker walker(b);
    std::vector<std::uint32_t> interior;
    std::uint32_t boundary = 0;
    walker.forEachFace([&](std::uint32_t f) {
        const std::uint32_t l = format::linkOf(b.words[f]);
        if (l < format::kLinkOutsideBrick)
            interior.push_back(f);
        else
            boundary = f;
    });
    ASSERT_FALSE(interior.empty());
    for (std::uint32_t f : interior)
        b.words[f] = (b.words[f] & ~format::kLinkMask) | boundary;
    const Scene scene(file);
    int wrong = 0;
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.05, 0.95);
    for (int i = 0; i < 200; ++i) {
        Ray r;
        r.direction = unit({u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5});
        r.origin = Vec3{u(rng), u(rng), u(rng)} - r.direction * 5;
        const RayStats s = traceRay(scene, r);
        if (s.lost || std::fabs(s.length - boxChord(r, ho.lo, ho.hi)) > 1e-6) ++wrong;
    }
    EXPECT_GT(wrong, 50);
}

// Orthographic views walk in view space (vertices rotated so that rays run along +z), while the
// ray setup stays in the world frame. A ray that only touches a cell at an edge or a vertex, as
// pixel centres on a regular mesh's vertices do, is found by the setup and may be missed by the
// rotated vertices: that must be no lost ray, and the thickness must be the world-frame walk's.
TEST(RayTraversal, ViewSpaceWalkLosesNoRayThatTouchesACell) {
    using namespace test::hard;
    const std::vector<double> c = uniformCoords(6);
    const struct {
        const char* name;
        PolyMesh mesh;
    } meshes[] = {{"tets", tetGrid(c, c, c)},
                  {"jittered hexes", hexBox(5, 5, 5, 0.2, 7)},
                  {"polygon faces", subdivideEdges(hexBox(4, 4, 4, 0.15, 2), 0.6, 0.6, 2)}};
    std::uint64_t rays = 0, entered = 0;
    for (const auto& m : meshes) {
        for (const std::int64_t maxCells : {std::int64_t{1} << 20, std::int64_t{40}}) {
            const format::TsfslFile file = brickedFile(m.mesh, maxCells);
            const Scene scene(file);
            for (const double azimuth : {0.0, 30.0, 45.0, 90.0, 137.0})
                for (const int width : {20, 31, 40, 47}) {
                    ViewSpec spec;
                    spec.azimuth = azimuth;
                    spec.elevation = azimuth == 0 ? 0 : 20;
                    spec.width = width, spec.height = width * 3 / 4;
                    const Camera cam = makeCamera(spec, scene.lo(), scene.hi());
                    const std::vector<std::uint32_t> order = format::bricksFrontToBack(
                        file.nodes, {cam.direction.x, cam.direction.y, cam.direction.z});
                    const ViewSpace view = makeViewSpace(scene, cam.right, cam.direction);
                    for (int y = 0; y < spec.height; ++y)
                        for (int x = 0; x < spec.width; ++x) {
                            SCOPED_TRACE(testing::Message()
                                         << m.name << ", bricks of " << maxCells << ", azimuth "
                                         << azimuth << ", " << width << " wide, pixel " << x << " "
                                         << y);
                            const Ray r = cam.primaryRay(x, y);
                            const RayStats world = traceRay(scene, r, order, SegmentVisitor{});
                            const RayStats inView =
                                traceRay(scene, r, order, SegmentVisitor{}, &view);
                            ASSERT_FALSE(world.lost);
                            ASSERT_FALSE(inView.lost) << inView.lostEvents << " lost walks";
                            ASSERT_NEAR(inView.length, world.length, 1e-9);
                            ++rays, entered += world.length > 0;
                        }
                }
        }
    }
    EXPECT_GT(entered, rays / 4); // the views do look at the meshes
}

TEST(Camera, DefaultViewFramesTheBounds) {
    ViewSpec v;
    v.width = 200, v.height = 100;
    for (Projection p : {Projection::Orthographic, Projection::Perspective}) {
        v.projection = p;
        const Camera cam = makeCamera(v, {0, 0, 0}, {2, 1, 1});
        EXPECT_NEAR(norm(cam.direction), 1, 1e-12);
        EXPECT_NEAR(dot(cam.direction, cam.up), 0, 1e-12);
        EXPECT_NEAR(dot(cam.direction, cam.right), 0, 1e-12);
        // the centre pixel's ray passes (nearly) through the box centre
        const Ray r = cam.primaryRay(100, 50);
        const Vec3 q = Vec3{1, 0.5, 0.5} - r.origin;
        EXPECT_LT(norm(cross(q, r.direction)), 0.05);
        // every corner of the box projects inside the image
        for (int c = 0; c < 8; ++c) {
            const Vec3 corner{c & 1 ? 2.0 : 0.0, c & 2 ? 1.0 : 0.0, c & 4 ? 1.0 : 0.0};
            const Vec3 rel = corner - cam.eye;
            double x, y;
            if (p == Projection::Orthographic) {
                x = dot(rel, cam.right) / cam.pixelWidth, y = dot(rel, cam.up) / cam.pixelHeight;
                EXPECT_GT(dot(rel, cam.direction), 0);
            } else {
                const double z = dot(rel, cam.direction);
                const double s = 2 * std::tan(cam.viewAngle * M_PI / 360) / v.height;
                x = dot(rel, cam.right) / z / s, y = dot(rel, cam.up) / z / s;
            }
            EXPECT_LT(std::fabs(x), 100) << c;
            EXPECT_LT(std::fabs(y), 50) << c;
        }
    }
    // azimuth 0, elevation 0: ParaView's default, looking down -z with +y up
    v.azimuth = 0, v.elevation = 0;
    const Camera cam = makeCamera(v, {0, 0, 0}, {1, 1, 1});
    EXPECT_NEAR(cam.direction.z, -1, 1e-12);
    EXPECT_NEAR(cam.up.y, 1, 1e-12);
    EXPECT_NEAR(cam.right.x, 1, 1e-12);
    v.elevation = 90;
    EXPECT_NEAR(makeCamera(v, {0, 0, 0}, {1, 1, 1}).direction.y, -1, 1e-12);
}

TEST(Camera, BadSpecsAreRefused) {
    ViewSpec v;
    v.width = 0;
    EXPECT_THROW((void)makeCamera(v, {0, 0, 0}, {1, 1, 1}), std::invalid_argument);
    v = {};
    v.zoom = 0;
    EXPECT_THROW((void)makeCamera(v, {0, 0, 0}, {1, 1, 1}), std::invalid_argument);
    v = {};
    v.eye = Vec3{0.5, 0.5, 0.5};
    EXPECT_THROW((void)makeCamera(v, {0, 0, 0}, {1, 1, 1}), std::invalid_argument);
    v = {};
    v.eye = Vec3{0.5, 5, 0.5};
    v.up = Vec3{0, 1, 0};
    EXPECT_THROW((void)makeCamera(v, {0, 0, 0}, {1, 1, 1}), std::invalid_argument);
    v = {};
    EXPECT_THROW((void)makeCamera(v, {1, 0, 0}, {0, 1, 1}), std::invalid_argument);
}

} // namespace
} // namespace tsfsl::render
