// readSceneFile (tools/render-common/SceneFile.hpp): a full scene reads back, OUT.json's camera
// replays, every bad scene is refused naming the file and the exact key path, and the schema
// (docs/scene.schema.json) and the page's examples (docs/scene.md) agree with the reader.
#include "RenderCommandLine.hpp"
#include "SceneFile.hpp"
#include "support/ScratchDir.hpp"

#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

using nlohmann::json;
using tsfsl::Vec3;
using tsfsl::tools::readSceneFile;
using tsfsl::tools::SceneDoi;
using tsfsl::tools::SceneFile;
namespace fs = std::filesystem;

const fs::path kSource = TSFSL_SOURCE_DIR;

fs::path writeText(const fs::path& p, const std::string& text) {
    std::ofstream(p, std::ios::binary) << text;
    return p;
}

std::string readText(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

SceneFile readText(const tsfsl::test::ScratchDir& dir, const std::string& text) {
    return readSceneFile(writeText(dir.path() / "scene.json", text));
}

// The error of reading `text`, or "" when it reads.
std::string errorOf(const fs::path& file, const std::string& text) {
    writeText(file, text);
    try {
        (void)readSceneFile(file);
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "";
}

constexpr const char* kFullScene = R"({
  "$schema": "../docs/scene.schema.json",
  "camera": {"projection": "perspective", "eye": [1, 2, 3], "target": [0, 0.5, 0],
             "up": [0, 0, 1], "view_angle": 40},
  "width": 640, "height": 480.0,
  "background": [0.1, 0.2, 0.3],
  "field": "T",
  "sampling": "mean-value",
  "mv_samples": 4,
  "theta": 0.25,
  "transfer_function": {"colormap": "cool-warm", "opacity": [[0, 0], [1, 0.5]],
                        "window": [280, 290], "density": 2},
  "optical_model": "iso",
  "iso_values": [282, 285.5],
  "iso_opacity": 0.7,
  "boundary": "silhouette",
  "boundary_color": [1, 1, 0],
  "surface_opacity": 0.3,
  "silhouette_exponent": 2.5,
  "shading": true,
  "lighting": {"ambient": 0.2, "diffuse": 0.6, "specular": 0.4, "shininess": 32},
  "doi": {"and": [{"field": "U", "range": [0, 0.1], "smooth": 0.05},
                  {"or": [{"field": "T", "range": [300, 400]}, {"field": "p", "range": [-1, 1]}]}]},
  "focus_context": {"lambda": 0.8, "context_luminance": [0.4, 0.5, 0.6], "focus_alpha": 0.9},
  "quality": "static",
  "clip": [{"origin": [0, 0, 0], "normal": [1, 0, 0]}, {"origin": [0, 1, 0], "normal": [0, -2, 0]}],
  "bricks": {"skip_empty": false, "unstructured_memory_mib": 64, "structured_resolution": 16}
})";

