// Least-significant-digit radix sorts, the kD bricking's sorts (KdBricking.cpp): its cells by
// Morton key, the ids of a node's cells, and the sample's coordinates. Linear in the count, and
// several times faster than std::sort on these sizes. Each skips the digits that all keys share
// (the high bits of ids of nearby cells, the high bytes of nearby coordinates).
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace tsfsl::detail {

// Sorts `a` stably by key(element), a key of at most `keyBits` bits (up to 32), 11 bits a pass.
template <class T, class Key> void radixSortBy(std::vector<T>& a, Key&& key, int keyBits) {
    const std::size_t n = a.size();
    if (n == 0) return;
    std::vector<T> b(n);
    for (int shift = 0; shift < keyBits; shift += 11) {
        const auto digit = [&](const T& e) {
            return (static_cast<std::uint32_t>(key(e)) >> shift) & 2047u;
        };
        std::array<std::size_t, 2049> count{};
        for (const T& e : a)
            ++count[digit(e) + 1];
        if (count[digit(a[0]) + 1] == n) continue; // every key has this digit
        for (std::size_t d = 1; d <= 2048; ++d)
            count[d] += count[d - 1];
        for (const T& e : a)
            b[count[digit(e)]++] = e;
        a.swap(b);
    }
}

// Sorts doubles (no NaN) ascending by their order-preserving bit patterns, a byte a pass; below
// 256 values, std::sort.
inline void radixSortDoubles(std::vector<double>& v) {
    const std::size_t m = v.size();
    if (m < 256) {
        std::sort(v.begin(), v.end());
        return;
    }
    constexpr std::uint64_t kSign = std::uint64_t{1} << 63;
    std::vector<std::uint64_t> a(m), b(m);
    std::array<std::array<std::uint32_t, 256>, 8> count{};
    for (std::size_t i = 0; i < m; ++i) {
        const auto u = std::bit_cast<std::uint64_t>(v[i]);
        a[i] = (u & kSign) ? ~u : (u | kSign);
        for (std::size_t d = 0; d < 8; ++d)
            ++count[d][(a[i] >> (8 * d)) & 255];
    }
    for (std::size_t d = 0; d < 8; ++d) {
        auto& c = count[d];
        if (c[(a[0] >> (8 * d)) & 255] == m) continue; // every key has this byte
        std::uint32_t sum = 0;
        for (std::uint32_t& x : c) {
            const std::uint32_t t = x;
            x = sum;
            sum += t;
        }
        for (std::size_t i = 0; i < m; ++i)
            b[c[(a[i] >> (8 * d)) & 255]++] = a[i];
        a.swap(b);
    }
    for (std::size_t i = 0; i < m; ++i)
        v[i] = std::bit_cast<double>((a[i] & kSign) ? (a[i] & ~kSign) : ~a[i]);
}

} // namespace tsfsl::detail
