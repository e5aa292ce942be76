// OpenFOAM dimension sets as units (FoamDimensions.hpp): the exponents of kg m s K mol A cd, in
// OpenFOAM's order, each with its base unit; what is not a dimension set has no units.
#include "tsfsl/converters/FoamDimensions.hpp"

#include <array>
#include <gtest/gtest.h>
#include <string>

namespace {

using tsfsl::foamDimensionsUnits;

TEST(FoamDimensions, EachExponentGoesWithItsBaseUnit) {
    static constexpr std::array<const char*, 7> base = {"kg", "m", "s", "K", "mol", "A", "cd"};
    for (std::size_t i = 0; i < base.size(); ++i) {
        std::string one = "[", minusTwo = "[";
        for (std::size_t j = 0; j < base.size(); ++j) {
            if (j > 0) one += ' ', minusTwo += ' ';
            one += i == j ? "1" : "0";
            minusTwo += i == j ? "-2" : "0";
        }
        EXPECT_EQ(foamDimensionsUnits(one + "]"), base[i]) << one;
        EXPECT_EQ(foamDimensionsUnits(minusTwo + "]"), std::string(base[i]).append("^-2"))
            << minusTwo;
    }
}

TEST(FoamDimensions, FieldsOfTheTutorials) {
    EXPECT_EQ(foamDimensionsUnits("[0 2 -2 0 0 0 0]"), "m^2 s^-2"); // kinematic p, k
    EXPECT_EQ(foamDimensionsUnits("[0 1 -1 0 0 0 0]"), "m s^-1");   // U
    EXPECT_EQ(foamDimensionsUnits("[1 -1 -2 0 0 0 0]"),
              "kg m^-1 s^-2");                              // p of compressible solvers
    EXPECT_EQ(foamDimensionsUnits("[0 0 0 1 0 0 0]"), "K"); // T
    EXPECT_EQ(foamDimensionsUnits("[0 0 0 0 0 0 0]"), "1"); // alpha.water
    EXPECT_EQ(foamDimensionsUnits("  [0 2 -3 0 0 0 0] ;"), "m^2 s^-3");
    EXPECT_EQ(foamDimensionsUnits("[1 -3 0 0 0]"), "kg m^-3"); // the older five exponents
    EXPECT_EQ(foamDimensionsUnits("[0 0.5 0 0 0 0 0]"), "m^0.5");
    EXPECT_EQ(foamDimensionsUnits("[m^2 s^-2]"), "m^2 s^-2"); // unit names, as written
}

TEST(FoamDimensions, AnythingElseHasNoUnits) {
    for (const char* bad : {"", "[]", "0 2 -2 0 0 0 0", "[0 2 -2 0 0 0]", "[0 2 -2 0 0 0 0 0]",
                            "[0 2 x 0 0 0 0]", "[0 2 -2 0 0 0 0", "(0 2 -2 0 0 0 0)"})
        EXPECT_EQ(foamDimensionsUnits(bad), "") << bad;
}

} // namespace
