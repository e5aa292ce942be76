// The centroid tetrahedralisation with TetGen for the cells it cannot take, proved exact
// (checkTetMesh) on meshes OpenFOAM's own tools made (the conformance fixtures: blockMesh hexes,
// TetGen + polyDualMesh polyhedra, refineMesh's split hexes, skewed and thin cells).
// Usage: test_tetra_openfoam CASE... (registered by tests/CMakeLists.txt)
#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/converters/MeshReader.hpp"
#include "tsfsl/tetra/CentroidTetrahedralization.hpp"
#include "tsfsl/tetra/TetMeshCheck.hpp"
#include "tsfsl/tetra/TetgenCells.hpp"

#include <gtest/gtest.h>
#include <iostream>
#include <string>
#include <vector>

namespace {

std::vector<std::string> gCases;

TEST(TetraOpenFoam, EveryCaseIsExact) {
    ASSERT_FALSE(gCases.empty());
    for (const std::string& dir : gCases) {
        const tsfsl::PolyMesh mesh = tsfsl::readMesh(dir, {});
        const tsfsl::FaceTriangulation tri = tsfsl::triangulateFaces(mesh);
        tsfsl::TetMesh tets = tsfsl::centroidTetrahedralization(mesh, tri);
        const std::vector<tsfsl::Label> fans = tsfsl::fanCentroidIds(mesh, tri);
        const tsfsl::TetMeshCheck centroid = tsfsl::checkTetMesh(mesh, tri, tets, fans);
        const std::vector<tsfsl::Label> refused =
            tsfsl::retetrahedralizeCells(mesh, tri, fans, centroid.badCells, tets);
        const tsfsl::TetMeshCheck check = tsfsl::checkTetMesh(mesh, tri, tets, fans);
        // Always: the tets conform and keep the volume. Exact, but for the cells TetGen refused
        // (their triangulated boundary intersects itself): only those keep bad tets.
        EXPECT_EQ(check.nonConformingTriangles, 0) << dir;
        EXPECT_EQ(check.missingBoundaryTriangles + check.extraBoundaryTriangles, 0) << dir;
        EXPECT_LE(check.volumeError(), 1e-12) << dir;
        EXPECT_EQ(check.badCells, refused) << dir;
        std::cout << dir << ": " << mesh.nCells << " cells, " << tets.size() << " tets, "
                  << centroid.badCells.size() << " cells not star-shaped from their centre, "
                  << refused.size() << " of them refused by TetGen; volume error "
                  << check.volumeError() << "\n";
    }
}

} // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    for (int i = 1; i < argc; ++i)
        gCases.emplace_back(argv[i]);
    return RUN_ALL_TESTS();
}
