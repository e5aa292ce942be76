// Two images of one scene agree to a PSNR (tools.parallel: the sort-last render against the
// serial one): test_image_match A B MIN_PSNR_DB A.json B.json. The renders' JSON must agree on
// the scale of a thickness or cell image (scale.max, the PNG's white), to 1e-6.
#include "tsfsl/render/ImageCompare.hpp"
#include "tsfsl/render/ImageIO.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <string>

namespace {

std::string gA, gB, gJsonA, gJsonB;
double gMinPsnr = 60;

TEST(ImageMatch, Psnr) {
    const tsfsl::render::FloatImage a = tsfsl::render::readImage(gA);
    const tsfsl::render::FloatImage b = tsfsl::render::readImage(gB);
    const tsfsl::render::ImageDifference d = tsfsl::render::compareImages(a, b);
    std::printf("%s against %s: PSNR %.2f dB, max |difference| %.3g, %zu of %zu pixels differ "
                "by more than 1/255\n",
                gA.c_str(), gB.c_str(), d.psnrDb, d.maxAbsAll, d.pixelsDiffering, d.pixels);
    EXPECT_GE(d.psnrDb, gMinPsnr);
    EXPECT_EQ(d.nonFinite, 0u);
    // (an empty image would match anything)
    double sum = 0;
    for (const float v : a.pixels)
        sum += v;
    EXPECT_GT(sum, 0) << "the image is black";
}

TEST(ImageMatch, Scale) {
    std::ifstream ia(gJsonA), ib(gJsonB);
    const nlohmann::json a = nlohmann::json::parse(ia), b = nlohmann::json::parse(ib);
    const nlohmann::json none;
    if (a.value("scale", none).is_null()) { // (colour images have no scale)
        EXPECT_TRUE(b.value("scale", none).is_null());
        return;
    }
    const double sa = a.at("scale").at("max").get<double>();
    const double sb = b.at("scale").at("max").get<double>();
    EXPECT_NEAR(sa, sb, 1e-6 * std::abs(sa));
}

} // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    if (argc != 6) {
        std::fprintf(stderr, "usage: test_image_match A B MIN_PSNR_DB A.json B.json\n");
        return 2;
    }
    gA = argv[1], gB = argv[2], gMinPsnr = std::stod(argv[3]);
    gJsonA = argv[4], gJsonB = argv[5];
    return RUN_ALL_TESTS();
}
