// The lexing the text importers share (OpenFOAM's FoamTokenizer, Fluent's S-expressions):
// character classes and scanners for numbers on raw pointers into a file held in memory.
//
// Each scanner reads one number starting exactly at p, which must be followed by a character of
// the caller's `delim` class (or the end of the data, e). It returns the position after the
// number, or nullptr for anything else (no digits, too many, a trailing letter); it never reads
// outside [p, e) and allocates nothing, so it is safe on any bytes. Callers that get nullptr word
// the error themselves: they know what was expected and how to name the position.
// Internal to converters/.
#pragma once

#include <array>
#include <cstdint>
#include <fast_float/fast_float.h>
#include <string_view>
#include <system_error>

namespace tsfsl::detail {

// A set of bytes, indexed by the byte's unsigned value.
using CharClass = std::array<bool, 256>;

constexpr CharClass charClass(std::string_view chars, CharClass base = {}) {
    for (char c : chars)
        base[static_cast<unsigned char>(c)] = true;
    return base;
}

// Whitespace as both formats (and C's isspace in the "C" locale) have it.
inline constexpr CharClass kBlank = charClass(" \t\n\r\f\v");

inline bool isIn(const CharClass& cls, char c) {
    return cls[static_cast<unsigned char>(c)];
}

inline const char* skipBlanks(const char* p, const char* e) {
    while (p != e && isIn(kBlank, *p))
        ++p;
    return p;
}

// True if a number may end at p.
inline bool endsNumber(const char* p, const char* e, const CharClass& delim) {
    return p == e || isIn(delim, *p);
}

// The value of each byte as a hexadecimal digit (either case), or -1. A table: Fluent's face
// records are hex numbers, and a lookup is what their scanning costs.
inline constexpr std::array<std::int8_t, 256> kHexDigit = [] {
    std::array<std::int8_t, 256> t{};
    t.fill(-1);
    for (int i = 0; i < 16; ++i) {
        t[static_cast<unsigned char>("0123456789abcdef"[i])] = static_cast<std::int8_t>(i);
        t[static_cast<unsigned char>("0123456789ABCDEF"[i])] = static_cast<std::int8_t>(i);
    }
    return t;
}();

inline int hexDigit(char c) {
    return kHexDigit[static_cast<unsigned char>(c)];
}

// An unsigned decimal of 1..18 digits (so that it cannot overflow).
inline const char* scanUnsigned(const char* p, const char* e, std::uint64_t& v,
                                const CharClass& delim) {
    const char* s = p;
    std::uint64_t acc = 0;
    while (p != e && static_cast<unsigned>(*p - '0') < 10u) {
        acc = acc * 10 + static_cast<unsigned>(*p - '0');
        ++p;
    }
    if (p == s || p - s > 18 || !endsNumber(p, e, delim)) return nullptr;
    v = acc;
    return p;
}

// An unsigned hexadecimal number of 1..16 digits.
inline const char* scanHex(const char* p, const char* e, std::uint64_t& v, const CharClass& delim) {
    const char* s = p;
    std::uint64_t acc = 0;
    for (int d; p != e && (d = hexDigit(*p)) >= 0; ++p)
        acc = acc * 16 + static_cast<unsigned>(d);
    if (p == s || p - s > 16 || !endsNumber(p, e, delim)) return nullptr;
    v = acc;
    return p;
}

// "[-]digits[.digits][e[+-]digits]" with at most 19 digits whose value Clinger's fast path gives
// exactly (mantissa <= 2^53, |power of ten| <= 22): the decimal is converted with one correctly
// rounded IEEE multiplication or division, so the result is the correctly rounded double, as
// fast_float's (which this skips for its generality). Assumes round-to-nearest, the default.
// The bulk of a mesh file is such numbers; anything else gives nullptr (see scanDouble).
inline const char* scanSimpleDouble(const char* p, const char* e, double& out,
                                    const CharClass& delim) {
    static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                        1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                        1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    const bool neg = p != e && *p == '-';
    if (neg) ++p;
    std::uint64_t m = 0;
    int digits = 0, exp10 = 0;
    while (p != e && static_cast<unsigned>(*p - '0') < 10u) {
        m = m * 10 + static_cast<unsigned>(*p - '0');
        ++p, ++digits;
    }
    if (p != e && *p == '.') {
        ++p;
        const char* f = p;
        while (p != e && static_cast<unsigned>(*p - '0') < 10u) {
            m = m * 10 + static_cast<unsigned>(*p - '0');
            ++p;
        }
        exp10 = -static_cast<int>(p - f);
        digits += static_cast<int>(p - f);
    }
    if (digits == 0 || digits > 19) return nullptr; // beyond 19 digits m may have wrapped
    if (p != e && (*p == 'e' || *p == 'E')) {
        ++p;
        const bool eneg = p != e && *p == '-';
        if (p != e && (*p == '-' || *p == '+')) ++p;
        const char* s = p;
        int ev = 0;
        while (p != e && static_cast<unsigned>(*p - '0') < 10u && p - s < 4) {
            ev = ev * 10 + (*p - '0');
            ++p;
        }
        if (p == s) return nullptr;
        exp10 += eneg ? -ev : ev;
    }
    if (!endsNumber(p, e, delim) || m > (std::uint64_t{1} << 53) || exp10 < -22 || exp10 > 22)
        return nullptr;
    double v = static_cast<double>(m);
    v = exp10 < 0 ? v / kPow10[-exp10] : v * kPow10[exp10];
    out = neg ? -v : v;
    return p;
}

// Any floating-point number fast_float reads (also "nan", "inf"), with an optional leading '+'
// (which fast_float, like strtod in C++17 mode, rejects). fast_float 3 (Debian 12) reads a
// magnitude beyond double's (1e999) as infinity.
inline const char* scanDouble(const char* p, const char* e, double& v, const CharClass& delim) {
    if (const char* q = scanSimpleDouble(p, e, v, delim)) [[likely]]
        return q;
    if (p != e && *p == '+') ++p;
    const auto r = fast_float::from_chars(p, e, v);
    if (r.ec != std::errc() || !endsNumber(r.ptr, e, delim)) return nullptr;
    return r.ptr;
}

} // namespace tsfsl::detail
