// The strict reader of --scene S.json (docs/scene.md): every value checked where it is read, every
// error naming the file and the key path, so that a typo never silently becomes a default.
#include "SceneFile.hpp"

#include "tsfsl/render/TransferFunction.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fmt/core.h>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string_view>
#include <system_error>

namespace tsfsl::tools {

using nlohmann::json;

namespace {

// A hostile file must not overflow the stack: the DOI reader recurses once per level, and
// nlohmann's dump() (for transfer_function) once per nesting level of the JSON.
constexpr std::size_t kMaxDoiDepth = 32;
constexpr std::size_t kMaxJsonDepth = 128;

constexpr int kMaxImageSize = 16384;

std::string member(const std::string& path, std::string_view key) {
    return path.empty() ? std::string(key) : fmt::format("{}.{}", path, key);
}
std::string element(const std::string& path, std::size_t i) {
    return fmt::format("{}[{}]", path, i);
}

std::string joined(std::initializer_list<std::string_view> names) {
    std::string out;
    for (std::string_view n : names)
        out += fmt::format("{}{}", out.empty() ? "" : ", ", n);
    return out;
}

// What was found instead, for messages: scalars as written, containers by their kind.
std::string found(const json& j) {
    if (j.is_number() || j.is_boolean() || j.is_null()) return j.dump();
    if (j.is_string()) {
        const auto& s = j.get_ref<const std::string&>();
        return s.size() <= 40 ? j.dump() : "a long string";
    }
    return j.is_array() ? "an array" : "an object";
}

// The key path of the value the parser is at, kept by the parse callback: nlohmann reports a
// duplicated key to the callback only, and a number overflow with no position at all.
class PathTracker {
public:
    void event(json::parse_event_t event, const json& parsed) {
        switch (event) {
        case json::parse_event_t::object_start:
        case json::parse_event_t::array_start:
            frames_.push_back({event == json::parse_event_t::array_start, {}, 0, {}});
            break;
        case json::parse_event_t::object_end:
        case json::parse_event_t::array_end:
            frames_.pop_back();
            advance();
            break;
        case json::parse_event_t::key:
            frames_.back().key = parsed.get<std::string>();
            break;
        case json::parse_event_t::value:
            advance();
            break;
        }
    }
    // The path of the value being parsed ("doi.and[1].range").
    [[nodiscard]] std::string path() const {
        std::string p;
        for (const Frame& f : frames_)
            p = f.array ? element(p, f.count) : member(p, f.key);
        return p;
    }
    [[nodiscard]] std::size_t depth() const { return frames_.size(); }
    // false when the current object already had this key
    bool firstTime() { return frames_.back().seen.insert(frames_.back().key).second; }

private:
    struct Frame {
        bool array;
        std::string key;            // object: the last key
        std::size_t count;          // array: the elements completed
        std::set<std::string> seen; // object: its keys so far
    };
    void advance() {
        if (!frames_.empty() && frames_.back().array) ++frames_.back().count;
    }
    std::vector<Frame> frames_;
};

class SceneReader {
public:
    explicit SceneReader(std::string file) : file_(std::move(file)) {}

    [[noreturn]] void fail(const std::string& path, const std::string& what) const {
        throw std::runtime_error(path.empty() ? fmt::format("{}: {}", file_, what)
                                              : fmt::format("{}: {}: {}", file_, path, what));
    }
    [[noreturn]] void expected(const json& j, const std::string& path,
                               const std::string& what) const {
        fail(path, fmt::format("must be {}, got {}", what, found(j)));
    }

    json parse(const std::string& text) const {
        PathTracker at;
        const json::parser_callback_t strict = [&](int, json::parse_event_t event, json& parsed) {
            at.event(event, parsed);
            if (event == json::parse_event_t::key && !at.firstTime())
                fail(at.path(), "key given twice (each key at most once)");
            if (at.depth() > kMaxJsonDepth)
                fail(at.path(), fmt::format("nested deeper than {} levels", kMaxJsonDepth));
            return true;
        };
        try {
            return json::parse(text, strict);
        } catch (const json::parse_error& e) {
            fail("",
                 fmt::format("not valid JSON at byte {} (counting from 1): {}", e.byte, e.what()));
        } catch (const json::out_of_range& e) { // a number beyond double's range
            fail(at.path(), e.what());
        }
    }

