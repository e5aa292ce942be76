// Two-phase face sequence generation (see FaceSequences.hpp, paper §3.2.2).
#include "tsfsl/builder/FaceSequences.hpp"

#include "tsfsl/math/HugePages.hpp"

#include <algorithm>
#include <cstdint>
#include <string>

namespace tsfsl {

namespace {

using std::size_t;

// Names the first bad face; kept out of line so phase 1's loop stays a tight loop.
[[noreturn, gnu::noinline, gnu::cold]] void throwBadFace(Label nCells, size_t f, Label o, Label n) {
    std::string why;
    if (o < 0 || o >= nCells)
        why = "owner " + std::to_string(o) + " is not a cell";
    else if (n == o)
        why = "owner and neighbour are the same cell " + std::to_string(o);
    else
        why = "neighbour " + std::to_string(n) + " is neither a cell nor kNoCell";
    throw std::invalid_argument("buildFaceSequences: face " + std::to_string(f) + ": " + why +
                                " (" + std::to_string(nCells) + " cells)");
}

// Phase 2 (§3.2.2) for the cells phase 1 left empty, in increasing cell order. Each chain starts
// at an empty cell c and takes, through a face not used by this chain, the face of the
// neighbour c_j with the most faces (ties: lowest face index); while that leaves n_j = 0 it goes
// on from c_j. A chain only moves a face into a cell it has just emptied, so it never fills a
// cell that was empty before it, and each chain removes exactly one empty sequence. Nor does it
// re-enter a cell: a cell it passed holds only the (used) face it took. So a chain has at most
// nCells faces, and it can only get stuck at a cell whose only face it took on arrival: with
// two or more faces per cell (any mesh) phase 2 always succeeds.
void repairEmptySequences(Label nCells, std::span<const Label> owner,
                          std::span<const Label> neighbour, std::span<const Label> empties,
                          std::vector<Label>& count, FaceSequences& out) {
    const size_t nFaces = owner.size();
    const auto nC = static_cast<size_t>(nCells);

    // Cell -> faces (CSR), faces of each cell in increasing order; only needed, and so only
    // built, when there is something to repair. 2 * nFaces < 2^32 since nFaces <= kMaxLabel.
    std::vector<std::uint32_t> start = hugeVector<std::uint32_t>(nC + 1, 0);
    for (size_t f = 0; f < nFaces; ++f) {
        ++start[static_cast<size_t>(owner[f]) + 1];
        if (neighbour[f] != kNoCell) ++start[static_cast<size_t>(neighbour[f]) + 1];
    }
    for (Label c : empties)
        if (start[static_cast<size_t>(c) + 1] == 0)
            throw std::runtime_error("buildFaceSequences: cell " + std::to_string(c) +
                                     " has no faces, so it cannot have a face sequence");
    for (size_t c = 0; c < nC; ++c)
        start[c + 1] += start[c];
    std::vector<Label> cellFaces = hugeVector<Label>(start[nC]);
    {
        std::vector<std::uint32_t> fill;
        reserveHugePages(fill, nC);
        fill.assign(start.begin(), start.end() - 1);
        for (size_t f = 0; f < nFaces; ++f) {
            cellFaces[fill[static_cast<size_t>(owner[f])]++] = static_cast<Label>(f);
            if (neighbour[f] != kNoCell)
                cellFaces[fill[static_cast<size_t>(neighbour[f])]++] = static_cast<Label>(f);
        }
    }

    std::vector<Label>& front = out.frontCell;
    std::vector<std::uint8_t> used = hugeVector<std::uint8_t>(nFaces, 0);
    std::vector<Label> chain; // the faces this chain moved (and flagged used)
    for (const Label first : empties) {
        Label c = first;
        chain.clear();
        for (;;) {
            // n_c = 0, so every face of c is in the sequence of its other cell: front[f] != c.
            Label best = -1, bestCount = 0;
            const auto cs = static_cast<size_t>(c);
            for (std::uint32_t k = start[cs]; k < start[cs + 1]; ++k) {
                const Label f = cellFaces[k];
                if (used[static_cast<size_t>(f)]) continue;
                const Label n = count[static_cast<size_t>(front[static_cast<size_t>(f)])];
                if (n > bestCount) {
                    best = f;
                    bestCount = n;
                }
            }
            if (best < 0)
                throw std::runtime_error(
                    "buildFaceSequences: cell " + std::to_string(c) +
                    " cannot get a face sequence: phase 2's chain from empty cell " +
                    std::to_string(first) + " took all its faces (" +
                    std::to_string(start[cs + 1] - start[cs]) + "), each needed by another cell");
            const auto b = static_cast<size_t>(best);
            const Label j = front[b];
            front[b] = c;
            count[cs] = 1;
            --count[static_cast<size_t>(j)];
            used[b] = 1;
            chain.push_back(best);
            if (count[static_cast<size_t>(j)] != 0) break;
            // A chain visits each cell once at most (see above); the check only makes a broken
            // invariant an error instead of a hang.
            if (chain.size() > nC)
                throw std::runtime_error("buildFaceSequences: phase 2 chain from cell " +
                                         std::to_string(first) + " does not end");
            c = j;
        }
        for (const Label f : chain) // O(chain length): only the flags this chain set
            used[static_cast<size_t>(f)] = 0;
        out.longestChain = std::max(out.longestChain, static_cast<Label>(chain.size()));
    }
}

} // namespace

FaceSequences buildFaceSequences(Label nCells, std::span<const Label> owner,
                                 std::span<const Label> neighbour) {
    if (nCells < 0)
        throw std::invalid_argument("buildFaceSequences: negative cell count " +
                                    std::to_string(nCells));
    if (owner.size() != neighbour.size())
        throw std::invalid_argument("buildFaceSequences: " + std::to_string(owner.size()) +
                                    " owners but " + std::to_string(neighbour.size()) +
                                    " neighbours");
    if (owner.size() > static_cast<size_t>(kMaxLabel))
        throw std::invalid_argument("buildFaceSequences: " + std::to_string(owner.size()) +
                                    " faces do not fit 32-bit labels");
    const size_t nFaces = owner.size();

    FaceSequences out;
    // Huge pages: at 10M faces these arrays are where the page faults would be (HugePages.hpp).
    reserveHugePages(out.frontCell, nFaces);
    out.frontCell.resize(nFaces);
    std::vector<Label> count = hugeVector<Label>(static_cast<size_t>(nCells), 0); // n_i, §3.2.2

    // Phase 1 (§3.2.2): each face to the cell with the shorter sequence so far, outside = ∞.
    // A boundary face compares its owner with itself, which makes it the owner's without a
    // branch; a tie goes to the neighbour, so such a face keeps its orientation.
    // Labels are checked in the same pass (one predictable branch) before they index `count`.
    const Label* own = owner.data();
    const Label* nei = neighbour.data();
    Label* front = out.frontCell.data();
    Label* n = count.data();
    const auto nC = static_cast<std::uint32_t>(nCells);
    for (size_t f = 0; f < nFaces; ++f) {
        const Label o = own[f], b = nei[f];
        // o in [0, nCells), b in [-1, nCells), o != b; unsigned compares catch negatives too
        if (static_cast<std::uint32_t>(o) >= nC || static_cast<std::uint32_t>(b) + 1u > nC ||
            o == b) [[unlikely]]
            throwBadFace(nCells, f, o, b);
        const Label other = b == kNoCell ? o : b;
        const Label c = n[o] < n[other] ? o : other;
        front[f] = c;
        ++n[c];
    }

    // Empty sequences are rare (§3.2.2: none in the paper's meshes), so one scan for them is
    // all phase 2 costs in the usual case.
    std::vector<Label> empties;
    for (Label c = 0; c < nCells; ++c)
        if (n[c] == 0) empties.push_back(c);
    if (empties.empty()) return out;
    out.repairedCells = static_cast<Label>(empties.size());
    repairEmptySequences(nCells, owner, neighbour, empties, count, out);
    return out;
}

} // namespace tsfsl
