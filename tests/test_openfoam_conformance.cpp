// Conformance with OpenFOAM itself: a case generated at test time by OpenFOAM's tools
// (scripts/make-sample-case.sh) is imported and every figure OpenFOAM's checkMesh printed for it
// (its log.checkMesh, written with 17 significant digits) must be reproduced.
//
// Usage: test_openfoam_conformance CASE_DIR   (registered by tests/CMakeLists.txt per variant)
#include "tsfsl/io/OpenFoamReader.hpp"
#include "tsfsl/mesh/CellShape.hpp"
#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/MeshCheck.hpp"
#include "tsfsl/mesh/MeshStats.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <map>
#include <optional>
#include <sstream>
#include <string>

namespace {

std::filesystem::path gCaseDir;

// The figures of one plain checkMesh run, parsed from its log.
struct CheckMeshLog {
    std::map<std::string, std::int64_t> meshStats; // "points", "faces", "internal faces", ...
    std::map<std::string, std::int64_t> cellTypes; // "hexahedra", ..., "polyhedra"
    std::map<int, std::int64_t> polyhedraByFaces;
    std::map<std::string, std::int64_t> patchFaces;
    double totalVolume = NAN;
    tsfsl::Vec3 bbLo, bbHi;
    std::int64_t incorrectlyOrientedFaces = 0; // "***Error in face pyramids: N faces ..."
};

// "    key words:   123" -> ("key words", 123); nullopt for any other line.
std::optional<std::pair<std::string, std::int64_t>> keyCount(const std::string& line) {
    const auto colon = line.find(':');
    if (colon == std::string::npos || line.empty() || line[0] != ' ') return std::nullopt;
    const std::string key =
        line.substr(line.find_first_not_of(' '), colon - line.find_first_not_of(' '));
    if (key.empty() || key.find_first_not_of("abcdefghijklmnopqrstuvwxyz ") != std::string::npos)
        return std::nullopt;
    std::istringstream rest(line.substr(colon + 1));
    std::int64_t n;
    std::string extra;
    if (!(rest >> n) || (rest >> extra)) return std::nullopt;
    return std::make_pair(key, n);
}

// The number after `marker` in `line`, if the marker is there.
std::optional<double> numberAfter(const std::string& line, std::string_view marker) {
    const auto at = line.find(marker);
    if (at == std::string::npos) return std::nullopt;
    std::istringstream in(line.substr(at + marker.size()));
    double v;
    return in >> v ? std::optional<double>(v) : std::nullopt;
}

CheckMeshLog parseCheckMeshLog(const std::filesystem::path& file) {
    std::ifstream in(file);
    if (!in) throw std::runtime_error("cannot read " + file.string());
    CheckMeshLog log;
    enum class Section { None, Stats, Types, Breakdown, Patches } section = Section::None;
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream words(line);
        if (line.starts_with("Mesh stats"))
            section = Section::Stats;
        else if (line.starts_with("Overall number of cells"))
            section = Section::Types;
        else if (line.find("Breakdown of polyhedra") != std::string::npos)
            section = Section::Breakdown;
        else if (line.find("Patch ") != std::string::npos &&
                 line.find("Faces") != std::string::npos)
            section = Section::Patches;
        else if (line.empty() || line.starts_with("Checking"))
            section = Section::None;
        else if (section == Section::Stats || section == Section::Types) {
            if (const auto kv = keyCount(line))
                (section == Section::Stats ? log.meshStats : log.cellTypes)[kv->first] = kv->second;
        } else if (section == Section::Breakdown) {
            int faces;
            std::int64_t n;
            if (words >> faces >> n) log.polyhedraByFaces[faces] = n;
        } else if (section == Section::Patches) {
            std::string name;
            std::int64_t faces, points;
            if (words >> name >> faces >> points) log.patchFaces[name] = faces;
        }
        // "Total volume = 3.0000000000000018.  Cell volumes OK." (the '.' ends the sentence)
        if (const auto v = numberAfter(line, "Total volume = ")) log.totalVolume = *v;
        if (const auto n = numberAfter(line, "***Error in face pyramids: "))
            log.incorrectlyOrientedFaces = static_cast<std::int64_t>(*n);
        if (const auto at = line.find("Overall domain bounding box ("); at != std::string::npos) {
            std::string box = line.substr(at + 28);
            for (char& ch : box)
                if (ch == '(' || ch == ')') ch = ' ';
            std::istringstream b(box);
            b >> log.bbLo.x >> log.bbLo.y >> log.bbLo.z >> log.bbHi.x >> log.bbHi.y >> log.bbHi.z;
        }
    }
    return log;
}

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
    }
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

} // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    if (argc > 1) gCaseDir = argv[1];
    return RUN_ALL_TESTS();
}