TEST(SceneFile, FullSceneReadsBackEveryField) {
    tsfsl::test::ScratchDir dir("scene");
    const SceneFile s = readText(dir, kFullScene);
    EXPECT_EQ(s.path, (dir.path() / "scene.json").string());
    ASSERT_TRUE(s.camera);
    EXPECT_EQ(s.camera->projection, "perspective");
    EXPECT_EQ(s.camera->eye, (Vec3{1, 2, 3}));
    EXPECT_EQ(s.camera->target, (Vec3{0, 0.5, 0}));
    EXPECT_EQ(s.camera->up, (Vec3{0, 0, 1}));
    EXPECT_FALSE(s.camera->direction || s.camera->right || s.camera->width ||
                 s.camera->pixelWidth || s.camera->parallelScale);
    EXPECT_EQ(s.camera->viewAngle, 40);
    EXPECT_EQ(s.width, 640);
    EXPECT_EQ(s.height, 480); // 480.0: an integral number is an integer
    EXPECT_EQ(s.background, (std::array<double, 3>{0.1, 0.2, 0.3}));
    EXPECT_EQ(s.field, "T");
    EXPECT_EQ(s.sampling, "mean-value");
    EXPECT_EQ(s.mvSamples, 4);
    EXPECT_EQ(s.theta, 0.25);
    ASSERT_TRUE(s.transferFunctionJson);
    EXPECT_EQ(json::parse(*s.transferFunctionJson),
              json::parse(R"({"colormap": "cool-warm", "opacity": [[0, 0], [1, 0.5]],
                              "window": [280, 290], "density": 2})"));
    EXPECT_EQ(s.opticalModel, "iso");
    EXPECT_EQ(s.isoValues, (std::vector<double>{282, 285.5}));
    EXPECT_EQ(s.isoOpacity, 0.7);
    EXPECT_EQ(s.boundary, "silhouette");
    EXPECT_EQ(s.boundaryColor, (std::array<double, 3>{1, 1, 0}));
    EXPECT_EQ(s.surfaceOpacity, 0.3);
    EXPECT_EQ(s.silhouetteExponent, 2.5);
    EXPECT_EQ(s.shading, true);
    ASSERT_TRUE(s.lighting);
    EXPECT_EQ(s.lighting->ambient, 0.2);
    EXPECT_EQ(s.lighting->diffuse, 0.6);
    EXPECT_EQ(s.lighting->specular, 0.4);
    EXPECT_EQ(s.lighting->shininess, 32);

    ASSERT_TRUE(s.doi);
    const SceneDoi& d = *s.doi;
    EXPECT_EQ(d.op, SceneDoi::Op::And);
    EXPECT_EQ(d.path, "doi");
    ASSERT_EQ(d.operands.size(), 2u);
    const SceneDoi& u = d.operands[0];
    EXPECT_EQ(u.op, SceneDoi::Op::Brush);
    EXPECT_EQ(u.path, "doi.and[0]");
    EXPECT_EQ(u.field, "U");
    EXPECT_EQ(u.lo, 0);
    EXPECT_EQ(u.hi, 0.1);
    EXPECT_EQ(u.smooth, 0.05);
    const SceneDoi& o = d.operands[1];
    EXPECT_EQ(o.op, SceneDoi::Op::Or);
    EXPECT_EQ(o.path, "doi.and[1]");
    ASSERT_EQ(o.operands.size(), 2u);
    EXPECT_EQ(o.operands[0].path, "doi.and[1].or[0]");
    EXPECT_EQ(o.operands[0].field, "T");
    EXPECT_EQ(o.operands[0].smooth, 0); // the default
    EXPECT_EQ(o.operands[1].path, "doi.and[1].or[1]");
    EXPECT_EQ(o.operands[1].lo, -1);
    EXPECT_EQ(o.operands[1].hi, 1);

    ASSERT_TRUE(s.focusContext);
    EXPECT_EQ(s.focusContext->lambda, 0.8);
    EXPECT_EQ(s.focusContext->luminance, (std::array<double, 3>{0.4, 0.5, 0.6}));
    EXPECT_EQ(s.focusContext->focusAlpha, 0.9);
    EXPECT_EQ(s.quality, "static");
    ASSERT_EQ(s.clip.size(), 2u);
    EXPECT_EQ(s.clip[0].origin, (Vec3{0, 0, 0}));
    EXPECT_EQ(s.clip[0].normal, (Vec3{1, 0, 0}));
    EXPECT_EQ(s.clip[1].origin, (Vec3{0, 1, 0}));
    EXPECT_EQ(s.clip[1].normal, (Vec3{0, -2, 0})); // not normalised
    ASSERT_TRUE(s.bricks);
    EXPECT_EQ(s.bricks->skipEmpty, false);
    EXPECT_EQ(s.bricks->unstructuredMemoryMiB, 64);
    EXPECT_EQ(s.bricks->structuredResolution, 16);
}

