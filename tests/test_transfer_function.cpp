// Transfer functions: the colour maps against their published values, the opacity ramp, the
// window and clamping, sigma = density * opacity, and the JSON form (round trip, every malformed
// case refused with the file and the key named).
#include "support/ScratchDir.hpp"
#include "tsfsl/render/TransferFunction.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <gtest/gtest.h>
#include <limits>
#include <string>
#include <vector>

namespace {

using tsfsl::render::ColorPoint;
using tsfsl::render::OpacityPoint;
using tsfsl::render::Rgb;
using tsfsl::render::TransferFunction;

void expectColor(const Rgb& c, double r, double g, double b, double tol, const std::string& what) {
    EXPECT_NEAR(c.r, r, tol) << what;
    EXPECT_NEAR(c.g, g, tol) << what;
    EXPECT_NEAR(c.b, b, tol) << what;
}
void expectColor8(const Rgb& c, int r, int g, int b, double tol, const std::string& what) {
    expectColor(c, r / 255.0, g / 255.0, b / 255.0, tol, what);
}

std::filesystem::path writeText(const std::filesystem::path& file, const std::string& text) {
    std::ofstream(file, std::ios::binary) << text;
    return file;
}

TEST(TransferFunction, NamedColormapsExist) {
    for (const char* name : {"viridis", "inferno", "cool-warm", "grayscale", "jet"}) {
        const auto names = tsfsl::render::colormapNames();
        EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
        EXPECT_NO_THROW((void)TransferFunction::fromColormap(name, 0, 1, 1)) << name;
    }
    try {
        (void)TransferFunction::fromColormap("rainbow", 0, 1, 1);
        FAIL() << "an unknown name was accepted";
    } catch (const std::invalid_argument& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("rainbow"), std::string::npos) << m;
        EXPECT_NE(m.find("viridis"), std::string::npos) << m; // the known maps are listed
    }
}

// Published endpoints (matplotlib: #440154, #fde725) and rows of the 256-entry tables half way
// between control points: the piecewise-linear map stays within 1/255 of the original.
TEST(TransferFunction, ViridisAndInfernoMatchTheirTables) {
    const auto viridis = TransferFunction::fromColormap("viridis", 0, 1, 1);
    expectColor8(viridis(0).color, 0x44, 0x01, 0x54, 0.5 / 255, "viridis(0)");
    expectColor8(viridis(1).color, 0xfd, 0xe7, 0x25, 0.5 / 255, "viridis(1)");
    struct Row {
        int index;
        double r, g, b;
    };
    const Row viridisRows[] = {
        {2, 0.269944, 0.014625, 0.341379},   {63, 0.231674, 0.318106, 0.544834},
        {127, 0.128729, 0.563265, 0.551229}, {128, 0.127568, 0.566949, 0.550556},
        {191, 0.360741, 0.785964, 0.387814}, {253, 0.974417, 0.903590, 0.130215}};
    for (const Row& r : viridisRows)
        expectColor(viridis(r.index / 255.0).color, r.r, r.g, r.b, 1.0 / 255,
                    "viridis row " + std::to_string(r.index));

    const auto inferno = TransferFunction::fromColormap("inferno", 0, 1, 1);
    expectColor(inferno(0).color, 0.001462, 0.000466, 0.013866, 1e-6, "inferno(0)");
    expectColor(inferno(1).color, 0.988362, 0.998364, 0.644924, 1e-6, "inferno(1)");
    const Row infernoRows[] = {
        {2, 0.003299, 0.002249, 0.024239},   {63, 0.335217, 0.060060, 0.428524},
        {127, 0.729909, 0.212759, 0.333861}, {128, 0.735683, 0.215906, 0.330245},
        {191, 0.977092, 0.550850, 0.039050}, {253, 0.976511, 0.989753, 0.616760}};
    for (const Row& r : infernoRows)
        expectColor(inferno(r.index / 255.0).color, r.r, r.g, r.b, 1.0 / 255,
                    "inferno row " + std::to_string(r.index));
}

