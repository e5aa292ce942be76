// tsfsl-render's command line end to end: the exit code of every kind of failure (bad options,
// CLI11 parse errors included; bad input; unwritable output, with nothing left behind), the
// legend's pixels, the scale of thickness and cell images, and the warnings. The input .tsfsl
// files are written here with the library (a generated hexahedral box), nothing is read from
// outside the build tree.
// Usage: test_render_cli TSFSL_RENDER_EXE (registered by tests/CMakeLists.txt)
#include "support/MeshGenerators.hpp"
#include "support/TestSupport.hpp"
#include "support/ToolRun.hpp"
#include "tsfsl/builder/TsfslExporter.hpp"
#include "tsfsl/render/ImageIO.hpp"
#include "tsfsl/render/TransferFunction.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using tsfsl::render::FloatImage;

std::string gRender;

using tsfsl::test::quoted;
using tsfsl::test::RunResult;
using tsfsl::test::slurp;

RunResult render(const std::string& args, const std::string& shellPrefix = "") {
    return tsfsl::test::runTool(gRender, args, shellPrefix);
}

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

// A 6 x 5 x 4 hexahedral box with the cell fields cellId (0 .. 119) and "constant" (2.5 in every
// cell), written as a .tsfsl file in `dir`.
fs::path writeBox(const fs::path& dir) {
    tsfsl::HexBoxOptions o;
    o.nx = 6, o.ny = 5, o.nz = 4;
    tsfsl::PolyMesh mesh = tsfsl::makeHexBox(o);
    tsfsl::Field constant;
    constant.name = "constant";
    constant.values.assign(static_cast<std::size_t>(mesh.nCells), 2.5);
    mesh.fields.push_back(constant);
    const fs::path path = dir / "box.tsfsl";
    const tsfsl::TsfslSourceInfo source{"generated-box", "generated", ""};
    tsfsl::TsfslBuildOptions options;
    options.maxBrickCells = 40; // several bricks
    (void)tsfsl::exportTsfsl(mesh, source, path, options);
    return path;
}

class RenderCli : public ::testing::Test {
protected:
    tsfsl::test::ScratchDir dir{"tmp-render-cli"};
    fs::path box = writeBox(dir.path());
    std::string boxArg = quoted(box);
    fs::path out(const std::string& name) const { return dir.path() / name; }
};

// A pixel's colour (3 channels) or gray value (1).
std::array<float, 3> pixel(const FloatImage& img, int x, int y) {
    const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) +
                          static_cast<std::size_t>(x);
    if (img.channels == 1) return {img.pixels[i], img.pixels[i], img.pixels[i]};
    return {img.pixels[3 * i], img.pixels[3 * i + 1], img.pixels[3 * i + 2]};
}

void expectColor(const std::array<float, 3>& got, tsfsl::render::Rgb want, const char* what) {
    // a PNG holds 8 bits per channel, rounded
    constexpr float tol = 0.5f / 255 + 1e-6f;
    EXPECT_NEAR(got[0], want.r, tol) << what;
    EXPECT_NEAR(got[1], want.g, tol) << what;
    EXPECT_NEAR(got[2], want.b, tol) << what;
}

// --- exit codes -------------------------------------------------------------------------------