TEST(SceneFile, EmptySceneLeavesEverythingToTheCommandLine) {
    tsfsl::test::ScratchDir dir("scene");
    const SceneFile s = readText(dir, "{}");
    EXPECT_FALSE(s.camera || s.width || s.height || s.background || s.field || s.sampling ||
                 s.mvSamples || s.theta || s.transferFunctionJson || s.opticalModel ||
                 s.isoOpacity || s.boundary || s.boundaryColor || s.surfaceOpacity ||
                 s.silhouetteExponent || s.shading || s.lighting || s.doi || s.focusContext ||
                 s.quality || s.bricks);
    EXPECT_TRUE(s.isoValues.empty());
    EXPECT_TRUE(s.clip.empty());
}

TEST(SceneFile, FocusContextShorthands) {
    tsfsl::test::ScratchDir dir("scene");
    const SceneFile s =
        readText(dir, R"({"focus_context": {"lambda": "doi", "context_luminance": 0.25}})");
    ASSERT_TRUE(s.focusContext);
    EXPECT_FALSE(s.focusContext->lambda);
    EXPECT_EQ(s.focusContext->luminance, (std::array<double, 3>{0.25, 0.25, 0.25}));
    EXPECT_FALSE(s.focusContext->focusAlpha);
}

// OUT.json's "camera", as tsfsl-render writes it, replays: every field back as written.
TEST(SceneFile, AcceptsTheCameraOfOutJson) {
    tsfsl::test::ScratchDir dir("scene");
    for (auto projection :
         {tsfsl::render::Projection::Orthographic, tsfsl::render::Projection::Perspective}) {
        tsfsl::render::ViewSpec spec;
        spec.projection = projection;
        spec.width = 320;
        spec.height = 200;
        spec.viewAngle = 35;
        const tsfsl::render::Camera c =
            tsfsl::render::makeCamera(spec, Vec3{-1, -2, -3}, Vec3{4, 5, 6});
        const json scene = {{"camera", tsfsl::tools::cameraJson(c)}};
        const SceneFile s = readText(dir, scene.dump(2));
        ASSERT_TRUE(s.camera);
        const auto& sc = *s.camera;
        EXPECT_EQ(sc.projection, projection == tsfsl::render::Projection::Orthographic
                                     ? "orthographic"
                                     : "perspective");
        EXPECT_EQ(sc.eye, c.eye);
        EXPECT_EQ(sc.target, c.target);
        EXPECT_EQ(sc.up, c.up);
        EXPECT_EQ(sc.direction, c.direction);
        EXPECT_EQ(sc.right, c.right);
        EXPECT_EQ(sc.width, c.width);
        EXPECT_EQ(sc.height, c.height);
        EXPECT_EQ(sc.pixelWidth, c.pixelWidth);
        EXPECT_EQ(sc.pixelHeight, c.pixelHeight);
        EXPECT_EQ(sc.parallelScale, c.parallelScale);
        EXPECT_EQ(sc.viewAngle, c.viewAngle);
    }
}

struct BadScene {
    std::string text;
    std::string path;                  // the message is "FILE: PATH: ..." ("FILE: ..." if empty)
    std::vector<std::string> mentions; // besides
};

std::string nested(int levels) { // a DOI `levels` deep
    std::string s = R"({"field": "p", "range": [0, 1]})";
    for (int i = 1; i < levels; ++i)
        s = R"({"and": [)" + s + "]}";
    return R"({"doi": )" + s + "}";
}

