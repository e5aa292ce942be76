// Transfer functions: the table behind operator() (the colour maps are math's, ColorMaps.hpp), and
// the JSON form (docs/rendering.md, "Transfer functions").
#include "tsfsl/render/TransferFunction.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fmt/core.h>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <span>
#include <stdexcept>

namespace tsfsl::render {

namespace {

const std::vector<OpacityPoint> kRamp{{0, 0}, {1, 1}};

bool unit(double v) {
    return v >= 0 && v <= 1;
} // false for NaN

// Shared by the constructor and fromJsonText (which prefixes the source and key); `what` names the
// curve in the message.
template <class P, class Values>
void checkCurve(const std::vector<P>& points, const char* what, Values values) {
    if (points.size() < 2)
        throw std::invalid_argument(
            fmt::format("{} curve has {} points, at least 2 are needed", what, points.size()));
    for (std::size_t i = 0; i < points.size(); ++i) {
        const P& p = points[i];
        if (!unit(p.x))
            throw std::invalid_argument(
                fmt::format("{} point {}: x = {} is outside [0, 1]", what, i, p.x));
        if (i > 0 && p.x < points[i - 1].x)
            throw std::invalid_argument(
                fmt::format("{} point {}: x = {} is less than the previous point's {} (points "
                            "must be sorted by x)",
                            what, i, p.x, points[i - 1].x));
        for (double v : values(p))
            if (!unit(v))
                throw std::invalid_argument(
                    fmt::format("{} point {}: value {} is outside [0, 1]", what, i, v));
    }
}

void checkColors(const std::vector<ColorPoint>& c) {
    checkCurve(c, "colour", [](const ColorPoint& p) {
        return std::array<double, 3>{p.color.r, p.color.g, p.color.b};
    });
}
void checkOpacity(const std::vector<OpacityPoint>& o) {
    checkCurve(o, "opacity",
               [](const OpacityPoint& p) { return std::array<double, 1>{p.opacity}; });
}
void checkWindow(double lo, double hi) {
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi))
        throw std::invalid_argument(
            fmt::format("window [{}, {}] is not an interval: lo < hi, both finite", lo, hi));
    // the lookup multiplies by (kTableSize - 1) / (hi - lo): both must be finite
    if (!std::isfinite(hi - lo) || !std::isfinite((TransferFunction::kTableSize - 1) / (hi - lo)))
        throw std::invalid_argument(
            fmt::format("window [{}, {}] is too wide or too narrow for double", lo, hi));
}
void checkDensity(double d) {
    if (!std::isfinite(d) || d < 0)
        throw std::invalid_argument(fmt::format("density {} is not a finite number >= 0", d));
}

// The opacity curve at x (sorted points; constant beyond the first and last), as colorAt
// evaluates the colour curve.
double opacityAt(const std::vector<OpacityPoint>& points, double x) {
    const auto b = std::upper_bound(points.begin(), points.end(), x,
                                    [](double v, const OpacityPoint& p) { return v < p.x; });
    if (b == points.begin()) return points.front().opacity;
    if (b == points.end()) return points.back().opacity;
    const OpacityPoint& a = *(b - 1);
    const double w = (x - a.x) / (b->x - a.x); // a.x <= x < b.x
    return a.opacity + w * (b->opacity - a.opacity);
}

} // namespace

TransferFunction::TransferFunction(std::vector<ColorPoint> colors,
                                   std::vector<OpacityPoint> opacity, double lo, double hi,
                                   double density)
    : colors_(std::move(colors)), opacity_(std::move(opacity)), lo_(lo), hi_(hi),
      density_(density) {
    checkColors(colors_);
    checkOpacity(opacity_);
    checkWindow(lo_, hi_);
    checkDensity(density_);
    scale_ = (kTableSize - 1) / (hi_ - lo_);
    table_.resize(kTableSize);
    for (int i = 0; i < kTableSize; ++i) {
        const double x = static_cast<double>(i) / (kTableSize - 1);
        const std::array<double, 3> c = colorAt(colors_, x);
        table_[static_cast<std::size_t>(i)] = {static_cast<float>(c[0]), static_cast<float>(c[1]),
                                               static_cast<float>(c[2]),
                                               static_cast<float>(opacityAt(opacity_, x))};
    }
}

