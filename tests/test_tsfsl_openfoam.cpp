// The TSFSL core on meshes OpenFOAM generated at test time (blockMesh hexahedra, tetgen
// tetrahedra, polyDualMesh polyhedra of a concave domain and of a box, refineMesh split
// hexahedra, the Fluent elbow): each converted whole and in many small bricks, with 16- and 32-bit
// indices, and checked brick by brick (TsfslCheck.hpp).
//
// Usage: test_tsfsl_openfoam CASE_DIR [gtest options]
#include "support/TsfslCheck.hpp"
#include "tsfsl/converters/MeshReader.hpp"

#include <algorithm>
#include <string>

namespace {

std::string gCase;

TEST(TsfslOpenFoam, WholeMeshOneBrick) {
    const tsfsl::PolyMesh mesh = tsfsl::readMesh(gCase);
    const auto r = tsfsl::test::checkTsfsl(mesh, {1 << 30, 32});
    EXPECT_EQ(r.bricks, 1);
    EXPECT_EQ(r.links, r.internalFaces + r.cells); // f + c (paper §3.2.2)
}

TEST(TsfslOpenFoam, SmallBricks16Bit) {
    const tsfsl::PolyMesh mesh = tsfsl::readMesh(gCase);
    const auto r = tsfsl::test::checkTsfsl(mesh, {std::max<std::int64_t>(8, mesh.nCells / 9), 16});
    EXPECT_GE(r.bricks, 9);
}

TEST(TsfslOpenFoam, SmallBricks32Bit) {
    const tsfsl::PolyMesh mesh = tsfsl::readMesh(gCase);
    tsfsl::test::checkTsfsl(mesh, {std::max<std::int64_t>(8, mesh.nCells / 4), 32});
}

} // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    if (argc < 2) {
        std::fprintf(stderr, "usage: test_tsfsl_openfoam CASE_DIR [gtest options]\n");
        return 2;
    }
    gCase = argv[1];
    return RUN_ALL_TESTS();
}
