// Conformance with OpenFOAM itself: a case generated at test time by OpenFOAM's tools
// (scripts/make-sample-case.sh) is imported and every figure OpenFOAM's checkMesh printed for it
// (its log.checkMesh and log.checkMesh-allGeometry, written with 17 significant digits) must be
// reproduced: counts, volumes, the quality figures, which checks fail and the verdict.
//
// Usage: test_openfoam_conformance CASE_DIR   (registered by tests/CMakeLists.txt per variant)
#include "support/CheckMeshLog.hpp"
#include "tsfsl/converters/OpenFoamReader.hpp"
#include "tsfsl/mesh/CellShape.hpp"
#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/MeshCheck.hpp"
#include "tsfsl/mesh/MeshQuality.hpp"
#include "tsfsl/mesh/MeshStats.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <gtest/gtest.h>
#include <limits>
#include <string>

namespace {

std::filesystem::path gCaseDir;

using tsfsl::test::CheckMeshLog;
using tsfsl::test::parseCheckMeshLog;

class OpenFoamConformance : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        ASSERT_FALSE(gCaseDir.empty()) << "usage: test_openfoam_conformance CASE_DIR";
        log_ = parseCheckMeshLog(gCaseDir / "log.checkMesh");
        mesh_ = tsfsl::readOpenFoam(gCaseDir, {.time = "none", .fields = {}});
        cellFaces_ = tsfsl::buildCellFaces(mesh_);
        const auto faceGeom = tsfsl::computeFaceGeometry(mesh_);
        cellGeom_ = tsfsl::computeCellGeometry(mesh_, cellFaces_, faceGeom);
        stats_ = tsfsl::computeMeshStats(mesh_, cellFaces_, cellGeom_);
        if (std::filesystem::exists(gCaseDir / "log.checkMesh-allGeometry"))
            allLog_ = parseCheckMeshLog(gCaseDir / "log.checkMesh-allGeometry");
    }
    // Our quality report, as checkMesh (allGeometry: as checkMesh -allGeometry).
    static tsfsl::MeshQualityReport quality(bool allGeometry) {
        tsfsl::MeshGeometry geometry;
        const tsfsl::MeshCheckReport checks =
            tsfsl::checkMesh(mesh_, {.allChecks = allGeometry}, &geometry);
        return tsfsl::computeMeshQuality(mesh_, geometry, checks, {.allGeometry = allGeometry});
    }
    static inline CheckMeshLog allLog_;
    static inline CheckMeshLog log_;
    static inline tsfsl::PolyMesh mesh_;
    static inline tsfsl::CellFaces cellFaces_;
    static inline std::vector<tsfsl::CellGeometry> cellGeom_;
    static inline tsfsl::MeshStats stats_;
};

TEST_F(OpenFoamConformance, CountsEqualCheckMesh) {
    ASSERT_TRUE(log_.meshStats.contains("cells")) << "log.checkMesh has no mesh stats";
    EXPECT_EQ(stats_.points, log_.meshStats.at("points"));
    EXPECT_EQ(stats_.faces, log_.meshStats.at("faces"));
    EXPECT_EQ(stats_.internalFaces, log_.meshStats.at("internal faces"));
    EXPECT_EQ(stats_.cells, log_.meshStats.at("cells"));
    EXPECT_EQ(static_cast<std::int64_t>(mesh_.patches.size()),
              log_.meshStats.at("boundary patches"));
}

TEST_F(OpenFoamConformance, PatchFaceCountsEqualCheckMesh) {
    ASSERT_EQ(log_.patchFaces.size(), mesh_.patches.size());
    for (const tsfsl::Patch& p : mesh_.patches) {
        ASSERT_TRUE(log_.patchFaces.contains(p.name)) << p.name;
        EXPECT_EQ(p.size, log_.patchFaces.at(p.name)) << p.name;
    }
}

TEST_F(OpenFoamConformance, CellTypesEqualCheckMesh) {
    ASSERT_EQ(log_.cellTypes.size(), static_cast<std::size_t>(tsfsl::kCellShapeCount));
    for (int i = 0; i < tsfsl::kCellShapeCount; ++i) {
        const std::string name(tsfsl::cellShapeName(static_cast<tsfsl::CellShape>(i)));
        ASSERT_TRUE(log_.cellTypes.contains(name)) << name;
        EXPECT_EQ(stats_.cellShapes[static_cast<std::size_t>(i)], log_.cellTypes.at(name)) << name;
    }
    EXPECT_EQ(stats_.polyhedraByFaceCount.size(), log_.polyhedraByFaces.size());
    for (const auto& [faces, n] : log_.polyhedraByFaces)
        EXPECT_EQ(stats_.polyhedraByFaceCount[faces], n) << "polyhedra with " << faces << " faces";
}

