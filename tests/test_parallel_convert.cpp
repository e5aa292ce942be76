// The distributed build's file against the serial one (issue 19; run by parallel-convert.sh):
// the same cells (the whole mesh's ids, volumes and centres), faces, points and field values, a
// file the reader validates, and a report that counts every rank and every face once.
//
// test_parallel_convert CASE PARALLEL.tsfsl SERIAL.tsfsl REPORT.json RANKS
#include "support/MeshExpectations.hpp"
#include "tsfsl/converters/OpenFoamReader.hpp"
#include "tsfsl/converters/TsfslImporter.hpp"
#include "tsfsl/formats/FaceRecord.hpp"
#include "tsfsl/formats/TsfslReader.hpp"
#include "tsfsl/formats/TsfslTraversal.hpp"

#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <string>

namespace {

using namespace tsfsl;

std::string gCase, gParallel, gSerial, gReport;
int gRanks = 0;

double extentOf(const PolyMesh& m) {
    return boundingBox(m.points).diagonal();
}

TEST(ParallelConvert, FileValidates) {
    const format::TsfslFile f = format::readTsfsl(gParallel); // every check of the reader
    EXPECT_GE(f.bricks.size(), static_cast<std::size_t>(gRanks));
}

TEST(ParallelConvert, SameMeshAsTheSerialFile) {
    TsfslImportInfo pi, si;
    const PolyMesh p = readTsfslMesh(gParallel, {}, &pi);
    const PolyMesh s = readTsfslMesh(gSerial, {}, &si);
    EXPECT_EQ(pi.missingCells, 0);
    ASSERT_EQ(p.nCells, s.nCells);
    EXPECT_EQ(p.nFaces(), s.nFaces());
    EXPECT_EQ(p.nInternalFaces, s.nInternalFaces);
    EXPECT_EQ(p.nPoints(), s.nPoints());
    // the same grid: positions are the same doubles, only the face loops' first vertices differ
    test::expectSameCells(p, s, 1e-12 * std::max(1.0, std::pow(extentOf(s), 3)));
    ASSERT_EQ(p.fields.size(), s.fields.size());
    ASSERT_FALSE(s.fields.empty()) << "the case has no fields to compare";
    for (const Field& fs : s.fields) {
        const Field* fp = p.findField(fs.name);
        ASSERT_NE(fp, nullptr) << fs.name;
        EXPECT_TRUE(fp->values == fs.values) << fs.name << ": the values differ";
    }
}

TEST(ParallelConvert, SameCellsAsTheCase) {
    const PolyMesh c = readOpenFoam(gCase, {.time = "none", .fields = {}});
    const PolyMesh p = readTsfslMesh(gParallel);
    ASSERT_EQ(p.nCells, c.nCells);
    EXPECT_EQ(p.nFaces(), c.nFaces());
    EXPECT_EQ(p.nInternalFaces, c.nInternalFaces);
    // positions are on a grid of 2^-23 of the extent
    const double e = extentOf(c);
    test::expectSameCells(p, c, 1e-6 * std::max(e, e * e * e));
}

// Every copy of a cell, in whichever brick, links outside the mesh through exactly its boundary
// faces: a face to a cell of another rank's region leads to another brick, not out of the mesh
// (the halo's purpose; without it such faces were boundary faces).
TEST(ParallelConvert, OnlyBoundaryFacesLeaveTheMesh) {
    const PolyMesh c = readOpenFoam(gCase, {.time = "none", .fields = {}});
    std::vector<int> boundaryFaces(static_cast<std::size_t>(c.nCells), 0);
    for (Label f = c.nInternalFaces; f < c.nFaces(); ++f)
        ++boundaryFaces[static_cast<std::size_t>(c.owner[static_cast<std::size_t>(f)])];
    const format::TsfslFile file = format::readTsfsl(gParallel);
    std::vector<format::FaceSide> faces;
    std::int64_t copies = 0;
    for (std::size_t b = 0; b < file.bricks.size(); ++b) {
        const format::Brick& brick = file.bricks[b];
        const format::BrickWalker walker(brick);
        for (std::uint32_t cell = 0; cell < brick.nCells; ++cell) {
            walker.facesOfCell(walker.firstFace(cell), faces);
            int outside = 0;
            for (const format::FaceSide& s : faces)
                outside += s.cellInFront && walker.backLinkRaw(s.face) == format::kLinkOutsideMesh;
            const std::uint32_t id = brick.cellIds[cell];
            ASSERT_LT(id, boundaryFaces.size());
            EXPECT_EQ(outside, boundaryFaces[id]) << "cell " << id << " in brick " << b;
            ++copies;
        }
    }
    EXPECT_GE(copies, c.nCells);
}

TEST(ParallelConvert, ReportCountsEveryRank) {
    std::ifstream in(gReport);
    const nlohmann::json r = nlohmann::json::parse(in);
    const PolyMesh c = readOpenFoam(gCase, {.time = "none", .fields = {}});
    EXPECT_EQ(r.at("cells").get<std::int64_t>(), c.nCells);
    EXPECT_EQ(r.at("faces").get<std::int64_t>(), c.nFaces());
    EXPECT_EQ(r.at("internalFaces").get<std::int64_t>(), c.nInternalFaces);
    EXPECT_EQ(r.at("points").get<std::int64_t>(), c.nPoints());
    ASSERT_EQ(r.at("ranks").size(), static_cast<std::size_t>(gRanks));
    std::int64_t read = 0, region = 0, bricks = 0;
    for (const nlohmann::json& k : r.at("ranks")) {
        read += k.at("cellsRead").get<std::int64_t>();
        region += k.at("regionCells").get<std::int64_t>();
        bricks += k.at("bricks").get<std::int64_t>();
        EXPECT_GT(k.at("regionCells").get<std::int64_t>(), 0) << "a rank bricked nothing";
    }
    EXPECT_EQ(read, c.nCells); // each cell read once
    EXPECT_GE(region, c.nCells);
    EXPECT_EQ(bricks, r.at("bricks").get<std::int64_t>());
    EXPECT_GE(r.at("brickCells").get<std::int64_t>(), region);

    // the mesh's figures, as the serial build recorded them (each face counted on one rank)
    const nlohmann::json meta = nlohmann::json::parse(format::readTsfsl(gSerial).metadata);
    const nlohmann::json& serial = meta.at("creation");
    for (const char* key : {"equivalentTetrahedra", "standardRepresentationBytes", "faceSplits",
                            "cellShapes", "boundaryFaces"})
        EXPECT_EQ(r.at(key), serial.at(key)) << key;
    EXPECT_GT(r.at("equivalentTetrahedra").get<std::int64_t>(), 0);
}

} // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    if (argc != 6) {
        std::fprintf(stderr, "usage: test_parallel_convert CASE PARALLEL.tsfsl SERIAL.tsfsl "
                             "REPORT.json RANKS\n");
        return 2;
    }
    gCase = argv[1], gParallel = argv[2], gSerial = argv[3], gReport = argv[4];
    gRanks = std::stoi(argv[5]);
    return RUN_ALL_TESTS();
}
