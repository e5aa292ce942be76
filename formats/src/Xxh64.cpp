// XXH64 after xxHash's doc/xxhash_spec.md: four 64-bit lanes over 32-byte stripes, then the tail
// in 8-, 4- and 1-byte steps, then the avalanche. Loads go through memcpy (any alignment, no
// aliasing questions) and are byte-swapped on big-endian hosts: the hash is of the bytes.
#include "tsfsl/formats/Xxh64.hpp"

#include <bit>
#include <cstring>

namespace tsfsl::format {
namespace {

constexpr std::uint64_t kPrime1 = 0x9E3779B185EBCA87ull;
constexpr std::uint64_t kPrime2 = 0xC2B2AE3D27D4EB4Full;
constexpr std::uint64_t kPrime3 = 0x165667B19E3779F9ull;
constexpr std::uint64_t kPrime4 = 0x85EBCA77C2B2AE63ull;
constexpr std::uint64_t kPrime5 = 0x27D4EB2F165667C5ull;

inline std::uint64_t load64(const unsigned char* p) noexcept {
    std::uint64_t v;
    std::memcpy(&v, p, sizeof v);
    if constexpr (std::endian::native == std::endian::big) {
        v = ((v & 0x00000000000000FFull) << 56) | ((v & 0x000000000000FF00ull) << 40) |
            ((v & 0x0000000000FF0000ull) << 24) | ((v & 0x00000000FF000000ull) << 8) |
            ((v & 0x000000FF00000000ull) >> 8) | ((v & 0x0000FF0000000000ull) >> 24) |
            ((v & 0x00FF000000000000ull) >> 40) | ((v & 0xFF00000000000000ull) >> 56);
    }
    return v;
}

inline std::uint64_t load32(const unsigned char* p) noexcept {
    return static_cast<std::uint64_t>(p[0]) | static_cast<std::uint64_t>(p[1]) << 8 |
           static_cast<std::uint64_t>(p[2]) << 16 | static_cast<std::uint64_t>(p[3]) << 24;
}

inline std::uint64_t round(std::uint64_t acc, std::uint64_t lane) noexcept {
    acc += lane * kPrime2;
    acc = std::rotl(acc, 31);
    return acc * kPrime1;
}

inline std::uint64_t mergeLane(std::uint64_t acc, std::uint64_t lane) noexcept {
    acc ^= round(0, lane);
    return acc * kPrime1 + kPrime4;
}

} // namespace

std::uint64_t xxh64(const void* data, std::size_t size, std::uint64_t seed) noexcept {
    const auto* p = static_cast<const unsigned char*>(data);
    std::size_t left = size;
    std::uint64_t acc;
    if (left >= 32) {
        std::uint64_t a1 = seed + kPrime1 + kPrime2;
        std::uint64_t a2 = seed + kPrime2;
        std::uint64_t a3 = seed;
        std::uint64_t a4 = seed - kPrime1;
        do {
            a1 = round(a1, load64(p));
            a2 = round(a2, load64(p + 8));
            a3 = round(a3, load64(p + 16));
            a4 = round(a4, load64(p + 24));
            p += 32;
            left -= 32;
        } while (left >= 32);
        acc = std::rotl(a1, 1) + std::rotl(a2, 7) + std::rotl(a3, 12) + std::rotl(a4, 18);
        acc = mergeLane(acc, a1);
        acc = mergeLane(acc, a2);
        acc = mergeLane(acc, a3);
        acc = mergeLane(acc, a4);
    } else {
        acc = seed + kPrime5;
    }
    acc += static_cast<std::uint64_t>(size);
    for (; left >= 8; left -= 8, p += 8) {
        acc ^= round(0, load64(p));
        acc = std::rotl(acc, 27) * kPrime1 + kPrime4;
    }
    if (left >= 4) {
        acc ^= load32(p) * kPrime1;
        acc = std::rotl(acc, 23) * kPrime2 + kPrime3;
        p += 4;
        left -= 4;
    }
    for (; left > 0; --left, ++p) {
        acc ^= static_cast<std::uint64_t>(*p) * kPrime5;
        acc = std::rotl(acc, 11) * kPrime1;
    }
    acc ^= acc >> 33;
    acc *= kPrime2;
    acc ^= acc >> 29;
    acc *= kPrime3;
    acc ^= acc >> 32;
    return acc;
}

} // namespace tsfsl::format
