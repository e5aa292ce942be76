// The transfer function of tsfsl-render: scalar -> (emission colour, extinction coefficient).
// A colour map over a window [lo, hi] of the field (values outside take the end colours) and an
// opacity curve over the same window, scaled by a density: sigma(s) = density * opacity(s), in
// 1 / (world length). The default opacity curve is a linear ramp from 0 at lo to 1 at hi (the
// hybrid paper's windowing, §4). Lookups go through a table of kTableSize entries over the window
// (linear interpolation between entries), so evaluation costs the same for every definition.
#pragma once

#include "tsfsl/math/ColorMaps.hpp"

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace tsfsl::render {

// The colour maps and their curves are math's (tsfsl/math/ColorMaps.hpp), shared with the assets.
using tsfsl::colormapNames;
using tsfsl::ColorPoint;
using tsfsl::Rgb;

struct TransferSample {
    Rgb color;        // emitted colour, each channel in [0, 1]
    double sigma = 0; // extinction coefficient, >= 0
};

// A control point of the opacity curve; x in [0, 1] over the window (colour points likewise).
struct OpacityPoint {
    double x = 0;
    double opacity = 0; // [0, 1], multiplies the density
};

class TransferFunction {
public:
    static constexpr int kTableSize = 1024;

    // Points must be sorted by x (equal x make a step); the curves are constant before the
    // first and after the last point. Throws std::invalid_argument for lo >= hi, non-finite
    // values, density < 0, points not sorted by x, x, a colour channel or an opacity outside
    // [0, 1], or fewer than 2 points of either kind.
    TransferFunction(std::vector<ColorPoint> colors, std::vector<OpacityPoint> opacity, double lo,
                     double hi, double density);

    // A named colour map (see colormapNames) with the linear opacity ramp.
    // Throws std::invalid_argument naming the known maps for an unknown name.
    static TransferFunction fromColormap(std::string_view name, double lo, double hi,
                                         double density);

    // A JSON file (docs/rendering.md): {"colormap": NAME | [[x, r, g, b], ...],
    //  "opacity": [[x, a], ...], "window": [lo, hi], "density": D}; every key optional, the
    // defaults being viridis, the ramp, [fieldMin, fieldMax] and defaultDensity. Throws
    // std::runtime_error naming the file and what is wrong: the byte offset of a JSON syntax
    // error; the key of an unknown, duplicated, mistyped or out-of-range entry; a default window
    // that is empty (fieldMin >= fieldMax: give "window"). With `densityGiven`, says whether the
    // file gives "density" (else defaultDensity was taken).
    static TransferFunction fromJsonFile(const std::filesystem::path& file, double fieldMin,
                                         double fieldMax, double defaultDensity,
                                         bool* densityGiven = nullptr);
    // The same JSON form from text (a scene file's "transfer_function"): the same checks and
    // messages, prefixed by `source` where fromJsonFile's are prefixed by the file name.
    static TransferFunction fromJsonText(std::string_view text, const std::string& source,
                                         double fieldMin, double fieldMax, double defaultDensity,
                                         bool* densityGiven = nullptr);

    // No allocation, no branch beyond the clamp: s below lo (or NaN) takes the value at lo, s
    // above hi the value at hi.
    [[nodiscard]] TransferSample operator()(double s) const;

    [[nodiscard]] double lo() const { return lo_; }
    [[nodiscard]] double hi() const { return hi_; }
    [[nodiscard]] double density() const { return density_; }
    // The table operator() interpolates (kTableSize entries of r, g, b, opacity over the
    // window) and its entries per field unit: for renderers that look the function up elsewhere
    // (the GL viewer's shaders).
    [[nodiscard]] const std::vector<std::array<float, 4>>& table() const { return table_; }
    [[nodiscard]] double tableScale() const { return scale_; }
    [[nodiscard]] const std::vector<ColorPoint>& colors() const { return colors_; }
    [[nodiscard]] const std::vector<OpacityPoint>& opacity() const { return opacity_; }
    // The definition as JSON text in the fromJsonFile form (for OUT.json and for peers): the
    // colour map as its points, every key given; fromJsonFile reads back exactly this function.
    [[nodiscard]] std::string json() const;

private:
    std::vector<ColorPoint> colors_;
    std::vector<OpacityPoint> opacity_;
    double lo_, hi_, density_;
    double scale_ = 0; // (kTableSize - 1) / (hi - lo): the table index per field unit
    std::vector<std::array<float, 4>> table_; // r, g, b, opacity
};

} // namespace tsfsl::render