TEST_F(RenderCli, BadOptionsExitWith2WithAMessageAndWriteNothing) {
    const std::string o = " -o " + quoted(out("x.png"));
    struct Case {
        std::string args, message; // message: a part of what stderr must say
    };
    const std::vector<Case> cases = {
        // CLI11's own parse errors (its raw codes 105, 106, 109, ... never reach the shell)
        {boxArg + o + " --nonsense", "nonsense"},
        {boxArg + o + " --width abc", "abc"},
        {boxArg + o + " --width -5", "--width"},
        {boxArg + o + " --height 0", "--height"},
        {boxArg + o + " --mode bogus", "bogus"},
        {boxArg + o + " --window 1", "--window"},
        {boxArg, "--output"},
        // the tool's own checks
        {boxArg + o + " --density -1", ">= 0"},
        {boxArg + o + " --density nan", ">= 0"},
        {boxArg + " -o " + quoted(out("x.jpg")), ".png"},
        {boxArg + " -o " + quoted(out("x")), ".pfm"},
        {boxArg + o + " --window 2 1", "LO < HI"},
        {boxArg + o + " --window 1 1", "LO < HI"},
        {boxArg + o + " --field cellId --sampling adaptive --theta -1", ">= 0"},
        {boxArg + o + " --field cellId --theta 0.1", "adaptive"},
        {boxArg + o + " --field cellId --mv-samples 4", "mean-value"},
        {boxArg + o + " --field cellId --sampling mean-value --mv-samples 0", "--mv-samples"},
        {boxArg + o + " --field cellId --sampling linear", "tsfsl-convert --cell-to-point"},
        {boxArg + o + " --mode thickness --field cellId", "--mode color only"},
        {boxArg + o + " --mode cells --colormap jet", "--mode color only"},
        {boxArg + o + " --mode thickness --background 1 1 1", "--mode color only"},
        {boxArg + o + " --transfer tf.json --window 0 1", "--transfer"},
        {boxArg + o + " --background 2 0 0", "[0, 1]"},
        {boxArg + o + " --view-angle 40", "perspective"},
        {boxArg + o + " --pfm " + quoted(out("x.txt")), ".pfm"},
        {boxArg + " -o " + quoted(out("x.pfm")) + " --legend", "PNG"},
        {boxArg + o + " --legend --width 24 --height 16", "too small"},
        {boxArg + o + " --view 0 0 0", "zoom"},
        {boxArg + o + " --field nope", "nope"},
        {boxArg + o + " --colormap nope", "viridis"},
        {boxArg + o + " --engine nope", "nope"},
        {boxArg + o + " --tet-scheme minimal", "--engine tets"},
        {boxArg + o + " --engine tets --tet-scheme nope", "nope"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.args);
        const RunResult r = render(c.args);
        EXPECT_EQ(r.exitCode, 2) << r.err;
        EXPECT_TRUE(contains(r.err, c.message)) << r.err;
        EXPECT_EQ(tsfsl::test::fileNames(dir.path()), std::vector<std::string>{"box.tsfsl"});
    }
    // --help and --version are not errors
    EXPECT_EQ(render("--help").exitCode, 0);
    EXPECT_EQ(render("--version").exitCode, 0);
}

TEST_F(RenderCli, BadInputExitsWith2AndNamesTheFile) {
    RunResult r = render(quoted(out("missing.tsfsl")) + " -o " + quoted(out("x.png")));
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_TRUE(contains(r.err, "missing.tsfsl")) << r.err;
    const fs::path garbage = out("garbage.tsfsl");
    std::ofstream(garbage) << "not a tsfsl file\n";
    r = render(quoted(garbage) + " -o " + quoted(out("x.png")));
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_TRUE(contains(r.err, "garbage.tsfsl")) << r.err;
    EXPECT_FALSE(fs::exists(out("x.png")));
    EXPECT_FALSE(fs::exists(out("x.json")));
}

TEST_F(RenderCli, UnwritableOutputExitsWith3NamingThePathAndTheReason) {
    RunResult r = render(boxArg + " -o /nonexistent/dir/x.png --width 8 --height 8");
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_TRUE(contains(r.err, "/nonexistent/dir/x.png")) << r.err;
    EXPECT_TRUE(contains(r.err, "No such file or directory")) << r.err;

    // the JSON's place taken by a directory: refused, and no image written either
    fs::create_directory(out("x.json"));
    r = render(boxArg + " -o " + quoted(out("x.png")) + " --width 8 --height 8");
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_TRUE(contains(r.err, out("x.json").string())) << r.err;
    EXPECT_TRUE(contains(r.err, "Is a directory")) << r.err;
    EXPECT_EQ(tsfsl::test::fileNames(dir.path()),
              (std::vector<std::string>{"box.tsfsl", "x.json"}));
    fs::remove(out("x.json"));
    // and the image's
    fs::create_directory(out("y.png"));
    r = render(boxArg + " -o " + quoted(out("y.png")) + " --width 8 --height 8");
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_TRUE(contains(r.err, out("y.png").string())) << r.err;
    EXPECT_EQ(tsfsl::test::fileNames(dir.path()), (std::vector<std::string>{"box.tsfsl", "y.png"}));
}