TransferFunction TransferFunction::fromColormap(std::string_view name, double lo, double hi,
                                                double density) {
    return TransferFunction(namedColormap(name), kRamp, lo, hi, density);
}

TransferSample TransferFunction::operator()(double s) const {
    // fmax/fmin rather than std::clamp: NaN lands on the low end instead of an undefined cast.
    const double t =
        std::fmin(std::fmax((s - lo_) * scale_, 0.0), static_cast<double>(kTableSize - 1));
    const int i = std::min(static_cast<int>(t), kTableSize - 2);
    const float w = static_cast<float>(t - i);
    const std::array<float, 4>& a = table_[static_cast<std::size_t>(i)];
    const std::array<float, 4>& b = table_[static_cast<std::size_t>(i) + 1];
    TransferSample out;
    out.color = {a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2])};
    out.sigma = density_ * static_cast<double>(a[3] + w * (b[3] - a[3]));
    return out;
}

TransferFunction TransferFunction::fromJsonFile(const std::filesystem::path& file, double fieldMin,
                                                double fieldMax, double defaultDensity,
                                                bool* densityGiven) {
    const std::string name = file.string();
    auto fail = [&](const std::string& what) {
        return std::runtime_error(fmt::format("{}: {}", name, what));
    };

    std::ifstream in(file, std::ios::binary);
    if (!in) throw fail(fmt::format("cannot open: {}", std::strerror(errno)));
    const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    if (in.bad()) throw fail("cannot read the file");
    return fromJsonText(text, name, fieldMin, fieldMax, defaultDensity, densityGiven);
}