TEST_F(OpenFoamConformance, TotalVolumeAgreesTo1e9) {
    ASSERT_FALSE(std::isnan(log_.totalVolume));
    EXPECT_NEAR(stats_.totalVolume, log_.totalVolume, 1e-9 * std::abs(log_.totalVolume));
}

TEST_F(OpenFoamConformance, BoundingBoxEqualsCheckMesh) {
    const double tol = 1e-9 * stats_.bounds.diagonal();
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(stats_.bounds.lo[k], log_.bbLo[k], tol);
        EXPECT_NEAR(stats_.bounds.hi[k], log_.bbHi[k], tol);
    }
}

TEST_F(OpenFoamConformance, FacePyramidFindingsEqualCheckMesh) {
    const tsfsl::MeshCheckReport report = tsfsl::checkMesh(mesh_);
    EXPECT_FALSE(report.fatal());
    const tsfsl::CheckFinding* pyr = report.find("facePyramids");
    ASSERT_NE(pyr, nullptr);
    EXPECT_EQ(pyr->count, log_.incorrectlyOrientedFaces);
    for (const char* clean :
         {"indexRange", "smallFaces", "repeatedVertices", "duplicateFaces", "unusedPoints",
          "fewFaceCells", "openCells", "inconsistentOrientation", "negativeVolumes"}) {
        const tsfsl::CheckFinding* f = report.find(clean);
        ASSERT_NE(f, nullptr) << clean;
        EXPECT_EQ(f->count, 0) << clean << ": checkMesh found this mesh clean";
    }
}

// checkMesh prints 17 significant digits, which read back to the double it printed: our figure
// must be that double, bar a few units in the last place where our sums may round differently.
void expectFigure(double ours, double foam, const char* what) {
    if (std::isnan(foam)) {
        ADD_FAILURE() << what << ": not in the checkMesh log";
        return;
    }
    const double tol =
        4 * std::numeric_limits<double>::epsilon() * std::max(std::abs(foam), 1e-300);
    EXPECT_NEAR(ours, foam, tol) << what << " (checkMesh printed " << foam << ")";
}

// checkMesh's figures that sums over many roundoff-sized terms make: equal to a few ulp of the
// terms' scale, not of the (tiny) result.
void expectRoundoff(double ours, double foam, double scale, const char* what) {
    EXPECT_NEAR(ours, foam, 64 * std::numeric_limits<double>::epsilon() * scale) << what;
}

TEST_F(OpenFoamConformance, QualityFiguresEqualCheckMesh) {
    const tsfsl::MeshQualityReport q = quality(false);
    ASSERT_TRUE(q.computed);
    const tsfsl::MeshQualityFigures& f = q.figures;
    EXPECT_EQ(f.nGeometricDirections, log_.geometricDirections);
    EXPECT_EQ(f.nSolutionDirections, log_.solutionDirections);
    EXPECT_EQ(f.regions, log_.regions);
    for (int k = 0; k < 3; ++k)
        expectRoundoff(f.boundaryOpenness[k], log_.boundaryOpenness[k], 1, "boundary openness");
    if (!std::isnan(log_.maxCellOpenness))
        expectRoundoff(f.maxCellOpenness, log_.maxCellOpenness, 1, "max cell openness");
    expectFigure(f.maxAspectRatio, log_.maxAspectRatio, "max aspect ratio");
    EXPECT_EQ(f.highAspectRatioCells, log_.highAspectRatioCells);
    EXPECT_EQ(f.openCells, log_.openCells);
    expectFigure(f.minFaceArea, log_.minFaceArea, "minimum face area");
    expectFigure(f.maxFaceArea, log_.maxFaceArea, "maximum face area");
    expectFigure(f.minVolume, log_.minVolume, "min volume");
    expectFigure(f.maxVolume, log_.maxVolume, "max volume");
    // An angle from acos near 1 magnifies the cosine's last-place roundoff (d angle = d cos /
    // sin angle): compare the cosines.
    const auto cosDeg = [](double deg) { return std::cos(deg * M_PI / 180); };
    expectRoundoff(cosDeg(f.maxNonOrthogonality), cosDeg(log_.maxNonOrthogonality), 1,
                   "cos(max non-orthogonality)");
    expectRoundoff(cosDeg(f.averageNonOrthogonality), cosDeg(log_.averageNonOrthogonality), 1,
                   "cos(average non-orthogonality)");
    EXPECT_EQ(f.severelyNonOrthogonalFaces, log_.severelyNonOrthogonalFaces);
    EXPECT_EQ(f.nonOrthogonalityErrors, log_.nonOrthogonalityErrors);
    if (log_.maxSkewness > 1e-6)
        expectFigure(f.maxSkewness, log_.maxSkewness, "max skewness");
    else // roundoff of a regular mesh: skewness of centres that line up
        expectRoundoff(f.maxSkewness, log_.maxSkewness, 1, "max skewness");
    const tsfsl::QualityCheck* skew = q.find("skewness");
    ASSERT_NE(skew, nullptr);
    EXPECT_EQ(skew->count, log_.highlySkewFaces);
    EXPECT_EQ(q.find("faceOrder")->count > 0, log_.upperTriangularError);
    EXPECT_EQ(q.find("edgeAlignment")->count, log_.misalignedEdges);
}

