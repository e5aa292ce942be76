// image-diff A B [--diff DIFF.png] [--scale 16]
//
// Compares two images of the same size (PNG or PFM, by extension; a gray image is compared as
// RGB with three equal channels): prints one JSON line with the RMSE, the mean and the maximum
// absolute error per channel (r, g, b) and over all channels, the PSNR (peak 1), and how many
// pixels differ by more than 1/255 in some channel. Values are those of the files: PNG in
// [0, 1]; PFM as stored (tsfsl-render's are in [0, 1]). With --diff, writes |A - B| * scale,
// clamped to [0, 1], as a PNG (the difference insets of the paper's Fig. 8 use scale 16).
#include "tsfsl/render/ImageIO.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fmt/core.h>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace {

using tsfsl::render::FloatImage;

FloatImage readImage(const std::filesystem::path& file) {
    std::string ext = file.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    return ext == ".pfm" ? tsfsl::render::readPfm(file) : tsfsl::render::readPng(file);
}

// Channel c (0..2) of pixel i; a gray image gives its one channel for all three.
float channel(const FloatImage& im, std::size_t i, int c) {
    return im.pixels[i * im.channels + (im.channels == 3 ? c : 0)];
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"Compare two images of the same size (PNG or PFM): RMSE and maximum error as "
                 "JSON, and an amplified difference image."};
    std::string a, b, diff;
    double scale = 16;
    app.add_option("A", a, "first image (.png or .pfm)")->required();
    app.add_option("B", b, "second image (.png or .pfm)")->required();
    app.add_option("--diff", diff, "write |A - B| * scale, clamped, as PNG");
    app.add_option("--scale", scale, "amplification of the difference image")
        ->check(CLI::PositiveNumber);
    CLI11_PARSE(app, argc, argv);

    try {
        const FloatImage ia = readImage(a), ib = readImage(b);
        if (ia.width != ib.width || ia.height != ib.height)
            throw std::runtime_error(fmt::format("sizes differ: {} is {}x{}, {} is {}x{}", a,
                                                 ia.width, ia.height, b, ib.width, ib.height));
        for (const FloatImage* im : {&ia, &ib})
            if ((im->channels != 1 && im->channels != 3) ||
                im->pixels.size() != static_cast<std::size_t>(im->width) * im->height *
                                         static_cast<std::size_t>(im->channels))
                throw std::runtime_error("unsupported image layout (need 1 or 3 channels)");
        const int channels = ia.channels == 1 && ib.channels == 1 ? 1 : 3;
        const std::size_t n = static_cast<std::size_t>(ia.width) * ia.height;

        std::array<double, 3> sq{}, abs{}, mx{};
        std::size_t differing = 0, nonFinite = 0;
        std::vector<float> d(n * channels);
        for (std::size_t i = 0; i < n; ++i) {
            bool differs = false;
            for (int c = 0; c < channels; ++c) {
                const double e = std::fabs(double(channel(ia, i, c)) - channel(ib, i, c));
                if (!std::isfinite(e)) {
                    ++nonFinite;
                    d[i * channels + c] = 1;
                    continue;
                }
                sq[c] += e * e;
                abs[c] += e;
                mx[c] = std::max(mx[c], e);
                differs = differs || e > 1.0 / 255;
                d[i * channels + c] = static_cast<float>(std::min(1.0, e * scale));
            }
            differing += differs;
        }

        const char* names[3] = {"r", "g", "b"};
        nlohmann::json rmse, meanAbs, maxAbs;
        double sqAll = 0, absAll = 0, mxAll = 0;
        for (int c = 0; c < channels; ++c) {
            const char* key = channels == 1 ? "gray" : names[c];
            rmse[key] = std::sqrt(sq[c] / double(n));
            meanAbs[key] = abs[c] / double(n);
            maxAbs[key] = mx[c];
            sqAll += sq[c];
            absAll += abs[c];
            mxAll = std::max(mxAll, mx[c]);
        }
        const double rmseAll = std::sqrt(sqAll / (double(n) * channels));
        rmse["all"] = rmseAll;
        meanAbs["all"] = absAll / (double(n) * channels);
        maxAbs["all"] = mxAll;

        if (!diff.empty()) tsfsl::render::writePng(diff, ia.width, ia.height, channels, d);

        nlohmann::json out = {
            {"a", a},
            {"b", b},
            {"width", ia.width},
            {"height", ia.height},
            {"channels", channels},
            {"rmse", rmse},
            {"mean_abs", meanAbs},
            {"max_abs", maxAbs},
            {"psnr_db",
             rmseAll > 0 ? 20 * std::log10(1 / rmseAll) : std::numeric_limits<double>::infinity()},
            {"pixels", n},
            {"pixels_differing", differing}, // some channel differs by more than 1/255
            {"non_finite", nonFinite},
        };
        if (!diff.empty()) {
            out["diff"] = diff;
            out["diff_scale"] = scale;
        }
        fmt::print("{}\n", out.dump());
    } catch (const std::exception& e) {
        fmt::print(stderr, "image-diff: {}\n", e.what());
        return 1;
    }
    return 0;
}
