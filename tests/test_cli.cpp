// End-to-end tests of the command lines (tsfsl-stats, tsfsl-convert, tsfsl-render) on a case
// OpenFOAM generated at test time; tsfsl-stats's exit code (checkMesh's verdict) also on the
// sibling cases hex-ascii, skewed and twoblocks next to CASE_DIR (the same ctest fixtures).
// Usage: test_cli TSFSL_STATS_EXE TSFSL_CONVERT_EXE CASE_DIR TSFSL_RENDER_EXE
// (registered by tests/CMakeLists.txt)
#include "support/CheckMeshLog.hpp"
#include "support/TestSupport.hpp"
#include "support/ToolRun.hpp"
#include "tsfsl/converters/MeshReader.hpp"
#include "tsfsl/converters/OpenFoamReader.hpp"
#include "tsfsl/mesh/FaceOrdering.hpp"
#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/render/ImageIO.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <string>

namespace {

std::string gExe, gConvert, gRender;
std::filesystem::path gCase;

using tsfsl::test::quoted;
using tsfsl::test::RunResult;
using tsfsl::test::slurp;

RunResult runExe(const std::string& exe, const std::string& args) {
    return tsfsl::test::runTool(exe, args);
}

RunResult run(const std::string& args) {
    return runExe(gExe, args);
}

// The exit code tsfsl-stats owes a case: checkMesh's verdict in its log (make-sample-case.sh
// writes log.checkMesh and log.checkMesh-allGeometry): 0 for "Mesh OK.", 1 (kExitMeshFindings)
// for "Failed N mesh checks.".
int verdictExit(const std::filesystem::path& caseDir, const char* log = "log.checkMesh") {
    const tsfsl::test::CheckMeshLog l = tsfsl::test::parseCheckMeshLog(caseDir / log);
    EXPECT_GE(l.failedChecks, 0) << caseDir / log << " has no verdict";
    return l.meshOk ? 0 : 1;
}
std::string verdictOf(const std::filesystem::path& caseDir, const char* log = "log.checkMesh") {
    const tsfsl::test::CheckMeshLog l = tsfsl::test::parseCheckMeshLog(caseDir / log);
    return l.meshOk ? std::string("Mesh OK.")
                    : "Failed " + std::to_string(l.failedChecks) + " mesh checks.";
}

double totalVolume(const tsfsl::PolyMesh& m) {
    double v = 0;
    for (const tsfsl::CellGeometry& c : tsfsl::computeMeshGeometry(m).cells)
        v += c.volume;
    return v;
}

TEST(StatsCli, JsonAgreesWithTheImporter) {
    const RunResult r = run(quoted(gCase) + " --json");
    ASSERT_EQ(r.exitCode, verdictExit(gCase)) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    const tsfsl::PolyMesh mesh = tsfsl::readOpenFoam(gCase);
    EXPECT_EQ(j["counts"]["cells"].get<long>(), mesh.nCells);
    EXPECT_EQ(j["counts"]["faces"].get<long>(), mesh.nFaces());
    EXPECT_EQ(j["counts"]["internalFaces"].get<long>(), mesh.nInternalFaces);
    EXPECT_EQ(j["counts"]["boundaryFaces"].get<long>(), mesh.nBoundaryFaces());
    EXPECT_EQ(j["counts"]["points"].get<long>(), mesh.nPoints());
    ASSERT_EQ(j["patches"].size(), mesh.patches.size());
    for (std::size_t i = 0; i < mesh.patches.size(); ++i) {
        EXPECT_EQ(j["patches"][i]["name"], mesh.patches[i].name);
        EXPECT_EQ(j["patches"][i]["nFaces"].get<long>(), mesh.patches[i].size);
    }
    long typed = 0;
    for (const auto& [name, n] : j["cellTypes"].items())
        typed += n.get<long>();
    EXPECT_EQ(typed, mesh.nCells) << "every cell has exactly one type";
    long poly = 0;
    for (const auto& [faces, n] : j["polyhedraByFaceCount"].items())
        poly += n.get<long>();
    EXPECT_EQ(poly, j["cellTypes"]["polyhedra"].get<long>());
    EXPECT_LE(j["facesPerCell"]["min"].get<double>(), j["facesPerCell"]["mean"].get<double>());
    EXPECT_LE(j["facesPerCell"]["mean"].get<double>(), j["facesPerCell"]["max"].get<double>());
    EXPECT_GT(j["totalVolume"].get<double>(), 0);
    const std::array<const char*, 12> checkNames = {
        "indexRange",      "smallFaces",   "repeatedVertices", "duplicateFaces",
        "unusedPoints",    "fewFaceCells", "openCells",        "inconsistentOrientation",
        "negativeVolumes", "facePyramids", "warpedFaces",      "concaveCells"};
    ASSERT_EQ(j["checks"].size(), checkNames.size());
    for (std::size_t i = 0; i < checkNames.size(); ++i)
        EXPECT_EQ(j["checks"][i]["name"], checkNames[i]);
    EXPECT_FALSE(j["fatal"].get<bool>());
    EXPECT_EQ(j["quality"]["verdict"], verdictOf(gCase));
    EXPECT_EQ(j["quality"]["meshOk"].get<bool>(), verdictExit(gCase) == 0);
    EXPECT_FALSE(j["quality"]["allGeometry"].get<bool>());
    EXPECT_TRUE(j["quality"]["computed"].get<bool>());
    for (const char* key : {"regions", "aspectRatio", "faceArea", "cellVolume", "nonOrthogonality",
                            "skewness", "faceFlatness", "cellDeterminant"})
        EXPECT_TRUE(j["quality"]["figures"].contains(key)) << key;
    EXPECT_EQ(j["quality"]["figures"]["regions"].get<long>(), 1);
    EXPECT_GE(j["timeSeconds"]["read"].get<double>(), 0);
    EXPECT_GE(j["timeSeconds"]["quality"].get<double>(), 0);
}

// tsfsl-stats exits 1 exactly when checkMesh fails the mesh: the skewed block (skewness > 4;
// with -allGeometry also the cell determinant) exits 1, the hexahedral box and the two blocks
// (two regions: a warning to checkMesh) 0; --all-checks is checkMesh -allGeometry's verdict.
TEST(StatsCli, ExitCodeIsCheckMeshVerdict) {
    const std::filesystem::path root = gCase.parent_path();
    const auto skewed = root / "skewed", hex = root / "hex-ascii", two = root / "twoblocks";
    RunResult r = run(quoted(skewed) + " --json");
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_EQ(verdictExit(skewed), 1) << "checkMesh must fail the skewed case";
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["quality"]["verdict"], verdictOf(skewed));
    EXPECT_EQ(j["quality"]["verdict"], "Failed 1 mesh checks.");
    EXPECT_GT(j["quality"]["figures"]["skewness"]["max"].get<double>(), 4);
    EXPECT_GT(j["quality"]["figures"]["skewness"]["highlySkewFaces"].get<long>(), 0);
    r = run(quoted(skewed) + " --all-checks --json");
    EXPECT_EQ(r.exitCode, 1) << r.err;
    j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j["quality"]["allGeometry"].get<bool>());
    EXPECT_EQ(j["quality"]["verdict"], verdictOf(skewed, "log.checkMesh-allGeometry"));
    r = run(quoted(skewed));
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_NE(r.out.find("  => Failed 1 mesh checks.\n"), std::string::npos) << r.out;

    for (const auto& ok : {hex, two}) {
        SCOPED_TRACE(ok.string());
        EXPECT_EQ(verdictExit(ok), 0);
        r = run(quoted(ok));
        EXPECT_EQ(r.exitCode, 0) << r.err;
        EXPECT_NE(r.out.find("  => Mesh OK.\n"), std::string::npos) << r.out;
        r = run(quoted(ok) + " --all-checks");
        EXPECT_EQ(r.exitCode, verdictExit(ok, "log.checkMesh-allGeometry")) << r.out;
    }
    j = nlohmann::json::parse(run(quoted(two) + " --json").out);
    EXPECT_EQ(j["quality"]["figures"]["regions"].get<long>(), 2);
}

