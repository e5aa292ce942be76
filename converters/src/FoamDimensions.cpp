#include "tsfsl/converters/FoamDimensions.hpp"

#include <array>
#include <charconv>
#include <vector>

namespace tsfsl {

namespace {

std::string_view trim(std::string_view s) {
    const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
    while (!s.empty() && space(s.front()))
        s.remove_prefix(1);
    while (!s.empty() && space(s.back()))
        s.remove_suffix(1);
    return s;
}

} // namespace

std::string foamDimensionsUnits(std::string_view dimensions) {
    std::string_view s = trim(dimensions);
    if (!s.empty() && s.back() == ';') s = trim(s.substr(0, s.size() - 1));
    if (s.size() < 2 || s.front() != '[' || s.back() != ']') return "";
    s = trim(s.substr(1, s.size() - 2));
    // exponents: numbers separated by blanks (OpenFOAM allows fractions such as 0.5)
    std::vector<std::string_view> words;
    for (std::size_t i = 0; i < s.size();) {
        const std::size_t end = s.find_first_of(" \t\n\r", i);
        const std::string_view w =
            s.substr(i, end == std::string_view::npos ? s.size() - i : end - i);
        if (!w.empty()) words.push_back(w);
        if (end == std::string_view::npos) break;
        i = end + 1;
    }
    std::vector<double> exponents;
    for (const std::string_view w : words) {
        double x = 0;
        const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), x);
        if (ec == std::errc() && end == w.data() + w.size()) exponents.push_back(x);
    }
    if (exponents.empty() && !words.empty()) return std::string(s); // unit names, as written
    if (exponents.size() != words.size() || (exponents.size() != 7 && exponents.size() != 5))
        return "";
    static constexpr std::array<const char*, 7> kBase = {"kg", "m", "s", "K", "mol", "A", "cd"};
    std::string units;
    for (std::size_t i = 0; i < exponents.size(); ++i) {
        if (exponents[i] == 0) continue;
        if (!units.empty()) units += ' ';
        units += kBase[i];
        if (exponents[i] != 1) {
            std::array<char, 32> b{};
            const auto r = std::to_chars(b.data(), b.data() + b.size(), exponents[i]);
            units += '^';
            units.append(b.data(), r.ptr);
        }
    }
    return units.empty() ? "1" : units;
}

} // namespace tsfsl
