// The tetrahedralisations on meshes OpenFOAM's own tools made (the conformance fixtures: blockMesh
// hexes, TetGen + polyDualMesh polyhedra, refineMesh's split hexes, skewed and thin cells), and
// tsfsl-convert --tetrahedralize on them, judged by VTK and OpenFOAM:
//  * every scheme conforms and keeps the volume to 1e-12; only the cells TetGen refused keep bad
//    tets, and each of those has a triangulated boundary that intersects itself;
//  * the .vtu that tsfsl-convert writes, read by VTK's XML reader: VTK_TETRA cells only, Float64
//    points, their volumes summing to checkMesh's "Total volume", as many negative tets as the
//    report says, and fields that go with the tets (OpenFOAM's writeCellCentres: each tet's cell
//    value Cx near its own centroid; the source points' point values kept);
//  * a mesh with such cells is refused, naming a cell, and nothing is written, unless
//    --allow-inexact-cells; a tet-only .tsfsl has one cell per tet.
// Usage: test_tetra_openfoam TSFSL_CONVERT_EXE TSFSL_STATS_EXE CASE... (tests/CMakeLists.txt)
#include "support/CheckMeshLog.hpp"
#include "support/ScratchDir.hpp"
#include "support/TestSupport.hpp"
#include "support/ToolRun.hpp"
#include "tsfsl/converters/MeshReader.hpp"
#include "tsfsl/tetra/TetMeshCheck.hpp"
#include "tsfsl/tetra/Tetrahedralize.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkIdList.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

namespace {

namespace fs = std::filesystem;
using tsfsl::Label;
using tsfsl::TetScheme;
using tsfsl::test::quoted;
using tsfsl::test::runTool;
using tsfsl::test::ScratchDir;

std::string gConvert, gStats;
std::vector<std::string> gCases;
constexpr TetScheme kSchemes[] = {TetScheme::Centroid, TetScheme::Minimal, TetScheme::Tetgen};

TEST(TetraOpenFoam, EverySchemeIsExactButForCellsThatIntersectThemselves) {
    ASSERT_FALSE(gCases.empty());
    for (const std::string& dir : gCases) {
        const tsfsl::PolyMesh mesh = tsfsl::readMesh(dir, {});
        for (const TetScheme scheme : kSchemes) {
            const tsfsl::Tetrahedralization t = tsfsl::tetrahedralize(mesh, scheme);
            const tsfsl::TetMeshCheck& check = t.check;
            const std::string what = dir + " " + std::string(tsfsl::tetSchemeName(scheme));
            EXPECT_EQ(check.nonConformingTriangles, 0) << what;
            EXPECT_EQ(check.missingBoundaryTriangles + check.extraBoundaryTriangles, 0) << what;
            EXPECT_LE(check.volumeError(), 1e-12) << what;
            EXPECT_EQ(check.badCells, t.refusedCells) << what;
            // TetGen refuses a cell only where no tetrahedralisation keeps its boundary
            EXPECT_EQ(t.selfIntersectingCells, t.refusedCells) << what;
            std::cout << what << ": " << mesh.nCells << " cells, " << t.tets.size() << " tets, "
                      << t.centredCells.size() << " centred, " << t.tetgenCells.size()
                      << " by TetGen, " << t.refusedCells.size() << " refused; volume error "
                      << check.volumeError() << ", overlap " << check.overlapError() << "\n";
        }
    }
}

vtkSmartPointer<vtkUnstructuredGrid> readVtu(const fs::path& file) {
    auto reader = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
    reader->SetFileName(file.c_str());
    reader->Update();
    return reader->GetOutput();
}

double tetVolume(vtkUnstructuredGrid* g, vtkIdType c, double* centroidX) {
    vtkIdList* ids = g->GetCell(c)->GetPointIds();
    double p[4][3];
    for (int k = 0; k < 4; ++k)
        g->GetPoint(ids->GetId(k), p[k]);
    double a[3], b[3], d[3];
    for (int i = 0; i < 3; ++i)
        a[i] = p[1][i] - p[0][i], b[i] = p[2][i] - p[0][i], d[i] = p[3][i] - p[0][i];
    *centroidX = (p[0][0] + p[1][0] + p[2][0] + p[3][0]) / 4;
    return (a[0] * (b[1] * d[2] - b[2] * d[1]) - a[1] * (b[0] * d[2] - b[2] * d[0]) +
            a[2] * (b[0] * d[1] - b[1] * d[0])) /
           6;
}

// Whether every boundary face is planar (its vertices within 1e-12 of the mesh's size from the
// plane of its area vector): then the volume the triangulated boundary encloses is OpenFOAM's,
// whose boundary faces are fans about their centres. (Warped internal faces do not matter: both
// sides split them alike.)
bool planarBoundary(const tsfsl::PolyMesh& mesh) {
    double size = 0;
    for (const tsfsl::Vec3& p : mesh.points)
        size = std::max({size, std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)});
    for (Label f = mesh.nInternalFaces; f < mesh.nFaces(); ++f) {
        const auto face = mesh.face(f);
        const tsfsl::Vec3 o = mesh.points[std::size_t(face[0])];
        tsfsl::Vec3 n{};
        for (std::size_t i = 1; i + 1 < face.size(); ++i)
            n = n + cross(mesh.points[std::size_t(face[i])] - o,
                          mesh.points[std::size_t(face[i + 1])] - o);
        n = n / norm(n);
        for (const Label v : face)
            if (std::fabs(dot(mesh.points[std::size_t(v)] - o, n)) > 1e-12 * size) return false;
    }
    return true;
}