TEST(StatsCli, TableNamesEveryFigure) {
    const RunResult r = run(quoted(gCase));
    ASSERT_EQ(r.exitCode, verdictExit(gCase)) << r.err;
    const tsfsl::PolyMesh mesh = tsfsl::readOpenFoam(gCase);
    for (const char* word :
         {"cells",         "internal faces",    "boundary faces", "points",
          "hexahedra",     "polyhedra",         "faces per cell", "vertices per face",
          "total volume",  "bounding box",      "Mesh checks",    "facePyramids",
          "read",          "Mesh quality",      "regions",        "face area",
          "cell volume",   "non-orthogonality", "skewness",       "aspect ratio",
          "face flatness", "cell determinant",  "degrees",        "length^3",
          "quality"})
        EXPECT_NE(r.out.find(word), std::string::npos) << word;
    EXPECT_NE(r.out.find("  => " + verdictOf(gCase) + "\n"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(" " + std::to_string(mesh.nCells) + "\n"), std::string::npos);
    for (const tsfsl::Patch& p : mesh.patches)
        EXPECT_NE(r.out.find(p.name), std::string::npos);
}

TEST(StatsCli, MissingInputExitsWith2AndNamesIt) {
    const RunResult r = run("/nonexistent/tsfsl-case");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("/nonexistent/tsfsl-case"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
}

TEST(StatsCli, BadArgumentsExitWith2) {
    EXPECT_EQ(run("").exitCode, 2);
    EXPECT_EQ(run(quoted(gCase) + " --format nonsense").exitCode, 2);
}

TEST(StatsCli, TruncatedFileExitsWith2WithFileAndLine) {
    const auto dir =
        std::filesystem::temp_directory_path() / ("tsfsl-cli-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir / "constant");
    std::filesystem::copy(gCase / "constant" / "polyMesh", dir / "constant" / "polyMesh",
                          std::filesystem::copy_options::recursive);
    const auto faces = dir / "constant" / "polyMesh" / "faces";
    const std::string text = slurp(faces);
    std::ofstream(faces, std::ios::binary | std::ios::trunc) << text.substr(0, text.size() / 2);
    const RunResult r = run("'" + dir.string() + "'");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find(faces.string() + ":"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
    std::filesystem::remove_all(dir);
}

// The readers name the option a user must set (FluentReadOptions::extrudeDepth); the tools name
// the flag that sets it, both tsfsl-stats and tsfsl-convert.
TEST(StatsCli, ReaderAdviceNamesTheFlags) {
    const auto dir =
        std::filesystem::temp_directory_path() / ("tsfsl-cli-flags-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const auto flat = dir / "flat.msh";
    std::ofstream(flat) << "(0 \"a 2D mesh\")\n(2 2)\n";
    const auto tri = dir / "tri.vtk";
    std::ofstream(tri) << "# vtk DataFile Version 3.0\ntriangle\nASCII\nDATASET UNSTRUCTURED_GRID\n"
                          "POINTS 3 double\n0 0 0 1 0 0 0 1 0\nCELLS 1 4\n3 0 1 2\n"
                          "CELL_TYPES 1\n5\n";
    for (const std::string& exe : {gExe, gConvert}) {
        const std::string out = exe == gConvert ? " -o '" + (dir / "out.vtu").string() + "'" : "";
        const RunResult f = runExe(exe, "'" + flat.string() + "'" + out);
        EXPECT_EQ(f.exitCode, 2) << f.err;
        EXPECT_NE(f.err.find(flat.string() + ":2:"), std::string::npos) << f.err;
        EXPECT_NE(f.err.find("use --extrude DEPTH to extrude it"), std::string::npos) << f.err;
        EXPECT_EQ(f.err.find("ReadOptions::"), std::string::npos) << f.err;
        const RunResult t = runExe(exe, "'" + tri.string() + "'" + out);
        EXPECT_EQ(t.exitCode, 2) << t.err;
        EXPECT_NE(t.err.find("skip them with --skip-2d"), std::string::npos) << t.err;
        EXPECT_EQ(t.err.find("ReadOptions::"), std::string::npos) << t.err;
    }
    std::filesystem::remove_all(dir);
}

// --- tsfsl-convert ------------------------------------------------------------------------------

TEST(ConvertCli, OpenFoamToVtuToOpenFoamKeepsTheMesh) {
    tsfsl::test::ScratchDir dir("tmp-cli");
    const auto vtu = dir.path() / "mesh.vtu";
    const auto foam = dir.path() / "case";
    RunResult r = runExe(gConvert, quoted(gCase) + " -o " + quoted(vtu));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("cells"), std::string::npos) << r.out;
    r = runExe(gConvert, quoted(vtu) + " -o " + quoted(foam) + " --quiet");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(r.out.empty());
    const tsfsl::PolyMesh orig = tsfsl::readOpenFoam(gCase);
    for (const auto& p : {vtu, foam}) {
        SCOPED_TRACE(p.string());
        const tsfsl::PolyMesh m = tsfsl::readMesh(p);
        EXPECT_EQ(m.nCells, orig.nCells);
        EXPECT_EQ(m.nFaces(), orig.nFaces());
        EXPECT_EQ(m.nInternalFaces, orig.nInternalFaces);
        EXPECT_EQ(m.nPoints(), orig.nPoints());
        EXPECT_TRUE(tsfsl::isUpperTriangular(m));
        EXPECT_NEAR(totalVolume(m), totalVolume(orig), 1e-9 * totalVolume(orig));
    }
    // tsfsl-stats reads the VTU too, detected by its name and by its content.
    // (Exit 0 or 1: checkMesh's verdict on the mesh, as the report gives it.)
    r = run(quoted(vtu) + " --json");
    ASSERT_LE(r.exitCode, 1) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["input"]["format"], "vtk");
    EXPECT_EQ(r.exitCode, nlohmann::json::parse(r.out)["quality"]["meshOk"].get<bool>() ? 0 : 1);
    const auto noExt = dir.path() / "mesh-without-extension";
    std::filesystem::copy_file(vtu, noExt);
    r = run(quoted(noExt) + " --json");
    ASSERT_LE(r.exitCode, 1) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["counts"]["cells"].get<long>(), orig.nCells);
}

TEST(ConvertCli, BadInputExitsWith2AndUnwritableOutputWith3) {
    tsfsl::test::ScratchDir dir("tmp-cli");
    RunResult r = runExe(gConvert, "/nonexistent/mesh.msh -o " + quoted(dir.path() / "x.vtu"));
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("/nonexistent/mesh.msh"), std::string::npos) << r.err;
    const auto garbage = dir.path() / "garbage.msh";
    std::ofstream(garbage) << "(10 (1 1 zz 1 3)(\n";
    r = runExe(gConvert, quoted(garbage) + " -o " + quoted(dir.path() / "x.vtu"));
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find(garbage.string()), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "x.vtu"));
    r = runExe(gConvert, quoted(gCase) + " -o /nonexistent/dir/x.vtu");
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_NE(r.err.find("/nonexistent/dir/x.vtu"), std::string::npos) << r.err;
    EXPECT_EQ(runExe(gConvert, "").exitCode, 2);
}