TEST_F(OpenFoamConformance, VerdictEqualsCheckMesh) {
    const tsfsl::MeshQualityReport q = quality(false);
    ASSERT_GE(log_.failedChecks, 0) << "log.checkMesh has no verdict";
    EXPECT_EQ(q.failedChecks(), log_.failedChecks);
    EXPECT_EQ(q.meshOk(), log_.meshOk);
    EXPECT_EQ(q.verdict(), log_.meshOk
                               ? std::string("Mesh OK.")
                               : "Failed " + std::to_string(log_.failedChecks) + " mesh checks.");
}

TEST_F(OpenFoamConformance, AllGeometryFiguresEqualCheckMesh) {
    if (allLog_.failedChecks < 0) GTEST_SKIP() << "no log.checkMesh-allGeometry";
    const tsfsl::MeshQualityReport q = quality(true);
    ASSERT_TRUE(q.computed);
    const tsfsl::MeshQualityFigures& f = q.figures;
    if (allLog_.warpedFaces >= 0 && !std::isnan(allLog_.minFlatness)) {
        expectFigure(f.minFlatness, allLog_.minFlatness, "min flatness");
        expectFigure(f.averageFlatness, allLog_.averageFlatness, "average flatness");
    }
    EXPECT_EQ(q.find("faceFlatness")->count, std::max<std::int64_t>(allLog_.warpedFaces, 0));
    if (allLog_.minDeterminant > 1e-12)
        expectFigure(f.minDeterminant, allLog_.minDeterminant, "min determinant");
    else
        expectRoundoff(f.minDeterminant, allLog_.minDeterminant, 1, "min determinant");
    expectFigure(f.averageDeterminant, allLog_.averageDeterminant, "average determinant");
    EXPECT_EQ(q.find("cellDeterminant")->count, allLog_.lowDeterminantCells);
    expectFigure(f.minFaceWeight, allLog_.minFaceWeight, "min face weight");
    expectFigure(f.averageFaceWeight, allLog_.averageFaceWeight, "average face weight");
    EXPECT_EQ(q.find("faceWeights")->count, allLog_.lowWeightFaces);
    expectFigure(f.minVolumeRatio, allLog_.minVolumeRatio, "min volume ratio");
    expectFigure(f.averageVolumeRatio, allLog_.averageVolumeRatio, "average volume ratio");
    EXPECT_EQ(q.find("volumeRatio")->count, allLog_.lowVolumeRatioFaces);
    EXPECT_EQ(q.find("faceTets")->count, allLog_.faceTetErrors);
    EXPECT_EQ(q.find("concaveCells")->count, allLog_.concaveCells);
}

TEST_F(OpenFoamConformance, AllGeometryVerdictEqualsCheckMesh) {
    if (allLog_.failedChecks < 0) GTEST_SKIP() << "no log.checkMesh-allGeometry";
    const tsfsl::MeshQualityReport q = quality(true);
    EXPECT_EQ(q.failedChecks(), allLog_.failedChecks);
    EXPECT_EQ(q.meshOk(), allLog_.meshOk);
}

} // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    if (argc > 1) gCaseDir = argv[1];
    return RUN_ALL_TESTS();
}
