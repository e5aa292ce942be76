// The colour legend and its bitmap font: glyphs distinct and inside their cell, UTF-8 taken as
// one character each, layouts inside the image for every placement and size (or refused with the
// size needed), the bar's ends exactly the ramp's ends, text drawn glyph for glyph, nothing
// drawn outside the panel.
#include "tsfsl/render/BitmapFont.hpp"
#include "tsfsl/render/ColorLegend.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <gtest/gtest.h>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace {

using namespace tsfsl::render;

std::vector<bool> glyphBits(char c) {
    std::vector<bool> bits;
    for (int y = 0; y < BitmapFont::kGlyphHeight; ++y)
        for (int x = 0; x < BitmapFont::kGlyphWidth; ++x)
            bits.push_back(BitmapFont::ink(c, x, y));
    return bits;
}

TEST(BitmapFont, EveryPrintableCharacterHasItsOwnGlyph) {
    std::set<std::vector<bool>> seen;
    for (char c = ' '; c <= '~'; ++c) {
        const std::vector<bool> bits = glyphBits(c);
        EXPECT_TRUE(seen.insert(bits).second) << "'" << c << "' looks like another character";
        const long inked = std::count(bits.begin(), bits.end(), true);
        EXPECT_EQ(inked == 0, c == ' ') << "'" << c << "'";
        // nothing outside the cell
        for (int y = -1; y <= BitmapFont::kGlyphHeight; ++y) {
            EXPECT_FALSE(BitmapFont::ink(c, -1, y));
            EXPECT_FALSE(BitmapFont::ink(c, BitmapFont::kGlyphWidth, y));
        }
    }
    // descenders use the last row; capitals and digits stay above it
    EXPECT_TRUE(BitmapFont::ink('g', 1, BitmapFont::kGlyphHeight - 1));
    for (char c : std::string("AZ09[]"))
        for (int x = 0; x < BitmapFont::kGlyphWidth; ++x)
            EXPECT_FALSE(BitmapFont::ink(c, x, BitmapFont::kGlyphHeight - 1)) << c;
    // outside printable ASCII: '?'
    EXPECT_EQ(glyphBits('\t'), glyphBits('?'));
    EXPECT_EQ(glyphBits(static_cast<char>(0xE9)), glyphBits('?'));
}

TEST(BitmapFont, PrintableTakesEachUtf8CharacterAsOne) {
    EXPECT_EQ(BitmapFont::printable("p [Pa]"), "p [Pa]");
    EXPECT_EQ(BitmapFont::printable("\xCF\x81 (rho)"), "? (rho)"); // ρ: 2 bytes
    EXPECT_EQ(BitmapFont::printable("T \xE2\x84\x83"), "T ?");     // ℃: 3 bytes
    EXPECT_EQ(BitmapFont::printable("a\tb\n"), "a?b?");
    EXPECT_EQ(BitmapFont::textWidth(""), 0);
    EXPECT_EQ(BitmapFont::textWidth("x"), BitmapFont::kGlyphWidth);
    EXPECT_EQ(BitmapFont::textWidth("abc"), 3 * BitmapFont::kAdvance - 1);
}

TEST(ColorLegend, PlacementNamesRoundTrip) {
    std::set<std::string_view> names;
    for (LegendPlacement p : kLegendPlacements) {
        EXPECT_EQ(placementFromName(placementName(p)), p);
        names.insert(placementName(p));
    }
    EXPECT_EQ(names, (std::set<std::string_view>{"right", "left", "bottom", "top"}));
    EXPECT_FALSE(placementFromName("Right").has_value());
    EXPECT_FALSE(placementFromName("").has_value());
}

TEST(ColorLegend, NumbersAreShort) {
    EXPECT_EQ(legendNumber(0), "0");
    EXPECT_EQ(legendNumber(-0.0), "0");
    EXPECT_EQ(legendNumber(0.25), "0.25");
    EXPECT_EQ(legendNumber(-3), "-3");
    EXPECT_EQ(legendNumber(1.0 / 3), "0.3333");
    EXPECT_EQ(legendNumber(150000), "1.5e+05");
}

bool inside(const PixelRect& inner, const PixelRect& outer) {
    return inner.x0 >= outer.x0 && inner.y0 >= outer.y0 && inner.x1 <= outer.x1 &&
           inner.y1 <= outer.y1 && inner.x0 < inner.x1 && inner.y0 < inner.y1;
}

PixelRect textBox(const LegendText& t, int scale) {
    return {t.x, t.y, t.x + BitmapFont::textWidth(t.text) * scale,
            t.y + BitmapFont::kGlyphHeight * scale};
}

bool overlap(const PixelRect& a, const PixelRect& b) {
    return a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;
}