TEST(ConvertCli, OpenFoamToTsfslAndStatsReadsIt) {
    tsfsl::test::ScratchDir dir("tmp-cli");
    const auto out = dir.path() / "mesh.tsfsl";
    const auto report = dir.path() / "report.json";
    RunResult r = runExe(gConvert, quoted(gCase) + " -o " + quoted(out) +
                                       " --max-brick-cells 200 --report " + quoted(report));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("bricks"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("bytes/tet"), std::string::npos) << r.out;
    const tsfsl::PolyMesh mesh = tsfsl::readMesh(gCase);
    const auto rep = nlohmann::json::parse(slurp(report));
    EXPECT_EQ(rep["cells"].get<long>(), mesh.nCells);
    EXPECT_EQ(rep["faces"].get<long>(), mesh.nFaces());
    EXPECT_GT(rep["bricks"].get<long>(), 1);
    EXPECT_EQ(rep["fileBytes"].get<long>(), static_cast<long>(std::filesystem::file_size(out)));

    // tsfsl-stats reads the file back: the same mesh, the same figures
    r = run(quoted(out) + " --json");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto st = nlohmann::json::parse(r.out);
    EXPECT_EQ(st["cells"].get<long>(), mesh.nCells);
    EXPECT_EQ(st["bricks"].get<long>(), rep["bricks"].get<long>());
    EXPECT_EQ(st["brickCells"].get<long>(), rep["brickCells"].get<long>());
    EXPECT_EQ(st["equivalentTetrahedra"].get<long>(), rep["equivalentTetrahedra"].get<long>());
    EXPECT_NEAR(st["bytesPerEquivalentTetrahedron"].get<double>(),
                rep["bytesPerEquivalentTetrahedron"].get<double>(), 1e-9);
    r = run(quoted(out));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    for (const char* label :
         {"cells / points / faces", "equivalent tetrahedra", "bricks / cell overhead",
          "TSFSL creation time", "bytes per equivalent tet", "standard representation"})
        EXPECT_NE(r.out.find(label), std::string::npos) << label << "\n" << r.out;

    // a damaged file is refused with its name and the byte offset
    std::string bytes = slurp(out);
    bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x40);
    const auto bad = dir.path() / "bad.tsfsl";
    std::ofstream(bad, std::ios::binary) << bytes;
    r = run(quoted(bad));
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find(bad.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("byte"), std::string::npos) << r.err;

    // an unknown field is bad input; an unwritable output a write failure
    r = runExe(gConvert, quoted(gCase) + " -o " + quoted(dir.path() / "x.tsfsl") + " --field nope");
    EXPECT_EQ(r.exitCode, 2) << r.err;
    r = runExe(gConvert, quoted(gCase) + " -o /nonexistent/dir/x.tsfsl");
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "x.tsfsl"));
}