TEST(TransferFunction, CoolWarmGrayscaleJet) {
    const auto cw = TransferFunction::fromColormap("cool-warm", 0, 1, 1);
    expectColor8(cw(0).color, 59, 76, 192, 1e-6, "cool-warm(0)");
    expectColor8(cw(0.5).color, 221, 221, 221, 0.5 / 255, "cool-warm(0.5)");
    expectColor8(cw(1).color, 180, 4, 38, 1e-6, "cool-warm(1)");
    expectColor8(cw(0.25).color, 141, 176, 254, 0.5 / 255, "cool-warm(0.25)");

    const auto gray = TransferFunction::fromColormap("grayscale", 0, 1, 1);
    for (double x : {0.0, 0.1, 0.37, 0.5, 0.9, 1.0})
        expectColor(gray(x).color, x, x, x, 1e-6, "grayscale(" + std::to_string(x) + ")");

    // matplotlib's jet: dark blue, cyan-ish, green-yellow, red, dark red
    const auto jet = TransferFunction::fromColormap("jet", 0, 1, 1);
    expectColor(jet(0).color, 0, 0, 0.5, 1e-6, "jet(0)");
    expectColor(jet(1).color, 0.5, 0, 0, 1e-6, "jet(1)");
    expectColor(jet(0.5).color, 0.15 / 0.31, 1, 0.15 / 0.31, 1e-3, "jet(0.5)");
    expectColor(jet(0.125).color, 0, 0, 1, 1e-3, "jet(0.125)");
    expectColor(jet(0.75).color, 1, 1 - 0.11 / 0.27, 0, 1e-3, "jet(0.75)");
}

TEST(TransferFunction, DefaultOpacityRampIsMonotoneAndLinear) {
    const double lo = -3, hi = 5, density = 2.5;
    const auto tf = TransferFunction::fromColormap("viridis", lo, hi, density);
    EXPECT_EQ(tf(lo).sigma, 0.0);
    EXPECT_DOUBLE_EQ(tf(hi).sigma, density);
    double previous = -1;
    for (int i = 0; i <= 10000; ++i) {
        const double s = lo + (hi - lo) * i / 10000.0;
        const double sigma = tf(s).sigma;
        EXPECT_GE(sigma, previous) << s;
        EXPECT_NEAR(sigma, density * (s - lo) / (hi - lo), 1e-6 * density) << s;
        previous = sigma;
    }
}

TEST(TransferFunction, ValuesOutsideTheWindowTakeTheEnds) {
    const auto tf = TransferFunction::fromColormap("inferno", 10, 20, 4);
    const auto atLo = tf(10), atHi = tf(20);
    const double inf = std::numeric_limits<double>::infinity();
    for (double s : {9.999, 0.0, -1e300, -inf, std::numeric_limits<double>::quiet_NaN()}) {
        expectColor(tf(s).color, atLo.color.r, atLo.color.g, atLo.color.b, 0, std::to_string(s));
        EXPECT_EQ(tf(s).sigma, atLo.sigma) << s;
    }
    for (double s : {20.001, 1e300, inf}) {
        expectColor(tf(s).color, atHi.color.r, atHi.color.g, atHi.color.b, 0, std::to_string(s));
        EXPECT_EQ(tf(s).sigma, atHi.sigma) << s;
    }
    // the window maps onto [0, 1]
    const auto unit = TransferFunction::fromColormap("inferno", 0, 1, 4);
    for (double x : {0.1, 0.5, 0.77})
        expectColor(tf(10 + 10 * x).color, unit(x).color.r, unit(x).color.g, unit(x).color.b, 1e-6,
                    std::to_string(x));
}