// The smallest size a refusal names ("... needs at least W x H pixels").
std::pair<int, int> sizeNamed(const std::string& message) {
    int w = 0, h = 0;
    const auto at = message.find("needs at least ");
    if (at == std::string::npos ||
        std::sscanf(message.c_str() + at, "needs at least %d x %d", &w, &h) != 2)
        ADD_FAILURE() << "no size in: " << message;
    return {w, h};
}

TEST(ColorLegend, LayoutFitsTheImageAtEverySizeAndPlacement) {
    LegendSpec spec;
    spec.title = "pressure";
    spec.units = "Pa";
    spec.lo = -1.25e5, spec.hi = 3.5;
    for (LegendPlacement p : kLegendPlacements)
        for (int w : {20, 50, 90, 160, 299, 300, 641, 1024, 4000})
            for (int h : {15, 40, 70, 120, 300, 768, 3000}) {
                SCOPED_TRACE(std::string(placementName(p)) + " " + std::to_string(w) + "x" +
                             std::to_string(h));
                spec.placement = p;
                LegendLayout l;
                try {
                    l = layoutLegend(w, h, spec);
                } catch (const std::invalid_argument& e) {
                    // refused only when small, naming a size that does take the legend
                    EXPECT_LT(std::min(w, h), 200) << e.what();
                    const auto [needW, needH] = sizeNamed(e.what());
                    EXPECT_TRUE(needW > w || needH > h) << e.what();
                    EXPECT_NO_THROW((void)layoutLegend(needW, needH, spec)) << e.what();
                    continue;
                }
                EXPECT_EQ(l.scale, 1 + std::min(w, h) / 300);
                EXPECT_TRUE(inside(l.panel, {0, 0, w, h}));
                const PixelRect frame{l.bar.x0 - l.scale, l.bar.y0 - l.scale, l.bar.x1 + l.scale,
                                      l.bar.y1 + l.scale};
                EXPECT_TRUE(inside(frame, l.panel));
                for (const LegendText* t : {&l.title, &l.loLabel, &l.hiLabel}) {
                    EXPECT_TRUE(inside(textBox(*t, l.scale), l.panel)) << t->text;
                    EXPECT_FALSE(overlap(textBox(*t, l.scale), frame)) << t->text;
                }
                EXPECT_FALSE(overlap(textBox(l.loLabel, l.scale), textBox(l.hiLabel, l.scale)));
                EXPECT_EQ(l.loLabel.text, "-1.25e+05");
                EXPECT_EQ(l.hiLabel.text, "3.5");
                EXPECT_EQ(l.vertical, p == LegendPlacement::Right || p == LegendPlacement::Left);
                // at the side asked for (no farther from it than from the opposite side), and
                // centred along it
                const int left = l.panel.x0, right = w - l.panel.x1;
                const int top = l.panel.y0, bottom = h - l.panel.y1;
                switch (p) {
                case LegendPlacement::Right:
                    EXPECT_LE(right, left);
                    break;
                case LegendPlacement::Left:
                    EXPECT_LE(left, right);
                    break;
                case LegendPlacement::Bottom:
                    EXPECT_LE(bottom, top);
                    break;
                case LegendPlacement::Top:
                    EXPECT_LE(top, bottom);
                    break;
                }
                EXPECT_LE(l.vertical ? std::abs(top - bottom) : std::abs(left - right), 1);
                // the bar runs along the side: longer than it is thick
                const int along = l.vertical ? l.bar.y1 - l.bar.y0 : l.bar.x1 - l.bar.x0;
                const int across = l.vertical ? l.bar.x1 - l.bar.x0 : l.bar.y1 - l.bar.y0;
                EXPECT_GT(along, across);
            }
}

TEST(ColorLegend, LongTitleIsCutTooSmallImageIsRefused) {
    LegendSpec spec;
    spec.title = std::string(200, 'x');
    const LegendLayout l = layoutLegend(400, 300, spec);
    ASSERT_GE(l.title.text.size(), 3u);
    EXPECT_EQ(l.title.text.substr(l.title.text.size() - 2), "..");
    EXPECT_LE(textBox(l.title, l.scale).x1, l.panel.x1);
    EXPECT_THROW((void)layoutLegend(20, 15, LegendSpec{}), std::invalid_argument);
    spec.placement = LegendPlacement::Bottom;
    EXPECT_THROW((void)layoutLegend(20, 200, spec), std::invalid_argument);
}