TEST(ConvertCli, VtmWithThePatchesAndTsfslBackToVtu) {
    tsfsl::test::ScratchDir dir("tmp-cli");
    const tsfsl::PolyMesh orig = tsfsl::readOpenFoam(gCase);
    // the .vtm holds every patch (no warning that they are lost, as for a .vtu)
    const auto vtm = dir.path() / "mesh.vtm";
    RunResult r = runExe(gConvert, quoted(gCase) + " -o " + quoted(vtm));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err.find("patches not written"), std::string::npos) << r.err;
    const tsfsl::PolyMesh fromVtm = tsfsl::readMesh(vtm);
    ASSERT_EQ(fromVtm.patches.size(), orig.patches.size());
    for (std::size_t i = 0; i < orig.patches.size(); ++i) {
        EXPECT_EQ(fromVtm.patches[i].name, orig.patches[i].name);
        EXPECT_EQ(fromVtm.patches[i].size, orig.patches[i].size);
    }
    r = runExe(gConvert, quoted(gCase) + " -o " + quoted(dir.path() / "mesh.vtu"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("tsfsl-convert: warning: patches not written"), std::string::npos)
        << r.err;
    r = runExe(gConvert,
               quoted(gCase) + " -o " + quoted(dir.path() / "mesh.vtu") + " --quiet --overwrite");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "");

    // .tsfsl -> .vtu: the cells come back, the patches do not (said on stderr)
    const auto tsfslFile = dir.path() / "mesh.tsfsl";
    const auto vtu = dir.path() / "back.vtu";
    ASSERT_EQ(runExe(gConvert, quoted(gCase) + " -o " + quoted(tsfslFile) + " --quiet").exitCode,
              0);
    r = runExe(gConvert, quoted(tsfslFile) + " -o " + quoted(vtu));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("(tsfsl"), std::string::npos) << r.out;
    EXPECT_NE(r.err.find("patches not written"), std::string::npos) << r.err;
    const tsfsl::PolyMesh back = tsfsl::readMesh(vtu);
    EXPECT_EQ(back.nCells, orig.nCells);
    EXPECT_EQ(back.nFaces(), orig.nFaces());
    EXPECT_NEAR(totalVolume(back), totalVolume(orig), 1e-5 * totalVolume(orig));
}

