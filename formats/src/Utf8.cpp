// Strict UTF-8 after RFC 3629 (Table 3-7 of the Unicode standard: the well-formed byte sequences).
#include "Utf8.hpp"

namespace tsfsl::format::detail {

bool isValidUtf8(std::string_view s, std::size_t* bad) {
    const auto* p = reinterpret_cast<const unsigned char*>(s.data());
    const std::size_t n = s.size();
    std::size_t i = 0;
    auto fail = [&] {
        if (bad) *bad = i;
        return false;
    };
    while (i < n) {
        const unsigned c = p[i];
        if (c < 0x80) {
            ++i;
            continue;
        }
        std::size_t len;
        unsigned lo = 0x80, hi = 0xBF; // the allowed range of the second byte
        if (c >= 0xC2 && c <= 0xDF) {
            len = 2;
        } else if (c >= 0xE0 && c <= 0xEF) {
            len = 3;
            if (c == 0xE0) lo = 0xA0; // no overlong forms
            if (c == 0xED) hi = 0x9F; // no surrogates
        } else if (c >= 0xF0 && c <= 0xF4) {
            len = 4;
            if (c == 0xF0) lo = 0x90; // no overlong forms
            if (c == 0xF4) hi = 0x8F; // nothing above U+10FFFF
        } else {
            return fail();
        }
        if (n - i < len) return fail();
        if (p[i + 1] < lo || p[i + 1] > hi) return fail();
        for (std::size_t k = 2; k < len; ++k)
            if (p[i + k] < 0x80 || p[i + k] > 0xBF) return fail();
        i += len;
    }
    return true;
}

} // namespace tsfsl::format::detail
