// Little-endian loads and stores on byte buffers (the file is little-endian; the host may not be).
// Internal to formats/.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>

namespace tsfsl::format::detail {

inline constexpr bool kLittleEndianHost = std::endian::native == std::endian::little;

[[nodiscard]] inline std::uint32_t byteSwap32(std::uint32_t v) {
    return (v >> 24) | ((v >> 8) & 0x0000FF00u) | ((v << 8) & 0x00FF0000u) | (v << 24);
}

[[nodiscard]] inline std::uint16_t load16(const unsigned char* p) {
    return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
[[nodiscard]] inline std::uint32_t load32(const unsigned char* p) {
    return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
           static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}
[[nodiscard]] inline std::uint64_t load64(const unsigned char* p) {
    return static_cast<std::uint64_t>(load32(p)) | static_cast<std::uint64_t>(load32(p + 4)) << 32;
}
[[nodiscard]] inline float loadF32(const unsigned char* p) {
    return std::bit_cast<float>(load32(p));
}
[[nodiscard]] inline double loadF64(const unsigned char* p) {
    return std::bit_cast<double>(load64(p));
}

inline void store16(unsigned char* p, std::uint16_t v) {
    p[0] = static_cast<unsigned char>(v);
    p[1] = static_cast<unsigned char>(v >> 8);
}
inline void store32(unsigned char* p, std::uint32_t v) {
    for (int i = 0; i < 4; ++i)
        p[i] = static_cast<unsigned char>(v >> (8 * i));
}
inline void store64(unsigned char* p, std::uint64_t v) {
    for (int i = 0; i < 8; ++i)
        p[i] = static_cast<unsigned char>(v >> (8 * i));
}
inline void storeF32(unsigned char* p, float v) {
    store32(p, std::bit_cast<std::uint32_t>(v));
}
inline void storeF64(unsigned char* p, double v) {
    store64(p, std::bit_cast<std::uint64_t>(v));
}

} // namespace tsfsl::format::detail