TEST_F(RenderCli, JsonThatCannotBeWrittenTakesTheImageWithIt) {
    // A file size limit between the image's size and the JSON's: the image's temporary is
    // written, the JSON's fails (EFBIG; SIGXFSZ ignored), and neither may be left behind.
    const std::string args = boxArg + " -o " + quoted(out("x.png")) + " --width 8 --height 6";
    RunResult r = render(args);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto pngBytes = fs::file_size(out("x.png")), jsonBytes = fs::file_size(out("x.json"));
    fs::remove(out("x.png")), fs::remove(out("x.json"));
    const auto blocks = (pngBytes + 511) / 512; // ulimit -f counts 512-byte blocks in sh
    ASSERT_LT(blocks * 512, jsonBytes) << "the test needs a JSON larger than the image";
    r = render(args, "trap '' XFSZ; ulimit -f " + std::to_string(blocks) + "; ");
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_TRUE(contains(r.err, out("x.json").string())) << r.err;
    EXPECT_TRUE(contains(r.err, "File too large")) << r.err;
    EXPECT_FALSE(contains(r.err, "Success")) << r.err;
    EXPECT_EQ(tsfsl::test::fileNames(dir.path()), std::vector<std::string>{"box.tsfsl"});
}

TEST_F(RenderCli, RendersWithExit0AndNoWarnings) {
    const RunResult r =
        render(boxArg + " -o " + quoted(out("x.png")) + " --field cellId --width 64 --height 48");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const json j = json::parse(slurp(out("x.json")));
    EXPECT_EQ(j["rays"]["lost"].get<long>(), 0);
    EXPECT_GT(j["rays"]["entered"].get<long>(), 0);
    EXPECT_TRUE(j["warnings"].empty()) << j["warnings"];
    EXPECT_TRUE(j["scale"].is_null());
    EXPECT_TRUE(j["legend"].is_null());
    EXPECT_FALSE(contains(r.err, "warning")) << r.err;
    EXPECT_EQ(tsfsl::test::fileNames(dir.path()),
              (std::vector<std::string>{"box.tsfsl", "x.json", "x.png"}));
}

// --engine tets: the tet ray caster on the file's mesh, with the TSFSL walk's camera, field and
// transfer function: the same image up to the float rounding of the geometry (the tets' points
// are the file's, their fan centroids recomputed in double), for every scheme.
TEST_F(RenderCli, TetEngineRendersWhatTheTsfslWalkRenders) {
    const std::string common = boxArg + " --field cellId --width 96 --height 72";
    ASSERT_EQ(render(common + " -o " + quoted(out("walk.pfm"))).exitCode, 0);
    const FloatImage walk = tsfsl::render::readImage(out("walk.pfm"));
    for (const char* scheme : {"centroid", "minimal", "tetgen"}) {
        SCOPED_TRACE(scheme);
        const std::string name = std::string("tets-") + scheme;
        const RunResult r = render(common + " --engine tets --tet-scheme " + scheme + " -o " +
                                   quoted(out(name + ".pfm")));
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const json j = json::parse(slurp(out(name + ".json")));
        EXPECT_EQ(j["engine"]["name"], "tets");
        EXPECT_EQ(j["engine"]["tets"]["scheme"], scheme);
        EXPECT_EQ(j["engine"]["tets"]["cells"], 120);
        EXPECT_EQ(j["engine"]["tets"]["inexact_cells"], 0);
        EXPECT_EQ(j["rays"]["lost"].get<long>(), 0);
        EXPECT_TRUE(j["warnings"].empty()) << j["warnings"];
        const FloatImage tets = tsfsl::render::readImage(out(name + ".pfm"));
        ASSERT_EQ(tets.pixels.size(), walk.pixels.size());
        double worst = 0;
        for (std::size_t i = 0; i < walk.pixels.size(); ++i)
            worst = std::max(worst, double(std::fabs(tets.pixels[i] - walk.pixels[i])));
        EXPECT_LT(worst, 1e-4);
    }
}

// --- the legend -------------------------------------------------------------------------------

