// The tetrahedralisations (tetra, issue 14) proved with exact predicates (checkTetMesh) on the
// generated hard-case meshes: jittered hexes, Kuhn tets, slivers, hexes with fan faces, polygon
// faces, non-planar faces, a comb and a concave box, L-shaped cells, a 1e6 offset.
//  * The centroid scheme (TSFSL paper §5.2): the tets always conform (each inside triangle in two
//    tets, one on each side; the boundary exactly the boundary faces' triangles) and their volumes
//    sum to the enclosed volume to 1e-12; where every cell is star-shaped from its centre every
//    tet is positive, and once TetGen has re-tetrahedralised the cells that are not
//    (retetrahedralizeCells) every mesh is exact.
//  * All three schemes through tetrahedralize(): exact on every case; the minimal scheme gives
//    1 tet per tet, 2 per pyramid, 3 per prism, 5 or 6 per hex (5 where the lowest-id diagonals
//    allow, on a renumbered box).
//  * Fields: a cell field goes to its cell's tets; a linear point field stays linear at every
//    added point (face centroids, cell centres, TetGen's points).
//  * The tets as a mesh model (tetPolyMesh): checkMesh clean, all tets, the patches' areas kept.
//  * The check catches what a broken tetrahedralisation gets wrong.
#include "support/HardCaseMeshes.hpp"
#include "support/MeshGenerators.hpp"
#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/mesh/CellShape.hpp"
#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/MeshCheck.hpp"
#include "tsfsl/tetra/CentroidTetrahedralization.hpp"
#include "tsfsl/tetra/MinimalTetrahedralization.hpp"
#include "tsfsl/tetra/TetFields.hpp"
#include "tsfsl/tetra/TetMeshCheck.hpp"
#include "tsfsl/tetra/TetPolyMesh.hpp"
#include "tsfsl/tetra/TetgenCells.hpp"
#include "tsfsl/tetra/Tetrahedralize.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <iostream>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <utility>
#include <vector>

using namespace tsfsl;

