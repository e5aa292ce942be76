// tsfsl-view's command line end to end, beside tsfsl-render's on the same files and options:
// its screenshots equal tsfsl-render's images (thickness to 1e-4 relative per covered pixel,
// colour at PSNR >= 40 dB with cell and linear sampling, both projections, one brick and many),
// its OUT.json has tsfsl-render's keys (and the GL renderer under "engine") with the same rays
// entered and none lost, and it fails as tsfsl-render does: bad options and inputs exit 2 with a
// clear message, an unwritable output 3 with nothing left behind, no display or no OpenGL 4.3
// core context 2 with one line.
// The .tsfsl files are written here with the library from generated meshes.
// Usage: test_view_cli TSFSL_VIEW TSFSL_RENDER (under xvfb-run -a; registered by
// tests/CMakeLists.txt)
#include "support/HardCaseMeshes.hpp"
#include "support/MeshGenerators.hpp"
#include "support/RenderComparison.hpp"
#include "support/ScratchDir.hpp"
#include "support/ToolRun.hpp"
#include "tsfsl/builder/TsfslExporter.hpp"
#include "tsfsl/converters/VtuWriter.hpp"
#include "tsfsl/render/ImageIO.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <string>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using tsfsl::render::FloatImage;
using tsfsl::test::quoted;
using tsfsl::test::RunResult;

std::string gView, gRender;

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

// A mesh with a cell field "c" and a point field "q", written as a .tsfsl in `dir`.
fs::path writeMesh(const fs::path& dir, const std::string& name, tsfsl::PolyMesh mesh,
                   std::int64_t maxBrickCells) {
    tsfsl::Field c{"c", tsfsl::FieldCentring::Cell, 1, {}};
    for (tsfsl::Label i = 0; i < mesh.nCells; ++i)
        c.values.push_back(double((i * 37) % 23));
    tsfsl::Field q{"q", tsfsl::FieldCentring::Point, 1, {}};
    for (const tsfsl::Vec3& p : mesh.points)
        q.values.push_back(p.x + 2 * p.y * p.y - p.z);
    mesh.fields.push_back(std::move(c));
    mesh.fields.push_back(std::move(q));
    const fs::path path = dir / (name + ".tsfsl");
    tsfsl::TsfslBuildOptions options;
    options.maxBrickCells = maxBrickCells;
    (void)tsfsl::exportTsfsl(mesh, {name, "generated", ""}, path, options);
    return path;
}

// One render both tools make of a file: what it shows, its options, colour or thickness.
struct Render {
    const char* what;
    std::string options;
    bool colour;
};

class ViewCli : public ::testing::Test {
protected:
    tsfsl::test::ScratchDir dir{"tmp-view-cli"};
    fs::path out(const std::string& name) const { return dir.path() / name; }
};

