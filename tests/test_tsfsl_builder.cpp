// TsfslBuilder: property tests on many generated meshes (regular, perturbed and tetrahedral
// grids, fan-split and polygon-faced polyhedra with non-planar and non-star faces, non-convex
// cells, concave and disconnected domains), each checked brick by brick by checkTsfsl.
#include "support/HardCaseMeshes.hpp"
#include "support/MeshGenerators.hpp"
#include "support/TsfslCheck.hpp"
#include "tsfsl/mesh/CellFaceMatching.hpp"

#include <map>
#include <random>

namespace tsfsl {
namespace {

using test::checkTsfsl;
using test::expectSameFile;

// ---- meshes ----------------------------------------------------------------------------------

// The shared generators (HardCaseMeshes.hpp).
using test::hard::hexBox;
using test::hard::lCells;
using test::hard::subdivideEdges;

// Kuhn's six tetrahedra per hexahedron of a regular grid (conforming across cells).
PolyMesh tetBox(int n) {
    const std::vector<double> c = test::hard::uniformCoords(n);
    return test::hard::tetGrid(c, c, c);
}

// An L-shaped (concave) domain: a box without one quarter column.
PolyMesh concaveBox(int n) {
    const PolyMesh box = hexBox(n, n, n, 0.2, 3);
    std::vector<std::uint8_t> keep(static_cast<std::size_t>(box.nCells), 1);
    for (int k = 0; k < n; ++k)
        for (int j = n / 2; j < n; ++j)
            for (int i = n / 2; i < n; ++i)
                keep[static_cast<std::size_t>(i + n * (j + n * k))] = 0;
    return extractCells(box, keep);
}

// Two boxes apart: a disconnected domain.
PolyMesh twoSolids(int n) {
    HexBoxOptions a, b;
    a.nx = a.ny = a.nz = n;
    b = a;
    b.lo = {2, 0, 0};
    b.hi = {3, 1.5, 0.5};
    b.jitter = 0.2;
    return mergeMeshes(makeHexBox(a), makeHexBox(b));
}

// ---- tests -----------------------------------------------------------------------------------

TEST(TsfslBuilder, HexGridsOneBrick) {
    for (int n : {1, 2, 5}) {
        SCOPED_TRACE(n);
        const TsfslBuildReport r = checkTsfsl(hexBox(n, n + 1, n + 2));
        EXPECT_EQ(r.bricks, 1);
        EXPECT_EQ(r.cellOverhead, 0);
        EXPECT_EQ(r.equivalentTetrahedra, 2 * (2 * r.internalFaces + r.boundaryFaces));
    }
}

TEST(TsfslBuilder, HexGridsManyBricksNoOverhead) {
    // regular grid: the kD planes fall between cell layers, no cell is stored twice
    for (std::int64_t maxCells : {8, 27, 100}) {
        SCOPED_TRACE(maxCells);
        const TsfslBuildReport r = checkTsfsl(hexBox(6, 6, 6), {maxCells});
        EXPECT_GT(r.bricks, 1);
        EXPECT_EQ(r.cellOverhead, 0);
    }
}

TEST(TsfslBuilder, PerturbedHexNonPlanarFaces) {
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        SCOPED_TRACE(seed);
        const TsfslBuildReport r =
            checkTsfsl(hexBox(6, 5, 4, 0.24, seed), {40, seed % 2 ? 16 : 32});
        EXPECT_GT(r.bricks, 1);
        EXPECT_GT(r.cellOverhead, 0); // jittered cells straddle the planes
    }
}

TEST(TsfslBuilder, Tetrahedra) {
    const PolyMesh mesh = tetBox(3);
    TsfslBuildReport r = checkTsfsl(mesh);
    EXPECT_EQ(r.bricksByKind[static_cast<std::size_t>(format::GeometryKind::Triangles)], 1);
    r = checkTsfsl(mesh, {20});
    EXPECT_EQ(r.bricksByKind[static_cast<std::size_t>(format::GeometryKind::Triangles)], r.bricks);
}

TEST(TsfslBuilder, FanSplitPolyhedra) {
    PolyMesh box = hexBox(4, 4, 4, 0.2, 9);
    std::vector<Label> faces;
    for (Label f = 0; f < box.nFaces(); f += 3)
        faces.push_back(f);
    checkTsfsl(splitFacesIntoFans(box, faces), {16});
}

TEST(TsfslBuilder, PolygonFacesNonPlanarAndNonStar) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        SCOPED_TRACE(seed);
        const PolyMesh mesh =
            subdivideEdges(hexBox(4, 4, 3, 0.15, seed), 0.6, 0.3 * static_cast<double>(seed), seed);
        const TsfslBuildReport r = checkTsfsl(mesh, {12, 16});
        EXPECT_GT(r.faceSplits[static_cast<std::size_t>(FaceSplit::Fan)], 0);
        EXPECT_GT(r.bricksByKind[static_cast<std::size_t>(format::GeometryKind::General)], 0);
    }
}