    // Calls `read(key, value, path)` for each key of object `j`, refusing unknown keys.
    using ReadKey = std::function<void(const std::string&, const json&, const std::string&)>;
    // `also` completes the list of what may be given, in the message.
    void forEach(const json& j, const std::string& path,
                 std::initializer_list<std::string_view> known, const ReadKey& read,
                 std::string_view also = "") const {
        if (!j.is_object())
            expected(j, path, fmt::format("an object with the keys {}", joined(known)));
        for (const auto& [key, value] : j.items()) {
            bool isKnown = false;
            for (std::string_view k : known)
                isKnown = isKnown || k == key;
            if (!isKnown)
                fail(member(path, key),
                     fmt::format("unknown key (known: {}{})", joined(known), also));
            read(key, value, member(path, key));
        }
    }
    void require(const json& j, const std::string& path, std::string_view key) const {
        if (!j.contains(key)) fail(member(path, key), "missing (it is required)");
    }

    double number(const json& j, const std::string& path, const char* what,
                  bool (*ok)(double)) const {
        if (!j.is_number() || !ok(j.get<double>())) expected(j, path, what);
        return j.get<double>();
    }
    double finite(const json& j, const std::string& path) const {
        return number(j, path, "a finite number", [](double v) { return std::isfinite(v); });
    }
    double nonNegative(const json& j, const std::string& path) const {
        return number(j, path, "a finite number >= 0",
                      [](double v) { return std::isfinite(v) && v >= 0; });
    }
    double positive(const json& j, const std::string& path) const {
        return number(j, path, "a finite number > 0",
                      [](double v) { return std::isfinite(v) && v > 0; });
    }
    double unit(const json& j, const std::string& path) const {
        return number(j, path, "a number in [0, 1]", [](double v) { return v >= 0 && v <= 1; });
    }
    double openUnit(const json& j, const std::string& path) const {
        return number(j, path, "a number in (0, 1]", [](double v) { return v > 0 && v <= 1; });
    }
    // An integer: a JSON integer, or a number with an integral value (3.0), so that a file
    // written by a tool that prints every number as a double still reads.
    int integer(const json& j, const std::string& path, int lo, int hi) const {
        const std::string what = fmt::format("an integer in [{}, {}]", lo, hi);
        if (!j.is_number()) expected(j, path, what);
        const double v = j.get<double>();
        if (!(std::floor(v) == v && v >= lo && v <= hi)) expected(j, path, what);
        return static_cast<int>(v);
    }
    bool boolean(const json& j, const std::string& path) const {
        if (!j.is_boolean()) expected(j, path, "true or false");
        return j.get<bool>();
    }
    std::string string(const json& j, const std::string& path, const char* what) const {
        if (!j.is_string() || j.get_ref<const std::string&>().empty()) expected(j, path, what);
        return j.get<std::string>();
    }
    std::string oneOf(const json& j, const std::string& path,
                      std::initializer_list<std::string_view> names) const {
        const std::string what = fmt::format("one of {}", joined(names));
        if (!j.is_string()) expected(j, path, what);
        const auto& s = j.get_ref<const std::string&>();
        for (std::string_view n : names)
            if (s == n) return s;
        expected(j, path, what);
    }
    // [n0, n1, n2], each checked by `check` at its own path
    template <class Check>
    std::array<double, 3> triple(const json& j, const std::string& path, const char* what,
                                 Check check) const {
        if (!j.is_array() || j.size() != 3) expected(j, path, what);
        std::array<double, 3> out{};
        for (std::size_t i = 0; i < 3; ++i)
            out[i] = check(j[i], element(path, i));
        return out;
    }
    Vec3 vec3(const json& j, const std::string& path) const {
        const auto v = triple(j, path, "[x, y, z] of finite numbers",
                              [&](const json& e, const std::string& p) { return finite(e, p); });
        return {v[0], v[1], v[2]};
    }
    std::array<double, 3> rgb(const json& j, const std::string& path) const {
        return triple(j, path, "[r, g, b], each in [0, 1]",
                      [&](const json& e, const std::string& p) { return unit(e, p); });
    }

