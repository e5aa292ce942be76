// The checkMesh quality report (MeshQuality.hpp) on generated meshes with known answers: a
// sheared cell pair (non-orthogonality atan(s/2), skewness s), stretched cells (aspect ratio),
// boxes (determinants nx ny nz / 8), two disjoint boxes (two regions), faces out of order, and
// the verdict: which checks fail, which only warn. The comparison with checkMesh itself is
// test_openfoam_conformance's.
#include "support/MeshGenerators.hpp"
#include "support/TestSupport.hpp"
#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/MeshCheck.hpp"
#include "tsfsl/mesh/MeshQuality.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

using namespace tsfsl;

namespace {

PolyMesh box(int nx, int ny, int nz, Vec3 hi = {1, 1, 1}, double jitter = 0) {
    HexBoxOptions o;
    o.nx = nx, o.ny = ny, o.nz = nz, o.hi = hi, o.jitter = jitter;
    return makeHexBox(o);
}

MeshQualityReport qualityOf(const PolyMesh& mesh, bool allGeometry = false,
                            bool countFaceOrder = true) {
    MeshGeometry geometry;
    const MeshCheckReport checks = checkMesh(mesh, {.allChecks = allGeometry}, &geometry);
    return computeMeshQuality(mesh, geometry, checks,
                              {.allGeometry = allGeometry, .countFaceOrder = countFaceOrder});
}

QualityStatus statusOf(const MeshQualityReport& q, const std::string& name) {
    const QualityCheck* c = q.find(name);
    EXPECT_NE(c, nullptr) << name;
    return c ? c->status : QualityStatus::Skipped;
}

// Two unit cells along x; the second one's far face (x = 2) shifted by s in y: a parallelepiped
// whose centre is (1.5, 0.5 + s/2, 0.5). The shared face (face 0) then has non-orthogonality
// atan(s/2), the far boundary face skewness s (its owner centre sits s/2 off its centre, whose
// half-width is 1/2).
PolyMesh shearedPair(double s) {
    PolyMesh m = box(2, 1, 1, {2, 1, 1});
    for (Vec3& p : m.points)
        if (p.x == 2) p.y += s;
    return m;
}

constexpr double kDeg = 180 / std::numbers::pi;

TEST(MeshQuality, RegularBoxIsPerfect) {
    const MeshQualityReport q = qualityOf(box(3, 3, 3), true);
    ASSERT_TRUE(q.computed);
    const MeshQualityFigures& f = q.figures;
    EXPECT_EQ(f.nGeometricDirections, 3);
    EXPECT_EQ(f.regions, 1);
    EXPECT_NEAR(f.maxNonOrthogonality, 0, 1e-6);
    EXPECT_NEAR(f.averageNonOrthogonality, 0, 1e-6);
    EXPECT_NEAR(f.maxSkewness, 0, 1e-12);
    EXPECT_NEAR(f.maxAspectRatio, 1, 1e-12);
    EXPECT_NEAR(f.minFlatness, 1, 1e-15);
    EXPECT_NEAR(f.averageFlatness, 1, 1e-15);
    EXPECT_NEAR(f.minFaceArea, 1.0 / 9, 1e-15);
    EXPECT_NEAR(f.maxFaceArea, 1.0 / 9, 1e-15);
    EXPECT_NEAR(f.minVolume, 1.0 / 27, 1e-15);
    EXPECT_NEAR(f.totalVolume, 1, 1e-14);
    // determinant = (internal faces along x)(along y)(along z) / 8: corner 1/8, edge 1/4, face
    // 1/2, centre 1; averaged over the 27 cells: (8/8 + 12/4 + 6/2 + 1) / 27
    EXPECT_NEAR(f.minDeterminant, 0.125, 1e-14);
    EXPECT_NEAR(f.averageDeterminant, 8.0 / 27, 1e-14);
    EXPECT_NEAR(f.minFaceWeight, 0.5, 1e-14);
    EXPECT_NEAR(f.minVolumeRatio, 1, 1e-14);
    for (const QualityCheck& c : q.checks)
        EXPECT_EQ(c.status, QualityStatus::Ok) << c.name;
    EXPECT_TRUE(q.meshOk());
    EXPECT_EQ(q.verdict(), "Mesh OK.");
}

TEST(MeshQuality, ShearedPairHasKnownAngleAndSkewness) {
    for (const double s : {0.5, 2.0, 5.0}) {
        SCOPED_TRACE(s);
        const PolyMesh m = shearedPair(s);
        const MeshQualityReport q = qualityOf(m);
        const MeshQualityFigures& f = q.figures;
        EXPECT_NEAR(f.maxNonOrthogonality, std::atan(s / 2) * kDeg, 1e-10);
        EXPECT_NEAR(f.averageNonOrthogonality, std::atan(s / 2) * kDeg, 1e-10); // one face
        EXPECT_EQ(f.maxNonOrthogonalityFace, 0);
        // The far face: owner centre s/2 off the face centre, face half-width 1/2, normal
        // distance 1/2 (0.4 * 1/2 < 1/2): skewness (s/2) / (1/2).
        EXPECT_NEAR(f.maxSkewness, s, 1e-12);
        const Patch& xMax = m.patches[1];
        ASSERT_EQ(xMax.name, "xMax");
        EXPECT_GE(f.maxSkewnessFace, xMax.start);
        EXPECT_LT(f.maxSkewnessFace, xMax.start + xMax.size);
        // aspect ratio of the sheared cell: component area sums (2 + 2s, 2, 2), volume 1
        EXPECT_NEAR(f.maxAspectRatio, 1 + s, 1e-12);
        EXPECT_EQ(f.maxAspectRatioCell, 1);
        EXPECT_EQ(statusOf(q, "skewness"), s > 4 ? QualityStatus::Failed : QualityStatus::Ok);
        EXPECT_EQ(q.failedChecks(), s > 4 ? 1 : 0);
    }
}

TEST(MeshQuality, SkewnessFormulasOnTheSharedFace) {
    // The shared face of the sheared pair: Cpf = (1/2, 0, 0), d = (1, s/2, 0): the line between
    // the centres meets the face s/4 from its centre; normalised by max(0.2 |d|, 1/2).
    const double s = 2;
    const PolyMesh m = shearedPair(s);
    const MeshGeometry g = computeMeshGeometry(m);
    const double skew =
        faceSkewness(m.points, m.face(0), g.faces[0], g.cells[0].centre, g.cells[1].centre);
    EXPECT_NEAR(skew, (s / 4) / std::max(0.2 * std::sqrt(1 + s * s / 4), 0.5), 1e-14);
    EXPECT_NEAR(faceOrthogonality(g.cells[0].centre, g.cells[1].centre, g.faces[0].area),
                1 / std::sqrt(1 + s * s / 4), 1e-15);
    // A boundary face of the cube: its owner centre lies on its normal: no skewness.
    const Label f = m.patches[0].start; // xMin
    EXPECT_NEAR(boundaryFaceSkewness(m.points, m.face(f), g.faces[static_cast<std::size_t>(f)],
                                     g.cells[0].centre),
                0, 1e-15);
}

TEST(MeshQuality, SevereNonOrthogonalityWarnsButDoesNotFail) {
    const MeshQualityReport q = qualityOf(shearedPair(6)); // atan(3) = 71.6 degrees
    EXPECT_GT(q.figures.maxNonOrthogonality, 70);
    EXPECT_EQ(q.figures.severelyNonOrthogonalFaces, 1);
    EXPECT_EQ(q.figures.nonOrthogonalityErrors, 0);
    EXPECT_EQ(statusOf(q, "nonOrthogonality"), QualityStatus::Warning);
    EXPECT_EQ(q.find("nonOrthogonality")->firstIds, std::vector<std::int64_t>{0});
    // the far face's skewness 6 fails, the angle does not
    EXPECT_EQ(q.failedChecks(), 1);
    EXPECT_EQ(q.verdict(), "Failed 1 mesh checks.");
}

TEST(MeshQuality, NonOrthogonalityOf90DegreesOrMoreFails) {
    // Fold the second cell back over and past the first (its far face from x = 2 to x = -0.5):
    // inverted, its centre (x = 0.25) lies behind the owner's (0.5), so d.S < 0. (A fold that
    // leaves its centre in front of the owner's, say to x = 0.25, stays below 90 degrees.)
    PolyMesh m = box(2, 1, 1, {2, 1, 1});
    for (Vec3& p : m.points)
        if (p.x == 2) p.x = -0.5;
    const MeshQualityReport q = qualityOf(m);
    EXPECT_EQ(q.figures.nonOrthogonalityErrors, 1);
    EXPECT_GT(q.figures.maxNonOrthogonality, 90);
    EXPECT_EQ(statusOf(q, "nonOrthogonality"), QualityStatus::Failed);
    EXPECT_EQ(statusOf(q, "cellVolumes"), QualityStatus::Failed); // the folded cell is inverted
    EXPECT_GE(q.failedChecks(), 2);
}

TEST(MeshQuality, StretchedCellsHaveTheirAspectRatio) {
    // 10 x 1 x 1: area sums (2, 20, 20), ratio 10; the volume term (42/6) / 10^(2/3) is smaller
    EXPECT_NEAR(qualityOf(box(1, 1, 1, {10, 1, 1})).figures.maxAspectRatio, 10, 1e-12);
    // a cube stretched along z, 1 x 1 x 3, in three cells: each a unit cube
    EXPECT_NEAR(qualityOf(box(1, 1, 3, {1, 1, 3})).figures.maxAspectRatio, 1, 1e-12);
    // 1 x 1 x 0.0005: 2000 > 1000, a failed check
    const MeshQualityReport thin = qualityOf(box(2, 2, 1, {2, 2, 0.0005}));
    EXPECT_NEAR(thin.figures.maxAspectRatio, 2000, 1e-9);
    EXPECT_EQ(thin.figures.highAspectRatioCells, 4);
    EXPECT_EQ(statusOf(thin, "cellClosedness"), QualityStatus::Failed);
    EXPECT_EQ(thin.find("cellClosedness")->count, 4);
    EXPECT_EQ(thin.failedChecks(), 1);
}

TEST(MeshQuality, DeterminantOfFewInternalFacesIsSmall) {
    // cells of a 2 x 1 x 1 pair see one internal face: a rank-1 area tensor, determinant 0
    const MeshQualityReport q = qualityOf(box(2, 1, 1), false);
    EXPECT_EQ(q.figures.minDeterminant, 0);
    EXPECT_EQ(q.find("cellDeterminant")->count, 2);
    // checkMesh judges the determinant only with -allGeometry: a warning without it
    EXPECT_EQ(statusOf(q, "cellDeterminant"), QualityStatus::Warning);
    EXPECT_TRUE(q.meshOk());
    const MeshQualityReport all = qualityOf(box(2, 1, 1), true);
    EXPECT_EQ(statusOf(all, "cellDeterminant"), QualityStatus::Failed);
    EXPECT_FALSE(all.meshOk());
}

TEST(MeshQuality, TwoDisjointBoxesAreTwoRegions) {
    const PolyMesh a = box(2, 2, 2);
    HexBoxOptions o;
    o.nx = o.ny = o.nz = 3;
    o.lo = {2, 0, 0}, o.hi = {3, 1, 1};
    const PolyMesh two = mergeMeshes(a, makeHexBox(o));
    const MeshQualityReport q = qualityOf(two);
    EXPECT_EQ(q.figures.regions, 2);
    EXPECT_EQ(statusOf(q, "regions"), QualityStatus::Warning);
    EXPECT_EQ(q.find("regions")->count, 2);
    EXPECT_TRUE(q.meshOk()) << "several regions are a warning to checkMesh, not a failure";
    EXPECT_EQ(countRegions(a), 1);
    EXPECT_EQ(countRegions(two), 2);
}

TEST(MeshQuality, ScaleFreeFiguresDoNotChangeWithScale) {
    const PolyMesh m = box(4, 3, 2, {1, 1, 1}, 0.2);
    PolyMesh big = m;
    for (Vec3& p : big.points)
        p *= 8;
    const MeshQualityReport a = qualityOf(m, true), b = qualityOf(big, true);
    const MeshQualityFigures &fa = a.figures, &fb = b.figures;
    EXPECT_NEAR(fa.maxNonOrthogonality, fb.maxNonOrthogonality, 1e-9);
    EXPECT_NEAR(fa.averageNonOrthogonality, fb.averageNonOrthogonality, 1e-9);
    EXPECT_NEAR(fa.maxSkewness, fb.maxSkewness, 1e-12);
    EXPECT_NEAR(fa.maxAspectRatio, fb.maxAspectRatio, 1e-12);
    EXPECT_NEAR(fa.minFlatness, fb.minFlatness, 1e-14);
    EXPECT_NEAR(fa.minDeterminant, fb.minDeterminant, 1e-12);
    EXPECT_NEAR(fa.averageDeterminant, fb.averageDeterminant, 1e-12);
    EXPECT_NEAR(fa.minFaceWeight, fb.minFaceWeight, 1e-12);
    EXPECT_NEAR(fa.minVolumeRatio, fb.minVolumeRatio, 1e-12);
    EXPECT_NEAR(fb.minVolume, 512 * fa.minVolume, 1e-12 * fb.minVolume);
    EXPECT_NEAR(fb.maxFaceArea, 64 * fa.maxFaceArea, 1e-12 * fb.maxFaceArea);
    EXPECT_EQ(a.failedChecks(), b.failedChecks());
    // a jittered box is warped and sheared, yet fine for checkMesh
    EXPECT_LT(fa.minFlatness, 1);
    EXPECT_GT(fa.maxNonOrthogonality, 1);
    EXPECT_TRUE(a.meshOk()) << a.verdict();
}

TEST(MeshQuality, FlatnessIsTheMinimumOverPolygons) {
    const PolyMesh m = box(3, 3, 3, {1, 1, 1}, 0.3);
    const MeshQualityReport q = qualityOf(m);
    double minFlat = 1;
    for (Label f = 0; f < m.nFaces(); ++f)
        minFlat = std::min(minFlat, faceFlatness(m.points, m.face(f)));
    EXPECT_DOUBLE_EQ(q.figures.minFlatness, minFlat);
    EXPECT_LT(q.figures.averageFlatness, 1);
    EXPECT_GE(q.figures.averageFlatness, minFlat);
}

TEST(MeshQuality, FacesOutOfUpperTriangularOrder) {
    // Cell 0's faces to cells 1 and 2 swapped: face 0 now leads to the higher cell.
    PolyMesh m = box(2, 2, 1);
    ASSERT_EQ(m.owner[0], 0);
    ASSERT_EQ(m.owner[1], 0);
    ASSERT_LT(m.neighbour[0], m.neighbour[1]);
    std::vector<std::vector<Label>> faces;
    for (Label f = 0; f < m.nFaces(); ++f)
        faces.emplace_back(m.face(f).begin(), m.face(f).end());
    std::swap(faces[0], faces[1]);
    std::swap(m.neighbour[0], m.neighbour[1]);
    m.faceOffsets.assign(1, 0);
    m.faceVertices.clear();
    for (const auto& f : faces) {
        m.faceVertices.insert(m.faceVertices.end(), f.begin(), f.end());
        m.faceOffsets.push_back(static_cast<Offset>(m.faceVertices.size()));
    }
    const MeshQualityReport q = qualityOf(m);
    EXPECT_EQ(statusOf(q, "faceOrder"), QualityStatus::Failed);
    EXPECT_EQ(q.find("faceOrder")->firstIds, std::vector<std::int64_t>{0});
    EXPECT_EQ(q.failedChecks(), 1);
    // not counted where the face order is not OpenFOAM's to keep
    const MeshQualityReport notCounted = qualityOf(m, false, false);
    EXPECT_EQ(statusOf(notCounted, "faceOrder"), QualityStatus::Warning);
    EXPECT_TRUE(notCounted.meshOk());
    EXPECT_EQ(statusOf(qualityOf(box(3, 2, 2)), "faceOrder"), QualityStatus::Ok);
}

TEST(MeshQuality, TetQualityIsOneForTheRegularTet) {
    const Vec3 a{1, 1, 1}, b{1, -1, -1}, c{-1, 1, -1}, d{-1, -1, 1};
    const double q = tetQuality(a, b, c, d);
    EXPECT_NEAR(std::abs(q), 1, 1e-12);
    EXPECT_NEAR(tetQuality(a, c, b, d), -q, 1e-15); // orientation flips the sign
    // flat: the circumradius of a degenerate tet is taken as 1e15, the volume is roundoff
    EXPECT_NEAR(tetQuality(a, b, c, (a + b + c) / 3), 0, 1e-30);
}

TEST(MeshQuality, TwoDimensionalMeshUsesItsTwoDirections) {
    // One cell thick, the z faces on an empty patch: checkMesh's 2D rules.
    PolyMesh m = box(4, 2, 1, {4, 1, 0.01});
    for (Patch& p : m.patches)
        if (p.name == "zMin" || p.name == "zMax") p.type = "empty";
    const MeshQualityReport q = qualityOf(m, true);
    const MeshQualityFigures& f = q.figures;
    EXPECT_EQ(f.nSolutionDirections, 2);
    EXPECT_EQ(f.nGeometricDirections, 2);
    EXPECT_FALSE(f.geometricDirections[2]);
    // 2D aspect ratio: x and y area sums only (cells 1 x 0.5: 2*0.5*0.01 against 2*1*0.01)
    EXPECT_NEAR(f.maxAspectRatio, 2, 1e-12);
    // 2D determinant, the z eigenvalue set to 1: an end cell of the 4 x 2 grid has one internal
    // x face (area 0.005) and one y face (0.01), average 0.0075: (2/3)^2 (4/3)^2 / 8 = 8/81
    EXPECT_NEAR(f.minDeterminant, 8.0 / 81, 1e-12);
    EXPECT_EQ(statusOf(q, "edgeAlignment"), QualityStatus::Ok);
    EXPECT_TRUE(q.meshOk()) << q.verdict();
}

TEST(MeshQuality, FatalFindingsSkipTheGeometryAndFail) {
    PolyMesh m = box(2, 2, 2);
    m.faceVertices[0] = 1000; // a vertex label out of range
    const MeshCheckReport checks = checkMesh(m);
    ASSERT_TRUE(checks.fatal());
    const MeshQualityReport q = computeMeshQuality(m, {}, checks);
    EXPECT_FALSE(q.computed);
    EXPECT_EQ(statusOf(q, "faceVertices"), QualityStatus::Failed);
    EXPECT_EQ(statusOf(q, "skewness"), QualityStatus::Skipped);
    EXPECT_GE(q.failedChecks(), 1);
}

TEST(MeshQuality, OpenBoundaryFails) {
    // A box without one boundary face: the boundary (and its cell) are open.
    PolyMesh m = box(2, 2, 2);
    const Label last = m.nFaces() - 1;
    m.faceVertices.resize(static_cast<std::size_t>(m.faceOffsets[static_cast<std::size_t>(last)]));
    m.faceOffsets.pop_back();
    m.owner.pop_back();
    m.neighbour.pop_back();
    m.patches.back().size -= 1;
    const MeshQualityReport q = qualityOf(m);
    EXPECT_EQ(statusOf(q, "boundaryOpenness"), QualityStatus::Failed);
    EXPECT_EQ(statusOf(q, "cellClosedness"), QualityStatus::Failed);
    EXPECT_EQ(q.figures.openCells, 1);
}

} // namespace
