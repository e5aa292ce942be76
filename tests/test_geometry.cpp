#include "support/MeshGenerators.hpp"
#include "support/TestSupport.hpp"
#include "tsfsl/mesh/Geometry.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <utility>
#include <vector>

using namespace tsfsl;

namespace {

void expectVecNear(const Vec3& a, const Vec3& b, double tol) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

using test::singleCell;

// The prism swept by a counter-clockwise xy polygon along `shift`: faces oriented outward.
PolyMesh extrude(const std::vector<std::pair<double, double>>& ccw, Vec3 shift) {
    const auto n = static_cast<Label>(ccw.size());
    std::vector<Vec3> pts;
    for (const auto& [x, y] : ccw)
        pts.push_back({x, y, 0});
    for (const auto& [x, y] : ccw)
        pts.push_back(Vec3{x, y, 0} + shift);
    std::vector<std::vector<Label>> faces;
    std::vector<Label> bottom, top;
    for (Label i = 0; i < n; ++i)
        bottom.push_back((n - i) % n), top.push_back(n + i);
    faces.push_back(bottom);
    faces.push_back(top);
    for (Label i = 0; i < n; ++i) {
        const Label j = (i + 1) % n;
        faces.push_back({i, j, j + n, i + n});
    }
    return singleCell(std::move(pts), faces);
}

struct Computed {
    CellFaces cellFaces;
    std::vector<FaceGeometry> faces;
    std::vector<CellGeometry> cells;
};

Computed compute(const PolyMesh& m) {
    Computed c{buildCellFaces(m), computeFaceGeometry(m), {}};
    c.cells = computeCellGeometry(m, c.cellFaces, c.faces);
    return c;
}

} // namespace

TEST(FaceGeometry, TriangleIsTakenDirectly) {
    const std::vector<Vec3> pts{{1, 0, 0}, {0, 2, 0}, {0, 0, 3}};
    const std::vector<Label> tri{0, 1, 2};
    const FaceGeometry g = faceGeometry(pts, tri);
    expectVecNear(g.centre, {1.0 / 3, 2.0 / 3, 1.0}, 1e-15);
    // 0.5 * (p1 - p0) x (p2 - p0) = 0.5 * (-1,2,0) x (-1,0,3) = 0.5 * (6, 3, 2)
    expectVecNear(g.area, {3.0, 1.5, 1.0}, 1e-15);
    EXPECT_DOUBLE_EQ(faceFlatness(pts, tri), 1.0);
    EXPECT_DOUBLE_EQ(faceNonPlanarity(pts, tri), 0.0);
}

TEST(FaceGeometry, PlanarQuadCentroidAndArea) {
    // A trapezoid in z = 2: area 3 (parallel sides 2 and 4, height 1); centroid by hand:
    // y_c = h (a + 2b) / (3 (a + b)) with a = 4 (at y=0), b = 2 (at y=1) -> 8/18 = 4/9.
    const std::vector<Vec3> pts{{0, 0, 2}, {4, 0, 2}, {3, 1, 2}, {1, 1, 2}};
    const std::vector<Label> quad{0, 1, 2, 3};
    const FaceGeometry g = faceGeometry(pts, quad);
    expectVecNear(g.area, {0, 0, 3}, 1e-14);
    expectVecNear(g.centre, {2, 4.0 / 9.0, 2}, 1e-14);
    EXPECT_NEAR(faceFlatness(pts, quad), 1.0, 1e-14);
    EXPECT_NEAR(faceNonPlanarity(pts, quad), 0.0, 1e-15);
    // Reversing the vertex order flips the area vector only.
    const std::vector<Label> rev{0, 3, 2, 1};
    const FaceGeometry r = faceGeometry(pts, rev);
    expectVecNear(r.area, {0, 0, -3}, 1e-14);
    expectVecNear(r.centre, g.centre, 1e-14);
}

