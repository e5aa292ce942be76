// A built-in 5 x 7 pixel bitmap font (with one row of descender) for the labels tsfsl-render
// draws into images: the project has no font library among its dependencies, and a colour
// legend needs only short ASCII labels (field names, numbers, units). The glyphs are drawn by
// hand for this project (render/src/BitmapFont.cpp), one per printable ASCII character.
#pragma once

#include <string>
#include <string_view>

namespace tsfsl::render {

struct BitmapFont {
    static constexpr int kGlyphWidth = 5;  // ink columns of a glyph
    static constexpr int kGlyphHeight = 8; // rows: 7 down to the baseline, 1 of descender
    static constexpr int kAdvance = 6;     // glyph width plus one column of spacing

    // Whether pixel (x, y) of character c's glyph is ink; x in [0, kGlyphWidth), y in
    // [0, kGlyphHeight) from the top; false outside. Characters outside printable ASCII
    // (32..126) are drawn as '?'.
    [[nodiscard]] static bool ink(char c, int x, int y);

    // `text` (UTF-8) as the characters that will be drawn: each multi-byte sequence and each
    // control character becomes one '?'.
    [[nodiscard]] static std::string printable(std::string_view text);

    // The width in font pixels of `printableText` drawn on one line: no spacing after the last
    // glyph, 0 for no text.
    [[nodiscard]] static int textWidth(std::string_view printableText) {
        return printableText.empty() ? 0 : static_cast<int>(printableText.size()) * kAdvance - 1;
    }
};

} // namespace tsfsl::render