TEST(TransferFunction, SigmaIsDensityTimesOpacity) {
    const std::vector<ColorPoint> colors{{0, {1, 0, 0}}, {1, {0, 0, 1}}};
    const std::vector<OpacityPoint> opacity{{0, 0}, {0.5, 0.2}, {0.5, 0.8}, {1, 0.6}}; // a step
    const TransferFunction one(colors, opacity, 0, 2, 1), three(colors, opacity, 0, 2, 3);
    for (int i = 0; i <= 200; ++i) {
        const double s = 2.0 * i / 200;
        EXPECT_DOUBLE_EQ(three(s).sigma, 3 * one(s).sigma) << s;
    }
    EXPECT_NEAR(one(0.5).sigma, 0.1, 1e-3);    // half way up to 0.2
    EXPECT_NEAR(one(0.99).sigma, 0.198, 1e-3); // just below the step
    EXPECT_NEAR(one(1.01).sigma, 0.798, 1e-3); // just above it
    EXPECT_NEAR(one(1.5).sigma, 0.7, 1e-3);
    EXPECT_NEAR(one(2).sigma, 0.6, 1e-6);
    expectColor(one(1).color, 0.5, 0, 0.5, 1e-3, "colour at the middle");
    const TransferFunction none(colors, opacity, 0, 2, 0);
    EXPECT_EQ(none(1.5).sigma, 0.0);
}

TEST(TransferFunction, ConstructorRefusesBadDefinitions) {
    const std::vector<ColorPoint> c{{0, {0, 0, 0}}, {1, {1, 1, 1}}};
    const std::vector<OpacityPoint> o{{0, 0}, {1, 1}};
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(TransferFunction(c, o, 1, 1, 1), std::invalid_argument);
    EXPECT_THROW(TransferFunction(c, o, 2, 1, 1), std::invalid_argument);
    EXPECT_THROW(TransferFunction(c, o, nan, 1, 1), std::invalid_argument);
    EXPECT_THROW(TransferFunction(c, o, 0, std::numeric_limits<double>::infinity(), 1),
                 std::invalid_argument);
    EXPECT_THROW(TransferFunction(c, o, 0, 1, -1), std::invalid_argument);
    EXPECT_THROW(TransferFunction(c, o, 0, 1, nan), std::invalid_argument);
    EXPECT_THROW(TransferFunction({{0, {0, 0, 0}}}, o, 0, 1, 1), std::invalid_argument);
    EXPECT_THROW(TransferFunction(c, {{0, 0}}, 0, 1, 1), std::invalid_argument);
    EXPECT_THROW(TransferFunction({{0.6, {0, 0, 0}}, {0.4, {1, 1, 1}}}, o, 0, 1, 1),
                 std::invalid_argument);
    EXPECT_THROW(TransferFunction({{-0.1, {0, 0, 0}}, {1, {1, 1, 1}}}, o, 0, 1, 1),
                 std::invalid_argument);
    EXPECT_THROW(TransferFunction({{0, {0, 1.5f, 0}}, {1, {1, 1, 1}}}, o, 0, 1, 1),
                 std::invalid_argument);
    EXPECT_THROW(TransferFunction(c, {{0, 0}, {1.2, 1}}, 0, 1, 1), std::invalid_argument);
    EXPECT_THROW(TransferFunction(c, {{0, 0}, {1, -0.1}}, 0, 1, 1), std::invalid_argument);
    EXPECT_THROW(TransferFunction(c, {{0, 0}, {1, nan}}, 0, 1, 1), std::invalid_argument);
}