TEST_F(RenderCli, LegendBarHasTheTransferFunctionsColoursAndLeavesTheRestAlone) {
    const std::string common = boxArg + " --field cellId --colormap cool-warm --window 10 100 " +
                               "--width 200 --height 150 --background 0.2 0.3 0.4 -q";
    ASSERT_EQ(render(common + " -o " + quoted(out("plain.png"))).exitCode, 0);
    for (const char* side : {"right", "bottom", "left", "top"}) {
        SCOPED_TRACE(side);
        const std::string name = std::string("legend-") + side;
        const RunResult r =
            render(common + " -o " + quoted(out(name + ".png")) + " --legend-position " + side);
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const json j = json::parse(slurp(out(name + ".json")));
        const json& l = j["legend"];
        ASSERT_TRUE(l.is_object()) << j.dump();
        EXPECT_EQ(l["placement"], side);
        EXPECT_EQ(l["title"], "cellId");
        EXPECT_TRUE(l["units"].is_null()); // the test mesh says no units for its fields
        EXPECT_EQ(l["lo"].get<double>(), 10);
        EXPECT_EQ(l["hi"].get<double>(), 100);
        const auto bar = l["bar"].get<std::array<int, 4>>();
        const auto panel = l["panel"].get<std::array<int, 4>>();
        const FloatImage img = tsfsl::render::readPng(out(name + ".png"));
        const FloatImage plain = tsfsl::render::readPng(out("plain.png"));
        ASSERT_EQ(img.pixels.size(), plain.pixels.size());
        const auto tf = tsfsl::render::TransferFunction::fromColormap("cool-warm", 10, 100, 1);
        const bool vertical = l["orientation"] == "vertical";
        EXPECT_EQ(vertical, std::string(side) == "right" || std::string(side) == "left");
        // the bar's ends: the colour map's ends, across the whole bar
        for (int k = vertical ? bar[0] : bar[1]; k < (vertical ? bar[2] : bar[3]); ++k) {
            const auto atLo = vertical ? pixel(img, k, bar[3] - 1) : pixel(img, bar[0], k);
            const auto atHi = vertical ? pixel(img, k, bar[1]) : pixel(img, bar[2] - 1, k);
            expectColor(atLo, tf(10).color, "lo end");
            expectColor(atHi, tf(100).color, "hi end");
        }
        // the middle of the bar: the middle of the map
        const auto mid = vertical ? pixel(img, bar[0], (bar[1] + bar[3]) / 2)
                                  : pixel(img, (bar[0] + bar[2]) / 2, bar[1]);
        const tsfsl::render::Rgb m = tf(55).color;
        EXPECT_NEAR(mid[0], m.r, 0.03);
        EXPECT_NEAR(mid[2], m.b, 0.03);
        // outside the panel the image is the plain one, pixel for pixel; inside it, text in
        // white ink on the dark panel (the background is dark)
        long changed = 0, ink = 0;
        for (int y = 0; y < img.height; ++y)
            for (int x = 0; x < img.width; ++x) {
                const bool inPanel = x >= panel[0] && x < panel[2] && y >= panel[1] && y < panel[3];
                const auto a = pixel(img, x, y), b = pixel(plain, x, y);
                if (!inPanel) {
                    ASSERT_EQ(a, b) << x << "," << y;
                } else {
                    changed += a != b;
                    ink += a == std::array<float, 3>{1, 1, 1};
                }
            }
        EXPECT_GT(changed, (panel[2] - panel[0]) * (panel[3] - panel[1]) / 2);
        EXPECT_GT(ink, 40); // the title and two labels
    }
}

TEST_F(RenderCli, ThicknessLegendIsGrayFromZeroToTheScale) {
    const RunResult r = render(boxArg + " -o " + quoted(out("t.png")) +
                               " --mode thickness --legend --width 120 --height 90 -q");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const json j = json::parse(slurp(out("t.json")));
    const json& l = j["legend"];
    EXPECT_EQ(l["title"], "thickness");
    EXPECT_EQ(l["units"], "m");
    EXPECT_EQ(l["lo"].get<double>(), 0);
    EXPECT_EQ(l["hi"].get<double>(), j["scale"]["max"].get<double>());
    const auto bar = l["bar"].get<std::array<int, 4>>();
    const FloatImage img = tsfsl::render::readPng(out("t.png"));
    ASSERT_EQ(img.channels, 1);
    EXPECT_EQ(pixel(img, bar[0], bar[3] - 1)[0], 0.0f);
    EXPECT_EQ(pixel(img, bar[0], bar[1])[0], 1.0f);
}

// --- scale and warnings -----------------------------------------------------------------------

