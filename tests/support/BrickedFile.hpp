// A mesh built into a .tsfsl file in memory with bricks of at most maxBrickCells cells: what the
// render tests walk (one brick, or many to cross brick boundaries).
#pragma once

#include "tsfsl/builder/TsfslBuilder.hpp"

#include <cstdint>

namespace tsfsl::test {

inline format::TsfslFile brickedFile(const PolyMesh& mesh, std::int64_t maxBrickCells,
                                     int indexBits = 16) {
    TsfslBuildOptions o;
    o.maxBrickCells = maxBrickCells;
    o.indexBits = indexBits;
    return buildTsfslFile(mesh, o);
}

} // namespace tsfsl::test