TEST(ColorLegend, DrawsTheRampTextAndNothingOutsideThePanel) {
    const TransferFunction tf = TransferFunction::fromColormap("jet", -2, 7, 1);
    const std::vector<Rgb> ramp = legendRamp(tf, 64);
    ASSERT_EQ(ramp.size(), 64u);
    EXPECT_EQ(ramp.front().r, tf(-2).color.r);
    EXPECT_EQ(ramp.back().b, tf(7).color.b);
    for (LegendPlacement p : {LegendPlacement::Right, LegendPlacement::Bottom}) {
        LegendSpec spec;
        spec.title = "T";
        spec.units = "K";
        spec.lo = tf.lo(), spec.hi = tf.hi();
        spec.placement = p;
        FloatImage img{320, 240, 3, std::vector<float>(320 * 240 * 3, 0.5f)};
        const LegendLayout l = layoutLegend(img.width, img.height, spec);
        drawLegend(img, l, ramp, Rgb{0, 0, 0});
        auto at = [&](int x, int y) {
            const std::size_t i = 3 * (static_cast<std::size_t>(y) * 320 + x);
            return Rgb{img.pixels[i], img.pixels[i + 1], img.pixels[i + 2]};
        };
        auto same = [](Rgb a, Rgb b) { return a.r == b.r && a.g == b.g && a.b == b.b; };
        for (int y = 0; y < img.height; ++y)
            for (int x = 0; x < img.width; ++x)
                if (!l.panel.contains(x, y)) {
                    ASSERT_TRUE(same(at(x, y), {0.5f, 0.5f, 0.5f})) << x << "," << y;
                }
        const PixelRect& b = l.bar;
        // exactly the ramp's ends
        const Rgb lo = l.vertical ? at(b.x0, b.y1 - 1) : at(b.x0, b.y0);
        const Rgb hi = l.vertical ? at(b.x1 - 1, b.y0) : at(b.x1 - 1, b.y1 - 1);
        EXPECT_TRUE(same(lo, ramp.front()));
        EXPECT_TRUE(same(hi, ramp.back()));
        // in between, the ramp interpolated linearly: pixel i of n at ramp position 63 i / (n - 1)
        const int n = l.vertical ? b.y1 - b.y0 : b.x1 - b.x0;
        for (int i = 0; i < n; ++i) {
            const double u = 63.0 * i / (n - 1);
            const int k = std::min(static_cast<int>(u), 62);
            const auto f = static_cast<float>(u - k);
            const Rgb& a = ramp[static_cast<std::size_t>(k)];
            const Rgb& c = ramp[static_cast<std::size_t>(k + 1)];
            const Rgb got = l.vertical ? at(b.x0, b.y1 - 1 - i) : at(b.x0 + i, b.y0);
            EXPECT_NEAR(got.r, a.r + f * (c.r - a.r), 1e-5) << i;
            EXPECT_NEAR(got.g, a.g + f * (c.g - a.g), 1e-5) << i;
            EXPECT_NEAR(got.b, a.b + f * (c.b - a.b), 1e-5) << i;
        }
        // the title's glyphs, pixel for pixel: ink white on the dark panel
        const Rgb ink{1, 1, 1}, paper{0.08f, 0.08f, 0.08f};
        ASSERT_EQ(l.title.text, "T [K]");
        for (std::size_t k = 0; k < l.title.text.size(); ++k)
            for (int gy = 0; gy < BitmapFont::kGlyphHeight; ++gy)
                for (int gx = 0; gx < BitmapFont::kAdvance; ++gx) {
                    const int x =
                        l.title.x + (static_cast<int>(k) * BitmapFont::kAdvance + gx) * l.scale;
                    const int y = l.title.y + gy * l.scale;
                    const bool on = BitmapFont::ink(l.title.text[k], gx, gy);
                    ASSERT_TRUE(same(at(x, y), on ? ink : paper))
                        << l.title.text[k] << " " << gx << "," << gy;
                }
    }
    // a light background: a light panel with black ink
    FloatImage gray{200, 150, 1, std::vector<float>(200 * 150, 1.0f)};
    LegendSpec spec;
    spec.title = "cells";
    const LegendLayout l = layoutLegend(gray.width, gray.height, spec);
    drawLegend(gray, l, std::vector<Rgb>{{0, 0, 0}, {1, 1, 1}}, Rgb{1, 1, 1});
    auto g = [&](int x, int y) { return gray.pixels[static_cast<std::size_t>(y) * 200 + x]; };
    EXPECT_EQ(g(l.bar.x0, l.bar.y1 - 1), 0.0f);
    EXPECT_EQ(g(l.bar.x0, l.bar.y0), 1.0f);
    EXPECT_FLOAT_EQ(g(l.panel.x0, l.panel.y0), 0.92f);
    EXPECT_EQ(g(l.bar.x0 - 1, l.bar.y0), 0.0f); // the frame, in ink
    EXPECT_THROW(drawLegend(gray, l, std::vector<Rgb>{{0, 0, 0}}), std::invalid_argument);
    FloatImage small{10, 10, 1, std::vector<float>(100, 0.0f)};
    EXPECT_THROW(drawLegend(small, l, std::vector<Rgb>{{0, 0, 0}, {1, 1, 1}}),
                 std::invalid_argument);
}

} // namespace