    SceneCamera camera(const json& j, const std::string& path) const {
        SceneCamera c;
        forEach(j, path,
                {"projection", "eye", "target", "up", "direction", "right", "width", "height",
                 "pixel_width", "pixel_height", "parallel_scale", "view_angle"},
                [&](const std::string& key, const json& v, const std::string& p) {
                    if (key == "projection")
                        c.projection = oneOf(v, p, {"orthographic", "perspective"});
                    else if (key == "eye")
                        c.eye = vec3(v, p);
                    else if (key == "target")
                        c.target = vec3(v, p);
                    else if (key == "up")
                        c.up = vec3(v, p);
                    else if (key == "direction")
                        c.direction = vec3(v, p);
                    else if (key == "right")
                        c.right = vec3(v, p);
                    else if (key == "width")
                        c.width = integer(v, p, 1, kMaxImageSize);
                    else if (key == "height")
                        c.height = integer(v, p, 1, kMaxImageSize);
                    // >= 0: OUT.json writes 0 for the pixel size and scale of a perspective view
                    else if (key == "pixel_width")
                        c.pixelWidth = nonNegative(v, p);
                    else if (key == "pixel_height")
                        c.pixelHeight = nonNegative(v, p);
                    else if (key == "parallel_scale")
                        c.parallelScale = nonNegative(v, p);
                    else
                        c.viewAngle = number(v, p, "a number in (0, 180) (degrees)",
                                             [](double a) { return a > 0 && a < 180; });
                });
        require(j, path, "projection");
        require(j, path, "eye");
        require(j, path, "target");
        if (c.projection == "orthographic" && c.parallelScale && !(*c.parallelScale > 0))
            fail(member(path, "parallel_scale"),
                 fmt::format("must be > 0 for an orthographic camera, got {}", *c.parallelScale));
        if (c.eye == c.target) fail(member(path, "target"), "must differ from the eye");
        return c;
    }

    SceneDoi doi(const json& j, const std::string& path, std::size_t depth) const {
        if (depth > kMaxDoiDepth)
            fail(path, fmt::format("DOI expressions nested deeper than {} levels", kMaxDoiDepth));
        const char* shape = "a brush {\"field\", \"range\", \"smooth\"} or {\"and\": [...]} or "
                            "{\"or\": [...]}";
        if (!j.is_object()) expected(j, path, shape);
        SceneDoi d;
        d.path = path;
        const bool combined = j.contains("and") || j.contains("or");
        if (combined) {
            if (j.size() != 1)
                fail(path, "an \"and\" or \"or\" expression must be the object's only key (a "
                           "brush's keys field, range, smooth go in an operand)");
            // (the iterator itself: a structured binding of *items().begin() would outlive the
            // proxy it reads from)
            const auto only = j.begin();
            const std::string key = only.key();
            const json& operands = only.value();
            const std::string p = member(path, key);
            if (!operands.is_array() || operands.empty())
                expected(operands, p, "a non-empty array of DOI expressions");
            d.op = key == "and" ? SceneDoi::Op::And : SceneDoi::Op::Or;
            for (std::size_t i = 0; i < operands.size(); ++i)
                d.operands.push_back(doi(operands[i], element(p, i), depth + 1));
            return d;
        }
        forEach(
            j, path, {"field", "range", "smooth"},
            [&](const std::string& key, const json& v, const std::string& p) {
                if (key == "field") {
                    d.field = string(v, p, "a field name (a non-empty string)");
                } else if (key == "range") {
                    if (!v.is_array() || v.size() != 2)
                        expected(v, p, "[LO, HI] of finite numbers, LO <= HI");
                    d.lo = finite(v[0], element(p, 0));
                    d.hi = finite(v[1], element(p, 1));
                    if (!(d.lo <= d.hi))
                        fail(p, fmt::format("must be [LO, HI] with LO <= HI, got [{}, {}]", d.lo,
                                            d.hi));
                } else {
                    d.smooth = nonNegative(v, p);
                }
            },
            "; or one key, \"and\" or \"or\"");
        require(j, path, "field");
        require(j, path, "range");
        return d;
    }

