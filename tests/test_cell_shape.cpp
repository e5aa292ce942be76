#include "support/MeshGenerators.hpp"
#include "support/TestSupport.hpp"
#include "tsfsl/mesh/CellShape.hpp"
#include "tsfsl/mesh/MeshCheck.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <gtest/gtest.h>
#include <utility>
#include <vector>

using namespace tsfsl;

namespace {

// The libmesh tests run every check, -allGeometry ones included.
const tsfsl::MeshCheckOptions kAllChecks{.allChecks = true};

using FaceList = std::vector<std::vector<Label>>;

using test::singleCell;

CellShape shapeOf(const PolyMesh& m, Label cell = 0) {
    return classifyCell(m, buildCellFaces(m), cell);
}

// Hand-built cells, faces oriented outward, so that checkMesh also finds them clean.
// Unit cube, points x fastest: 0 (000) 1 (100) 2 (010) 3 (110) 4 (001) 5 (101) 6 (011) 7 (111).
const std::vector<Vec3> kCubePoints{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0},
                                    {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
const FaceList kCubeFaces{{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                          {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};

PolyMesh hexCell() {
    return singleCell(kCubePoints, kCubeFaces);
}

PolyMesh prismCell() {
    // Triangle (0,0) (1,0) (0,1) swept along z.
    return singleCell({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}},
                      {{0, 2, 1}, {3, 4, 5}, {0, 1, 4, 3}, {1, 2, 5, 4}, {2, 0, 3, 5}});
}

PolyMesh wedgeCell() {
    // A hexahedron with one edge collapsed into point 5, placed so that every face is planar:
    // the quads 0-1-5-4 and 2-6-5-3 lie in y = x/2 and y = 1 - x/2, the triangles 1-3-5 and
    // 4-5-6 are what is left of the faces on the collapsed edge.
    const std::vector<Vec3> pts{{0, 0, 0}, {0.5, 0.25, 0}, {0, 1, 0}, {0.5, 0.75, 0},
                                {0, 0, 1}, {1, 0.5, 1},    {0, 1, 1}};
    return singleCell(
        pts, {{0, 4, 6, 2}, {1, 3, 5}, {0, 1, 5, 4}, {2, 6, 5, 3}, {0, 2, 3, 1}, {4, 5, 6}});
}

PolyMesh pyramidCell() {
    return singleCell({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 1}},
                      {{0, 3, 2, 1}, {0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}});
}

PolyMesh tetWedgeCell() {
    // The prism with one edge of a triangle collapsed into point 0: 2 triangles + 2 quads on 5
    // points. The two quads share two edges, so one of them is necessarily warped.
    return singleCell({{0, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}},
                      {{2, 3, 4}, {0, 3, 2}, {0, 1, 4, 3}, {0, 2, 4, 1}});
}

PolyMesh tetCell() {
    return singleCell({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
                      {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
}

// Every check clean; the tet wedge may be warped (and so concave): its two quads share two
// edges, so they cannot both be planar.
void expectClean(const PolyMesh& m, bool warpAllowed = false) {
    const MeshCheckReport r = checkMesh(m, kAllChecks);
    for (const CheckFinding& f : r.findings) {
        EXPECT_FALSE(f.skipped) << f.name;
        if (warpAllowed && (f.name == "concaveCells" || f.name == "warpedFaces")) continue;
        EXPECT_EQ(f.count, 0) << f.name;
    }
}

} // namespace

TEST(CellShape, Names) {
    EXPECT_EQ(cellShapeName(CellShape::Hexahedron), "hexahedra");
    EXPECT_EQ(cellShapeName(CellShape::Prism), "prisms");
    EXPECT_EQ(cellShapeName(CellShape::Wedge), "wedges");
    EXPECT_EQ(cellShapeName(CellShape::Pyramid), "pyramids");
    EXPECT_EQ(cellShapeName(CellShape::TetWedge), "tet wedges");
    EXPECT_EQ(cellShapeName(CellShape::Tetrahedron), "tetrahedra");
    EXPECT_EQ(cellShapeName(CellShape::Polyhedron), "polyhedra");
}

TEST(CellShape, EachModelByHand) {
    const std::pair<PolyMesh, CellShape> cases[] = {
        {hexCell(), CellShape::Hexahedron},    {prismCell(), CellShape::Prism},
        {wedgeCell(), CellShape::Wedge},       {pyramidCell(), CellShape::Pyramid},
        {tetWedgeCell(), CellShape::TetWedge}, {tetCell(), CellShape::Tetrahedron},
    };
    for (const auto& [mesh, shape] : cases) {
        EXPECT_EQ(shapeOf(mesh), shape) << cellShapeName(shape);
        expectClean(mesh, shape == CellShape::TetWedge);
    }
}

TEST(CellShape, GeneralPolyhedron) {
    // An octagonal prism: 2 octagons + 8 quads.
    std::vector<Vec3> pts;
    FaceList faces(2);
    for (int k = 0; k < 2; ++k)
        for (int i = 0; i < 8; ++i)
            pts.push_back({std::cos(i * 0.785398163397448), std::sin(i * 0.785398163397448),
                           static_cast<double>(k)});
    for (Label i = 0; i < 8; ++i)
        faces[0].push_back((8 - i) % 8), faces[1].push_back(8 + i);
    for (Label i = 0; i < 8; ++i)
        faces.push_back({i, (i + 1) % 8, (i + 1) % 8 + 8, i + 8});
    const PolyMesh m = singleCell(pts, faces);
    EXPECT_EQ(shapeOf(m), CellShape::Polyhedron);
    expectClean(m);
}

TEST(CellShape, HexWithSplitFaceIsPolyhedron) {
    // Face x=1 split into two quads through new points 8 (1,.5,0) and 9 (1,.5,1); the faces
    // z=0 and z=1 take the new points as well, so the cell is still closed.
    std::vector<Vec3> pts = kCubePoints;
    pts.push_back({1, 0.5, 0});
    pts.push_back({1, 0.5, 1});
    const PolyMesh m = singleCell(pts, {{0, 4, 6, 2},
                                        {1, 8, 9, 5},
                                        {8, 3, 7, 9},
                                        {0, 1, 5, 4},
                                        {2, 6, 7, 3},
                                        {0, 2, 3, 8, 1},
                                        {4, 5, 9, 7, 6}});
    EXPECT_EQ(shapeOf(m), CellShape::Polyhedron);
    // The two halves of the split face are coplanar, which checkMesh -allGeometry's face-plane
    // test (and so concaveCells) counts as "concave or planar"; every other check is clean.
    const MeshCheckReport r = checkMesh(m, kAllChecks);
    for (const CheckFinding& f : r.findings)
        EXPECT_EQ(f.count, f.name == "concaveCells" ? 1 : 0) << f.name;
}

TEST(CellShape, CubeWithVertexMissingFromAFace) {
    // Vertex 7 dropped from the top face: 5 quads + 1 triangle, no model has that; the cell is
    // also open, which checkMesh reports.
    FaceList faces = kCubeFaces;
    faces[5] = {4, 5, 6};
    const PolyMesh m = singleCell(kCubePoints, faces);
    EXPECT_EQ(shapeOf(m), CellShape::Polyhedron);
    const MeshCheckReport r = checkMesh(m, kAllChecks);
    EXPECT_EQ(r.find("openCells")->count, 1);
}

TEST(CellShape, RightCountsButNotClosedIsPolyhedron) {
    // A bow-tie vertex order on one face: still 6 quads on 8 vertices, but edges 0-6 and 4-2
    // belong to no other face.
    FaceList faces = kCubeFaces;
    faces[0] = {0, 6, 4, 2};
    EXPECT_EQ(shapeOf(singleCell(kCubePoints, faces)), CellShape::Polyhedron);
    // Three "pillows" (two quads on the same 4 vertices): every edge used twice, 6 quads, but
    // 12 vertices and three pieces, not a hexahedron.
    std::vector<Vec3> pts;
    FaceList pillows;
    for (Label k = 0; k < 3; ++k) {
        for (int i = 0; i < 4; ++i)
            pts.push_back(
                {static_cast<double>(i % 2), static_cast<double>(i / 2), static_cast<double>(k)});
        const Label b = 4 * k;
        pillows.push_back({b, b + 1, b + 3, b + 2});
        pillows.push_back({b, b + 2, b + 3, b + 1});
    }
    EXPECT_EQ(shapeOf(singleCell(pts, pillows)), CellShape::Polyhedron);
    // Four triangles on 5 vertices (an open surface): the tetrahedron's face counts only.
    EXPECT_EQ(shapeOf(singleCell({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}},
                                 {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 4}})),
              CellShape::Polyhedron);
    // A quad naming a vertex twice among otherwise hex-like faces.
    FaceList repeated = kCubeFaces;
    repeated[5] = {4, 5, 7, 7};
    EXPECT_EQ(shapeOf(singleCell(kCubePoints, repeated)), CellShape::Polyhedron);
}

TEST(CellShape, FaceCountsOutsideEveryModel) {
    // 3 faces, 7 faces, a pentagon: rejected before any topology is looked at.
    EXPECT_EQ(shapeOf(singleCell(kCubePoints, {{0, 1, 2}, {0, 2, 3}, {0, 3, 1}})),
              CellShape::Polyhedron);
    FaceList seven = kCubeFaces;
    seven.push_back({0, 1, 2});
    EXPECT_EQ(shapeOf(singleCell(kCubePoints, seven)), CellShape::Polyhedron);
    FaceList penta = kCubeFaces;
    penta[0] = {0, 4, 6, 2, 1};
    EXPECT_EQ(shapeOf(singleCell(kCubePoints, penta)), CellShape::Polyhedron);
}

TEST(CellShape, CountsOnMixedMesh) {
    // All models side by side in one mesh (disjoint cells, boundary faces only).
    PolyMesh mixed;
    const PolyMesh parts[] = {hexCell(), prismCell(),    wedgeCell(), pyramidCell(),
                              tetCell(), tetWedgeCell(), hexCell(),   tetCell()};
    for (const PolyMesh& p : parts) {
        const Label base = mixed.nPoints();
        mixed.points.insert(mixed.points.end(), p.points.begin(), p.points.end());
        for (Label f = 0; f < p.nFaces(); ++f) {
            for (const Label v : p.face(f))
                mixed.faceVertices.push_back(v + base);
            mixed.faceOffsets.push_back(static_cast<Offset>(mixed.faceVertices.size()));
            mixed.owner.push_back(mixed.nCells);
            mixed.neighbour.push_back(kNoCell);
        }
        ++mixed.nCells;
    }
    const auto counts = countCellShapes(mixed, buildCellFaces(mixed));
    const std::array<std::int64_t, kCellShapeCount> expected{2, 1, 1, 1, 1, 2, 0};
    EXPECT_EQ(counts, expected);
}

TEST(CellShape, HexBoxIsAllHexahedra) {
    HexBoxOptions o;
    o.nx = 23, o.ny = 17, o.nz = 11, o.jitter = 0.2;
    const PolyMesh m = makeHexBox(o);
    const auto counts = countCellShapes(m, buildCellFaces(m));
    EXPECT_EQ(counts[static_cast<std::size_t>(CellShape::Hexahedron)], 23 * 17 * 11);
    std::int64_t others = 0;
    for (std::size_t i = 1; i < counts.size(); ++i)
        others += counts[i];
    EXPECT_EQ(others, 0);
}