TransferFunction TransferFunction::fromJsonText(std::string_view text, const std::string& source,
                                                double fieldMin, double fieldMax,
                                                double defaultDensity, bool* densityGiven) {
    using nlohmann::json;
    auto fail = [&](const std::string& what) {
        return std::runtime_error(fmt::format("{}: {}", source, what));
    };

    // nlohmann keeps the last of duplicated keys silently; a strict format refuses them. The last
    // key seen locates a number overflow, which nlohmann reports without a position.
    std::vector<std::set<std::string>> seen;
    std::string lastKey;
    const json::parser_callback_t noDuplicates = [&](int, json::parse_event_t event, json& parsed) {
        if (event == json::parse_event_t::object_start) {
            seen.emplace_back();
        } else if (event == json::parse_event_t::object_end) {
            seen.pop_back();
        } else if (event == json::parse_event_t::key) {
            lastKey = parsed.get<std::string>();
            if (!seen.back().insert(lastKey).second)
                throw fail(fmt::format("key \"{}\" appears twice", lastKey));
        }
        return true;
    };
    json root;
    try {
        root = json::parse(text.begin(), text.end(), noDuplicates);
    } catch (const json::parse_error& e) {
        throw fail(
            fmt::format("not valid JSON at byte {} (counting from 1): {}", e.byte, e.what()));
    } catch (const json::out_of_range& e) { // a number beyond double's range
        throw fail(fmt::format("key \"{}\": {}", lastKey, e.what()));
    }
    if (!root.is_object()) throw fail("expected a JSON object at the top level");

    auto keyError = [&](std::string_view key, const std::string& what) {
        return fail(fmt::format("key \"{}\": {}", key, what));
    };
    // [n0, n1, ...] of exactly `count` numbers
    auto numbers = [&](std::string_view key, const json& j, std::size_t count,
                       const std::string& where, const char* shape) {
        if (!j.is_array() || j.size() != count)
            throw keyError(key, fmt::format("{} must be {}", where, shape));
        std::vector<double> v;
        for (const json& e : j) {
            if (!e.is_number()) throw keyError(key, fmt::format("{} must be {}", where, shape));
            v.push_back(e.get<double>());
        }
        return v;
    };
    auto pointList = [&](std::string_view key, const json& j, std::size_t count,
                         const char* shape) {
        if (!j.is_array()) throw keyError(key, fmt::format("must be an array of points {}", shape));
        std::vector<std::vector<double>> out;
        for (std::size_t i = 0; i < j.size(); ++i)
            out.push_back(numbers(key, j[i], count, fmt::format("point {}", i), shape));
        return out;
    };
    // the constructor's checks, reported with the key they concern
    auto check = [&](std::string_view key, auto&& checker) {
        try {
            checker();
        } catch (const std::invalid_argument& e) {
            throw keyError(key, e.what());
        }
    };

    std::vector<ColorPoint> colors = namedColormap("viridis");
    std::vector<OpacityPoint> opacity = kRamp;
    double lo = fieldMin, hi = fieldMax, density = defaultDensity;
    bool haveWindow = false;
    if (densityGiven) *densityGiven = false;
    for (const auto& [key, value] : root.items()) {
        if (key == "colormap") {
            if (value.is_string()) {
                // (a copy: clang 15 cannot capture a structured binding)
                const std::string name = value.get<std::string>();
                check(key, [&] { colors = namedColormap(name); });
            } else if (value.is_array()) {
                colors.clear();
                for (const auto& p : pointList(key, value, 4, "[x, r, g, b]"))
                    colors.push_back({p[0],
                                      {static_cast<float>(p[1]), static_cast<float>(p[2]),
                                       static_cast<float>(p[3])}});
                check(key, [&] { checkColors(colors); });
            } else {
                throw keyError(key, "must be a colour map name or an array of points [x, r, g, b]");
            }
        } else if (key == "opacity") {
            opacity.clear();
            for (const auto& p : pointList(key, value, 2, "[x, opacity]"))
                opacity.push_back({p[0], p[1]});
            check(key, [&] { checkOpacity(opacity); });
        } else if (key == "window") {
            const auto w = numbers(key, value, 2, "the value", "[lo, hi]");
            lo = w[0];
            hi = w[1];
            haveWindow = true;
            check(key, [&] { checkWindow(lo, hi); });
        } else if (key == "density") {
            if (!value.is_number()) throw keyError(key, "must be a number");
            density = value.get<double>();
            check(key, [&] { checkDensity(density); });
            if (densityGiven) *densityGiven = true;
        } else {
            throw fail(
                fmt::format("unknown key \"{}\" (known: colormap, opacity, window, density)", key));
        }
    }
    try {
        return TransferFunction(std::move(colors), std::move(opacity), lo, hi, density);
    } catch (const std::invalid_argument& e) {
        // only the defaults can fail here: the keys were checked above
        throw fail(fmt::format("{} (the defaults: window = the field's range, density {}){}",
                               e.what(), defaultDensity,
                               haveWindow ? "" : "; give \"window\" explicitly"));
    }
}

std::string TransferFunction::json() const {
    // One point per line; fmt's shortest round-trip formatting, so fromJsonFile reads back the
    // same doubles (and, for the float channels, the same floats).
    std::string out = "{\n  \"colormap\": [\n";
    for (std::size_t i = 0; i < colors_.size(); ++i) {
        const ColorPoint& p = colors_[i];
        out += fmt::format("    [{}, {}, {}, {}]{}\n", p.x, p.color.r, p.color.g, p.color.b,
                           i + 1 < colors_.size() ? "," : "");
    }
    out += "  ],\n  \"opacity\": [\n";
    for (std::size_t i = 0; i < opacity_.size(); ++i)
        out += fmt::format("    [{}, {}]{}\n", opacity_[i].x, opacity_[i].opacity,
                           i + 1 < opacity_.size() ? "," : "");
    out +=
        fmt::format("  ],\n  \"window\": [{}, {}],\n  \"density\": {}\n}}\n", lo_, hi_, density_);
    return out;
}

} // namespace tsfsl::render
