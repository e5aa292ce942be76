// Strict UTF-8 validation (no overlong forms, no surrogates, nothing above U+10FFFF) for the
// metadata text and field names. Internal to formats/.
#pragma once

#include <cstddef>
#include <string_view>

namespace tsfsl::format::detail {

// True if `s` is valid UTF-8; otherwise false and *bad is the offset of the first bad byte.
[[nodiscard]] bool isValidUtf8(std::string_view s, std::size_t* bad = nullptr);

} // namespace tsfsl::format::detail
