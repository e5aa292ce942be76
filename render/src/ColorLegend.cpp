// The colour legend: layout in font pixels scaled to the image, then a panel, a framed bar and
// three labels drawn over the image. All sizes are multiples of the font scale s so that the
// legend looks the same at every resolution.
#include "tsfsl/render/ColorLegend.hpp"

#include "tsfsl/render/BitmapFont.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/core.h>
#include <stdexcept>

namespace tsfsl::render {

std::string_view placementName(LegendPlacement p) {
    switch (p) {
    case LegendPlacement::Right:
        return "right";
    case LegendPlacement::Left:
        return "left";
    case LegendPlacement::Bottom:
        return "bottom";
    case LegendPlacement::Top:
        return "top";
    }
    return "?";
}

std::optional<LegendPlacement> placementFromName(std::string_view name) {
    for (LegendPlacement p : kLegendPlacements)
        if (placementName(p) == name) return p;
    return std::nullopt;
}

std::string legendNumber(double v) {
    if (v == 0) return "0"; // not "-0"
    return fmt::format("{:.4g}", v);
}

namespace {

// The parts of the legend, in font pixels (times the scale).
struct Metrics {
    int s, margin, pad, gap, frame, barThickness, textHeight;
    explicit Metrics(int scale)
        : s(scale), margin(2 * scale), pad(3 * scale), gap(2 * scale), frame(scale),
          barThickness(8 * scale), textHeight(BitmapFont::kGlyphHeight * scale) {}
    [[nodiscard]] int width(const std::string& printableText) const {
        return BitmapFont::textWidth(printableText) * s;
    }
};

// The title cut to at most maxWidth pixels, ending in ".." where it was cut.
std::string fitTitle(std::string title, int maxWidth, const Metrics& m) {
    if (m.width(title) <= maxWidth) return title;
    while (!title.empty() && m.width(title + "..") > maxWidth)
        title.pop_back();
    return title.empty() ? std::string() : title + "..";
}

[[noreturn]] void tooSmall(int width, int height, const LegendSpec& spec, int needW, int needH) {
    throw std::invalid_argument(
        fmt::format("the image ({} x {}) is too small for a legend at the {}: it needs at least "
                    "{} x {} pixels",
                    width, height, placementName(spec.placement), std::max(width, needW),
                    std::max(height, needH)));
}

} // namespace

LegendLayout layoutLegend(int width, int height, const LegendSpec& spec) {
    if (width < 1 || height < 1)
        throw std::invalid_argument(fmt::format("no legend on a {} x {} image", width, height));
    LegendLayout out;
    out.scale = 1 + std::min(width, height) / 300;
    const Metrics m(out.scale);
    out.vertical =
        spec.placement == LegendPlacement::Right || spec.placement == LegendPlacement::Left;
    out.loLabel.text = BitmapFont::printable(legendNumber(spec.lo));
    out.hiLabel.text = BitmapFont::printable(legendNumber(spec.hi));
    const std::string title = BitmapFont::printable(
        spec.units.empty() ? spec.title : spec.title + " [" + spec.units + "]");
    const int loW = m.width(out.loLabel.text), hiW = m.width(out.hiLabel.text);
    const int maxContentW = width - 2 * m.margin - 2 * m.pad;
    // what sits above the bar (title) and around it (frame), the same for both orientations
    const int titleBlock = m.textHeight + m.gap;

    if (out.vertical) {
        // bar, frame, then the labels to its right; the two labels must not overlap
        const int barBlockW = 2 * m.frame + m.barThickness + m.gap + std::max(loW, hiW);
        const int minBar = 2 * m.textHeight + m.gap;
        const int fixedH = 2 * m.pad + titleBlock + 2 * m.frame;
        const int barLen = std::max(minBar, std::min(height / 2, height - 2 * m.margin - fixedH));
        if (barBlockW > maxContentW || fixedH + barLen > height - 2 * m.margin)
            tooSmall(width, height, spec, barBlockW + 2 * m.pad + 2 * m.margin,
                     fixedH + minBar + 2 * m.margin);
        out.title.text = fitTitle(title, maxContentW, m);
        const int contentW = std::max(barBlockW, m.width(out.title.text));
        const int panelW = contentW + 2 * m.pad, panelH = fixedH + barLen;
        out.panel.x0 =
            spec.placement == LegendPlacement::Right ? width - m.margin - panelW : m.margin;
        out.panel.y0 = (height - panelH) / 2;
        out.panel.x1 = out.panel.x0 + panelW;
        out.panel.y1 = out.panel.y0 + panelH;
        out.title.x = out.panel.x0 + m.pad;
        out.title.y = out.panel.y0 + m.pad;
        out.bar.x0 = out.panel.x0 + m.pad + m.frame;
        out.bar.y0 = out.title.y + titleBlock + m.frame;
        out.bar.x1 = out.bar.x0 + m.barThickness;
        out.bar.y1 = out.bar.y0 + barLen;
        // hi level with the bar's top, lo with its bottom (the glyphs' baseline on its last row)
        out.hiLabel.x = out.loLabel.x = out.bar.x1 + m.frame + m.gap;
        out.hiLabel.y = out.bar.y0;
        out.loLabel.y = out.bar.y1 - (BitmapFont::kGlyphHeight - 1) * m.s;
    } else {
        // the bar with the labels under its ends
        const int minBar = loW + hiW + 2 * m.gap;
        const int fixedW = 2 * m.frame;
        const int barLen = std::max(minBar, std::min(width / 2, maxContentW - fixedW));
        const int panelH =
            2 * m.pad + titleBlock + 2 * m.frame + m.barThickness + m.gap + m.textHeight;
        if (fixedW + barLen > maxContentW || panelH > height - 2 * m.margin)
            tooSmall(width, height, spec, fixedW + minBar + 2 * m.pad + 2 * m.margin,
                     panelH + 2 * m.margin);
        out.title.text = fitTitle(title, maxContentW, m);
        const int contentW = std::max(fixedW + barLen, m.width(out.title.text));
        const int panelW = contentW + 2 * m.pad;
        out.panel.x0 = (width - panelW) / 2;
        out.panel.y0 =
            spec.placement == LegendPlacement::Bottom ? height - m.margin - panelH : m.margin;
        out.panel.x1 = out.panel.x0 + panelW;
        out.panel.y1 = out.panel.y0 + panelH;
        out.title.x = out.panel.x0 + m.pad;
        out.title.y = out.panel.y0 + m.pad;
        out.bar.x0 = out.panel.x0 + m.pad + m.frame + (contentW - fixedW - barLen) / 2;
        out.bar.y0 = out.title.y + titleBlock + m.frame;
        out.bar.x1 = out.bar.x0 + barLen;
        out.bar.y1 = out.bar.y0 + m.barThickness;
        out.loLabel.x = out.bar.x0;
        out.hiLabel.x = out.bar.x1 - hiW;
        out.loLabel.y = out.hiLabel.y = out.bar.y1 + m.frame + m.gap;
    }
    return out;
}

std::vector<Rgb> legendRamp(const TransferFunction& tf, int n) {
    if (n < 2) throw std::invalid_argument("a legend ramp needs at least 2 colours");
    std::vector<Rgb> ramp(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
        // the last sample exactly at hi (not lo + (hi - lo) * 1, which may round below it)
        const double v = i == n - 1 ? tf.hi() : tf.lo() + (tf.hi() - tf.lo()) * i / (n - 1);
        ramp[static_cast<std::size_t>(i)] = tf(v).color;
    }
    return ramp;
}

namespace {

class Canvas {
public:
    explicit Canvas(FloatImage& image) : image_(image) {}
    void set(int x, int y, Rgb c) {
        if (x < 0 || y < 0 || x >= image_.width || y >= image_.height) return;
        const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(image_.width) +
                              static_cast<std::size_t>(x);
        if (image_.channels == 3) {
            image_.pixels[3 * i] = c.r, image_.pixels[3 * i + 1] = c.g,
                              image_.pixels[3 * i + 2] = c.b;
        } else {
            image_.pixels[i] = (c.r + c.g + c.b) / 3.0f;
        }
    }
    void fill(const PixelRect& r, Rgb c) {
        for (int y = r.y0; y < r.y1; ++y)
            for (int x = r.x0; x < r.x1; ++x)
                set(x, y, c);
    }
    void text(const LegendText& t, int scale, Rgb c) {
        for (std::size_t k = 0; k < t.text.size(); ++k)
            for (int gy = 0; gy < BitmapFont::kGlyphHeight; ++gy)
                for (int gx = 0; gx < BitmapFont::kGlyphWidth; ++gx)
                    if (BitmapFont::ink(t.text[k], gx, gy)) {
                        const int x0 =
                            t.x + (static_cast<int>(k) * BitmapFont::kAdvance + gx) * scale;
                        fill({x0, t.y + gy * scale, x0 + scale, t.y + (gy + 1) * scale}, c);
                    }
    }

private:
    FloatImage& image_;
};

// (1 - f) a + f b: exactly a at f = 0 and exactly b at f = 1
Rgb lerp(Rgb a, Rgb b, float f) {
    const float g = 1 - f;
    return {g * a.r + f * b.r, g * a.g + f * b.g, g * a.b + f * b.b};
}

} // namespace

void drawLegend(FloatImage& image, const LegendLayout& layout, std::span<const Rgb> ramp,
                Rgb background) {
    if (ramp.size() < 2) throw std::invalid_argument("a legend ramp needs at least 2 colours");
    const PixelRect& p = layout.panel;
    if (p.x0 < 0 || p.y0 < 0 || p.x1 > image.width || p.y1 > image.height || p.x0 >= p.x1 ||
        p.y0 >= p.y1)
        throw std::invalid_argument(
            fmt::format("the legend's panel [{}, {}) x [{}, {}) does not fit the {} x {} image",
                        p.x0, p.x1, p.y0, p.y1, image.width, image.height));
    if (image.channels != 1 && image.channels != 3)
        throw std::invalid_argument("a legend is drawn into a 1- or 3-channel image");
    const double luminance = 0.2126 * background.r + 0.7152 * background.g + 0.0722 * background.b;
    const bool light = luminance > 0.5;
    const Rgb paper = light ? Rgb{0.92f, 0.92f, 0.92f} : Rgb{0.08f, 0.08f, 0.08f};
    const Rgb ink = light ? Rgb{0, 0, 0} : Rgb{1, 1, 1};
    Canvas canvas(image);
    canvas.fill(p, paper);
    const int f = layout.scale; // the frame, just outside the bar
    const PixelRect& b = layout.bar;
    canvas.fill({b.x0 - f, b.y0 - f, b.x1 + f, b.y1 + f}, ink);
    const int length = layout.vertical ? b.y1 - b.y0 : b.x1 - b.x0;
    const auto last = static_cast<double>(ramp.size() - 1);
    for (int i = 0; i < length; ++i) {
        // i = 0 is the lo end: exactly ramp.front(); i = length - 1 exactly ramp.back()
        const double u = length > 1 ? last * i / (length - 1) : 0.0;
        const auto k = std::min(static_cast<std::size_t>(u), ramp.size() - 2);
        const Rgb c = lerp(ramp[k], ramp[k + 1], static_cast<float>(u - static_cast<double>(k)));
        if (layout.vertical)
            canvas.fill({b.x0, b.y1 - 1 - i, b.x1, b.y1 - i}, c);
        else
            canvas.fill({b.x0 + i, b.y0, b.x0 + i + 1, b.y1}, c);
    }
    canvas.text(layout.title, layout.scale, ink);
    canvas.text(layout.loLabel, layout.scale, ink);
    canvas.text(layout.hiLabel, layout.scale, ink);
}

} // namespace tsfsl::render
