// Numbers as text for error messages (std::to_chars: locale-independent, shortest round trip).
#pragma once

#include <charconv>
#include <cstdint>
#include <string>

namespace tsfsl::format::detail {

inline std::string num(std::uint64_t v) {
    return std::to_string(v);
}

inline std::string hex(std::uint64_t v) {
    char buf[24];
    auto r = std::to_chars(buf, buf + sizeof buf, v, 16);
    return "0x" + std::string(buf, r.ptr);
}

inline std::string real(double v) {
    char buf[32];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

inline std::string real(float v) {
    char buf[32];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

} // namespace tsfsl::format::detail
