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

// --- scenes (--scene S.json, docs/scene.md) -------------------------------------------------

// A 6 x 5 x 4 hexahedral box for the effects: the cell field cellId (no point copy), the point
// field q = x + 2y^2 - z (range [-1, 3]), and the cell field s with its point copy s_point (what
// tsfsl-convert --cell-to-point writes), so that iso has a point field to cross.
fs::path writeFieldBox(const fs::path& dir) {
    tsfsl::HexBoxOptions o;
    o.nx = 6, o.ny = 5, o.nz = 4;
    tsfsl::PolyMesh mesh = tsfsl::makeHexBox(o);
    tsfsl::Field q{"q", tsfsl::FieldCentring::Point, 1, {}};
    tsfsl::Field sPoint{"s_point", tsfsl::FieldCentring::Point, 1, {}};
    for (const tsfsl::Vec3& p : mesh.points) {
        q.values.push_back(p.x + 2 * p.y * p.y - p.z);
        sPoint.values.push_back(p.x);
    }
    tsfsl::Field s{"s", tsfsl::FieldCentring::Cell, 1, {}};
    for (tsfsl::Label c = 0; c < mesh.nCells; ++c)
        s.values.push_back((double(c % o.nx) + 0.5) / o.nx); // x of the cell's centre
    mesh.fields.push_back(std::move(q));
    mesh.fields.push_back(std::move(s));
    mesh.fields.push_back(std::move(sPoint));
    const fs::path path = dir / "fields.tsfsl";
    tsfsl::TsfslBuildOptions options;
    options.maxBrickCells = 40;
    (void)tsfsl::exportTsfsl(mesh, {"generated-fields", "generated", ""}, path, options);
    return path;
}

fs::path writeScene(const fs::path& path, const json& scene) {
    std::ofstream(path) << scene.dump(2) << '\n';
    return path;
}

// How many pixel values differ (images of different sizes: all of them).
std::size_t differingValues(const FloatImage& a, const FloatImage& b) {
    if (a.width != b.width || a.height != b.height || a.channels != b.channels)
        return std::max(a.pixels.size(), b.pixels.size());
    std::size_t n = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i)
        n += a.pixels[i] != b.pixels[i]; // exact: the same render gives the same floats
    return n;
}

TEST_F(RenderCli, SceneWithPlainKeysRendersWhatTheFlagsRender) {
    const fs::path scene =
        writeScene(out("plain.json"),
                   {{"field", "cellId"},
                    {"width", 40},
                    {"height", 30},
                    {"background", {0.1, 0.2, 0.3}},
                    {"sampling", "cell"},
                    {"transfer_function", {{"colormap", "inferno"}, {"window", {10, 100}}}}});
    RunResult r = render(boxArg + " -o " + quoted(out("flags.pfm")) +
                         " --field cellId --width 40 --height 30 --background 0.1 0.2 0.3"
                         " --sampling cell --colormap inferno --window 10 100 -q");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = render(boxArg + " -o " + quoted(out("scene.pfm")) + " --scene " + quoted(scene) + " -q");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(slurp(out("flags.pfm")) == slurp(out("scene.pfm"))) << "the PFMs' bytes differ";
    const FloatImage a = tsfsl::render::readPfm(out("flags.pfm"));
    const FloatImage b = tsfsl::render::readPfm(out("scene.pfm"));
    EXPECT_EQ(b.width, 40);
    EXPECT_EQ(b.height, 30);
    EXPECT_EQ(differingValues(a, b), 0u);
    const json fj = json::parse(slurp(out("flags.json")));
    const json sj = json::parse(slurp(out("scene.json")));
    EXPECT_TRUE(fj["scene"].is_null());
    EXPECT_EQ(sj["scene"], scene.string());
    EXPECT_EQ(sj["camera"], fj["camera"]);
    EXPECT_EQ(sj["transfer_function"], fj["transfer_function"]);
    EXPECT_EQ(sj["options"]["sampling"], fj["options"]["sampling"]);
}

