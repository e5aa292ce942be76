#include "tsfsl/render/ImageCompare.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace tsfsl::render {

namespace {
// Channel c (0..2) of pixel i; a gray image gives its one channel for all three.
float channel(const FloatImage& im, std::size_t i, int c) {
    return im.pixels[i * std::size_t(im.channels) + std::size_t(im.channels == 3 ? c : 0)];
}
} // namespace

ImageDifference compareImages(const FloatImage& a, const FloatImage& b, double diffScale) {
    if (a.width != b.width || a.height != b.height)
        throw std::invalid_argument("the images' sizes differ: " + std::to_string(a.width) + "x" +
                                    std::to_string(a.height) + " and " + std::to_string(b.width) +
                                    "x" + std::to_string(b.height));
    for (const FloatImage* im : {&a, &b})
        if ((im->channels != 1 && im->channels != 3) ||
            im->pixels.size() !=
                std::size_t(im->width) * std::size_t(im->height) * std::size_t(im->channels))
            throw std::invalid_argument("unsupported image layout (need 1 or 3 channels)");
    ImageDifference d;
    d.channels = a.channels == 1 && b.channels == 1 ? 1 : 3;
    const std::size_t n = std::size_t(a.width) * std::size_t(a.height);
    d.pixels = n;
    d.scaledDiff.resize(n * std::size_t(d.channels));
    std::array<double, 3> sq{}, abs{};
    for (std::size_t i = 0; i < n; ++i) {
        bool differs = false;
        for (int c = 0; c < d.channels; ++c) {
            float& out = d.scaledDiff[i * std::size_t(d.channels) + std::size_t(c)];
            const double e = std::fabs(double(channel(a, i, c)) - channel(b, i, c));
            if (!std::isfinite(e)) {
                ++d.nonFinite;
                out = 1;
                continue;
            }
            sq[std::size_t(c)] += e * e;
            abs[std::size_t(c)] += e;
            d.maxAbs[std::size_t(c)] = std::max(d.maxAbs[std::size_t(c)], e);
            differs = differs || e > 1.0 / 255;
            out = static_cast<float>(std::min(1.0, e * diffScale));
        }
        d.pixelsDiffering += differs;
    }
    double sqAll = 0, absAll = 0;
    for (std::size_t c = 0; c < std::size_t(d.channels); ++c) {
        d.rmse[c] = std::sqrt(sq[c] / double(n));
        d.meanAbs[c] = abs[c] / double(n);
        sqAll += sq[c], absAll += abs[c];
        d.maxAbsAll = std::max(d.maxAbsAll, d.maxAbs[c]);
    }
    d.rmseAll = std::sqrt(sqAll / (double(n) * d.channels));
    d.meanAbsAll = absAll / (double(n) * d.channels);
    d.psnrDb =
        d.rmseAll > 0 ? 20 * std::log10(1 / d.rmseAll) : std::numeric_limits<double>::infinity();
    return d;
}

} // namespace tsfsl::render
