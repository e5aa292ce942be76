#include "BrickSubmesh.hpp"

namespace tsfsl::detail {

BrickSubmesh gatherBrickSubmesh(const PolyMesh& mesh, const CellFaces& cellFaces,
                                std::span<const Label> cells, BrickScratch& s) {
    const Label nLocalCells = static_cast<Label>(cells.size());
    s.begin(mesh);
    const std::uint32_t epoch = s.epoch;
    for (Label i = 0; i < nLocalCells; ++i) {
        const auto c = static_cast<std::size_t>(cells[static_cast<std::size_t>(i)]);
        s.cells[c] = {epoch, i};
    }
    auto localCell = [&](Label c) {
        return c != kNoCell && s.cells[static_cast<std::size_t>(c)].stamp == epoch
                   ? s.cells[static_cast<std::size_t>(c)].local
                   : kNoCell;
    };
    BrickSubmesh sub;
    for (Label i = 0; i < nLocalCells; ++i) {
        for (const Label f : cellFaces.of(cells[static_cast<std::size_t>(i)])) {
            const auto fi = static_cast<std::size_t>(f);
            if (s.faces[fi] == epoch) continue;
            s.faces[fi] = epoch;
            sub.faceGlobal.push_back(f);
            const Label own = localCell(mesh.owner[fi]);
            const Label nei = localCell(mesh.neighbour[fi]);
            if (own != kNoCell) {
                sub.owner.push_back(own);
                sub.neighbour.push_back(nei);
                sub.outsideBrick.push_back(nei == kNoCell && mesh.neighbour[fi] != kNoCell);
            } else {
                sub.owner.push_back(nei);
                sub.neighbour.push_back(kNoCell);
                sub.outsideBrick.push_back(1);
            }
        }
    }
    return sub;
}

SequenceOrder orderSequences(const BrickSubmesh& sub, const FaceSequences& seq, Label nLocalCells) {
    const std::size_t nLocalFaces = sub.faceGlobal.size();
    const auto nc = static_cast<std::size_t>(nLocalCells);
    SequenceOrder o;
    o.behind.resize(nLocalFaces);
    o.seqOff.assign(nc + 1, 0);
    o.behOff.assign(nc + 1, 0);
    for (std::size_t k = 0; k < nLocalFaces; ++k) {
        const Label front = seq.frontCell[k];
        o.behind[k] = front == sub.owner[k] ? sub.neighbour[k] : sub.owner[k];
        ++o.seqOff[static_cast<std::size_t>(front) + 1];
        if (o.behind[k] != kNoCell) ++o.behOff[static_cast<std::size_t>(o.behind[k]) + 1];
    }
    for (std::size_t c = 0; c < nc; ++c) {
        o.seqOff[c + 1] += o.seqOff[c];
        o.behOff[c + 1] += o.behOff[c];
    }
    o.seqFaces.resize(nLocalFaces);
    o.behFaces.resize(static_cast<std::size_t>(o.behOff.back()));
    o.behIndex.assign(nLocalFaces, -1);
    std::vector<Offset> sp(o.seqOff.begin(), o.seqOff.end() - 1),
        bp(o.behOff.begin(), o.behOff.end() - 1);
    for (std::size_t k = 0; k < nLocalFaces; ++k) {
        o.seqFaces[static_cast<std::size_t>(sp[static_cast<std::size_t>(seq.frontCell[k])]++)] =
            static_cast<Label>(k);
        if (o.behind[k] != kNoCell) {
            const auto bc = static_cast<std::size_t>(o.behind[k]);
            o.behIndex[k] = static_cast<Label>(bp[bc] - o.behOff[bc]);
            o.behFaces[static_cast<std::size_t>(bp[bc]++)] = static_cast<Label>(k);
        }
    }
    return o;
}

} // namespace tsfsl::detail
