// The command lines' promises to a CFD engineer (issue 11), end to end on a case OpenFOAM's
// blockMesh generated at test time: a user's data is never overwritten without --overwrite, the
// output's kind and place are checked before anything is read, bad input (Gmsh files, meshless
// cases, non-finite points, faces under 3 vertices) is exit 2 with the file named, ParaView's
// case.foam is the case, and every tool has --version and the one exit-code convention.
// Usage: test_convert_cli TSFSL_STATS_EXE TSFSL_CONVERT_EXE TSFSL_RENDER_EXE CASE_DIR
// (CASE_DIR: an ASCII blockMesh case, one point and one face per line; tests/CMakeLists.txt)
#include "support/TestSupport.hpp"
#include "support/ToolRun.hpp"
#include "tsfsl/converters/OpenFoamReader.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using tsfsl::test::quoted;
using tsfsl::test::RunResult;
using tsfsl::test::runTool;
using tsfsl::test::ScratchDir;
using tsfsl::test::slurp;

std::string gStats, gConvert, gRender;
fs::path gCase;

RunResult convert(const std::string& args) {
    return runTool(gConvert, args);
}

// Every file under `dir` with its bytes: what "nothing changed" compares.
std::map<std::string, std::string> contents(const fs::path& dir) {
    std::map<std::string, std::string> files;
    if (fs::is_regular_file(dir)) return {{dir.string(), slurp(dir)}};
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = slurp(e.path());
    return files;
}

// A copy of the generated case to change.
fs::path copyCase(const ScratchDir& dir, const std::string& name = "case") {
    const fs::path c = dir.path() / name;
    fs::copy(gCase, c, fs::copy_options::recursive);
    return c;
}

// Replaces entry `index` of an ASCII OpenFOAM list file written one entry per line (blockMesh's
// points and faces) by `text`.
void replaceListEntry(const fs::path& file, std::size_t index, const std::string& text) {
    std::istringstream in(slurp(file));
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);)
        lines.push_back(l);
    std::size_t open = 0;
    while (open < lines.size() && lines[open] != "(")
        ++open;
    ASSERT_LT(open + 1 + index, lines.size()) << file << " has no list entry " << index;
    lines[open + 1 + index] = text;
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    for (const std::string& l : lines)
        out << l << '\n';
}