TEST_F(RenderCli, CommandLineOverridesTheScene) {
    const fs::path scene = writeScene(out("s.json"), {{"width", 40}, {"height", 30}});
    const RunResult r = render(boxArg + " -o " + quoted(out("x.pfm")) + " --scene " +
                               quoted(scene) + " --width 24 -q");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const FloatImage img = tsfsl::render::readPfm(out("x.pfm"));
    EXPECT_EQ(img.width, 24);
    EXPECT_EQ(img.height, 30); // the scene's, where the command line says nothing
    const json j = json::parse(slurp(out("x.json")));
    EXPECT_EQ(j["camera"]["width"], 24);
    EXPECT_EQ(j["camera"]["height"], 30);
    EXPECT_EQ(j["scene"], scene.string());
}

// A render never writes over what it reads: -o s.png beside --scene s.json would write s.json,
// and -o x.png beside --transfer x.json x.json; both are refused before anything is read, and
// the inputs keep their bytes.
TEST_F(RenderCli, OutputsNeverReplaceTheInputs) {
    const fs::path scene = writeScene(out("s.json"), {{"width", 40}, {"height", 30}});
    const std::string before = slurp(scene);
    RunResult r = render(boxArg + " -o " + quoted(out("s.png")) + " --scene " + quoted(scene));
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("the --scene file"), std::string::npos) << r.err;
    EXPECT_EQ(slurp(scene), before);
    EXPECT_FALSE(fs::exists(out("s.png")));
    const fs::path tf = out("x.json");
    { std::ofstream(tf) << R"({"colormap": "inferno"})"; }
    r = render(boxArg + " -o " + quoted(out("x.png")) + " --transfer " + quoted(tf));
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("the --transfer file"), std::string::npos) << r.err;
    EXPECT_EQ(slurp(tf), R"({"colormap": "inferno"})");
}

// OUT.json's camera, copied into a scene, replays the render ray for ray (docs/scene.md).
TEST_F(RenderCli, SceneCameraFromOutJsonReplaysTheRender) {
    for (const char* projection : {"perspective", "orthographic"}) {
        SCOPED_TRACE(projection);
        const std::string p = projection;
        const std::string common = boxArg + " --field cellId -q";
        RunResult r = render(common + " -o " + quoted(out(p + ".pfm")) +
                             " --width 40 --height 30 --view 30 20 1.3 --projection " + p);
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const json camera = json::parse(slurp(out(p + ".json")))["camera"];
        ASSERT_EQ(camera["projection"], p);
        const fs::path scene = writeScene(out(p + "-scene.json"), {{"camera", camera}});
        r = render(common + " -o " + quoted(out(p + "-replay.pfm")) + " --scene " + quoted(scene));
        ASSERT_EQ(r.exitCode, 0) << r.err;
        // the same camera (up and right recomputed from eye, target and up, to the last bits)
        const json replayed = json::parse(slurp(out(p + "-replay.json")))["camera"];
        for (const auto& [key, value] : camera.items()) {
            SCOPED_TRACE(key);
            if (!value.is_array()) {
                EXPECT_EQ(replayed[key], value);
                continue;
            }
            for (std::size_t k = 0; k < 3; ++k)
                EXPECT_NEAR(replayed[key][k].get<double>(), value[k].get<double>(), 1e-12);
        }
        const FloatImage a = tsfsl::render::readPfm(out(p + ".pfm"));
        const FloatImage b = tsfsl::render::readPfm(out(p + "-replay.pfm"));
        EXPECT_EQ(b.width, 40);
        EXPECT_EQ(b.height, 30);
        EXPECT_EQ(differingValues(a, b), 0u);

        // a direction that disagrees with eye, target and up: refused, nothing written
        json edited = camera;
        edited["direction"] = {camera["direction"][1], camera["direction"][0],
                               camera["direction"][2]};
        const fs::path bad = writeScene(out(p + "-edited.json"), {{"camera", edited}});
        r = render(common + " -o " + quoted(out(p + "-bad.pfm")) + " --scene " + quoted(bad));
        EXPECT_EQ(r.exitCode, 2) << r.err;
        EXPECT_TRUE(contains(r.err, "camera.direction")) << r.err;
        EXPECT_TRUE(contains(r.err, bad.string())) << r.err;
        EXPECT_FALSE(fs::exists(out(p + "-bad.pfm")));
        EXPECT_FALSE(fs::exists(out(p + "-bad.json")));
    }
}