TEST_F(ViewCli, ScreenshotsEqualTsfslRenderImages) {
    const fs::path files[] = {
        writeMesh(dir.path(), "box", tsfsl::test::hard::hexBox(6, 5, 4, 0.2, 3), 1 << 20),
        writeMesh(dir.path(), "comb", tsfsl::test::hard::comb(6, 0.1, 4), 30)};
    const Render renders[] = {
        {"thickness, orthographic", "--mode thickness --view 30 20 1", false},
        {"thickness, perspective", "--mode thickness --projection perspective --view 100 -30 1.3",
         false},
        {"cell sampling", "--field c --view 60 10 1", true},
        {"linear sampling, perspective", "--field q --projection perspective", true},
        {"linear sampling by default (auto), opaque", "--field q --density 200 --view 0 0 1", true},
    };
    for (const fs::path& file : files)
        for (const Render& r : renders) {
            const std::string where = file.filename().string() + ", " + r.what;
            const std::string size = " --width 96 --height 64 ";
            const fs::path cpuImage = out("cpu.pfm"), gpuImage = out("gpu.pfm");
            const RunResult cpu = tsfsl::test::runTool(
                gRender, quoted(file) + " -o " + quoted(cpuImage) + size + r.options +
                             (contains(r.options, "--field q") && !contains(r.options, "sampling")
                                  ? " --sampling linear"
                                  : "") +
                             " -q");
            const RunResult gpu =
                tsfsl::test::runTool(gView, quoted(file) + " --screenshot " + quoted(gpuImage) +
                                                size + r.options + " -q");
            ASSERT_EQ(cpu.exitCode, 0) << where << ": " << cpu.err;
            ASSERT_EQ(gpu.exitCode, 0) << where << ": " << gpu.err;
            const FloatImage c = tsfsl::render::readPfm(cpuImage);
            const FloatImage g = tsfsl::render::readPfm(gpuImage);
            ASSERT_EQ(c.pixels.size(), g.pixels.size()) << where;
            if (r.colour) {
                EXPECT_GE(tsfsl::test::psnr(g.pixels, c.pixels), 40.0) << where;
            } else {
                std::size_t bad = 0, covered = 0;
                for (std::size_t i = 0; i < c.pixels.size(); ++i) {
                    covered += c.pixels[i] > 0;
                    bad += !(std::fabs(g.pixels[i] - c.pixels[i]) <= 1e-4 * c.pixels[i]);
                }
                EXPECT_EQ(bad, 0u) << where;
                EXPECT_GT(covered, c.pixels.size() / 8) << where;
            }
            const json cj = json::parse(tsfsl::test::slurp(out("cpu.json")));
            const json gj = json::parse(tsfsl::test::slurp(out("gpu.json")));
            for (const auto& [key, value] : cj.items())
                EXPECT_TRUE(gj.contains(key)) << where << ": OUT.json has no '" << key << "'";
            EXPECT_EQ(gj["rays"]["entered"], cj["rays"]["entered"]) << where;
            EXPECT_EQ(gj["rays"]["cast"], cj["rays"]["cast"]) << where;
            EXPECT_EQ(gj["rays"]["lost"], 0) << where;
            EXPECT_EQ(gj["camera"], cj["camera"]) << where;
            EXPECT_EQ(gj["options"]["sampling"], cj["options"]["sampling"]) << where;
            EXPECT_TRUE(gj["engine"]["renderer"].is_string()) << where;
        }
}

