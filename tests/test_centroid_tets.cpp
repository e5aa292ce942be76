// The centroid tetrahedralisation (tetra's centroidTetrahedralization, TSFSL paper §5.2) proved
// with exact predicates (checkTetMesh) on the generated hard-case meshes: jittered hexes, Kuhn
// tets, slivers, hexes with fan faces, polygon faces, non-planar faces, a comb and a concave box,
// L-shaped cells, a 1e6 offset. Every mesh: the tets conform (each inside triangle in two tets,
// one on each side; the boundary exactly the boundary faces' triangles) and their volumes sum to
// the enclosed volume to 1e-12; where every cell is star-shaped from its centre, every tet is
// positive, and once TetGen has re-tetrahedralised the cells that are not (retetrahedralizeCells)
// every mesh is exact. And the check catches what a broken tetrahedralisation gets wrong.
#include "support/HardCaseMeshes.hpp"
#include "support/MeshGenerators.hpp"
#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/tetra/CentroidTetrahedralization.hpp"
#include "tsfsl/tetra/TetMeshCheck.hpp"
#include "tsfsl/tetra/TetgenCells.hpp"

#include <gtest/gtest.h>
#include <iostream>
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