// OpenFOAM's writeCellCentres in a copy of the case: the cell field Cx (and C, Cy, Cz) in constant/
// (a case without time directories).
fs::path caseWithCellCentres(const ScratchDir& scratch, const std::string& dir) {
    const fs::path c = scratch.path() / fs::path(dir).filename();
    fs::copy(dir, c, fs::copy_options::recursive);
    const std::string cmd = "cd " + quoted(c) +
                            " && WM_PROJECT_DIR=/usr/share/openfoam postProcess -func "
                            "writeCellCentres > log.writeCellCentres 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return c;
}

TEST(TetraOpenFoam, ConvertWritesTetsVtkAndOpenFoamAgreeWith) {
    ScratchDir scratch("tmp-tetra-cli");
    for (const std::string& dir : gCases) {
        const tsfsl::test::CheckMeshLog log =
            tsfsl::test::parseCheckMeshLog(fs::path(dir) / "log.checkMesh");
        ASSERT_TRUE(std::isfinite(log.totalVolume)) << dir;
        const bool planar = planarBoundary(tsfsl::readMesh(dir, {}));
        const fs::path c = caseWithCellCentres(scratch, dir);
        const fs::path plain = scratch.path() / "plain.vtu";
        fs::remove(plain);
        ASSERT_EQ(runTool(gConvert, quoted(c) + " --time constant --field Cx --cell-to-point -o " +
                                        quoted(plain))
                      .exitCode,
                  0);
        const auto source = readVtu(plain);
        vtkDataArray* sourcePoint = source->GetPointData()->GetArray("Cx_point");
        ASSERT_NE(sourcePoint, nullptr);
        for (const TetScheme scheme : kSchemes) {
            const std::string name(tsfsl::tetSchemeName(scheme));
            const std::string what = dir + " " + name;
            const fs::path out = scratch.path() / (name + ".vtu");
            const fs::path report = scratch.path() / (name + ".json");
            fs::remove(out);
            const auto r =
                runTool(gConvert, quoted(c) + " --time constant --field Cx --cell-to-point -o " +
                                      quoted(out) + " --tetrahedralize " + name +
                                      " --allow-inexact-cells --report " + quoted(report));
            ASSERT_EQ(r.exitCode, 0) << what << "\n" << r.err;
            const nlohmann::json j =
                nlohmann::json::parse(tsfsl::test::slurp(report))["tetrahedralization"];
            const auto g = readVtu(out);
            ASSERT_EQ(g->GetNumberOfCells(), j["tets"].get<vtkIdType>()) << what;
            EXPECT_EQ(g->GetPoints()->GetDataType(), VTK_DOUBLE) << what;
            vtkDataArray* cx = g->GetCellData()->GetArray("Cx");
            vtkDataArray* cxPoint = g->GetPointData()->GetArray("Cx_point");
            ASSERT_TRUE(cx && cxPoint) << what;
            double volume = 0, cellSize = 0;
            std::int64_t negative = 0, notTets = 0, far = 0;
            double b[6];
            source->GetBounds(b);
            cellSize = (b[1] - b[0]) / std::cbrt(double(source->GetNumberOfCells()));
            for (vtkIdType t = 0; t < g->GetNumberOfCells(); ++t) {
                notTets += g->GetCellType(t) != VTK_TETRA;
                double x = 0;
                const double v = tetVolume(g, t, &x);
                volume += v;
                negative += v < 0;
                // a tet's Cx is its source cell's centroid: near the tet (a few cells at most
                // for the thin and skewed cases; a wrong cell is anywhere in the domain)
                far += std::fabs(cx->GetComponent(t, 0) - x) > 4 * cellSize;
            }
            EXPECT_EQ(notTets, 0) << what;
            EXPECT_EQ(far, 0) << what;
            // the volume survives the file (Float64 points), and is OpenFOAM's where the boundary
            // is planar (the skewed case's is not: 0.16% apart)
            const double enclosed = j["check"]["enclosed_volume"].get<double>();
            EXPECT_NEAR(volume, enclosed, 1e-12 * enclosed) << what;
            if (planar) {
                EXPECT_NEAR(volume, log.totalVolume, 1e-11 * std::fabs(log.totalVolume)) << what;
            }
            EXPECT_EQ(negative, j["check"]["negative_tets"].get<std::int64_t>()) << what;
            // the source's points come first, with their values
            ASSERT_GE(g->GetNumberOfPoints(), source->GetNumberOfPoints());
            for (vtkIdType p = 0; p < source->GetNumberOfPoints(); ++p)
                ASSERT_EQ(cxPoint->GetComponent(p, 0), sourcePoint->GetComponent(p, 0)) << what;
            std::cout << what << ": VTK reads " << g->GetNumberOfCells() << " tets, volume "
                      << volume << " (checkMesh " << log.totalVolume
                      << (planar ? "" : ", warped boundary") << "), " << negative << " negative\n";
        }
    }
}