TEST(FaceGeometry, NonPlanarQuadMatchesHandDerivation) {
    // p2 lifted by 1: vertex mean m = (1/2, 1/2, 1/4). The fan triangles about m have
    // 2 x area |n_i| = sqrt(5)/4 (edges p0p1, p3p0) and 3/4 (edges p1p2, p2p3), 3 x centroids
    // (3/2,1/2,1/4), (5/2,3/2,5/4), (3/2,5/2,5/4), (1/2,3/2,1/4), and sum n_i = (-1,-1,2).
    // So area = (-1/2,-1/2,1) and centre_x = centre_y = (sqrt5 + 6) / (3 (sqrt5 + 3)),
    // centre_z = (sqrt5 + 15) / (12 (sqrt5 + 3)) = centre_x - 1/4.
    const std::vector<Vec3> pts{{0, 0, 0}, {1, 0, 0}, {1, 1, 1}, {0, 1, 0}};
    const std::vector<Label> quad{0, 1, 2, 3};
    const FaceGeometry g = faceGeometry(pts, quad);
    const double s5 = std::sqrt(5.0);
    const double a = (s5 + 6) / (3 * (s5 + 3));
    expectVecNear(g.area, {-0.5, -0.5, 1.0}, 1e-15);
    expectVecNear(g.centre, {a, a, (s5 + 15) / (12 * (s5 + 3))}, 1e-15);
    // The vertex mean is not the centre: the area weighting moved it.
    EXPECT_GT(std::abs(g.centre.x - 0.5), 0.02);

    // Flatness: |A| / sum of the fan-triangle areas about the centre c = (a, a, a - 1/4):
    // triangles p0p1c, p3p0c have area sqrt((a-1/4)^2 + a^2)/2, p1p2c, p2p3c
    // sqrt(1/16 + 2 (1-a)^2)/2.
    const double expectedFlatness = std::sqrt(1.5) / (std::sqrt((a - 0.25) * (a - 0.25) + a * a) +
                                                      std::sqrt(0.0625 + 2 * (1 - a) * (1 - a)));
    EXPECT_NEAR(faceFlatness(pts, quad), expectedFlatness, 1e-14);
    EXPECT_LT(faceFlatness(pts, quad), 1.0);
    // Every vertex is 1/4 / |A| from the plane through c (A . c = -1/4, A . p_i = 0 or -1/2).
    EXPECT_NEAR(faceNonPlanarity(pts, quad), 0.25 / std::pow(1.5, 0.75), 1e-14);
}

