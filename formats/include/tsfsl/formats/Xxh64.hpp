// XXH64, the 64-bit xxHash (Yann Collet; algorithm as in xxHash's doc/xxhash_spec.md), used for
// every checksum of a .tsfsl file. Hand-written rather than taken from libxxhash because formats/
// must embed with the C++ standard library alone; the tests check it against libxxhash.
#pragma once

#include <cstddef>
#include <cstdint>

namespace tsfsl::format {

// The XXH64 hash of `size` bytes at `data` (any alignment; `data` may be null when size is 0).
[[nodiscard]] std::uint64_t xxh64(const void* data, std::size_t size,
                                  std::uint64_t seed = 0) noexcept;

} // namespace tsfsl::format
