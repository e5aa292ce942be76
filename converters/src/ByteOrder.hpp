// Loads of fixed-width binary values from a file's bytes, in the file's byte order. The one place
// converters/ swaps bytes: OpenFOAM's `arch "MSB;..."` and Fluent's machine-configuration section
// both say only whether the file's order differs from this machine's (`swap`).
// Internal to converters/.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace tsfsl::detail {

inline constexpr bool kBigEndianHost = std::endian::native == std::endian::big;

// The value of type T (4 or 8 bytes: int32/int64/float/double) stored at p, unaligned; its bytes
// reversed first if `swap`.
template <class T> inline T loadRaw(const char* p, bool swap) {
    static_assert(std::is_trivially_copyable_v<T> && (sizeof(T) == 4 || sizeof(T) == 8));
    using Bits = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
    Bits u;
    std::memcpy(&u, p, sizeof u);
    if (swap) {
        if constexpr (sizeof(T) == 4)
            u = __builtin_bswap32(u);
        else
            u = __builtin_bswap64(u);
    }
    return std::bit_cast<T>(u);
}

// A signed integer of `width` bytes (4 or 8) at p.
inline std::int64_t loadInt(const char* p, std::size_t width, bool swap) {
    return width == 4 ? loadRaw<std::int32_t>(p, swap) : loadRaw<std::int64_t>(p, swap);
}

// A floating-point value of `width` bytes (4: float, 8: double) at p, as a double.
inline double loadFloat(const char* p, std::size_t width, bool swap) {
    return width == 4 ? static_cast<double>(loadRaw<float>(p, swap)) : loadRaw<double>(p, swap);
}

} // namespace tsfsl::detail
