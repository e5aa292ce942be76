#include "tsfsl/mesh/PolyMesh.hpp"

#include "tsfsl/math/HugePages.hpp"

namespace tsfsl {

CellFaces buildCellFaces(const PolyMesh& mesh) {
    const auto nCells = static_cast<std::size_t>(mesh.nCells);
    const auto inRange = [&](Label c) { return c >= 0 && static_cast<std::size_t>(c) < nCells; };

    CellFaces cf;
    cf.offsets.assign(nCells + 1, 0);
    for (Label f = 0; f < mesh.nFaces(); ++f) {
        const Label o = mesh.owner[static_cast<std::size_t>(f)];
        const Label n = mesh.neighbour[static_cast<std::size_t>(f)];
        if (inRange(o)) ++cf.offsets[static_cast<std::size_t>(o) + 1];
        if (n != kNoCell && n != o && inRange(n)) ++cf.offsets[static_cast<std::size_t>(n) + 1];
    }
    for (std::size_t c = 0; c < nCells; ++c)
        cf.offsets[c + 1] += cf.offsets[c];

    reserveHugePages(cf.faces, static_cast<std::size_t>(cf.offsets.back()));
    cf.faces.resize(static_cast<std::size_t>(cf.offsets.back()));
    std::vector<Offset> fill(cf.offsets.begin(), cf.offsets.end() - 1);
    for (Label f = 0; f < mesh.nFaces(); ++f) {
        const Label o = mesh.owner[static_cast<std::size_t>(f)];
        const Label n = mesh.neighbour[static_cast<std::size_t>(f)];
        if (inRange(o)) cf.faces[static_cast<std::size_t>(fill[static_cast<std::size_t>(o)]++)] = f;
        if (n != kNoCell && n != o && inRange(n))
            cf.faces[static_cast<std::size_t>(fill[static_cast<std::size_t>(n)]++)] = f;
    }
    return cf;
}

} // namespace tsfsl