TEST(TransferFunction, JsonRoundTrip) {
    tsfsl::test::ScratchDir dir("tf");
    std::vector<TransferFunction> tfs;
    for (const std::string& name : tsfsl::render::colormapNames())
        tfs.push_back(TransferFunction::fromColormap(name, -1.25, 3e5, 0.125));
    tfs.emplace_back(std::vector<ColorPoint>{{0, {0.1f, 0.2f, 0.3f}},
                                             {0.3, {1, 0, 0.7f}},
                                             {1, {1.0f / 3, 0, 1}}},
                     std::vector<OpacityPoint>{{0, 0.05}, {0.25, 1.0 / 3}, {0.25, 0.9}, {1, 0}},
                     1e-7, 2e-7, 1.0 / 7);
    for (std::size_t i = 0; i < tfs.size(); ++i) {
        const TransferFunction& a = tfs[i];
        const auto file = writeText(dir.path() / ("tf" + std::to_string(i) + ".json"), a.json());
        // the defaults must not matter: every key is written
        const TransferFunction b = TransferFunction::fromJsonFile(file, 100, 200, 42);
        EXPECT_EQ(b.lo(), a.lo());
        EXPECT_EQ(b.hi(), a.hi());
        EXPECT_EQ(b.density(), a.density());
        ASSERT_EQ(b.colors().size(), a.colors().size());
        for (std::size_t k = 0; k < a.colors().size(); ++k) {
            EXPECT_EQ(b.colors()[k].x, a.colors()[k].x);
            EXPECT_EQ(b.colors()[k].color.r, a.colors()[k].color.r);
            EXPECT_EQ(b.colors()[k].color.g, a.colors()[k].color.g);
            EXPECT_EQ(b.colors()[k].color.b, a.colors()[k].color.b);
        }
        ASSERT_EQ(b.opacity().size(), a.opacity().size());
        for (std::size_t k = 0; k < a.opacity().size(); ++k) {
            EXPECT_EQ(b.opacity()[k].x, a.opacity()[k].x);
            EXPECT_EQ(b.opacity()[k].opacity, a.opacity()[k].opacity);
        }
        for (int k = 0; k <= 100; ++k) {
            const double s = a.lo() + (a.hi() - a.lo()) * k / 100;
            EXPECT_EQ(b(s).sigma, a(s).sigma);
            EXPECT_EQ(b(s).color.g, a(s).color.g);
        }
        EXPECT_EQ(b.json(), a.json());
    }
}

TEST(TransferFunction, JsonDefaultsAndExplicitValues) {
    tsfsl::test::ScratchDir dir("tf");
    const auto empty = writeText(dir.path() / "empty.json", "{}");
    const auto d = TransferFunction::fromJsonFile(empty, -2, 6, 0.75);
    EXPECT_EQ(d.lo(), -2);
    EXPECT_EQ(d.hi(), 6);
    EXPECT_EQ(d.density(), 0.75);
    const auto viridis = TransferFunction::fromColormap("viridis", -2, 6, 0.75);
    EXPECT_EQ(d.json(), viridis.json());

    const auto named = writeText(dir.path() / "named.json", R"({"colormap": "cool-warm"})");
    EXPECT_EQ(TransferFunction::fromJsonFile(named, 0, 1, 1).json(),
              TransferFunction::fromColormap("cool-warm", 0, 1, 1).json());

    const auto full = writeText(dir.path() / "full.json", R"({
        "colormap": [[0, 1, 0, 0], [1, 0, 0, 1]],
        "opacity": [[0, 1], [1, 1]],
        "window": [-1, 1],
        "density": 2.5
    })");
    const auto f = TransferFunction::fromJsonFile(full, 100, 200, 7);
    expectColor(f(0).color, 0.5, 0, 0.5, 1e-6, "explicit map at the middle");
    EXPECT_EQ(f(0).sigma, 2.5);
    EXPECT_EQ(f(-5).sigma, 2.5);
    EXPECT_EQ(f.lo(), -1);
    EXPECT_EQ(f.hi(), 1);
}

struct BadJson {
    const char* text;
    std::vector<std::string> mentions; // besides the file name
};