TEST_F(ViewCli, FailsAsTsfslRenderDoes) {
    const fs::path box =
        writeMesh(dir.path(), "box", tsfsl::test::hard::hexBox(4, 4, 4, 0.2, 3), 1 << 20);
    const std::string b = quoted(box);
    struct Case {
        const char* what;
        std::string args;
        int exitCode;
        const char* message;
    };
    const Case cases[] = {
        {"mean-value sampling", "--field q --sampling mean-value", 2, "not offered on the GPU"},
        {"an unknown option", "--no-such-option", 2, "--no-such-option"},
        {"an image format by extension", "--screenshot " + quoted(out("x.jpg")), 2, "x.jpg"},
        {"an unknown field", "--field nope", 2, "nope"},
        {"--pfm without --screenshot", "--pfm " + quoted(out("x.pfm")), 2, "--pfm"},
        {"--compare without --screenshot", "--compare " + quoted(out("x.pfm")), 2, "--compare"},
        {"an unreadable --compare image",
         "--screenshot " + quoted(out("c.png")) + " --compare " + quoted(out("none.pfm")), 2,
         "none.pfm"},
        {"an unwritable output", "--screenshot " + quoted(out("no/such/dir/x.png")), 3, "x.png"},
    };
    for (const Case& c : cases) {
        const RunResult r = tsfsl::test::runTool(gView, b + " " + c.args);
        EXPECT_EQ(r.exitCode, c.exitCode) << c.what << ": " << r.err;
        EXPECT_TRUE(contains(r.err, c.message)) << c.what << ": " << r.err;
    }
    const RunResult missing = tsfsl::test::runTool(
        gView, quoted(out("missing.tsfsl")) + " --screenshot " + quoted(out("m.png")));
    EXPECT_EQ(missing.exitCode, 2) << missing.err;
    EXPECT_TRUE(contains(missing.err, "missing.tsfsl")) << missing.err;
    EXPECT_FALSE(fs::exists(out("m.png")));
    // no display: one line, exit 2, nothing written
    const RunResult noDisplay = tsfsl::test::runTool(
        gView, b + " --screenshot " + quoted(out("nd.png")), "unset DISPLAY WAYLAND_DISPLAY; ");
    EXPECT_EQ(noDisplay.exitCode, 2);
    EXPECT_EQ(noDisplay.err, "tsfsl-view: no display: set DISPLAY or run under xvfb-run -a\n");
    EXPECT_FALSE(fs::exists(out("nd.png")));
    EXPECT_FALSE(fs::exists(out("nd.json")));
    // no OpenGL 4.3 core (Mesa told to offer 3.3): one line naming what was found, exit 2
    const RunResult old = tsfsl::test::runTool(gView, b + " --screenshot " + quoted(out("old.png")),
                                               "MESA_GL_VERSION_OVERRIDE=3.3 ");
    EXPECT_EQ(old.exitCode, 2);
    EXPECT_TRUE(contains(old.err, "tsfsl-view: OpenGL 4.3 core is not available (got 3.3"))
        << old.err;
    EXPECT_EQ(std::count(old.err.begin(), old.err.end(), '\n'), 1) << old.err;
    EXPECT_FALSE(fs::exists(out("old.png")));
    // rendered: exit 0, image and JSON
    const RunResult ok = tsfsl::test::runTool(gView, b + " --screenshot " + quoted(out("ok.png")) +
                                                         " --width 32 --height 24 -q");
    EXPECT_EQ(ok.exitCode, 0) << ok.err;
    EXPECT_TRUE(fs::exists(out("ok.png")) && fs::exists(out("ok.json")));
}

// --scene: plain keys are taken as tsfsl-render takes them; an effect the GPU ray caster does not
// draw is refused, not dropped (docs/scene.md).
TEST_F(ViewCli, SceneEffectsBeyondPlainDvrAreRefused) {
    const fs::path box =
        writeMesh(dir.path(), "box", tsfsl::test::hard::hexBox(4, 4, 4, 0.2, 3), 1 << 20);
    auto scene = [&](const std::string& name, const json& j) {
        std::ofstream(out(name)) << j.dump() << '\n';
        return out(name);
    };
    const fs::path effect = scene("effect.json", {{"boundary", "silhouette"}});
    RunResult r = tsfsl::test::runTool(gView, quoted(box) + " --scene " + quoted(effect) +
                                                  " --screenshot " + quoted(out("e.png")) + " -q");
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_TRUE(contains(r.err, "renders plain DVR only")) << r.err;
    EXPECT_FALSE(fs::exists(out("e.png")));
    EXPECT_FALSE(fs::exists(out("e.json")));

    const fs::path plain = scene("plain.json", {{"width", 32}, {"height", 24}});
    r = tsfsl::test::runTool(gView, quoted(box) + " --scene " + quoted(plain) + " --screenshot " +
                                        quoted(out("p.pfm")) + " -q");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const FloatImage img = tsfsl::render::readPfm(out("p.pfm"));
    EXPECT_EQ(img.width, 32);
    EXPECT_EQ(img.height, 24);
    EXPECT_EQ(json::parse(tsfsl::test::slurp(out("p.json")))["scene"], plain.string());
}

