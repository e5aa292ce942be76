// How far apart two images are: RMSE, mean and maximum absolute error per channel and over all,
// the PSNR (peak 1) and the pixels that differ by more than 1/255 in some channel. A gray image is
// compared as RGB with three equal channels. For bench/image-diff and tsfsl-view --compare (the
// GPU's image against tsfsl-render's).
#pragma once

#include "tsfsl/render/ImageIO.hpp"

#include <array>
#include <cstddef>
#include <vector>

namespace tsfsl::render {

struct ImageDifference {
    int channels = 1;                                  // 1 if both are gray, else 3
    std::array<double, 3> rmse{}, meanAbs{}, maxAbs{}; // per channel (the first only if gray)
    double rmseAll = 0, meanAbsAll = 0, maxAbsAll = 0;
    double psnrDb = 0; // 20 log10(1 / rmseAll); infinite for equal images
    std::size_t pixels = 0, pixelsDiffering = 0, nonFinite = 0;
    std::vector<float> scaledDiff; // |a - b| * diffScale clamped to [0, 1], `channels` per pixel
};

// Throws std::invalid_argument for images of different sizes or of other than 1 or 3 channels.
[[nodiscard]] ImageDifference compareImages(const FloatImage& a, const FloatImage& b,
                                            double diffScale = 16);

} // namespace tsfsl::render