TEST_F(RenderCli, ThicknessAndCellImagesRecordTheirScale) {
    for (const char* mode : {"thickness", "cells"}) {
        SCOPED_TRACE(mode);
        const std::string m = mode;
        const std::string view = " --width 60 --height 40 --view 20 30 1.2 -q --mode " + m;
        ASSERT_EQ(render(boxArg + " -o " + quoted(out(m + ".pfm")) + view).exitCode, 0);
        ASSERT_EQ(render(boxArg + " -o " + quoted(out(m + "-gray.png")) + view).exitCode, 0);
        const FloatImage pfm = tsfsl::render::readPfm(out(m + ".pfm"));
        const float mx = *std::max_element(pfm.pixels.begin(), pfm.pixels.end());
        ASSERT_GT(mx, 0);
        const json j = json::parse(slurp(out(m + ".json")));
        EXPECT_EQ(j["scale"]["quantity"], m);
        EXPECT_EQ(j["scale"]["min"].get<double>(), 0);
        EXPECT_EQ(j["scale"]["max"].get<float>(), mx);
        EXPECT_EQ(j["scale"]["units"], m == "thickness" ? "m" : "cells");
        // the PNG's white is that maximum: gray = value / max, 8 bits
        EXPECT_EQ(json::parse(slurp(out(m + "-gray.json")))["scale"], j["scale"]);
        const FloatImage png = tsfsl::render::readPng(out(m + "-gray.png"));
        ASSERT_EQ(png.pixels.size(), pfm.pixels.size());
        for (std::size_t i = 0; i < png.pixels.size(); ++i)
            ASSERT_NEAR(png.pixels[i], pfm.pixels[i] / mx, 0.5 / 255 + 1e-6) << i;
    }
    // the box is 1 x 1 x 1: no ray is longer than its diagonal, and one along the view
    // crosses at least the 4 cells of its shortest side
    const json t = json::parse(slurp(out("thickness.json")));
    EXPECT_LE(t["scale"]["max"].get<double>(), std::sqrt(3.0) * (1 + 1e-6));
    EXPECT_GE(json::parse(slurp(out("cells.json")))["scale"]["max"].get<double>(), 4);
}

TEST_F(RenderCli, ConstantFieldIsWarnedAboutAndStillShows) {
    const RunResult r =
        render(boxArg + " -o " + quoted(out("c.png")) + " --field constant --width 40 --height 30");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(contains(r.err, "warning: field 'constant' is constant (2.5)")) << r.err;
    const json j = json::parse(slurp(out("c.json")));
    ASSERT_EQ(j["warnings"].size(), 1u) << j["warnings"];
    EXPECT_TRUE(contains(j["warnings"][0].get<std::string>(), "constant")) << j["warnings"];
    // the default window is centred on the value, so the mesh is visible (not transparent)
    const auto window = j["transfer_function"]["window"].get<std::array<double, 2>>();
    EXPECT_DOUBLE_EQ(0.5 * (window[0] + window[1]), 2.5);
    const FloatImage img = tsfsl::render::readPng(out("c.png"));
    long lit = 0;
    for (float v : img.pixels)
        lit += v > 0.05f;
    EXPECT_GT(lit, 100);
    // given a window, the warning stays (in the JSON too, even with -q)
    ASSERT_EQ(render(boxArg + " -o " + quoted(out("c.png")) +
                     " --field constant --window 0 5 --width 40 --height 30 -q")
                  .exitCode,
              0);
    EXPECT_EQ(json::parse(slurp(out("c.json")))["warnings"].size(), 1u);
}

TEST_F(RenderCli, WindowOutsideTheFieldIsWarnedAbout) {
    const RunResult r = render(boxArg + " -o " + quoted(out("w.png")) +
                               " --field cellId --window 500 600 --width 40 --height 30");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(contains(r.err, "does not overlap")) << r.err;
}

TEST_F(RenderCli, EmptyImageIsWarnedAboutInEveryMode) {
    // looking along +z from x = 10: the unit box is far outside the view
    for (const char* mode : {"color", "thickness", "cells"}) {
        SCOPED_TRACE(mode);
        const RunResult r = render(boxArg + " -o " + quoted(out("e.png")) + " --mode " + mode +
                                   " --eye 10 0.5 -5 --target 10 0.5 0 --width 32 --height 24");
        ASSERT_EQ(r.exitCode, 0) << r.err;
        EXPECT_TRUE(contains(r.err, "warning: the image is empty")) << r.err;
        const json j = json::parse(slurp(out("e.json")));
        EXPECT_EQ(j["rays"]["entered"].get<long>(), 0);
        bool found = false;
        for (const auto& w : j["warnings"])
            found = found || contains(w.get<std::string>(), "empty");
        EXPECT_TRUE(found) << j["warnings"];
    }
}

} // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    if (argc > 1) gRender = argv[1];
    if (gRender.empty()) {
        std::fprintf(stderr, "usage: test_render_cli TSFSL_RENDER_EXE\n");
        return 2;
    }
    return RUN_ALL_TESTS();
}