TEST_F(RenderCli, BadScenesExitWith2NamingTheFileAndTheKeyAndWriteNothing) {
    const json brush = {{"field", "cellId"}, {"range", {0, 10}}};
    struct Case {
        const char* what;
        json scene;
        std::vector<std::string> messages; // each a part of what stderr must say
    };
    const std::vector<Case> cases = {
        {"an unknown top-level key", {{"widht", 40}}, {"widht", "unknown key"}},
        {"a range with LO > HI in an operand",
         {{"doi", {{"or", {brush, {{"field", "cellId"}, {"range", {2, 1}}}}}}}},
         {"doi.or[1].range"}},
        {"a range that is no pair",
         {{"doi", {{"or", {brush, {{"field", "cellId"}, {"range", json::array({2})}}}}}}},
         {"doi.or[1].range"}},
        {"an unknown optical model", {{"optical_model", "volume"}}, {"optical_model", "volume"}},
        {"a brush on a field the file lacks",
         {{"doi", {{"field", "nope"}, {"range", {0, 1}}}}},
         {"doi.field", "no field", "nope"}},
        {"a nested brush on a field the file lacks",
         {{"doi", {{"and", {brush, {{"field", "nope"}, {"range", {0, 1}}}}}}}},
         {"doi.and[1]", "no field", "nope"}},
        {"iso values without the iso model", {{"iso_values", json::array({50})}}, {"iso_values"}},
        {"iso values with optical model dvr",
         {{"optical_model", "dvr"}, {"iso_values", json::array({50})}},
         {"iso_values"}},
        {"the iso model without iso values", {{"optical_model", "iso"}}, {"iso_values"}},
        {"surface_opacity without boundary surface",
         {{"boundary", "none"}, {"surface_opacity", 0.5}},
         {"surface_opacity"}},
    };
    for (std::size_t i = 0; i < cases.size(); ++i) {
        const Case& c = cases[i];
        SCOPED_TRACE(c.what);
        const fs::path scene = writeScene(out("bad" + std::to_string(i) + ".json"), c.scene);
        const RunResult r = render(boxArg + " -o " + quoted(out("x.png")) + " --scene " +
                                   quoted(scene) + " --width 16 --height 12");
        EXPECT_EQ(r.exitCode, 2) << r.err;
        EXPECT_TRUE(contains(r.err, scene.string())) << r.err;
        for (const std::string& m : c.messages)
            EXPECT_TRUE(contains(r.err, m)) << m << " in: " << r.err;
        EXPECT_FALSE(fs::exists(out("x.png")));
        EXPECT_FALSE(fs::exists(out("x.json")));
    }
}

TEST_F(RenderCli, EveryOpticalModelWithEveryBoundaryRenders) {
    const fs::path fields = writeFieldBox(dir.path());
    const char* models[] = {"dvr", "shaded-cell-faces", "smooth-iso", "iso"};
    const char* boundaries[] = {"none", "silhouette", "shaded-backface", "surface"};
    for (const char* model : models)
        for (const char* boundary : boundaries) {
            const std::string m = model, b = boundary, where = m + ", " + b;
            SCOPED_TRACE(where);
            const std::string name = m + "-" + b;
            const RunResult r =
                render(quoted(fields) + " -o " + quoted(out(name + ".pfm")) +
                       " --field q --width 32 --height 24 -q --optical-model " + m +
                       " --boundary " + b + (m == "iso" ? " --iso-values 0.5 1.5" : ""));
            ASSERT_EQ(r.exitCode, 0) << r.err;
            const json j = json::parse(slurp(out(name + ".json")));
            const json& e = j["effects"];
            EXPECT_EQ(e["optical_model"], m);
            EXPECT_EQ(e["boundary"], b);
            EXPECT_EQ(e["shading"], false);
            EXPECT_EQ(e["doi"], false);
            EXPECT_EQ(e["clip_planes"], 0);
            if (m == "iso")
                EXPECT_EQ(e["iso_values"], json::array({0.5, 1.5}));
            else
                EXPECT_FALSE(e.contains("iso_values")) << e;
            EXPECT_TRUE(j["scene"].is_null());
            EXPECT_EQ(j["rays"]["lost"], 0);
            // something shows: the box fills the middle of the view
            const FloatImage img = tsfsl::render::readPfm(out(name + ".pfm"));
            ASSERT_EQ(img.width, 32);
            ASSERT_EQ(img.height, 24);
            EXPECT_TRUE(
                std::any_of(img.pixels.begin(), img.pixels.end(), [](float v) { return v != 0; }));
        }
    // a cell field with a point copy: iso crosses s_point
    RunResult r = render(quoted(fields) + " -o " + quoted(out("s.pfm")) +
                         " --field s --width 32 --height 24 -q --optical-model iso "
                         "--iso-values 0.5");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(json::parse(slurp(out("s.json")))["field"]["name"], "s_point");
    // a cell field without one: refused, naming the copy it needs
    r = render(quoted(fields) + " -o " + quoted(out("c.pfm")) +
               " --field cellId --width 32 --height 24 --optical-model iso --iso-values 50");
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_TRUE(contains(r.err, "cellId_point")) << r.err;
    EXPECT_FALSE(fs::exists(out("c.pfm")));
    EXPECT_FALSE(fs::exists(out("c.json")));
}

