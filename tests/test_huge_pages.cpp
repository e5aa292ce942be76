// HugePages.hpp: the advice and the parallel first touch change how memory is faulted in, never
// what an array holds. Arrays above the 64 MiB at which the touch starts.
#include "tsfsl/math/HugePages.hpp"

#include <cstdint>
#include <gtest/gtest.h>
#include <numeric>
#include <vector>

namespace {

using namespace tsfsl;

constexpr std::size_t kBig = (std::size_t{96} << 20) / sizeof(std::uint32_t); // 96 MiB

TEST(HugePages, HugeVectorHoldsItsValue) {
    const std::vector<std::uint32_t> v = hugeVector<std::uint32_t>(kBig + 3, 0xA5A5A5A5u);
    ASSERT_EQ(v.size(), kBig + 3);
    std::size_t wrong = 0;
    for (const std::uint32_t x : v)
        wrong += x != 0xA5A5A5A5u;
    EXPECT_EQ(wrong, 0u);
}

TEST(HugePages, ReservingKeepsWhatTheVectorHolds) {
    // a vector already holding more than 64 MiB: only the room past its elements is touched
    std::vector<std::uint32_t> v(kBig);
    std::iota(v.begin(), v.end(), 1u);
    reserveHugePages(v, 3 * kBig);
    ASSERT_GE(v.capacity(), 3 * kBig);
    ASSERT_EQ(v.size(), kBig);
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < v.size(); ++i)
        wrong += v[i] != i + 1;
    EXPECT_EQ(wrong, 0u);
}

TEST(HugePages, TouchingLeavesNeighboursAlone) {
    // an unaligned range inside a buffer: the bytes either side keep their values
    std::vector<unsigned char> buf((std::size_t{80} << 20) + 2 * 4096, 0x5A);
    const std::size_t first = 4096 + 123, bytes = buf.size() - 2 * 4096 - 200;
    firstTouchInParallel(buf.data() + first, bytes);
    std::size_t wrongOutside = 0;
    for (std::size_t i = 0; i < first; ++i)
        wrongOutside += buf[i] != 0x5A;
    for (std::size_t i = first + bytes; i < buf.size(); ++i)
        wrongOutside += buf[i] != 0x5A;
    EXPECT_EQ(wrongOutside, 0u);
}

} // namespace
