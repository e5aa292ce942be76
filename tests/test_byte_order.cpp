// converters/src/ByteOrder.hpp: binary values of every width and type the importers read, stored
// in either byte order at any alignment, read back as written. The reference stores bytes one by
// one with shifts, so it does not share the helper's memcpy and builtin swaps.
#include "ByteOrder.hpp"

#include <bit>
#include <cstdint>
#include <cstring>
#include <gtest/gtest.h>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace tsfsl::detail;

// The `width` low bytes of `bits` at p, most significant first if `big`.
void store(char* p, std::uint64_t bits, std::size_t width, bool big) {
    for (std::size_t i = 0; i < width; ++i) {
        const auto byte = static_cast<unsigned char>(bits >> (8 * i));
        p[big ? width - 1 - i : i] = static_cast<char>(byte);
    }
}

// The swap flag a reader derives for a file in that order.
bool swapFor(bool bigFile) {
    return bigFile != kBigEndianHost;
}

TEST(ByteOrder, HostOrderIsKnown) {
    const std::uint32_t one = 1;
    unsigned char first;
    std::memcpy(&first, &one, 1);
    EXPECT_EQ(kBigEndianHost, first == 0);
}

TEST(ByteOrder, IntegersOfEveryWidthRoundTripInBothOrdersAtEveryAlignment) {
    std::mt19937_64 rng(4);
    std::vector<std::int64_t> values = {0,
                                        1,
                                        -1,
                                        std::numeric_limits<std::int32_t>::min(),
                                        std::numeric_limits<std::int32_t>::max(),
                                        std::numeric_limits<std::int64_t>::min(),
                                        std::numeric_limits<std::int64_t>::max(),
                                        0x0102030405060708};
    for (int k = 0; k < 2000; ++k)
        values.push_back(static_cast<std::int64_t>(rng()));
    char buf[24];
    for (const bool big : {false, true})
        for (std::size_t at = 0; at < 8; ++at)
            for (const std::int64_t v : values) {
                const auto bits = static_cast<std::uint64_t>(v);
                store(buf + at, bits, 8, big);
                EXPECT_EQ(loadRaw<std::int64_t>(buf + at, swapFor(big)), v);
                EXPECT_EQ(loadInt(buf + at, 8, swapFor(big)), v);
                // 4 bytes: the low half, sign-extended.
                store(buf + at, bits, 4, big);
                const auto narrow = static_cast<std::int32_t>(static_cast<std::uint32_t>(bits));
                EXPECT_EQ(loadRaw<std::int32_t>(buf + at, swapFor(big)), narrow);
                EXPECT_EQ(loadInt(buf + at, 4, swapFor(big)), std::int64_t{narrow});
            }
}

TEST(ByteOrder, FloatsOfEveryWidthRoundTripBitForBit) {
    std::mt19937_64 rng(8);
    char buf[24];
    for (const bool big : {false, true})
        for (int k = 0; k < 4000; ++k) {
            const std::size_t at = static_cast<std::size_t>(k % 8);
            // Any bit pattern, NaNs and denormals included: the helper moves bits, never values.
            const std::uint64_t bits = rng();
            store(buf + at, bits, 8, big);
            EXPECT_EQ(std::bit_cast<std::uint64_t>(loadRaw<double>(buf + at, swapFor(big))), bits);
            const auto bits32 = static_cast<std::uint32_t>(bits);
            store(buf + at, bits32, 4, big);
            EXPECT_EQ(std::bit_cast<std::uint32_t>(loadRaw<float>(buf + at, swapFor(big))), bits32);
        }
    // loadFloat widens single precision exactly.
    for (const bool big : {false, true}) {
        store(buf, std::bit_cast<std::uint32_t>(0.1f), 4, big);
        EXPECT_EQ(loadFloat(buf, 4, swapFor(big)), static_cast<double>(0.1f));
        store(buf, std::bit_cast<std::uint64_t>(-2.5e-300), 8, big);
        EXPECT_EQ(loadFloat(buf, 8, swapFor(big)), -2.5e-300);
    }
}

TEST(ByteOrder, TheWrongOrderGivesTheSwappedValue) {
    // A reader that ignored the file's order would see these; the tests above would then fail.
    char buf[8];
    store(buf, 0x01020304, 4, true);
    EXPECT_EQ(loadInt(buf, 4, !swapFor(true)), 0x04030201);
    store(buf, 1, 8, false);
    EXPECT_EQ(loadInt(buf, 8, !swapFor(false)), std::int64_t{1} << 56);
}

// VTK XML arrays: integers of 1, 2, 4 and 8 bytes, signed or not, widened to 64 bits.
TEST(ByteOrder, AnyIntegerWidthSignedOrNot) {
    char buf[8];
    for (const bool big : {false, true}) {
        for (const std::size_t width : {1u, 2u, 4u, 8u}) {
            SCOPED_TRACE(std::to_string(width) + (big ? " big" : " little"));
            store(buf, ~std::uint64_t{0}, width, big); // every bit set: -1, or the largest
            EXPECT_EQ(loadAnyInt(buf, width, true, swapFor(big)), -1);
            const std::int64_t largest =
                width == 8 ? -1 : static_cast<std::int64_t>((std::uint64_t{1} << (8 * width)) - 1);
            EXPECT_EQ(loadAnyInt(buf, width, false, swapFor(big)), largest);
            store(buf, 0x41, width, big);
            EXPECT_EQ(loadAnyInt(buf, width, true, swapFor(big)), 0x41);
        }
    }
}

} // namespace