// A DOI that is 0 throughout the mesh makes every brick empty (docs/scene.md, "Empty bricks"):
// nothing of the volume is drawn, the boundary still is.
TEST_F(RenderCli, DoiOutsideTheFieldEmptiesEveryBrick) {
    const fs::path scene = writeScene(
        out("doi.json"), {{"field", "cellId"},
                          {"background", {0.2, 0.3, 0.4}},
                          {"doi", {{"field", "cellId"}, {"range", {500, 600}}, {"smooth", 10}}}});
    const std::string common =
        boxArg + " --scene " + quoted(scene) + " --width 32 --height 24 -q -o ";
    RunResult r = render(common + quoted(out("none.pfm")) + " --boundary none");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    json j = json::parse(slurp(out("none.json")));
    EXPECT_EQ(j["effects"]["doi"], true);
    EXPECT_EQ(j["effects"]["skip_empty_bricks"], true);
    EXPECT_GT(j["bricks"]["total"].get<long>(), 1);
    EXPECT_EQ(j["bricks"]["empty"], j["bricks"]["total"]);
    const FloatImage img = tsfsl::render::readPfm(out("none.pfm"));
    ASSERT_EQ(img.channels, 3);
    std::size_t notBackground = 0;
    for (std::size_t i = 0; i < img.pixels.size(); i += 3)
        notBackground +=
            img.pixels[i] != 0.2f || img.pixels[i + 1] != 0.3f || img.pixels[i + 2] != 0.4f;
    EXPECT_EQ(notBackground, 0u);
    // an empty brick's boundary is still drawn
    r = render(common + quoted(out("silhouette.pfm")) + " --boundary silhouette");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    j = json::parse(slurp(out("silhouette.json")));
    EXPECT_EQ(j["bricks"]["empty"], j["bricks"]["total"]);
    EXPECT_GT(differingValues(img, tsfsl::render::readPfm(out("silhouette.pfm"))), 0u);
}

TEST_F(RenderCli, InteractionQualityHalvesTheDefaultImageOnly) {
    RunResult r = render(boxArg + " -o " + quoted(out("half.pfm")) + " --quality interaction -q");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    FloatImage img = tsfsl::render::readPfm(out("half.pfm"));
    EXPECT_EQ(img.width, 512);
    EXPECT_EQ(img.height, 384);
    // a size given explicitly is kept; the other is still halved
    r = render(boxArg + " -o " + quoted(out("w.pfm")) + " --quality interaction --width 40 -q");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    img = tsfsl::render::readPfm(out("w.pfm"));
    EXPECT_EQ(img.width, 40);
    EXPECT_EQ(img.height, 384);
    // and so is one the scene gives
    const fs::path scene = writeScene(out("q.json"), {{"quality", "interaction"}, {"width", 40}});
    r = render(boxArg + " -o " + quoted(out("s.pfm")) + " --scene " + quoted(scene) + " -q");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    img = tsfsl::render::readPfm(out("s.pfm"));
    EXPECT_EQ(img.width, 40);
    EXPECT_EQ(img.height, 384);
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