namespace {

struct Case {
    std::string name;
    PolyMesh mesh;
    bool starShaped; // every cell star-shaped from its centre (convex cells)
};

std::vector<Case> cases() {
    const std::vector<double> slivers{0, 0.25, 0.5, 0.5 + 1e-5, 0.75, 1};
    PolyMesh fans = test::hard::hexBox(5, 5, 5, 0.24, 5);
    fans = splitFacesIntoFans(fans, test::hard::everyKthFace(fans, 3, 1));
    std::vector<Case> c;
    c.push_back({"hex-regular", test::hard::hexBox(5, 4, 3), true});
    c.push_back({"kuhn-tets",
                 test::hard::tetGrid(test::hard::uniformCoords(4), test::hard::uniformCoords(4),
                                     test::hard::uniformCoords(4)),
                 true});
    c.push_back({"slivers", test::hard::tetGrid(slivers, slivers, slivers), true});
    c.push_back({"hex-jittered", test::hard::hexBox(6, 6, 6, 0.25, 7), false});
    c.push_back({"hex-fans", std::move(fans), false});
    c.push_back({"polygon-faces",
                 test::hard::subdivideEdges(test::hard::hexBox(4, 4, 4, 0.15, 12), 0.6, 0.5, 12),
                 false});
    c.push_back({"comb", test::hard::comb(6, 0.1, 4), false});
    c.push_back({"concave-box", test::hard::concaveBox(6, 0.1, 5), false});
    c.push_back({"l-cells", test::hard::lCells(4, 0.1, 6), false});
    c.push_back({"translated-1e6",
                 test::hard::translated(test::hard::hexBox(3, 3, 3, 0.2, 21), {1e6, -1e6, 1e6}),
                 false});
    return c;
}

TEST(CentroidTets, ConformAndKeepTheVolumeOnEveryHardCase) {
    for (const Case& c : cases()) {
        const FaceTriangulation tri = triangulateFaces(c.mesh);
        const TetMesh tets = centroidTetrahedralization(c.mesh, tri);
        const std::vector<Label> fans = fanCentroidIds(c.mesh, tri);
        const TetMeshCheck check = checkTetMesh(c.mesh, tri, tets, fans);
        EXPECT_EQ(check.nonConformingTriangles, 0) << c.name;
        EXPECT_EQ(check.missingBoundaryTriangles, 0) << c.name;
        EXPECT_EQ(check.extraBoundaryTriangles, 0) << c.name;
        EXPECT_LE(check.volumeError(), 1e-12)
            << c.name << ": " << check.tetVolume << " vs " << check.enclosedVolume;
        EXPECT_GT(check.enclosedVolume, 0) << c.name;
        if (c.starShaped) {
            EXPECT_TRUE(check.exact()) << c.name;
        }
        // a tet per face triangle of each cell: twice each internal triangle, once a boundary one
        std::size_t triangles = 0;
        std::vector<std::array<Label, 3>> t;
        for (Label f = 0; f < c.mesh.nFaces(); ++f) {
            t.clear();
            appendFaceTriangles(c.mesh, tri, f, fans[std::size_t(f)], t);
            triangles += t.size() * (c.mesh.isInternal(f) ? 2 : 1);
        }
        EXPECT_EQ(tets.size(), triangles) << c.name;
        EXPECT_EQ(tets.tetCell.size(), tets.size()) << c.name;
        std::cout << c.name << ": " << c.mesh.nCells << " cells, " << tets.size() << " tets, "
                  << check.negativeTets << " negative, " << check.flatTets << " flat in "
                  << check.badCells.size() << " cells; volume error " << check.volumeError()
                  << "\n";
    }
}

// The cells the centroid scheme cannot take (a negative or flat tet), handed to TetGen: then every
// hard case is exact.
TEST(CentroidTets, TetgenMakesEveryHardCaseExact) {
    std::size_t retetrahedralized = 0;
    for (const Case& c : cases()) {
        const FaceTriangulation tri = triangulateFaces(c.mesh);
        TetMesh tets = centroidTetrahedralization(c.mesh, tri);
        const std::vector<Label> fans = fanCentroidIds(c.mesh, tri);
        const std::vector<Label> bad = checkTetMesh(c.mesh, tri, tets, fans).badCells;
        EXPECT_TRUE(retetrahedralizeCells(c.mesh, tri, fans, bad, tets).empty()) << c.name;
        const TetMeshCheck check = checkTetMesh(c.mesh, tri, tets, fans);
        EXPECT_TRUE(check.exact()) << c.name << ": " << check.negativeTets << " negative, "
                                   << check.flatTets << " flat, " << check.nonConformingTriangles
                                   << " non-conforming, volume error " << check.volumeError();
        retetrahedralized += bad.size();
        std::cout << c.name << ": " << bad.size() << " cells by TetGen, " << tets.size()
                  << " tets, " << tets.points.size() << " points\n";
    }
    EXPECT_GT(retetrahedralized, 0u); // (polygon-faces and l-cells have such cells)
}

constexpr TetScheme kSchemes[] = {TetScheme::Centroid, TetScheme::Minimal, TetScheme::Tetgen};

TEST(Tetrahedralize, EverySchemeIsExactOnEveryHardCase) {
    for (const Case& c : cases())
        for (const TetScheme scheme : kSchemes) {
            const Tetrahedralization t = tetrahedralize(c.mesh, scheme);
            const TetMeshCheck& k = t.check;
            EXPECT_TRUE(t.refusedCells.empty()) << c.name << " " << tetSchemeName(scheme);
            EXPECT_TRUE(k.exact())
                << c.name << " " << tetSchemeName(scheme) << ": " << k.negativeTets << " negative, "
                << k.flatTets << " flat, " << k.nonConformingTriangles << " non-conforming, "
                << k.missingBoundaryTriangles << " missing, " << k.extraBoundaryTriangles
                << " extra, volume error " << k.volumeError();
            EXPECT_LE(k.overlapError(), 1e-12) << c.name << " " << tetSchemeName(scheme);
            EXPECT_EQ(t.tets.tetCell.size(), t.tets.size());
            EXPECT_EQ(t.tets.added.size(), t.tets.points.size() - std::size_t(c.mesh.nPoints()));
            // every point is used (the centres of the cells TetGen re-made are removed)
            std::vector<char> used(t.tets.points.size(), 0);
            for (const auto& q : t.tets.tets)
                for (const Label v : q)
                    used[std::size_t(v)] = 1;
            EXPECT_EQ(std::count(used.begin() + c.mesh.nPoints(), used.end(), 0), 0) << c.name;
            std::cout << c.name << " " << tetSchemeName(scheme) << ": " << t.tets.size()
                      << " tets, " << t.tets.added.size() << " points added, "
                      << t.centredCells.size() << " centred, " << t.tetgenCells.size()
                      << " by TetGen\n";
        }
}

// The mesh with its points renumbered by `order` (new id i is old point order[i]).
PolyMesh renumberedPoints(const PolyMesh& mesh, const std::vector<Label>& order) {
    PolyMesh out = mesh;
    std::vector<Label> newId(order.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
        newId[std::size_t(order[i])] = Label(i);
        out.points[i] = mesh.points[std::size_t(order[i])];
    }
    for (Label& v : out.faceVertices)
        v = newId[std::size_t(v)];
    out.fields.clear();
    return out;
}

std::map<CellShape, std::int64_t> tetsPerShape(const PolyMesh& mesh, const TetMesh& tets,
                                               std::map<CellShape, std::int64_t>& cells) {
    const CellFaces cf = buildCellFaces(mesh);
    std::map<CellShape, std::int64_t> n;
    for (const Label c : tets.tetCell)
        ++n[classifyCell(mesh, cf, c)];
    for (Label c = 0; c < mesh.nCells; ++c)
        ++cells[classifyCell(mesh, cf, c)];
    return n;
}

TEST(Tetrahedralize, MinimalGivesTheFewestTetsPerShape) {
    const std::vector<double> g = test::hard::uniformCoords(4);
    struct ShapeCase {
        const char* name;
        PolyMesh mesh;
        CellShape shape;
        int perCell;
    };
    std::vector<ShapeCase> shapes;
    shapes.push_back({"tets", test::hard::tetGrid(g, g, g), CellShape::Tetrahedron, 1});
    shapes.push_back({"pyramids", test::hard::pyramidGrid(g, g, g), CellShape::Pyramid, 2});
    shapes.push_back({"prisms", test::hard::prismGrid(g, g, g), CellShape::Prism, 3});
    shapes.push_back({"hexes", test::hard::hexBox(4, 4, 4, 0.2, 3), CellShape::Hexahedron, 6});
    for (const ShapeCase& sc : shapes) {
        const Tetrahedralization t = tetrahedralize(sc.mesh, TetScheme::Minimal);
        EXPECT_TRUE(t.check.exact()) << sc.name;
        EXPECT_TRUE(t.centredCells.empty() && t.tetgenCells.empty()) << sc.name;
        EXPECT_EQ(t.tets.added.size(), 0u) << sc.name; // no point added
        std::map<CellShape, std::int64_t> cells;
        const auto n = tetsPerShape(sc.mesh, t.tets, cells);
        EXPECT_EQ(cells[sc.shape], sc.mesh.nCells) << sc.name;
        // (blockMesh numbering: a hex's lowest point is a corner of three of its faces' diagonals
        // and the other three faces' lowest points are its neighbours: 6, never 5)
        EXPECT_EQ(n.at(sc.shape), std::int64_t(sc.perCell) * sc.mesh.nCells) << sc.name;
    }
    // Renumbered points: some hexes' lowest-id diagonals meet in four points: 5 tets there.
    const PolyMesh box = test::hard::hexBox(5, 5, 5, 0.2, 4);
    std::vector<Label> order(std::size_t(box.nPoints()));
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), std::mt19937(7));
    const PolyMesh mesh = renumberedPoints(box, order);
    const Tetrahedralization t = tetrahedralize(mesh, TetScheme::Minimal);
    EXPECT_TRUE(t.check.exact());
    std::vector<int> perCell(std::size_t(mesh.nCells), 0);
    for (const Label c : t.tets.tetCell)
        ++perCell[std::size_t(c)];
    const auto fives = std::count(perCell.begin(), perCell.end(), 5);
    const auto sixes = std::count(perCell.begin(), perCell.end(), 6);
    EXPECT_GT(fives, 0);
    EXPECT_EQ(fives + sixes, mesh.nCells);
    std::cout << "renumbered box: " << fives << " hexes in 5 tets, " << sixes << " in 6\n";
}

