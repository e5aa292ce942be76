// A mesh built into a .tsfsl file in memory with bricks of at most maxBrickCells cells: what the
// render tests walk (one brick, or many to cross brick boundaries).
#pragma once

#include "tsfsl/builder/TsfslBuilder.hpp"

#include <array>
#include <cstdint>
#include <string>

namespace tsfsl::test {

inline format::TsfslFile brickedFile(const PolyMesh& mesh, std::int64_t maxBrickCells,
                                     int indexBits = 16) {
    TsfslBuildOptions o;
    o.maxBrickCells = maxBrickCells;
    o.indexBits = indexBits;
    return buildTsfslFile(mesh, o);
}

// The brick sizes the GPU tests build each mesh with: all in one brick, and 24 cells per brick.
inline constexpr std::array<std::int64_t, 2> kOneBrickAndMany{std::int64_t(1) << 20, 24};

// "NAME, one brick" or "NAME, N bricks", for the tests' messages.
inline std::string brickedName(const std::string& name, const format::TsfslFile& file) {
    return name + (file.bricks.size() == 1 ? std::string(", one brick")
                                           : ", " + std::to_string(file.bricks.size()) + " bricks");
}

} // namespace tsfsl::test