TEST(TransferFunction, JsonErrorsNameTheFileAndTheKey) {
    tsfsl::test::ScratchDir dir("tf");
    const BadJson cases[] = {
        {R"({"density": })", {"byte 13", "not valid JSON"}},
        {"{\"window\": [0, 1]", {"byte 18", "not valid JSON"}}, // nlohmann counts from 1
        {"", {"byte 1", "not valid JSON"}},
        {R"([0, 1])", {"object"}},
        {R"({"colour": "viridis"})", {"\"colour\"", "unknown key"}},
        {R"({"density": 1, "density": 2})", {"\"density\"", "twice"}},
        {R"({"colormap": 3})", {"\"colormap\""}},
        {R"({"colormap": "rainbow"})", {"\"colormap\"", "rainbow", "viridis"}},
        {R"({"colormap": [[0, 1, 1], [1, 0, 0, 0]]})", {"\"colormap\"", "point 0"}},
        {R"({"colormap": [[0, "1", 0, 0], [1, 0, 0, 0]]})", {"\"colormap\"", "point 0"}},
        {R"({"colormap": [[0.5, 1, 1, 1], [0.2, 0, 0, 0]]})", {"\"colormap\"", "sorted"}},
        {R"({"colormap": [[-0.1, 1, 1, 1], [1, 0, 0, 0]]})", {"\"colormap\"", "[0, 1]"}},
        {R"({"colormap": [[0, 1.5, 1, 1], [1, 0, 0, 0]]})", {"\"colormap\"", "1.5"}},
        {R"({"colormap": [[0, 1, 1, 1]]})", {"\"colormap\"", "at least 2"}},
        {R"({"colormap": [[0, 1, 1, 1], 7]})", {"\"colormap\"", "point 1"}},
        {R"({"opacity": {"x": 1}})", {"\"opacity\""}},
        {R"({"opacity": [[0, 0], [0.7, 1], [0.6, 1]]})", {"\"opacity\"", "sorted"}},
        {R"({"opacity": [[0, 0], [1.5, 1]]})", {"\"opacity\"", "[0, 1]"}},
        {R"({"opacity": [[0, -0.5], [1, 1]]})", {"\"opacity\"", "-0.5"}},
        {R"({"opacity": [[0, 0], [1, true]]})", {"\"opacity\"", "point 1"}},
        {R"({"window": [1, 1]})", {"\"window\""}},
        {R"({"window": [2, 1]})", {"\"window\""}},
        {R"({"window": [1]})", {"\"window\"", "[lo, hi]"}},
        {R"({"window": ["a", "b"]})", {"\"window\""}},
        {R"({"window": [0, 1e999]})", {"\"window\"", "range"}},
        {R"({"density": -1})", {"\"density\"", "-1"}},
        {R"({"density": "1"})", {"\"density\""}},
        {R"({"density": true})", {"\"density\""}},
        {R"({"density": null})", {"\"density\""}},
    };
    int i = 0;
    for (const BadJson& c : cases) {
        const auto file = writeText(dir.path() / ("bad" + std::to_string(i++) + ".json"), c.text);
        try {
            (void)TransferFunction::fromJsonFile(file, 0, 1, 1);
            ADD_FAILURE() << "accepted: " << c.text;
        } catch (const std::runtime_error& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find(file.string()), std::string::npos) << m;
            for (const std::string& s : c.mentions)
                EXPECT_NE(m.find(s), std::string::npos) << "'" << s << "' not in: " << m;
        }
    }
    // the default window from an empty field range, and a file that is not there
    const auto empty = writeText(dir.path() / "empty.json", "{}");
    try {
        (void)TransferFunction::fromJsonFile(empty, 3, 3, 1);
        ADD_FAILURE() << "an empty default window was accepted";
    } catch (const std::runtime_error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find(empty.string()), std::string::npos) << m;
        EXPECT_NE(m.find("\"window\""), std::string::npos) << m;
    }
    const auto missing = dir.path() / "missing.json";
    try {
        (void)TransferFunction::fromJsonFile(missing, 0, 1, 1);
        ADD_FAILURE() << "a missing file was read";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
    }
}

} // namespace