// A linear field, and a cell field, on the tets of every scheme.
TEST(Tetrahedralize, FieldsGoWithTheTets) {
    const Vec3 a{0.3, -1.7, 2.1};
    const double b = 0.4;
    for (const Case& c : cases())
        for (const TetScheme scheme : kSchemes) {
            const Tetrahedralization t = tetrahedralize(c.mesh, scheme, false);
            Field linear{"f", FieldCentring::Point, 1, {}};
            for (const Vec3& p : c.mesh.points)
                linear.values.push_back(dot(a, p) + b);
            const Field pf = tetField(c.mesh, t.triangulation, t.fanCentroid, t.tets, linear);
            ASSERT_EQ(pf.values.size(), t.tets.points.size());
            double scale = 0, worst = 0;
            for (const Vec3& p : t.tets.points)
                scale = std::max(scale, std::fabs(dot(a, p) + b));
            std::map<AddedPointKind, int> kinds;
            for (std::size_t i = 0; i < t.tets.points.size(); ++i) {
                worst = std::max(worst, std::fabs(pf.values[i] - (dot(a, t.tets.points[i]) + b)));
                if (i >= std::size_t(c.mesh.nPoints()))
                    ++kinds[t.tets.added[i - std::size_t(c.mesh.nPoints())].kind];
            }
            // (mean value coordinates reproduce linear functions to rounding)
            EXPECT_LE(worst, 1e-9 * scale) << c.name << " " << tetSchemeName(scheme);

            Field cf{"c", FieldCentring::Cell, 3, {}};
            for (Label k = 0; k < c.mesh.nCells; ++k)
                for (int j = 0; j < 3; ++j)
                    cf.values.push_back(10.0 * k + j);
            const Field tf = tetField(c.mesh, t.triangulation, t.fanCentroid, t.tets, cf);
            ASSERT_EQ(tf.values.size(), 3 * t.tets.size());
            for (std::size_t i = 0; i < t.tets.size(); ++i)
                ASSERT_EQ(tf.values[3 * i + 1], 10.0 * t.tets.tetCell[i] + 1) << c.name;
        }
    Field wrong{"w", FieldCentring::Cell, 1, {1.0, 2.0}};
    const PolyMesh box = test::hard::hexBox(2, 2, 2);
    const Tetrahedralization t = tetrahedralize(box, TetScheme::Centroid, false);
    EXPECT_THROW((void)tetField(box, t.triangulation, t.fanCentroid, t.tets, wrong),
                 std::invalid_argument);
}