    SceneFocusContext focusContext(const json& j, const std::string& path) const {
        SceneFocusContext f;
        forEach(j, path, {"lambda", "context_luminance", "focus_alpha"},
                [&](const std::string& key, const json& v, const std::string& p) {
                    if (key == "lambda") {
                        if (v.is_string() && v.get_ref<const std::string&>() == "doi") return;
                        if (!v.is_number())
                            expected(v, p, "a number in [0, 1] or \"doi\" (from the DOI)");
                        f.lambda = unit(v, p);
                    } else if (key == "context_luminance") {
                        if (v.is_number()) {
                            const double g = unit(v, p);
                            f.luminance = std::array<double, 3>{g, g, g};
                        } else if (v.is_array()) {
                            f.luminance = rgb(v, p);
                        } else {
                            expected(v, p, "a gray level in [0, 1] or [r, g, b], each in [0, 1]");
                        }
                    } else {
                        f.focusAlpha = unit(v, p);
                    }
                });
        return f;
    }

    SceneLighting lighting(const json& j, const std::string& path) const {
        SceneLighting l;
        forEach(j, path, {"ambient", "diffuse", "specular", "shininess"},
                [&](const std::string& key, const json& v, const std::string& p) {
                    const double x = nonNegative(v, p);
                    if (key == "ambient")
                        l.ambient = x;
                    else if (key == "diffuse")
                        l.diffuse = x;
                    else if (key == "specular")
                        l.specular = x;
                    else
                        l.shininess = x;
                });
        return l;
    }

    std::vector<SceneClipPlane> clip(const json& j, const std::string& path) const {
        if (!j.is_array()) expected(j, path, "an array of planes {\"origin\", \"normal\"}");
        std::vector<SceneClipPlane> planes;
        for (std::size_t i = 0; i < j.size(); ++i) {
            const std::string p = element(path, i);
            SceneClipPlane c;
            forEach(j[i], p, {"origin", "normal"},
                    [&](const std::string& key, const json& v, const std::string& kp) {
                        if (key == "origin") {
                            c.origin = vec3(v, kp);
                        } else {
                            c.normal = vec3(v, kp);
                            if (c.normal == Vec3{0, 0, 0})
                                fail(kp, "must not be [0, 0, 0] (it says which side is kept)");
                        }
                    });
            require(j[i], p, "origin");
            require(j[i], p, "normal");
            planes.push_back(c);
        }
        return planes;
    }

    SceneBricks bricks(const json& j, const std::string& path) const {
        SceneBricks b;
        forEach(j, path, {"skip_empty", "unstructured_memory_mib", "structured_resolution"},
                [&](const std::string& key, const json& v, const std::string& p) {
                    if (key == "skip_empty")
                        b.skipEmpty = boolean(v, p);
                    else if (key == "unstructured_memory_mib")
                        b.unstructuredMemoryMiB = nonNegative(v, p);
                    else
                        b.structuredResolution = integer(v, p, 2, 256);
                });
        return b;
    }

    void transferFunction(const json& j, const std::string& path, SceneFile& scene) const {
        if (!j.is_object())
            expected(j, path, "an object in the --transfer JSON form (docs/rendering.md)");
        scene.transferFunctionJson = j.dump();
        // Checked now with a stand-in field range [0, 1]: keys, types, ranges and an explicit
        // window; the real default window comes from the field, in RenderCommandLine::setUp.
        try {
            (void)render::TransferFunction::fromJsonText(
                *scene.transferFunctionJson, fmt::format("{}: {}", file_, path), 0, 1, 1);
        } catch (const std::exception& e) {
            throw std::runtime_error(e.what());
        }
    }