TEST(TetraOpenFoam, CellsWithoutTetsAreRefusedByNameAndNothingIsWritten) {
    ScratchDir scratch("tmp-tetra-refuse");
    bool refusedOne = false;
    for (const std::string& dir : gCases) {
        const tsfsl::PolyMesh mesh = tsfsl::readMesh(dir, {});
        const tsfsl::Tetrahedralization t = tsfsl::tetrahedralize(mesh, TetScheme::Centroid, false);
        const fs::path out = scratch.path() / "tets.vtu";
        const auto r = runTool(gConvert, quoted(fs::path(dir)) + " -o " + quoted(out) +
                                             " --tetrahedralize centroid");
        if (t.refusedCells.empty()) {
            EXPECT_EQ(r.exitCode, 0) << dir << "\n" << r.err;
            fs::remove(out);
            continue;
        }
        refusedOne = true;
        EXPECT_EQ(r.exitCode, 2) << dir;
        EXPECT_NE(r.err.find("cell " + std::to_string(t.refusedCells[0])), std::string::npos)
            << r.err;
        EXPECT_NE(r.err.find("--allow-inexact-cells"), std::string::npos) << r.err;
        EXPECT_TRUE(fs::is_empty(scratch.path())) << dir << ": something was written";
    }
    EXPECT_TRUE(refusedOne); // (poly-ascii has such a cell)
    // options that need --tetrahedralize
    const std::string dir = quoted(fs::path(gCases.front()));
    const fs::path out = scratch.path() / "x.vtu";
    for (const std::string& args :
         {dir + " -o " + quoted(out) + " --allow-inexact-cells",
          dir + " -o " + quoted(out) + " --report " + quoted(scratch.path() / "r.json")}) {
        const auto r = runTool(gConvert, args);
        EXPECT_EQ(r.exitCode, 2) << args;
        EXPECT_NE(r.err.find("--tetrahedralize"), std::string::npos) << r.err;
        EXPECT_TRUE(fs::is_empty(scratch.path())) << args;
    }
}

TEST(TetraOpenFoam, TetOnlyTsfslHasACellPerTet) {
    ScratchDir scratch("tmp-tetra-tsfsl");
    const std::string dir = gCases.front();
    const fs::path out = scratch.path() / "tets.tsfsl", report = scratch.path() / "r.json";
    const auto r = runTool(gConvert, quoted(fs::path(dir)) + " -o " + quoted(out) +
                                         " --tetrahedralize minimal --report " + quoted(report));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(tsfsl::test::slurp(report));
    const auto stats = runTool(gStats, quoted(out) + " --json");
    ASSERT_EQ(stats.exitCode, 0) << stats.err;
    const nlohmann::json s = nlohmann::json::parse(stats.out);
    const auto tets = j["tetrahedralization"]["tets"].get<std::int64_t>();
    EXPECT_EQ(j["cells"].get<std::int64_t>(), tets);
    EXPECT_EQ(s["cells"].get<std::int64_t>(), tets);
    EXPECT_EQ(s["cellShapes"]["tetrahedra"].get<std::int64_t>(), tets);
    // a tet-only file: every brick of the triangles-only kind
    EXPECT_EQ(s["bricksByKind"]["triangles"], s["bricks"]);
    // (the blockMesh hexes: 6 tets each)
    EXPECT_EQ(tets, 6 * j["tetrahedralization"]["cells"].get<std::int64_t>());
}

} // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    if (argc < 4) {
        std::cerr << "usage: test_tetra_openfoam TSFSL_CONVERT TSFSL_STATS CASE...\n";
        return 2;
    }
    gConvert = argv[1];
    gStats = argv[2];
    for (int i = 3; i < argc; ++i)
        gCases.emplace_back(argv[i]);
    return RUN_ALL_TESTS();
}