bool has(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

TEST(ConvertOutput, ExistingOutputsAreKeptUnlessOverwriteIsGiven) {
    ScratchDir dir("tmp-convert-cli");
    for (const char* name : {"m.tsfsl", "m.vtu", "m.vtm", "case", "m.obj", "m.glb"}) {
        SCOPED_TRACE(name);
        const fs::path out = dir.path() / name;
        RunResult r = convert(quoted(gCase) + " -o " + quoted(out) + " -q");
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const auto before = contents(out);
        ASSERT_FALSE(before.empty());
        r = convert(quoted(gCase) + " -o " + quoted(out) + " -q");
        EXPECT_EQ(r.exitCode, 2) << r.err;
        EXPECT_TRUE(has(r.err, out.string()) && has(r.err, "--overwrite")) << r.err;
        EXPECT_EQ(contents(out), before) << "a refused conversion changed the output";
        r = convert(quoted(gCase) + " -o " + quoted(out) + " -q --overwrite");
        EXPECT_EQ(r.exitCode, 0) << r.err;
    }
    // a .vtm's blocks go to NAME/: a directory of that name is the user's too
    fs::create_directories(dir.path() / "blocks");
    std::ofstream(dir.path() / "blocks" / "mine.txt") << "user data";
    const RunResult r = convert(quoted(gCase) + " -o " + quoted(dir.path() / "blocks.vtm") + " -q");
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_FALSE(fs::exists(dir.path() / "blocks.vtm"));
    EXPECT_EQ(slurp(dir.path() / "blocks" / "mine.txt"), "user data");
}

TEST(ConvertOutput, CaseOutputKeepsTheCasesOwnFiles) {
    ScratchDir dir("tmp-convert-cli");
    const fs::path c = copyCase(dir);
    const std::string controlDict = slurp(c / "system" / "controlDict") + "// the user's\n";
    std::ofstream(c / "system" / "controlDict", std::ios::trunc) << controlDict;
    std::ofstream(c / "notes.txt") << "mine";
    RunResult r = convert(quoted(c) + " -o " + quoted(c) + " -q");
    EXPECT_EQ(r.exitCode, 2) << "converting a case into itself without --overwrite";
    r = convert(quoted(c) + " -o " + quoted(c) + " -q --overwrite");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(slurp(c / "system" / "controlDict"), controlDict);
    EXPECT_EQ(slurp(c / "notes.txt"), "mine");
    EXPECT_EQ(tsfsl::readOpenFoam(c).nCells, tsfsl::readOpenFoam(gCase).nCells);
}

TEST(ConvertOutput, WhatAnOutputCannotHoldIsSaid) {
    ScratchDir dir("tmp-convert-cli");
    const std::size_t patches = tsfsl::readOpenFoam(gCase).patches.size();
    ASSERT_GT(patches, 0u);
    RunResult r = convert(quoted(gCase) + " -o " + quoted(dir.path() / "m.tsfsl"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(has(r.out, "not stored: the " + std::to_string(patches) + " patches")) << r.out;
    r = convert(quoted(gCase) + " -o " + quoted(dir.path() / "m.vtu"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(has(r.err, "warning: patches not written")) << r.err;
}

TEST(ConvertOutput, UnknownExtensionIsRefusedUnlessTheFormatIsNamed) {
    ScratchDir dir("tmp-convert-cli");
    const fs::path out = dir.path() / "out.txt";
    RunResult r = convert(quoted(gCase) + " -o " + quoted(out) + " -q");
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_TRUE(has(r.err, "unknown output type '.txt'")) << r.err;
    EXPECT_FALSE(fs::exists(out));
    r = convert(quoted(gCase) + " -o " + quoted(out) + " -q --to openfoam");
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(fs::exists(out / "constant" / "polyMesh" / "faces"));
}

TEST(ConvertOutput, SurfaceOutputTakesTheBoundaryPatchesNamed) {
    ScratchDir dir("tmp-convert-cli");
    const fs::path all = dir.path() / "all.obj";
    RunResult r = convert(quoted(gCase) + " -o " + quoted(all) + " -q");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string obj = slurp(all);
    EXPECT_TRUE(has(obj, "\nv ") && has(obj, "\nvn ") && has(obj, "\nf ")) << obj.substr(0, 200);
    EXPECT_TRUE(r.out.empty()) << r.out; // (-q: OpenMesh's own log too)
    // an unknown patch: the patches there are, and nothing written
    const fs::path none = dir.path() / "none.stl";
    r = convert(quoted(gCase) + " -o " + quoted(none) + " --patch no-such-patch -q");
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_TRUE(has(r.err, "no boundary patch 'no-such-patch'; the mesh has: ")) << r.err;
    EXPECT_FALSE(fs::exists(none));
    // one patch named: fewer triangles than all of them
    const std::size_t at = r.err.find("the mesh has: ") + 14;
    const std::string first = r.err.substr(at, r.err.find_first_of(",\n", at) - at);
    const fs::path one = dir.path() / "one.obj";
    r = convert(quoted(gCase) + " -o " + quoted(one) + " --patch " + first + " -q");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    auto faces = [](const std::string& text) {
        std::size_t n = 0;
        for (std::size_t at = text.find("\nf "); at != std::string::npos;
             at = text.find("\nf ", at + 1))
            ++n;
        return n;
    };
    EXPECT_GT(faces(slurp(one)), 0u);
    EXPECT_LT(faces(slurp(one)), faces(obj));
    // Draco's options are for glTF only; a .glb without Draco is larger than with it
    r = convert(quoted(gCase) + " -o " + quoted(dir.path() / "x.obj") + " --no-draco -q");
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_TRUE(has(r.err, "apply to glTF output")) << r.err;
    const fs::path draco = dir.path() / "d.glb", plain = dir.path() / "p.glb";
    ASSERT_EQ(convert(quoted(gCase) + " -o " + quoted(draco) + " -q").exitCode, 0);
    ASSERT_EQ(convert(quoted(gCase) + " -o " + quoted(plain) + " --no-draco -q").exitCode, 0);
    EXPECT_TRUE(has(slurp(draco), "KHR_draco_mesh_compression"));
    EXPECT_FALSE(has(slurp(plain), "KHR_draco_mesh_compression"));
    // --patch is for surfaces only
    r = convert(quoted(gCase) + " -o " + quoted(dir.path() / "m.vtu") + " --patch " + first +
                " -q");
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_TRUE(has(r.err, "--patch applies to surface output")) << r.err;
}

TEST(ConvertOutput, GltfTakesFieldsIsoSurfacesAndDecimation) {
    // the case with a cell field T: each cell's id (OpenFOAM's 0/T, nonuniform)
    ScratchDir dir("tmp-convert-cli");
    const fs::path c = dir.path() / "case";
    fs::copy(gCase, c, fs::copy_options::recursive);
    const tsfsl::PolyMesh m = tsfsl::readOpenFoam(gCase);
    fs::create_directories(c / "0");
    std::ofstream t(c / "0" / "T");
    t << "FoamFile { version 2.0; format ascii; class volScalarField; object T; }\n"
         "dimensions [0 0 0 1 0 0 0];\ninternalField nonuniform List<scalar> "
      << m.nCells << "(";
    for (tsfsl::Label i = 0; i < m.nCells; ++i)
        t << i << ' ';
    t << ");\nboundaryField { \".*\" { type zeroGradient; } }\n";
    t.close();
    const std::string mid = std::to_string(m.nCells / 2) + ".5";
    const fs::path glb = dir.path() / "t.glb";
    RunResult r =
        convert(quoted(c) + " -o " + quoted(glb) + " --field T --colormap jet --iso T=" + mid +
                " --decimate 0.5 --no-draco -q");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string bytes = slurp(glb);
    const std::uint32_t jsonLength = *reinterpret_cast<const std::uint32_t*>(bytes.data() + 12);
    const nlohmann::json j = nlohmann::json::parse(bytes.substr(20, jsonLength));
    const nlohmann::json& extras = j["asset"]["extras"];
    EXPECT_EQ(extras["fields"][0]["name"], "T");
    EXPECT_EQ(extras["fields"][0]["units"], "K");
    EXPECT_EQ(extras["colors"]["colormap"], "jet");
    EXPECT_EQ(extras["patches"].back(), "T=" + mid);
    EXPECT_EQ(j["meshes"].back()["name"], "T=" + mid);
    for (const nlohmann::json& mesh : j["meshes"]) {
        EXPECT_TRUE(mesh["primitives"][0]["attributes"].contains("_T")) << mesh;
        EXPECT_TRUE(mesh["primitives"][0]["attributes"].contains("COLOR_0")) << mesh;
    }
    // an iso-surface alone is read with its field; its field need not be on the surfaces
    r = convert(quoted(c) + " -o " + quoted(dir.path() / "iso.obj") + " --iso T=" + mid + " -q");
    EXPECT_EQ(r.exitCode, 0) << r.err;
    // bad requests: what there is, and nothing written
    const fs::path none = dir.path() / "none.glb";
    for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
             {" --field nope", "nope"},
             {" --iso nope=1", "no field 'nope'; the mesh has: T"},
             {" --iso T", "--iso T: expected FIELD=VALUE"},
             {" --colormap jet", "--colormap and --window need --field"},
             {" --field T --window 2 1", "--window 2 1: LO < HI"},
             {" --field T --colormap rainbow", "--colormap"},
             {" --decimate 0", "--decimate"}}) {
        r = convert(quoted(c) + " -o " + quoted(none) + args + " -q");
        EXPECT_EQ(r.exitCode, 2) << args << ": " << r.err;
        EXPECT_TRUE(has(r.err, message)) << args << ": " << r.err;
        EXPECT_FALSE(fs::exists(none)) << args;
    }
    r = convert(quoted(c) + " -o " + quoted(dir.path() / "x.stl") + " --field T --window 0 1 -q");
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_TRUE(has(r.err, "apply to glTF output")) << r.err;
    r = convert(quoted(c) + " -o " + quoted(dir.path() / "x.vtu") + " --iso T=1 -q");
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_TRUE(has(r.err, "--iso and --decimate apply to surface output")) << r.err;
}

TEST(ConvertOutput, MissingDirectoryIsAWriteFailureAndIsNotCreated) {
    ScratchDir dir("tmp-convert-cli");
    for (const char* name : {"nodir/deeper/case", "nodir/m.vtu", "nodir/m.tsfsl", "nodir/m.vtm"}) {
        const RunResult r = convert(quoted(gCase) + " -o " + quoted(dir.path() / name) + " -q");
        EXPECT_EQ(r.exitCode, 3) << name << ": " << r.err;
        EXPECT_TRUE(has(r.err, "does not exist")) << r.err;
    }
    EXPECT_FALSE(fs::exists(dir.path() / "nodir"));
}

TEST(ConvertOutput, OutputOfTheWrongKindIsRefused) {
    ScratchDir dir("tmp-convert-cli");
    std::ofstream(dir.path() / "plainfile") << "x";
    fs::create_directories(dir.path() / "dir.vtu");
    RunResult r = convert(quoted(gCase) + " -o " + quoted(dir.path() / "plainfile") + " -q");
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_TRUE(has(r.err, "not a directory")) << r.err;
    r = convert(quoted(gCase) + " -o " + quoted(dir.path() / "dir.vtu") + " -q --overwrite");
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_TRUE(has(r.err, "is a directory")) << r.err;
    EXPECT_EQ(slurp(dir.path() / "plainfile"), "x");
}

TEST(ConvertInput, CaseFoamIsTheCase) {
    ScratchDir dir("tmp-convert-cli");
    const fs::path c = copyCase(dir);
    std::ofstream(c / "case.foam").close(); // what ParaView users make and pass
    const RunResult stats = runTool(gStats, quoted(c / "case.foam") + " --json");
    ASSERT_LE(stats.exitCode, 1) << stats.err; // 1: the mesh has findings, still a report
    EXPECT_EQ(nlohmann::json::parse(stats.out)["counts"]["cells"].get<long>(),
              tsfsl::readOpenFoam(gCase).nCells);
    const RunResult r = convert(quoted(c / "case.foam") + " -o " + quoted(dir.path() / "m.vtu"));
    EXPECT_EQ(r.exitCode, 0) << r.err;
}

TEST(ConvertInput, GmshFileIsNamedAsGmsh) {
    ScratchDir dir("tmp-convert-cli");
    const fs::path msh = dir.path() / "mesh.msh";
    std::ofstream(msh) << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n";
    for (const RunResult& r : {runTool(gStats, quoted(msh)),
                               convert(quoted(msh) + " -o " + quoted(dir.path() / "m.vtu"))}) {
        EXPECT_EQ(r.exitCode, 2) << r.err;
        EXPECT_TRUE(has(r.err, msh.string()) && has(r.err, "Gmsh") && has(r.err, "gmshToFoam"))
            << r.err;
        EXPECT_FALSE(has(r.err, "Fluent")) << r.err;
    }
}

TEST(ConvertInput, CaseWithoutMeshSaysSo) {
    ScratchDir dir("tmp-convert-cli");
    const fs::path c = copyCase(dir);
    for (const auto& e : fs::directory_iterator(c / "constant" / "polyMesh"))
        fs::remove_all(e.path());
    const RunResult r = runTool(gStats, quoted(c));
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_TRUE(has(r.err, "holds no mesh")) << r.err;
}

TEST(ConvertInput, NonFinitePointIsBadInputNamingFileAndPoint) {
    ScratchDir dir("tmp-convert-cli");
    const fs::path c = copyCase(dir);
    for (const char* bad : {"(nan 0 0)", "(0 inf 0)", "(0 0 -inf)"}) {
        SCOPED_TRACE(bad);
        replaceListEntry(c / "constant" / "polyMesh" / "points", 3, bad);
        const fs::path out = dir.path() / "m.vtu";
        for (const RunResult& r :
             {runTool(gStats, quoted(c)), convert(quoted(c) + " -o " + quoted(out))}) {
            EXPECT_EQ(r.exitCode, 2) << r.err;
            EXPECT_TRUE(has(r.err, (c / "constant" / "polyMesh" / "points").string()) &&
                        has(r.err, "point 3") && has(r.err, "finite"))
                << r.err;
        }
        EXPECT_FALSE(fs::exists(out));
    }
}

TEST(ConvertInput, FaceUnderThreeVerticesIsBadInputForEveryOutput) {
    ScratchDir dir("tmp-convert-cli");
    const fs::path c = copyCase(dir);
    replaceListEntry(c / "constant" / "polyMesh" / "faces", 0, "2(0 1)");
    for (const char* name : {"m.tsfsl", "m.vtu", "out"}) {
        const RunResult r = convert(quoted(c) + " -o " + quoted(dir.path() / name) + " -q");
        EXPECT_EQ(r.exitCode, 2) << name << ": " << r.err;
        EXPECT_TRUE(has(r.err, c.string()) && has(r.err, "face 0")) << r.err;
        EXPECT_FALSE(fs::exists(dir.path() / name)) << name;
    }
}

TEST(ToolConventions, VersionAndBadOptions) {
    for (const auto& [exe, tool] : std::vector<std::pair<std::string, std::string>>{
             {gStats, "tsfsl-stats"}, {gConvert, "tsfsl-convert"}, {gRender, "tsfsl-render"}}) {
        SCOPED_TRACE(tool);
        RunResult r = runTool(exe, "--version");
        EXPECT_EQ(r.exitCode, 0) << r.err;
        for (const char* part : {"commit", "VTK", "CGAL", "Embree", "oneTBB"})
            EXPECT_TRUE(has(r.out, part)) << part << " missing in: " << r.out;
        EXPECT_TRUE(has(r.out, tool)) << r.out;
        // CLI11's own codes (105, 106, 109, 114...) never reach the shell: bad options are 2
        for (const char* args : {"--no-such-option", "", "a b c d"}) {
            r = runTool(exe, args);
            EXPECT_EQ(r.exitCode, 2) << "'" << args << "': " << r.err;
            EXPECT_FALSE(r.err.empty()) << args;
        }
        r = runTool(exe, "--help");
        EXPECT_EQ(r.exitCode, 0);
        EXPECT_TRUE(has(r.out, "Exit codes: 0 ")) << "--help says the exit codes: " << r.out;
    }
}

} // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    if (argc != 5) {
        std::fprintf(stderr, "usage: test_convert_cli STATS CONVERT RENDER CASE_DIR\n");
        return 2;
    }
    gStats = argv[1];
    gConvert = argv[2];
    gRender = argv[3];
    gCase = fs::absolute(argv[4]);
    return RUN_ALL_TESTS();
}