    SceneFile scene(const json& root) const {
        if (!root.is_object()) fail("", "expected a JSON object at the top level");
        SceneFile s;
        s.path = file_;
        forEach(
            root, "",
            {"$schema",
             "camera",
             "width",
             "height",
             "background",
             "field",
             "sampling",
             "mv_samples",
             "theta",
             "transfer_function",
             "optical_model",
             "iso_values",
             "iso_opacity",
             "boundary",
             "boundary_color",
             "surface_opacity",
             "silhouette_exponent",
             "shading",
             "lighting",
             "doi",
             "focus_context",
             "quality",
             "clip",
             "bricks"},
            [&](const std::string& key, const json& v, const std::string& p) {
                if (key == "$schema")
                    (void)string(v, p, "a string (the schema, for editors)");
                else if (key == "camera")
                    s.camera = camera(v, p);
                else if (key == "width")
                    s.width = integer(v, p, 1, kMaxImageSize);
                else if (key == "height")
                    s.height = integer(v, p, 1, kMaxImageSize);
                else if (key == "background")
                    s.background = rgb(v, p);
                else if (key == "field")
                    s.field = string(v, p, "a field name (a non-empty string)");
                else if (key == "sampling")
                    s.sampling = oneOf(v, p, {"auto", "cell", "linear", "mean-value", "adaptive"});
                else if (key == "mv_samples")
                    s.mvSamples = integer(v, p, 1, 1024);
                else if (key == "theta")
                    s.theta = nonNegative(v, p);
                else if (key == "transfer_function")
                    transferFunction(v, p, s);
                else if (key == "optical_model")
                    s.opticalModel = oneOf(v, p, {"dvr", "shaded-cell-faces", "smooth-iso", "iso"});
                else if (key == "iso_values") {
                    if (!v.is_array() || v.empty())
                        expected(v, p, "a non-empty array of finite numbers");
                    for (std::size_t i = 0; i < v.size(); ++i)
                        s.isoValues.push_back(finite(v[i], element(p, i)));
                } else if (key == "iso_opacity")
                    s.isoOpacity = openUnit(v, p);
                else if (key == "boundary")
                    s.boundary = oneOf(v, p, {"none", "silhouette", "shaded-backface", "surface"});
                else if (key == "boundary_color")
                    s.boundaryColor = rgb(v, p);
                else if (key == "surface_opacity")
                    s.surfaceOpacity = openUnit(v, p);
                else if (key == "silhouette_exponent")
                    s.silhouetteExponent = positive(v, p);
                else if (key == "shading")
                    s.shading = boolean(v, p);
                else if (key == "lighting")
                    s.lighting = lighting(v, p);
                else if (key == "doi")
                    s.doi = doi(v, p, 1);
                else if (key == "focus_context")
                    s.focusContext = focusContext(v, p);
                else if (key == "quality")
                    s.quality = oneOf(v, p, {"interaction", "static", "presentation"});
                else if (key == "clip")
                    s.clip = clip(v, p);
                else
                    s.bricks = bricks(v, p);
            });
        return s;
    }

private:
    std::string file_;
};

} // namespace

SceneFile readSceneFile(const std::filesystem::path& file) {
    const SceneReader reader(file.string());
    std::error_code ec;
    if (std::filesystem::is_directory(file, ec))
        reader.fail("", fmt::format("cannot open: {}", std::strerror(EISDIR)));
    std::ifstream in(file, std::ios::binary);
    if (!in) reader.fail("", fmt::format("cannot open: {}", std::strerror(errno)));
    const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    if (in.bad()) reader.fail("", "cannot read the file");
    return reader.scene(reader.parse(text));
}

} // namespace tsfsl::tools