TEST(TsfslBuilder, NonConvexCells) {
    checkTsfsl(lCells(3, 0, 1));
    checkTsfsl(lCells(3, 0, 1), {12});
}

TEST(TsfslBuilder, ConcaveAndDisconnectedDomains) {
    checkTsfsl(concaveBox(6), {30});
    const TsfslBuildReport r = checkTsfsl(twoSolids(4), {40});
    EXPECT_GE(r.bricks, 2);
}

TEST(TsfslBuilder, SingleCell) {
    checkTsfsl(hexBox(1, 1, 1));
}

TEST(TsfslBuilder, FieldsSelectedAndMagnitude) {
    const PolyMesh mesh = hexBox(3, 3, 3, 0.1);
    TsfslBuildOptions o;
    EXPECT_EQ(selectTsfslFields(mesh, o).size(), 1u); // cellId; "position" is a vector
    o.magnitudes = true;
    ASSERT_EQ(selectTsfslFields(mesh, o).size(), 2u);
    EXPECT_EQ(selectTsfslFields(mesh, o)[1].info.name, "|position|");
    EXPECT_EQ(selectTsfslFields(mesh, o)[1].info.centring, format::Centring::Point);
    checkTsfsl(mesh, {10, 16, true});
    o = {};
    o.fields = {"nope"};
    EXPECT_THROW(selectTsfslFields(mesh, o), std::invalid_argument);
    o.fields = {"position"};
    try { // a vector without magnitudes: the message names the option to set
        (void)selectTsfslFields(mesh, o);
        ADD_FAILURE() << "no error";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("TsfslBuildOptions::magnitudes"), std::string::npos)
            << e.what();
    }
}

TEST(TsfslBuilder, SameMeshSameFile) {
    const PolyMesh mesh = hexBox(8, 7, 6, 0.2, 5);
    TsfslBuildOptions o;
    o.maxBrickCells = 30;
    const format::TsfslFile a = buildTsfslFile(mesh, o), b = buildTsfslFile(mesh, o);
    expectSameFile(a, b);
}

TEST(TsfslBuilder, BadOptions) {
    const PolyMesh mesh = hexBox(2, 2, 2);
    TsfslBuildOptions o;
    o.indexBits = 24;
    EXPECT_THROW(buildTsfslFile(mesh, o), std::invalid_argument);
    o.indexBits = 16;
    o.maxBrickCells = 0;
    EXPECT_THROW(buildTsfslFile(mesh, o), std::invalid_argument);
}

TEST(TsfslBuilder, HugeOffsetKeepsRelativePrecision) {
    // positions are stored relative to the brick's centre: a mesh at 1e6 is stored as precisely
    // as at the origin
    PolyMesh mesh = hexBox(4, 4, 4, 0.2, 11);
    const format::TsfslFile near = buildTsfslFile(mesh, {});
    for (Vec3& p : mesh.points)
        p += Vec3{1e6, -1e6, 1e6};
    const format::TsfslFile far = buildTsfslFile(mesh, {});
    ASSERT_EQ(near.bricks.size(), 1u);
    ASSERT_EQ(far.bricks.size(), 1u);
    const auto& a = near.bricks[0].positions;
    const auto& b = far.bricks[0].positions;
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i)
        EXPECT_NEAR(a[i], b[i], 1e-6f);
}

} // namespace
} // namespace tsfsl
