// A colour legend drawn into a rendered image: a bar of the colour map from the window's low end
// to its high end, framed, with the field name (and its units where known) above it and the two
// end values as labels, on an opaque panel at one side of the image. Plain data in and out: the
// layout is computed from the image size and the labels alone (so that tsfsl-render can refuse an
// image too small for one before rendering, and record where the bar is), and drawing needs only
// the image, the layout and the colours along the bar. Text uses BitmapFont.
#pragma once

#include "tsfsl/render/ImageIO.hpp"
#include "tsfsl/render/TransferFunction.hpp"

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace tsfsl::render {

enum class LegendPlacement : std::uint8_t { Right, Left, Bottom, Top };

inline constexpr LegendPlacement kLegendPlacements[] = {
    LegendPlacement::Right, LegendPlacement::Left, LegendPlacement::Bottom, LegendPlacement::Top};

// "right", "left", "bottom", "top"; placementFromName is the inverse (nullopt for other names).
[[nodiscard]] std::string_view placementName(LegendPlacement p);
[[nodiscard]] std::optional<LegendPlacement> placementFromName(std::string_view name);

struct LegendSpec {
    std::string title;     // the field (or quantity) shown, e.g. "p" or "thickness"
    std::string units;     // shown as "title [units]"; empty where unknown
    double lo = 0, hi = 1; // the values at the bar's ends
    LegendPlacement placement = LegendPlacement::Right;
};

// A rectangle of pixels [x0, x1) x [y0, y1), row 0 at the top.
struct PixelRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    [[nodiscard]] bool contains(int x, int y) const {
        return x >= x0 && x < x1 && y >= y0 && y < y1;
    }
};

// Where a text goes: its top-left pixel, and the characters drawn (BitmapFont::printable).
struct LegendText {
    int x = 0, y = 0;
    std::string text;
};

struct LegendLayout {
    int scale = 1;        // screen pixels per font pixel
    PixelRect panel;      // everything the legend covers; pixels outside it are left as they are
    PixelRect bar;        // the colour bar itself (its frame lies just outside it)
    bool vertical = true; // Right/Left: lo at the bottom row, hi at the top; else lo at the left
    LegendText title, loLabel, hiLabel;
};

// The tick label of a value: up to 4 significant digits ("0.25", "1.5e+05", "-3").
[[nodiscard]] std::string legendNumber(double v);

// Lays a legend out on a width x height image. The font scale grows with the image (1 below
// 300 pixels in the smaller dimension, 2 from 300, ...); a title too long for the panel is cut
// and ends in "..". Throws std::invalid_argument naming the smallest size that would do when the
// image is too small for the bar and its labels.
[[nodiscard]] LegendLayout layoutLegend(int width, int height, const LegendSpec& spec);

// The colours along the bar: `n` (>= 2) emission colours of `tf`, evenly spaced from tf.lo() to
// tf.hi(), both ends included.
[[nodiscard]] std::vector<Rgb> legendRamp(const TransferFunction& tf, int n = 256);

// Draws the legend into `image` (1 or 3 channels; a 1-channel image takes the mean of each
// colour's channels). The bar's pixel at the lo end has exactly ramp.front(), the one at the hi
// end ramp.back(), and pixels in between interpolate the ramp linearly. The panel is dark with
// white text, or light with black text where `background` is light, so that it stands out
// against the image's background. Throws std::invalid_argument for a layout that does not fit
// the image or fewer than 2 ramp colours.
void drawLegend(FloatImage& image, const LegendLayout& layout, std::span<const Rgb> ramp,
                Rgb background = {0, 0, 0});

} // namespace tsfsl::render
