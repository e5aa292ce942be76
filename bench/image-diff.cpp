// image-diff A B [--diff DIFF.png] [--scale 16]
//
// Compares two images of the same size (PNG or PFM, by extension; a gray image is compared as
// RGB with three equal channels): prints one JSON line with the RMSE, the mean and the maximum
// absolute error per channel (r, g, b) and over all channels, the PSNR (peak 1), and how many
// pixels differ by more than 1/255 in some channel. Values are those of the files: PNG in
// [0, 1]; PFM as stored (tsfsl-render's are in [0, 1]). With --diff, writes |A - B| * scale,
// clamped to [0, 1], as a PNG (the difference insets of the paper's Fig. 8 use scale 16).
#include "tsfsl/render/ImageCompare.hpp"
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
        const tsfsl::render::FloatImage ia = tsfsl::render::readImage(a),
                                        ib = tsfsl::render::readImage(b);
        const tsfsl::render::ImageDifference d = tsfsl::render::compareImages(ia, ib, scale);
        const int channels = d.channels;
        const char* names[3] = {"r", "g", "b"};
        nlohmann::json rmse, meanAbs, maxAbs;
        for (int c = 0; c < channels; ++c) {
            const char* key = channels == 1 ? "gray" : names[c];
            rmse[key] = d.rmse[std::size_t(c)];
            meanAbs[key] = d.meanAbs[std::size_t(c)];
            maxAbs[key] = d.maxAbs[std::size_t(c)];
        }
        rmse["all"] = d.rmseAll;
        meanAbs["all"] = d.meanAbsAll;
        maxAbs["all"] = d.maxAbsAll;
        const std::size_t n = d.pixels;
        const std::vector<float>& diffPixels = d.scaledDiff;

        if (!diff.empty()) tsfsl::render::writePng(diff, ia.width, ia.height, channels, diffPixels);

        nlohmann::json out = {
            {"a", a},
            {"b", b},
            {"width", ia.width},
            {"height", ia.height},
            {"channels", channels},
            {"rmse", rmse},
            {"mean_abs", meanAbs},
            {"max_abs", maxAbs},
            {"psnr_db", d.psnrDb},
            {"pixels", n},
            {"pixels_differing", d.pixelsDiffering}, // some channel differs by more than 1/255
            {"non_finite", d.nonFinite},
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
