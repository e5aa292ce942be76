// Loads of fixed-width binary values from a file's bytes, in the file's byte order. The one place
// converters/ swaps bytes: OpenFOAM's `arch "MSB;..."`, Fluent's machine-configuration section and
// a VTK XML file's byte_order all say only whether the file's order differs from this machine's
// (`swap`).
// Internal to converters/.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace tsfsl::detail {

inline constexpr bool kBigEndianHost = std::endian::native == std::endian::big;

// The value of type T (1, 2, 4 or 8 bytes: an integer, float or double) stored at p, unaligned;
// its bytes reversed first if `swap`.
template <class T> inline T loadRaw(const char* p, bool swap) {
    static_assert(std::is_trivially_copyable_v<T> &&
                  (sizeof(T) == 1 || sizeof(T) == 2 || sizeof(T) == 4 || sizeof(T) == 8));
    using Bits = std::conditional_t<
        sizeof(T) == 1, std::uint8_t,
        std::conditional_t<sizeof(T) == 2, std::uint16_t,
                           std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>>;
    Bits u;
    std::memcpy(&u, p, sizeof u);
    if (swap) {
        if constexpr (sizeof(T) == 2)
            u = __builtin_bswap16(u);
        else if constexpr (sizeof(T) == 4)
            u = __builtin_bswap32(u);
        else if constexpr (sizeof(T) == 8)
            u = __builtin_bswap64(u);
    }
    return std::bit_cast<T>(u);
}

// A signed integer of `width` bytes (4 or 8) at p.
inline std::int64_t loadInt(const char* p, std::size_t width, bool swap) {
    return width == 4 ? loadRaw<std::int32_t>(p, swap) : loadRaw<std::int64_t>(p, swap);
}

// An integer of `width` bytes (1, 2, 4 or 8) at p, signed or not, widened to 64 bits (an
// unsigned 64-bit value above INT64_MAX keeps its bits).
inline std::int64_t loadAnyInt(const char* p, std::size_t width, bool isSigned, bool swap) {
    // (each branch widened on its own: `?:` would convert a signed value to the unsigned type)
    if (width == 1)
        return isSigned ? std::int64_t{loadRaw<std::int8_t>(p, swap)}
                        : std::int64_t{loadRaw<std::uint8_t>(p, swap)};
    if (width == 2)
        return isSigned ? std::int64_t{loadRaw<std::int16_t>(p, swap)}
                        : std::int64_t{loadRaw<std::uint16_t>(p, swap)};
    if (width == 4)
        return isSigned ? std::int64_t{loadRaw<std::int32_t>(p, swap)}
                        : std::int64_t{loadRaw<std::uint32_t>(p, swap)};
    return loadRaw<std::int64_t>(p, swap);
}

// A floating-point value of `width` bytes (4: float, 8: double) at p, as a double.
inline double loadFloat(const char* p, std::size_t width, bool swap) {
    return width == 4 ? static_cast<double>(loadRaw<float>(p, swap)) : loadRaw<double>(p, swap);
}

} // namespace tsfsl::detail