TEST(SceneFile, ErrorsNameTheFileAndTheKeyPath) {
    tsfsl::test::ScratchDir dir("scene");
    const std::string cam = R"("projection": "perspective", "eye": [0, 0, 1], "target": [0, 0, 0])";
    const std::string brush = R"({"field": "p", "range": [0, 1]})";
    std::string doi33 = "doi";
    for (int i = 1; i < 33; ++i)
        doi33 += ".and[0]";
    const BadScene cases[] = {
        // unknown keys, with the known ones at that level
        {R"({"colour": 1})", "colour", {"unknown key", "camera", "bricks", "$schema"}},
        {"{\"camera\": {" + cam + R"(, "fov": 30}})", "camera.fov", {"view_angle"}},
        {R"({"lighting": {"glossy": 1}})", "lighting.glossy", {"shininess"}},
        {R"({"bricks": {"skip": true}})", "bricks.skip", {"skip_empty"}},
        {R"({"focus_context": {"alpha": 1}})", "focus_context.alpha", {"focus_alpha"}},
        {R"({"clip": [{"origin": [0, 0, 0], "normal": [1, 0, 0], "offset": 1}]})",
         "clip[0].offset",
         {"origin, normal"}},
        {R"({"doi": {"or": [)" + brush + R"(, {"field": "q", "range": [0, 1], "soft": 1}]}})",
         "doi.or[1].soft",
         {"field, range, smooth", "\"and\""}},
        // duplicated keys, at the top and deep down
        {R"({"width": 10, "width": 20})", "width", {"twice"}},
        {R"({"doi": {"and": [{"field": "p", "range": [0, 1], "field": "q"}]}})",
         "doi.and[0].field",
         {"twice"}},
        // types
        {R"({"shading": 1})", "shading", {"true or false", "got 1"}},
        {R"({"width": 10.5})", "width", {"an integer in [1, 16384]", "10.5"}},
        {R"({"width": "10"})", "width", {"an integer"}},
        {R"({"field": ""})", "field", {"non-empty string"}},
        {R"({"camera": [0, 0, 1]})", "camera", {"an object", "projection"}},
        {"{\"camera\": {" + cam + R"(, "up": [0, 1]}})", "camera.up", {"[x, y, z]"}},
        {R"({"iso_values": [1, "2"]})", "iso_values[1]", {"finite number"}},
        {R"({"iso_values": []})", "iso_values", {"non-empty array"}},
        {R"({"transfer_function": "viridis"})", "transfer_function", {"--transfer"}},
        // ranges
        {R"({"focus_context": {"focus_alpha": 1.5}})",
         "focus_context.focus_alpha",
         {"a number in [0, 1]", "1.5"}},
        {R"({"focus_context": {"lambda": "auto"}})", "focus_context.lambda", {"\"doi\""}},
        {R"({"focus_context": {"context_luminance": [0, 0, -1]}})",
         "focus_context.context_luminance[2]",
         {"[0, 1]"}},
        {R"({"height": 0})", "height", {"[1, 16384]"}},
        {R"({"mv_samples": 2000})", "mv_samples", {"[1, 1024]"}},
        {R"({"iso_opacity": 0})", "iso_opacity", {"(0, 1]"}},
        {R"({"silhouette_exponent": 0})", "silhouette_exponent", {"> 0"}},
        {R"({"theta": -1})", "theta", {">= 0"}},
        {R"({"background": [0, 0, 2]})", "background[2]", {"[0, 1]"}},
        {R"({"lighting": {"shininess": -1}})", "lighting.shininess", {">= 0"}},
        {R"({"bricks": {"structured_resolution": 1}})",
         "bricks.structured_resolution",
         {"[2, 256]"}},
        {"{\"camera\": {" + cam + R"(, "view_angle": 180}})", "camera.view_angle", {"(0, 180)"}},
        {R"({"camera": {"projection": "orthographic", "eye": [0, 0, 1], "target": [0, 0, 0],
                        "parallel_scale": 0}})",
         "camera.parallel_scale",
         {"> 0"}},
        {R"({"camera": {"projection": "perspective", "eye": [1, 1, 1], "target": [1, 1, 1]}})",
         "camera.target",
         {"eye"}},
        {R"({"camera": {"eye": [0, 0, 1], "target": [0, 0, 0]}})",
         "camera.projection",
         {"required"}},
        {R"({"clip": [{"origin": [0, 0, 0], "normal": [0, 0, 0]}]})",
         "clip[0].normal",
         {"[0, 0, 0]"}},
        {R"({"clip": [{"normal": [1, 0, 0]}]})", "clip[0].origin", {"required"}},
        // enumerations
        {R"({"optical_model": "mip"})",
         "optical_model",
         {"must be one of dvr, shaded-cell-faces, smooth-iso, iso", "\"mip\""}},
        {R"({"boundary": "edges"})", "boundary", {"none, silhouette, shaded-backface, surface"}},
        {R"({"sampling": 3})", "sampling", {"auto, cell, linear, mean-value, adaptive"}},
        {R"({"quality": "best"})", "quality", {"interaction, static, presentation"}},
        {"{\"camera\": {" + std::string(R"("projection": "fisheye", "eye": [0, 0, 1],
                                            "target": [0, 0, 0]}})"),
         "camera.projection",
         {"orthographic, perspective"}},
        // DOI expressions
        {R"({"doi": {"or": [)" + brush + R"(, {"field": "q", "range": [2, 1]}]}})",
         "doi.or[1].range",
         {"LO <= HI"}},
        {R"({"doi": {"and": [)" + brush + R"(, {"or": [{"field": "q", "range": [0, "x"]}]}]}})",
         "doi.and[1].or[0].range[1]",
         {"finite number"}},
        {R"({"doi": {"range": [0, 1]}})", "doi.field", {"required"}},
        {R"({"doi": {"and": []}})", "doi.and", {"non-empty array"}},
        {R"({"doi": {"or": [)" + brush + R"(, 3]}})", "doi.or[1]", {"a brush"}},
        {R"({"doi": {"field": "p", "range": [0, 1], "and": [)" + brush + "]}}",
         "doi",
         {"only key"}},
        {nested(40), doi33, {"deeper than 32"}},
        // the JSON itself
        {R"({"width": })", "", {"not valid JSON at byte 11 (counting from 1)"}},
        {"", "", {"not valid JSON at byte 1"}},
        {"[1]", "", {"object at the top level"}},
        {R"({"camera": {"eye": [0, 1e999, 0]}})", "camera.eye[1]", {"overflow"}},
        {R"({"theta": 1e400})", "theta", {"overflow"}},
        {R"({"transfer_function": {"opacity": [[0, )" + std::string(200, '[') +
             std::string(200, ']') + "]]}}",
         "transfer_function.opacity[0][1]" +
             [] {
                 std::string s;
                 for (int i = 0; i < 125; ++i)
                     s += "[0]";
                 return s;
             }(),
         {"nested deeper than 128"}},
        // the transfer function's own checks, under its key
        {R"({"transfer_function": {"opacity": [[0, 0], [1.5, 1]]}})",
         "transfer_function",
         {"key \"opacity\"", "[0, 1]"}},
        {R"({"transfer_function": {"colour": "jet"}})",
         "transfer_function",
         {"unknown key \"colour\""}},
        {R"({"transfer_function": {"window": [3, 3]}})", "transfer_function", {"key \"window\""}},
        {R"({"$schema": 3})", "$schema", {"a string"}},
    };
    int i = 0;
    for (const BadScene& c : cases) {
        const fs::path file = dir.path() / ("bad" + std::to_string(i++) + ".json");
        const std::string m = errorOf(file, c.text);
        if (m.empty()) {
            ADD_FAILURE() << "accepted: " << c.text;
            continue;
        }
        const std::string prefix = file.string() + ": " + (c.path.empty() ? "" : c.path + ": ");
        EXPECT_EQ(m.rfind(prefix, 0), 0u) << "'" << prefix << "' does not begin: " << m;
        for (const std::string& s : c.mentions)
            EXPECT_NE(m.find(s), std::string::npos) << "'" << s << "' not in: " << m;
    }
    // 32 levels are allowed
    EXPECT_EQ(errorOf(dir.path() / "deep.json", nested(32)), "");
    const fs::path missing = dir.path() / "missing.json";
    try {
        (void)readSceneFile(missing);
        ADD_FAILURE() << "a missing file was read";
    } catch (const std::runtime_error& e) {
        EXPECT_EQ(std::string(e.what()).rfind(missing.string() + ": cannot open: ", 0), 0u)
            << e.what();
    }
}