TEST(RenderCli, ThicknessCellsAndColorWithTheirJson) {
    tsfsl::test::ScratchDir dir("tmp-cli-render");
    // OpenFOAM's own postProcess gives the case cell-centred fields (written to constant/)
    const auto foam = dir.path() / "case";
    std::filesystem::copy(gCase, foam, std::filesystem::copy_options::recursive);
    ::setenv("WM_PROJECT_DIR", "/usr/share/openfoam", 0);
    ASSERT_EQ(std::system(
                  ("postProcess -func writeCellCentres -case " + quoted(foam) + " >/dev/null 2>&1")
                      .c_str()),
              0);
    const auto mesh = dir.path() / "mesh.tsfsl";
    RunResult r = runExe(gConvert, quoted(foam) + " -o " + quoted(mesh) +
                                       " --time constant --field Cx --cell-to-point "
                                       "--max-brick-cells 300 -q");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    // the vector field C without --magnitude: refused, naming the flag to add
    const RunResult vector =
        runExe(gConvert, quoted(foam) + " -o " + quoted(dir.path() / "vector.tsfsl") +
                             " --time constant --field C -q");
    EXPECT_EQ(vector.exitCode, 2) << vector.err;
    EXPECT_NE(vector.err.find("add --magnitude to store |C|"), std::string::npos) << vector.err;

    // thickness: float image, one value per ray, never longer than the bounds' diagonal
    const auto thick = dir.path() / "thick.pfm";
    r = runExe(gRender, quoted(mesh) + " -o " + quoted(thick) +
                            " --mode thickness --width 80 --height 60 -q");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const tsfsl::render::FloatImage t = tsfsl::render::readPfm(thick);
    ASSERT_EQ(t.width, 80);
    ASSERT_EQ(t.height, 60);
    const auto j = nlohmann::json::parse(slurp(dir.path() / "thick.json"));
    EXPECT_EQ(j["rays"]["cast"].get<long>(), 80 * 60);
    EXPECT_EQ(j["rays"]["lost"].get<long>(), 0);
    EXPECT_GT(j["rays"]["entered"].get<long>(), 80 * 60 / 10);
    EXPECT_GT(j["camera"]["pixel_width"].get<double>(), 0);
    EXPECT_EQ(j["camera"]["projection"], "orthographic");
    EXPECT_GT(j["time"]["frame_s"].get<double>(), 0);
    const tsfsl::PolyMesh pm = tsfsl::readMesh(gCase);
    tsfsl::Vec3 lo = pm.points[0], hi = pm.points[0];
    for (const tsfsl::Vec3& p : pm.points)
        lo = min(lo, p), hi = max(hi, p);
    float maxT = 0;
    long covered = 0;
    for (float v : t.pixels)
        maxT = std::max(maxT, v), covered += v > 0;
    EXPECT_EQ(covered, j["rays"]["entered"].get<long>());
    EXPECT_GT(maxT, 0.2 * norm(hi - lo));
    EXPECT_LE(maxT, norm(hi - lo) * (1 + 1e-6));

    // cells: the count of cells per ray, a whole number
    r = runExe(gRender, quoted(mesh) + " -o " + quoted(dir.path() / "cells.pfm") +
                            " --mode cells --width 40 --height 30 --projection perspective -q");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    for (float v : tsfsl::render::readPfm(dir.path() / "cells.pfm").pixels)
        EXPECT_EQ(v, std::floor(v));

    // colour, each sampling, PNG with its JSON
    for (const char* sampling : {"cell", "linear", "mean-value", "adaptive"}) {
        const auto png = dir.path() / (std::string(sampling) + ".png");
        r = runExe(gRender, quoted(mesh) + " -o " + quoted(png) + " --field Cx --sampling " +
                                sampling + " --width 64 --height 48 --colormap cool-warm");
        ASSERT_EQ(r.exitCode, 0) << sampling << ": " << r.err;
        EXPECT_NE(r.err.find("rays/s"), std::string::npos) << r.err;
        const tsfsl::render::FloatImage img = tsfsl::render::readPng(png);
        EXPECT_EQ(img.width, 64);
        long lit = 0;
        for (float v : img.pixels)
            lit += v > 0;
        EXPECT_GT(lit, 300) << sampling;
        const auto cj =
            nlohmann::json::parse(slurp(png.parent_path() / (std::string(sampling) + ".json")));
        EXPECT_EQ(cj["options"]["sampling"], sampling);
        EXPECT_EQ(cj["field"]["name"], std::string(sampling) == "cell" ? "Cx" : "Cx_point");
        EXPECT_EQ(cj["rays"]["lost"].get<long>(), 0);
    }

    // what cannot be done is refused with exit 2; an unwritable image is exit 3
    r = runExe(gRender, quoted(mesh) + " -o " + quoted(dir.path() / "x.png") + " --field nope");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("nope"), std::string::npos) << r.err;
    r = runExe(gRender,
               quoted(dir.path() / "missing.tsfsl") + " -o " + quoted(dir.path() / "x.png"));
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("missing.tsfsl"), std::string::npos) << r.err;
    r = runExe(gRender, quoted(mesh) + " -o /nonexistent/dir/x.png --width 8 --height 8");
    EXPECT_EQ(r.exitCode, 3) << r.err;
    const auto noFields = dir.path() / "nofields.tsfsl";
    ASSERT_EQ(
        runExe(gConvert, quoted(gCase) + " -o " + quoted(noFields) + " --time none -q").exitCode,
        0);
    r = runExe(gRender, quoted(noFields) + " -o " + quoted(dir.path() / "x.png"));
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("no fields"), std::string::npos) << r.err;
}

} // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    if (argc > 4) gExe = argv[1], gConvert = argv[2], gCase = argv[3], gRender = argv[4];
    if (gExe.empty()) {
        std::fprintf(
            stderr,
            "usage: test_cli TSFSL_STATS_EXE TSFSL_CONVERT_EXE CASE_DIR TSFSL_RENDER_EXE\n");
        return 2;
    }
    return RUN_ALL_TESTS();
}
