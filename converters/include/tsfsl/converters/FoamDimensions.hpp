// OpenFOAM's dimension sets as units people read: "[0 2 -2 0 0 0 0]" (the exponents of kg, m, s,
// K, mol, A, cd, OpenFOAM's dimensionSet) is "m^2 s^-2"; a dimensionless field is "1" (the SI
// convention). The OpenFOAM reader sets Field::units with it; a render's legend shows them.
#pragma once

#include <string>
#include <string_view>

namespace tsfsl {

// The units of an OpenFOAM `dimensions` entry: 7 (or the older 5) exponents in brackets; a
// bracket of unit names ("[m^2 s^-2]", OpenFOAM's other spelling) is given back as written.
// "" for anything else.
std::string foamDimensionsUnits(std::string_view dimensions);

} // namespace tsfsl