// The keys named by an unknown key's message: "(known: a, b, c)" or "(known: a, b; ...)".
std::set<std::string> knownKeys(const std::string& message) {
    const auto from = message.find("(known: ");
    EXPECT_NE(from, std::string::npos) << message;
    if (from == std::string::npos) return {};
    const auto to = message.find_first_of(";)", from);
    std::set<std::string> keys;
    std::stringstream list(message.substr(from + 8, to - from - 8));
    for (std::string k; std::getline(list, k, ',');)
        keys.insert(k.substr(k.find_first_not_of(' ')));
    return keys;
}

std::set<std::string> schemaKeys(const json& object) {
    std::set<std::string> keys;
    for (const auto& [k, v] : object.at("properties").items())
        keys.insert(k);
    return keys;
}

// The schema is the reader's: the same keys at every level, additionalProperties false.
TEST(SceneFile, SchemaListsTheKeysTheReaderKnows) {
    tsfsl::test::ScratchDir dir("scene");
    const json schema = json::parse(readText(kSource / "docs" / "scene.schema.json"));
    EXPECT_EQ(schema.at("$schema"), "https://json-schema.org/draft/2020-12/schema");
    EXPECT_EQ(schema.at("type"), "object");
    EXPECT_EQ(schema.at("additionalProperties"), false);
    const json& defs = schema.at("$defs");
    // a scene with an unknown key at each level, and that level's schema
    const std::string cam = R"("projection": "perspective", "eye": [0, 0, 1], "target": [0, 0, 0])";
    const std::pair<std::string, const json*> levels[] = {
        {R"({"zzz": 1})", &schema},
        {"{\"camera\": {" + cam + R"(, "zzz": 1}})", &defs.at("camera")},
        {R"({"lighting": {"zzz": 1}})", &defs.at("lighting")},
        {R"({"focus_context": {"zzz": 1}})", &defs.at("focus_context")},
        {R"({"bricks": {"zzz": 1}})", &defs.at("bricks")},
        {R"({"clip": [{"zzz": 1}]})", &defs.at("clip_plane")},
        {R"({"doi": {"zzz": 1}})", &defs.at("brush")},
    };
    for (const auto& [text, level] : levels) {
        EXPECT_EQ(level->at("additionalProperties"), false) << text;
        EXPECT_EQ(knownKeys(errorOf(dir.path() / "level.json", text)), schemaKeys(*level)) << text;
    }
    EXPECT_EQ(schemaKeys(defs.at("and")), (std::set<std::string>{"and"}));
    EXPECT_EQ(schemaKeys(defs.at("or")), (std::set<std::string>{"or"}));
    // every level of the schema says additionalProperties false
    std::vector<const json*> todo{&schema};
    while (!todo.empty()) {
        const json& j = *todo.back();
        todo.pop_back();
        if (j.is_object() && j.contains("properties")) {
            EXPECT_EQ(j.value("additionalProperties", true), false) << j.dump();
        }
        if (j.is_structured())
            for (const json& e : j)
                todo.push_back(&e);
    }
}

// Every scene the page shows reads (the full example, the replay example, the snippets).
TEST(SceneFile, ExamplesOfTheDocsRead) {
    tsfsl::test::ScratchDir dir("scene");
    const std::string page = readText(kSource / "docs" / "scene.md");
    int examples = 0;
    for (std::size_t at = page.find("```json\n"); at != std::string::npos;
         at = page.find("```json\n", at)) {
        at += 8;
        const std::size_t end = page.find("```", at);
        ASSERT_NE(end, std::string::npos);
        const std::string text = page.substr(at, end - at);
        EXPECT_EQ(errorOf(dir.path() / ("example" + std::to_string(examples++) + ".json"), text),
                  "")
            << text;
    }
    EXPECT_GE(examples, 2);
}

} // namespace
