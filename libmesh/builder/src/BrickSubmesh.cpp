#include "BrickSubmesh.hpp"

namespace tsfsl::detail {

BrickSubmesh gatherBrickSubmesh(const PolyMesh& mesh, const CellFaces& cellFaces,
                                std::span<const Label> cells, BrickScratch& s) {
    const Label nLocalCells = static_cast<Label>(cells.size());
    s.begin(mesh);
    const std::uint16_t epoch = s.epoch;
    for (Label i = 0; i < nLocalCells; ++i) {
        const auto c = static_cast<std::size_t>(cells[static_cast<std::size_t>(i)]);
        s.cells[c] = {i, epoch};
    }
    auto localCell = [&](Label c) {
        return c != kNoCell && s.cells[static_cast<std::size_t>(c)].stamp == epoch
                   ? s.cells[static_cast<std::size_t>(c)].local
                   : kNoCell;
    };
    // (locals, moved into the result: no reloads of members after each store)
    std::vector<Label> faceGlobal, owner, neighbour;
    std::vector<std::uint8_t> outsideBrick;
    for (Label i = 0; i < nLocalCells; ++i) {
        for (const Label f : cellFaces.of(cells[static_cast<std::size_t>(i)])) {
            const auto fi = static_cast<std::size_t>(f);
            if (s.faces[fi] == epoch) continue;
            s.faces[fi] = epoch;
            faceGlobal.push_back(f);
            const Label own = localCell(mesh.owner[fi]);
            const Label nei = localCell(mesh.neighbour[fi]);
            if (own != kNoCell) {
                owner.push_back(own);
                neighbour.push_back(nei);
                outsideBrick.push_back(nei == kNoCell && mesh.neighbour[fi] != kNoCell);
            } else {
                owner.push_back(nei);
                neighbour.push_back(kNoCell);
                outsideBrick.push_back(1);
            }
        }
    }
    return {std::move(faceGlobal), std::move(owner), std::move(neighbour), std::move(outsideBrick)};
}

SequenceOrder orderSequences(const BrickSubmesh& sub, const FaceSequences& seq, Label nLocalCells) {
    const std::size_t nLocalFaces = sub.faceGlobal.size();
    const auto nc = static_cast<std::size_t>(nLocalCells);
    const std::span<const Label> owner = sub.owner, neighbour = sub.neighbour,
                                 frontCell = seq.frontCell;
    // (locals, moved into the result: no reloads of members after each store)
    std::vector<Label> behind(nLocalFaces);
    std::vector<Offset> seqOff(nc + 1, 0), behOff(nc + 1, 0);
    for (std::size_t k = 0; k < nLocalFaces; ++k) {
        const Label front = frontCell[k];
        behind[k] = front == owner[k] ? neighbour[k] : owner[k];
        ++seqOff[static_cast<std::size_t>(front) + 1];
        if (behind[k] != kNoCell) ++behOff[static_cast<std::size_t>(behind[k]) + 1];
    }
    for (std::size_t c = 0; c < nc; ++c) {
        seqOff[c + 1] += seqOff[c];
        behOff[c + 1] += behOff[c];
    }
    std::vector<Label> seqFaces(nLocalFaces), behFaces(static_cast<std::size_t>(behOff.back()));
    std::vector<Label> behIndex(nLocalFaces, -1);
    std::vector<Offset> sp(seqOff.begin(), seqOff.end() - 1), bp(behOff.begin(), behOff.end() - 1);
    for (std::size_t k = 0; k < nLocalFaces; ++k) {
        seqFaces[static_cast<std::size_t>(sp[static_cast<std::size_t>(frontCell[k])]++)] =
            static_cast<Label>(k);
        if (behind[k] != kNoCell) {
            const auto bc = static_cast<std::size_t>(behind[k]);
            behIndex[k] = static_cast<Label>(bp[bc] - behOff[bc]);
            behFaces[static_cast<std::size_t>(bp[bc]++)] = static_cast<Label>(k);
        }
    }
    return {std::move(behind),   std::move(seqOff),   std::move(behOff),
            std::move(seqFaces), std::move(behFaces), std::move(behIndex)};
}

} // namespace tsfsl::detail