TEST(Tetrahedralize, TheTetsAsAMeshKeepPatchesAndFields) {
    for (const Case& c : cases())
        for (const TetScheme scheme : kSchemes) {
            const Tetrahedralization t = tetrahedralize(c.mesh, scheme, false);
            const PolyMesh m = tetPolyMesh(c.mesh, t);
            ASSERT_EQ(m.nCells, Label(t.tets.size())) << c.name;
            const MeshCheckReport rep = checkMesh(m);
            EXPECT_FALSE(rep.fatal()) << c.name;
            for (const char* name : {"openCells", "negativeVolumes", "inconsistentOrientation"}) {
                const CheckFinding* f = rep.find(name);
                ASSERT_NE(f, nullptr);
                EXPECT_EQ(f->count, 0) << c.name << " " << tetSchemeName(scheme) << ": " << name;
            }
            std::map<CellShape, std::int64_t> cells;
            (void)tetsPerShape(m, TetMesh{}, cells);
            EXPECT_EQ(cells[CellShape::Tetrahedron], m.nCells) << c.name;
            // each patch keeps its name and its area (vector sums: a fan's triangles add up to
            // the face's area vector)
            ASSERT_EQ(m.patches.size(), c.mesh.patches.size()) << c.name;
            const MeshGeometry gs = computeMeshGeometry(c.mesh), gt = computeMeshGeometry(m);
            for (std::size_t p = 0; p < m.patches.size(); ++p) {
                EXPECT_EQ(m.patches[p].name, c.mesh.patches[p].name);
                double as = 0, at = 0;
                for (Label f = c.mesh.patches[p].start;
                     f < c.mesh.patches[p].start + c.mesh.patches[p].size; ++f)
                    as += norm(gs.faces[std::size_t(f)].area);
                for (Label f = m.patches[p].start; f < m.patches[p].start + m.patches[p].size; ++f)
                    at += norm(gt.faces[std::size_t(f)].area);
                // (planar faces: the same; a warped face's triangles sum to at least its area)
                EXPECT_GE(at, as * (1 - 1e-12)) << c.name << " " << m.patches[p].name;
                EXPECT_LE(at, as * 1.25) << c.name << " " << m.patches[p].name;
            }
            ASSERT_EQ(m.fields.size(), c.mesh.fields.size());
            for (std::size_t i = 0; i < m.fields.size(); ++i)
                EXPECT_EQ(m.fields[i].count(),
                          std::size_t(m.fields[i].centring == FieldCentring::Cell ? m.nCells
                                                                                  : m.nPoints()));
        }
}