// --engine vsbuffer: the sweep-plane baseline through the same command (screenshot and window),
// its images equal to tsfsl-render's on convex cells, its figures in OUT.json's "engine", the
// non-convex cells counted and warned of; its options refused without it.
TEST_F(ViewCli, VsBufferEngineRendersThroughTheViewerCommand) {
    const std::vector<double> xs{0, 0.2, 0.3, 0.7, 1}, ys{0, 0.5, 1}, zs{0, 0.1, 0.6, 1};
    const fs::path hexes =
        writeMesh(dir.path(), "hexes", tsfsl::test::hard::rectilinearHex(xs, ys, zs), 5);
    const std::string size = " --width 64 --height 48 ";
    const Render renders[] = {
        {"thickness", "--mode thickness --view 30 20 1", false},
        {"cell sampling", "--field c --view 60 10 1", true},
        {"linear sampling", "--field q --sampling linear --projection perspective", true},
    };
    for (const Render& r : renders) {
        const RunResult cpu = tsfsl::test::runTool(
            gRender, quoted(hexes) + " -o " + quoted(out("cpu.pfm")) + size + r.options + " -q");
        const RunResult vs = tsfsl::test::runTool(
            gView, quoted(hexes) + " --engine vsbuffer --vsbuffer-rows 4096 --screenshot " +
                       quoted(out("vs.pfm")) + size + r.options + " -q");
        ASSERT_EQ(cpu.exitCode, 0) << r.what << ": " << cpu.err;
        ASSERT_EQ(vs.exitCode, 0) << r.what << ": " << vs.err;
        const FloatImage c = tsfsl::render::readPfm(out("cpu.pfm"));
        const FloatImage v = tsfsl::render::readPfm(out("vs.pfm"));
        ASSERT_EQ(c.pixels.size(), v.pixels.size()) << r.what;
        // thickness to 1e-3 relative, but where a ray crossed a cell for less than the rows'
        // spacing (1/4096 of the depths: at the silhouette), which the VSBUFFER can miss
        std::size_t short_ = 0;
        if (r.colour) {
            EXPECT_GE(tsfsl::test::psnr(v.pixels, c.pixels), 40.0) << r.what;
        } else {
            std::size_t bad = 0, covered = 0;
            for (std::size_t i = 0; i < c.pixels.size(); ++i) {
                covered += c.pixels[i] > 0;
                const double d = std::fabs(v.pixels[i] - c.pixels[i]);
                if (d <= 1e-3 * c.pixels[i]) continue;
                if (d <= std::sqrt(3.0) / 4096) {
                    ++short_;
                } else if (++bad < 4) {
                    ADD_FAILURE() << "pixel " << i << ": " << v.pixels[i] << " against "
                                  << c.pixels[i];
                }
            }
            EXPECT_EQ(bad, 0u) << r.what;
            EXPECT_LE(short_, 2u) << r.what;
            EXPECT_GT(covered, c.pixels.size() / 8) << r.what;
        }
        const json cj = json::parse(tsfsl::test::slurp(out("cpu.json")));
        const json vj = json::parse(tsfsl::test::slurp(out("vs.json")));
        for (const auto& [key, value] : cj.items())
            EXPECT_TRUE(vj.contains(key)) << r.what << ": OUT.json has no '" << key << "'";
        EXPECT_EQ(vj["camera"], cj["camera"]) << r.what;
        EXPECT_LE(std::abs(vj["rays"]["entered"].get<int>() - cj["rays"]["entered"].get<int>()),
                  int(short_))
            << r.what;
        const json& e = vj["engine"];
        EXPECT_EQ(e["name"], "vsbuffer") << r.what;
        EXPECT_EQ(e["rows"], 4096) << r.what;
        EXPECT_EQ(e["parts"], 1) << r.what;
        EXPECT_EQ(e["cells"], 24) << r.what;
        EXPECT_EQ(e["non_convex_cells"], 0) << r.what;
        EXPECT_GT(e["drawn_cells"].get<double>(), 0) << r.what;
        EXPECT_GT(e["graphics_s"].get<double>(), 0) << r.what;
        EXPECT_GE(e["integration_s"].get<double>(), 0) << r.what;
        EXPECT_TRUE(e["renderer"].is_string()) << r.what;
    }
    // any mesh tsfsl reads, built in memory: the same mesh as a .vtu renders as its .tsfsl
    const tsfsl::PolyMesh mesh = tsfsl::test::hard::rectilinearHex(xs, ys, zs);
    tsfsl::writeVtu(mesh, out("hexes.vtu"));
    for (const std::string engine : {"tsfsl", "vsbuffer"}) {
        const std::string opts = size + "--mode thickness --engine " + engine + " -q ";
        const RunResult a = tsfsl::test::runTool(
            gView, quoted(out("hexes.vtu")) + " --screenshot " + quoted(out("vtu.pfm")) + opts);
        const RunResult b = tsfsl::test::runTool(gView, quoted(hexes) + " --screenshot " +
                                                            quoted(out("file.pfm")) + opts);
        ASSERT_EQ(a.exitCode, 0) << engine << ": " << a.err;
        ASSERT_EQ(b.exitCode, 0) << engine << ": " << b.err;
        const FloatImage fromVtu = tsfsl::render::readPfm(out("vtu.pfm"));
        const FloatImage fromFile = tsfsl::render::readPfm(out("file.pfm"));
        ASSERT_EQ(fromVtu.pixels.size(), fromFile.pixels.size()) << engine;
        std::size_t bad = 0, covered = 0;
        for (std::size_t i = 0; i < fromVtu.pixels.size(); ++i) {
            covered += fromFile.pixels[i] > 0;
            bad += !(std::fabs(fromVtu.pixels[i] - fromFile.pixels[i]) <= 1e-5);
        }
        EXPECT_EQ(bad, 0u) << engine;
        EXPECT_GT(covered, fromFile.pixels.size() / 8) << engine;
    }
    // non-convex cells: rendered, counted, warned of
    const fs::path ls = writeMesh(dir.path(), "l", tsfsl::test::hard::lCells(2, 0, 1), 1 << 20);
    RunResult r = tsfsl::test::runTool(gView, quoted(ls) + " --engine vsbuffer --screenshot " +
                                                  quoted(out("l.png")) + size);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(contains(r.err, "8 of the 16 cells are not convex")) << r.err;
    const json lj = json::parse(tsfsl::test::slurp(out("l.json")));
    EXPECT_EQ(lj["engine"]["non_convex_cells"], 8);
    EXPECT_TRUE(contains(lj["warnings"].dump(), "not convex")) << lj["warnings"];
    // the window: one full-quality frame, then closed
    r = tsfsl::test::runTool(gView, quoted(hexes) + " --engine vsbuffer --quit-after 1 " +
                                        "--window-report " + quoted(out("w.json")) + size + "-q");
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(fs::exists(out("w.json")));
    // refused: its options without it, and what it cannot sample
    r = tsfsl::test::runTool(gView, quoted(hexes) + " --vsbuffer-rows 100 --screenshot " +
                                        quoted(out("x.png")));
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_TRUE(contains(r.err, "--vsbuffer-rows needs --engine vsbuffer")) << r.err;
    r = tsfsl::test::runTool(gView, quoted(hexes) +
                                        " --engine vsbuffer --field q --sampling "
                                        "mean-value --screenshot " +
                                        quoted(out("x.png")));
    EXPECT_EQ(r.exitCode, 2) << r.err;
    r = tsfsl::test::runTool(gView,
                             quoted(hexes) + " --engine nope --screenshot " + quoted(out("x.png")));
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_FALSE(fs::exists(out("x.png")));
}

} // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    if (argc != 3) {
        std::fprintf(stderr, "usage: test_view_cli TSFSL_VIEW TSFSL_RENDER\n");
        return 2;
    }
    gView = argv[1], gRender = argv[2];
    return RUN_ALL_TESTS();
}
