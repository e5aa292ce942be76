// TsfslBuilder: property tests on many generated meshes (regular, perturbed and tetrahedral
// grids, fan-split and polygon-faced polyhedra with non-planar and non-star faces, non-convex
// cells, concave and disconnected domains), each checked brick by brick by checkTsfsl; and the
// build's stages (CellSizes.hpp, BrickBuilder.hpp) run on their own.
#include "support/HardCaseMeshes.hpp"
#include "support/MeshGenerators.hpp"
#include "support/TsfslCheck.hpp"
#include "tsfsl/builder/BrickBuilder.hpp"
#include "tsfsl/builder/CellSizes.hpp"
#include "tsfsl/mesh/CellFaceMatching.hpp"

#include <map>
#include <mutex>
#include <numeric>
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
    return test::hard::concaveBox(n, 0.2, 3);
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

// ---- the stages on their own ------------------------------------------------------------------

// Polyhedra with non-planar and non-star polygon faces: every record shape, fan centroids.
PolyMesh polygonMesh() {
    return subdivideEdges(hexBox(4, 4, 3, 0.15, 2), 0.6, 0.6, 2);
}

// The stages of buildTsfsl before the bricks, run by hand (no renumbering).
struct StageTables {
    explicit StageTables(const PolyMesh& m) : mesh(m) {}
    const PolyMesh& mesh;
    TsfslBuildOptions options;
    std::vector<TsfslFieldSource> fields = selectTsfslFields(mesh, options);
    FaceTriangulation tri = triangulateFaces(mesh);
    CellFaces cellFaces = buildCellFaces(mesh);
    FaceRecordSizes records = measureFaceRecords(mesh, tri, options.indexBits);
    CellSizes cellSizes = measureCells(mesh, cellFaces, tri);
    BrickTables tables{mesh,   cellFaces,         tri,     records.words,
                       fields, options.indexBits, nullptr, tsfslPositionGrid(mesh)};
};

TEST(TsfslBuildStages, CellWeightsSumToTheWholeMeshAsOneBrick) {
    const PolyMesh mesh = polygonMesh();
    const StageTables s(mesh);
    ASSERT_EQ(s.cellSizes.boxes.size(), static_cast<std::size_t>(mesh.nCells));
    std::vector<Label> all(static_cast<std::size_t>(mesh.nCells));
    std::iota(all.begin(), all.end(), 0);
    BrickScratch scratch;
    const BrickSize whole = measureBrick(s.tables, all, scratch);
    // every point and fan centroid is shared out over the cells that use it
    const double weights =
        std::accumulate(s.cellSizes.vertexWeight.begin(), s.cellSizes.vertexWeight.end(), 0.0);
    EXPECT_GT(whole.vertices, mesh.nPoints()); // fan centroids too
    EXPECT_NEAR(weights, static_cast<double>(whole.vertices), 1e-9 * weights);
    // every face once, and a terminator and cell word per cell
    const std::int64_t faceWords =
        std::accumulate(s.records.words.begin(), s.records.words.end(), std::int64_t{0});
    EXPECT_EQ(whole.words, faceWords + 2 * mesh.nCells);
    for (Label c = 0; c < mesh.nCells; ++c) {
        BoundingBox box;
        for (const Label f : s.cellFaces.of(c))
            for (const Label p : mesh.face(f))
                box.add(mesh.points[static_cast<std::size_t>(p)]);
        ASSERT_EQ(s.cellSizes.boxes[static_cast<std::size_t>(c)].lo, box.lo) << c;
        ASSERT_EQ(s.cellSizes.boxes[static_cast<std::size_t>(c)].hi, box.hi) << c;
    }
}

TEST(TsfslBuildStages, MeasureIsTheBuiltBrickSizeAndStagesMakeTheFile) {
    const PolyMesh mesh = polygonMesh();
    StageTables s(mesh);
    s.options.maxBrickCells = 10;
    s.options.renumber = false;
    BrickingOptions bo;
    bo.maxCells = s.options.maxBrickCells;
    bo.maxWords = format::kMaxBrickWords - 1;
    std::mutex m;
    BrickScratch scratch;
    const KdBricks kd = buildKdBricks(s.cellSizes.boxes, s.cellSizes.vertexWeight, bo,
                                      [&](std::span<const Label> cells) {
                                          const std::lock_guard lock(m);
                                          return measureBrick(s.tables, cells, scratch);
                                      });
    ASSERT_GT(kd.nBricks(), 4u);
    format::TsfslFile file;
    file.metadata = "{}";
    for (const TsfslFieldSource& f : s.fields)
        file.fields.push_back(f.info);
    for (const KdTreeNode& n : kd.nodes)
        file.nodes.push_back(
            {n.axis, n.axis < 3 ? s.tables.grid.snap(n.split, n.axis) : n.split, n.low, n.high});
    for (std::size_t b = 0; b < kd.nBricks(); ++b) {
        SCOPED_TRACE(b);
        BrickStats stats;
        format::Brick brick = buildBrick(s.tables, kd, b, scratch, stats);
        const BrickSize size = measureBrick(s.tables, kd.cellsOf(b), scratch);
        EXPECT_EQ(size.vertices, brick.nVertices);
        EXPECT_EQ(size.words, static_cast<std::int64_t>(brick.words.size()));
        EXPECT_EQ(stats.words, size.words);
        file.bricks.push_back(std::move(brick));
    }
    expectSameFile(file, buildTsfslFile(mesh, s.options));
}

} // namespace
} // namespace tsfsl