TEST(CentroidTets, TheCheckCatchesBrokenTetrahedralisations) {
    const PolyMesh mesh = test::hard::hexBox(3, 3, 3, 0.1, 2);
    const FaceTriangulation tri = triangulateFaces(mesh);
    const TetMesh good = centroidTetrahedralization(mesh, tri);
    const std::vector<Label> fans = fanCentroidIds(mesh, tri);
    ASSERT_TRUE(checkTetMesh(mesh, tri, good, fans).exact());
    {
        TetMesh t = good; // one tet turned inside out
        std::swap(t.tets[5][1], t.tets[5][2]);
        const TetMeshCheck c = checkTetMesh(mesh, tri, t, fans);
        EXPECT_EQ(c.negativeTets, 1);
        EXPECT_EQ(c.badCells, std::vector<Label>{t.tetCell[5]});
        EXPECT_FALSE(c.exact());
    }
    {
        TetMesh t = good; // one tet left out: a hole
        t.tets.erase(t.tets.begin() + 7);
        t.tetCell.erase(t.tetCell.begin() + 7);
        const TetMeshCheck c = checkTetMesh(mesh, tri, t, fans);
        EXPECT_GT(c.extraBoundaryTriangles + c.missingBoundaryTriangles, 0);
        EXPECT_GT(c.volumeError(), 1e-6);
        EXPECT_FALSE(c.exact());
    }
    {
        TetMesh t = good; // one tet twice: an overlap
        t.tets.push_back(t.tets[3]);
        t.tetCell.push_back(t.tetCell[3]);
        const TetMeshCheck c = checkTetMesh(mesh, tri, t, fans);
        EXPECT_GT(c.nonConformingTriangles, 0);
        EXPECT_FALSE(c.exact());
    }
    {
        TetMesh t = good; // a cell centre moved far out of its cell: negative tets
        t.points.back() = t.points.back() + Vec3{10, 0, 0};
        const TetMeshCheck c = checkTetMesh(mesh, tri, t, fans);
        EXPECT_GT(c.negativeTets, 0);
        EXPECT_EQ(c.badCells, std::vector<Label>{mesh.nCells - 1});
        EXPECT_FALSE(c.exact());
    }
}

} // namespace