TEST(FaceGeometry, DegenerateFaces) {
    const std::vector<Vec3> pts{{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
    // Collinear quad: no area, centre falls back to the vertex mean.
    const std::vector<Label> line{0, 1, 2, 3};
    const FaceGeometry g = faceGeometry(pts, line);
    expectVecNear(g.area, {0, 0, 0}, 1e-15);
    expectVecNear(g.centre, {1.5, 1.5, 1.5}, 1e-15);
    EXPECT_DOUBLE_EQ(faceFlatness(pts, line), 1.0);
    EXPECT_DOUBLE_EQ(faceNonPlanarity(pts, line), 0.0);
    // Two vertices: a segment, same fallback.
    const std::vector<Label> seg{0, 3};
    expectVecNear(faceGeometry(pts, seg).centre, {1.5, 1.5, 1.5}, 1e-15);
    expectVecNear(faceGeometry(pts, seg).area, {0, 0, 0}, 1e-15);
    // Empty face: zeros, no read.
    const FaceGeometry e = faceGeometry(pts, std::span<const Label>{});
    expectVecNear(e.centre, {0, 0, 0}, 0);
    expectVecNear(e.area, {0, 0, 0}, 0);
}

TEST(CellGeometry, UnitCube) {
    const PolyMesh m = makeHexBox({1, 1, 1});
    const Computed c = compute(m);
    ASSERT_EQ(c.cells.size(), 1u);
    EXPECT_NEAR(c.cells[0].volume, 1.0, 1e-15);
    expectVecNear(c.cells[0].centre, {0.5, 0.5, 0.5}, 1e-15);
    // Patches xMin, xMax, yMin, yMax, zMin, zMax, one face each, outward unit areas.
    const Vec3 areas[6] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
    const Vec3 centres[6] = {{0, .5, .5}, {1, .5, .5}, {.5, 0, .5},
                             {.5, 1, .5}, {.5, .5, 0}, {.5, .5, 1}};
    ASSERT_EQ(c.faces.size(), 6u);
    for (int f = 0; f < 6; ++f) {
        expectVecNear(c.faces[static_cast<std::size_t>(f)].area, areas[f], 1e-15);
        expectVecNear(c.faces[static_cast<std::size_t>(f)].centre, centres[f], 1e-15);
    }
    EXPECT_TRUE(isCellConvex(m, c.cellFaces, 0));
}

TEST(CellGeometry, Tetrahedron) {
    // Volume |det| / 6 = 2*3*4 / 6 = 4, centroid = vertex mean.
    const PolyMesh m = singleCell({{1, 1, 1}, {3, 1, 1}, {1, 4, 1}, {1, 1, 5}},
                                  {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
    const Computed c = compute(m);
    EXPECT_NEAR(c.cells[0].volume, 4.0, 1e-14);
    expectVecNear(c.cells[0].centre, {1.5, 1.75, 2.0}, 1e-14);
    EXPECT_TRUE(isCellConvex(m, c.cellFaces, 0));
}

TEST(CellGeometry, ShearedPrismVolumeIsBaseTimesHeight) {
    // Base triangle of area 1, swept by (0.7, 0.3, 3): volume 3, centroid = base centroid + s/2.
    const PolyMesh m = extrude({{0, 0}, {2, 0}, {0, 1}}, {0.7, 0.3, 3});
    const Computed c = compute(m);
    EXPECT_NEAR(c.cells[0].volume, 3.0, 1e-14);
    expectVecNear(c.cells[0].centre, {2.0 / 3 + 0.35, 1.0 / 3 + 0.15, 1.5}, 1e-14);
    EXPECT_TRUE(isCellConvex(m, c.cellFaces, 0));
}

TEST(CellGeometry, LShapedCellIsExactAndNotConvex) {
    // L = [0,2]x[0,1] + [0,1]x[1,2]: area 3, centroid (5/6, 5/6); height 1.
    const PolyMesh m = extrude({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, {0, 0, 1});
    const Computed c = compute(m);
    EXPECT_NEAR(c.cells[0].volume, 3.0, 1e-14);
    expectVecNear(c.cells[0].centre, {5.0 / 6, 5.0 / 6, 0.5}, 1e-14);
    EXPECT_FALSE(isCellConvex(m, c.cellFaces, 0));
}

TEST(CellGeometry, NotchedCellWhoseFanFoldsOverStillHasExactVolume) {
    // The vertex mean of this L, (4/3, 4/3), lies in the notch, so two fan triangles of each cap
    // are inverted; the area vector (and hence the volume) is still exact: 5 * 2.
    const PolyMesh m = extrude({{0, 0}, {3, 0}, {3, 1}, {1, 1}, {1, 3}, {0, 3}}, {0, 0, 2});
    const Computed c = compute(m);
    expectVecNear(c.faces[1].area, {0, 0, 5}, 1e-14);
    EXPECT_NEAR(c.cells[0].volume, 10.0, 1e-13);
    EXPECT_FALSE(isCellConvex(m, c.cellFaces, 0));
}

TEST(CellGeometry, ConvexityToleranceAndDents) {
    PolyMesh m = makeHexBox({1, 1, 1});
    const CellFaces cf = buildCellFaces(m);
    ASSERT_TRUE(isCellConvex(m, cf, 0));
    // Corner (1,1,1) is point 7 (x fastest). Pulled in: a dent.
    m.points[7] = {0.8, 0.8, 0.8};
    EXPECT_FALSE(isCellConvex(m, cf, 0));
    // Moved by far less than relTol * diagonal: still convex.
    m.points[7] = {1 + 1e-9, 1 - 1e-9, 1 + 1e-9};
    EXPECT_TRUE(isCellConvex(m, cf, 0));
    EXPECT_FALSE(isCellConvex(m, cf, 0, 1e-12));
}

TEST(CellGeometry, ZeroVolumeCellKeepsItsEstimate) {
    // All points in z = 0: every pyramid is flat, so the centre is the face-centre mean.
    const PolyMesh flat = singleCell({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}},
                                     {{0, 1, 2}, {1, 3, 2}, {0, 2, 3}, {0, 3, 1}});
    const Computed c = compute(flat);
    EXPECT_EQ(c.cells[0].volume, 0.0);
    Vec3 mean;
    for (const FaceGeometry& f : c.faces)
        mean += f.centre;
    expectVecNear(c.cells[0].centre, mean / 4.0, 1e-15);
}

TEST(BoundingBoxTest, CoversPointsAndEmpty) {
    EXPECT_TRUE(boundingBox({}).empty());
    EXPECT_EQ(boundingBox({}).diagonal(), 0.0);
    std::vector<Vec3> pts;
    for (int i = 0; i < 50000; ++i)
        pts.push_back({std::sin(i * 1.0), std::cos(i * 0.5) * 2, static_cast<double>(i % 7)});
    pts[31234] = {-5, 0, 0};
    pts[77] = {0, 9, 0};
    const BoundingBox b = boundingBox(pts);
    EXPECT_EQ(b.lo.x, -5.0);
    EXPECT_EQ(b.hi.y, 9.0);
    EXPECT_EQ(b.lo.z, 0.0);
    EXPECT_EQ(b.hi.z, 6.0);
}

// Property tests on jittered boxes: the fan-triangulated cells tile the box exactly, so the
// pyramid volumes must add up to it (internal faces cancel whatever their warp; the boundary
// faces are planar).
class JitteredBox : public ::testing::TestWithParam<std::tuple<int, int, int, std::uint64_t>> {};

TEST_P(JitteredBox, VolumesAreasAndTranslation) {
    const auto [nx, ny, nz, seed] = GetParam();
    HexBoxOptions o;
    o.nx = nx, o.ny = ny, o.nz = nz;
    o.lo = {-1, 0.5, 2};
    o.hi = {2, 1.5, 4.5};
    o.jitter = 0.25;
    o.seed = seed;
    const PolyMesh m = makeHexBox(o);
    const Computed c = compute(m);
    const double boxVolume = 3.0 * 1.0 * 2.5;

    double total = 0;
    for (const CellGeometry& g : c.cells) {
        EXPECT_GT(g.volume, 0);
        total += g.volume;
    }
    EXPECT_NEAR(total, boxVolume, 1e-12 * boxVolume);

    // The boundary is closed: its area vectors cancel; each face's cell is closed too.
    Vec3 boundarySum;
    double boundaryMag = 0;
    for (Label f = m.nInternalFaces; f < m.nFaces(); ++f) {
        boundarySum += c.faces[static_cast<std::size_t>(f)].area;
        boundaryMag += norm(c.faces[static_cast<std::size_t>(f)].area);
    }
    EXPECT_NEAR(boundaryMag, 2 * (3 * 1 + 3 * 2.5 + 1 * 2.5), 1e-12 * boundaryMag);
    EXPECT_LT(norm(boundarySum), 1e-13 * boundaryMag);
    for (Label cell = 0; cell < m.nCells; ++cell) {
        Vec3 sum;
        for (const Label f : c.cellFaces.of(cell))
            sum += m.owner[static_cast<std::size_t>(f)] == cell
                       ? c.faces[static_cast<std::size_t>(f)].area
                       : -c.faces[static_cast<std::size_t>(f)].area;
        EXPECT_LT(norm(sum), 1e-14);
    }

    // Parallel and single-entity paths, and the overloads taking precomputed face geometry,
    // agree bit for bit.
    for (Label f = 0; f < m.nFaces(); f += 7) {
        const FaceGeometry g = faceGeometry(m.points, m.face(f));
        EXPECT_EQ(g.centre, c.faces[static_cast<std::size_t>(f)].centre);
        EXPECT_EQ(g.area, c.faces[static_cast<std::size_t>(f)].area);
        EXPECT_EQ(faceFlatness(m.points, m.face(f)), faceFlatness(m.points, m.face(f), g));
    }
    for (Label cell = 0; cell < m.nCells; cell += 3) {
        const CellGeometry g = cellGeometry(m, c.cellFaces, c.faces, cell);
        EXPECT_EQ(g.centre, c.cells[static_cast<std::size_t>(cell)].centre);
        EXPECT_EQ(g.volume, c.cells[static_cast<std::size_t>(cell)].volume);
        EXPECT_EQ(isCellConvex(m, c.cellFaces, cell), isCellConvex(m, c.cellFaces, c.faces, cell));
    }

    // Far from the origin (as real CFD coordinates often are) the volumes survive to 1e-6.
    PolyMesh shifted = m;
    for (Vec3& p : shifted.points)
        p += Vec3{1e6, 1e6, 1e6};
    const Computed s = compute(shifted);
    for (std::size_t i = 0; i < c.cells.size(); ++i) {
        EXPECT_NEAR(s.cells[i].volume, c.cells[i].volume, 1e-6 * c.cells[i].volume);
        expectVecNear(s.cells[i].centre - Vec3{1e6, 1e6, 1e6}, c.cells[i].centre, 1e-6);
    }
}

INSTANTIATE_TEST_SUITE_P(Sizes, JitteredBox,
                         ::testing::Values(std::make_tuple(1, 1, 1, 1ULL),
                                           std::make_tuple(2, 3, 4, 7ULL),
                                           std::make_tuple(5, 5, 5, 42ULL),
                                           std::make_tuple(12, 7, 9, 12345ULL),
                                           std::make_tuple(20, 3, 2, 99ULL)));

TEST(CellGeometry, BitForBitWithOpenFoamV1912) {
    // Reference values from OpenFOAM v1912 on this very mesh (checkMesh and
    // `postProcess -func 'writeCellVolumes' / 'writeCellCentres'`, writePrecision 17, which
    // round-trips doubles): the same summation order gives the same bits, not just close values.
    HexBoxOptions o;
    o.nx = 6, o.ny = 5, o.nz = 4;
    o.jitter = 0.25;
    o.seed = 9;
    o.lo = {1e3, 2e3, -5};
    o.hi = {1e3 + 3, 2e3 + 1, -4};
    const PolyMesh m = makeHexBox(o);
    const Computed c = compute(m);
    ASSERT_EQ(c.cells.size(), 120u);
    EXPECT_EQ(c.cells[0].volume, 0.025878279205989632);
    EXPECT_EQ(c.cells[0].centre,
              (Vec3{1000.234977064334, 2000.0995001297181, -4.8711070861707055}));
    EXPECT_EQ(c.cells[1].volume, 0.02466981758682614);
    EXPECT_EQ(c.cells[1].centre,
              (Vec3{1000.7582246823339, 2000.0958991403591, -4.8769125939178792}));
    EXPECT_EQ(c.cells[77].volume, 0.026386569573341297);
    EXPECT_EQ(c.cells[77].centre,
              (Vec3{1002.7487196720774, 2000.4885810346912, -4.3760560524591217}));
    double total = 0, lo = 1e300, hi = 0;
    for (const CellGeometry& g : c.cells) {
        total += g.volume;
        lo = std::min(lo, g.volume);
        hi = std::max(hi, g.volume);
    }
    // checkMesh: "Min volume = 0.018314361495240201. Max volume = 0.036959475948023825.
    // Total volume = 3.0000000000001794."
    EXPECT_EQ(lo, 0.018314361495240201);
    EXPECT_EQ(hi, 0.036959475948023825);
    EXPECT_EQ(total, 3.0000000000001794);
}
