// The named colour maps (viridis, inferno, cool-warm, grayscale, jet) as piecewise-linear curves
// over [0, 1], and their evaluation: what tsfsl-render's transfer functions colour samples with
// and what the assets colour surfaces with, so that both show a value in the same colour.
// Colours are the maps' published values, sRGB-encoded, each channel in [0, 1].
#pragma once

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace tsfsl {

struct Rgb {
    float r = 0, g = 0, b = 0;
};

// A control point of a colour curve; x in [0, 1].
struct ColorPoint {
    double x = 0;
    Rgb color;
};

// "viridis", "inferno", "cool-warm", "grayscale", "jet".
[[nodiscard]] std::vector<std::string> colormapNames();

// The named map's control points, sorted by x from 0 to 1. Throws std::invalid_argument naming
// the known maps for an unknown name.
[[nodiscard]] std::vector<ColorPoint> namedColormap(std::string_view name);

// The curve at x, each channel linear between the points around x (equal x make a step: the
// later point wins) and constant before the first and after the last point; `points` sorted by x,
// not empty.
[[nodiscard]] std::array<double, 3> colorAt(std::span<const ColorPoint> points, double x);

} // namespace tsfsl
