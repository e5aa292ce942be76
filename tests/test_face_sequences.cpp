// Two-phase face sequence generation (paper §3.2.2): every cell gets exactly one non-empty
// sequence, on meshes, reordered and reoriented meshes, submeshes and random cell graphs; phase 1
// and phase 2 agree face by face with a straightforward re-implementation written from the
// paper's text; inputs built to leave empty sequences after phase 1 are repaired as the paper
// says, and inputs that cannot be repaired or are malformed are refused.
#include "support/MeshGenerators.hpp"
#include "tsfsl/builder/FaceSequences.hpp"

#include <algorithm>
#include <gtest/gtest.h>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

using namespace tsfsl;

namespace {

using std::size_t;

// The input of buildFaceSequences, as owned arrays the tests can reorder and rewrite.
struct Input {
    Label nCells = 0;
    std::vector<Label> owner, neighbour;
    [[nodiscard]] size_t nFaces() const { return owner.size(); }
};

Input fromMesh(const PolyMesh& m) {
    return {m.nCells, m.owner, m.neighbour};
}

FaceSequences run(const Input& in) {
    return buildFaceSequences(in.nCells, in.owner, in.neighbour);
}

// The faces in a random order; with `flip`, each internal face also swaps its cells with
// probability 1/2 (a reversed face), which phase 1's tie rule sees.
Input shuffled(const Input& in, std::mt19937& rng, bool flip) {
    std::vector<size_t> order(in.nFaces());
    std::iota(order.begin(), order.end(), size_t{0});
    std::shuffle(order.begin(), order.end(), rng);
    Input out{in.nCells, {}, {}};
    for (size_t f : order) {
        Label o = in.owner[f], n = in.neighbour[f];
        if (flip && n != kNoCell && (rng() & 1u)) std::swap(o, n);
        out.owner.push_back(o);
        out.neighbour.push_back(n);
    }
    return out;
}

// The submesh of the cells with keep[c], as one brick of §4 sees it: cells renumbered in order,
// a face to a cell outside becomes a boundary face owned by the cell inside.
Input submesh(const Input& in, const std::vector<bool>& keep) {
    std::vector<Label> newId(static_cast<size_t>(in.nCells), kNoCell);
    Input out;
    for (Label c = 0; c < in.nCells; ++c)
        if (keep[static_cast<size_t>(c)]) newId[static_cast<size_t>(c)] = out.nCells++;
    for (size_t f = 0; f < in.nFaces(); ++f) {
        const Label o = newId[static_cast<size_t>(in.owner[f])];
        const Label n =
            in.neighbour[f] == kNoCell ? kNoCell : newId[static_cast<size_t>(in.neighbour[f])];
        if (o == kNoCell && n == kNoCell) continue;
        out.owner.push_back(o != kNoCell ? o : n);
        out.neighbour.push_back(o != kNoCell ? n : kNoCell);
    }
    return out;
}

// A random cell graph: every cell gets at least `minFaces` faces, each a boundary face with
// probability pBoundary or else a face to a random other cell, randomly oriented; then random
// extra faces. Cells may share several faces (as fan-split faces do).
Input randomCellGraph(std::mt19937& rng, Label nCells, int minFaces, double pBoundary,
                      int extraFaces) {
    Input in{nCells, {}, {}};
    std::vector<int> degree(static_cast<size_t>(nCells), 0);
    std::uniform_real_distribution<double> unit(0, 1);
    std::uniform_int_distribution<Label> cell(0, nCells - 1);
    auto add = [&](Label a, Label b) {
        if (b != kNoCell && (rng() & 1u)) std::swap(a, b);
        in.owner.push_back(a);
        in.neighbour.push_back(b);
        ++degree[static_cast<size_t>(a)];
        if (b != kNoCell) ++degree[static_cast<size_t>(b)];
    };
    for (Label c = 0; c < nCells; ++c)
        while (degree[static_cast<size_t>(c)] < minFaces) {
            if (nCells == 1 || unit(rng) < pBoundary) {
                add(c, kNoCell);
                continue;
            }
            const Label d = cell(rng);
            if (d != c) add(c, d);
        }
    for (int k = 0; k < extraFaces && nCells > 1; ++k) {
        const Label a = cell(rng), b = cell(rng);
        if (a != b) add(a, b);
    }
    return shuffled(in, rng, false);
}

// ---- the paper's algorithm once more, written for clarity, not speed ------------------------

// Phase 1 as §3.2.2 states it: each face in order to the adjacent cell with the lower n,
// outside the mesh n = infinity; equal n: the neighbour (the face keeps its orientation).
std::vector<Label> phase1Reference(const Input& in, std::vector<long>* nOut = nullptr) {
    std::vector<long> n(static_cast<size_t>(in.nCells), 0);
    std::vector<Label> front(in.nFaces());
    for (size_t f = 0; f < in.nFaces(); ++f) {
        const Label o = in.owner[f], nb = in.neighbour[f];
        const long nOwner = n[static_cast<size_t>(o)];
        const long nNeighbour =
            nb == kNoCell ? std::numeric_limits<long>::max() : n[static_cast<size_t>(nb)];
        if (nOwner < nNeighbour)
            front[f] = o;
        else
            front[f] = nb; // nNeighbour < nOwner, or a tie
        ++n[static_cast<size_t>(front[f])];
    }
    if (nOut) *nOut = n;
    return front;
}

// Both phases; on failure `failedCell` is the cell that could not get a face.
struct ReferenceResult {
    std::vector<Label> front;
    Label repairedCells = 0, longestChain = 0;
    std::optional<Label> failedCell;
};

ReferenceResult referenceSequences(const Input& in) {
    ReferenceResult r;
    std::vector<long> n;
    r.front = phase1Reference(in, &n);
    auto touches = [&](size_t f, Label c) { return in.owner[f] == c || in.neighbour[f] == c; };
    for (Label c = 0; c < in.nCells; ++c) {
        bool hasFace = false;
        for (size_t f = 0; f < in.nFaces(); ++f)
            hasFace = hasFace || touches(f, c);
        if (!hasFace) {
            r.failedCell = c;
            return r;
        }
    }
    // Phase 2: every cell that is empty when its turn comes (cell order) starts a chain.
    for (Label start = 0; start < in.nCells; ++start) {
        if (n[static_cast<size_t>(start)] != 0) continue;
        ++r.repairedCells;
        std::set<size_t> used;
        std::set<Label> visited{start}; // FaceSequences.hpp: a chain never re-enters a cell
        Label ci = start;
        for (;;) {
            std::optional<size_t> pick; // unused face of ci to the c_j with the largest n_j
            for (size_t f = 0; f < in.nFaces(); ++f) {
                if (!touches(f, ci) || used.count(f)) continue;
                const Label cj = r.front[f]; // ci is empty, so the face is in s_j
                EXPECT_NE(cj, ci);
                if (!pick || n[static_cast<size_t>(cj)] > n[static_cast<size_t>(r.front[*pick])])
                    pick = f;
            }
            if (!pick) {
                r.failedCell = ci;
                return r;
            }
            const Label cj = r.front[*pick];
            r.front[*pick] = ci;
            ++n[static_cast<size_t>(ci)];
            --n[static_cast<size_t>(cj)];
            used.insert(*pick);
            EXPECT_TRUE(visited.insert(cj).second) << "chain from " << start << " re-enters " << cj;
            if (n[static_cast<size_t>(cj)] != 0) break;
            ci = cj;
        }
        r.longestChain = std::max(r.longestChain, static_cast<Label>(used.size()));
    }
    return r;
}

// Empty sequences phase 1 leaves, counted from the reference phase 1.
Label emptiesAfterPhase1(const Input& in) {
    std::vector<long> n;
    phase1Reference(in, &n);
    return static_cast<Label>(std::count(n.begin(), n.end(), 0L));
}

// ---- checks ---------------------------------------------------------------------------------

// What must hold for any successful result, checked without the reference phase 2.
::testing::AssertionResult invariantsHold(const Input& in, const FaceSequences& s) {
    if (s.frontCell.size() != in.nFaces())
        return ::testing::AssertionFailure() << "frontCell has " << s.frontCell.size()
                                             << " entries for " << in.nFaces() << " faces";
    std::vector<long> n(static_cast<size_t>(in.nCells), 0);
    for (size_t f = 0; f < in.nFaces(); ++f) {
        const Label c = s.frontCell[f];
        if (in.neighbour[f] == kNoCell && c != in.owner[f])
            return ::testing::AssertionFailure() << "boundary face " << f << " faces cell " << c
                                                 << ", not its owner " << in.owner[f];
        if (c != in.owner[f] && c != in.neighbour[f])
            return ::testing::AssertionFailure()
                   << "face " << f << " faces cell " << c << ", neither of its cells";
        ++n[static_cast<size_t>(c)];
    }
    for (Label c = 0; c < in.nCells; ++c)
        if (n[static_cast<size_t>(c)] == 0)
            return ::testing::AssertionFailure() << "cell " << c << " has an empty sequence";
    if (std::accumulate(n.begin(), n.end(), 0L) != static_cast<long>(in.nFaces()))
        return ::testing::AssertionFailure() << "sequence sizes do not add up to the faces";
    const Label empties = emptiesAfterPhase1(in);
    if (s.repairedCells != empties)
        return ::testing::AssertionFailure() << "repairedCells " << s.repairedCells << " but "
                                             << empties << " empty sequences after phase 1";
    if ((s.repairedCells == 0) != (s.longestChain == 0))
        return ::testing::AssertionFailure()
               << "repairedCells " << s.repairedCells << " with longestChain " << s.longestChain;
    // Phase 2 changes at most longestChain faces per chain; without it phase 1 is the result.
    const std::vector<Label> p1 = phase1Reference(in);
    long changed = 0;
    for (size_t f = 0; f < in.nFaces(); ++f)
        changed += p1[f] != s.frontCell[f];
    if (changed > static_cast<long>(s.repairedCells) * s.longestChain)
        return ::testing::AssertionFailure()
               << changed << " faces differ from phase 1, more than " << s.repairedCells
               << " chains of at most " << s.longestChain << " can move";
    if (s.repairedCells > 0 && changed == 0)
        return ::testing::AssertionFailure() << "empty sequences repaired without moving a face";
    return ::testing::AssertionSuccess();
}

// The implementation and the reference agree: the same faces in the same sequences and the
// same report, or both refuse the input naming the same cell.
::testing::AssertionResult matchesReference(const Input& in) {
    const ReferenceResult ref = referenceSequences(in);
    try {
        const FaceSequences s = run(in);
        if (ref.failedCell)
            return ::testing::AssertionFailure()
                   << "succeeded, the reference fails at cell " << *ref.failedCell;
        if (s.frontCell != ref.front)
            return ::testing::AssertionFailure() << "assignment differs from the reference";
        if (s.repairedCells != ref.repairedCells || s.longestChain != ref.longestChain)
            return ::testing::AssertionFailure()
                   << "report (" << s.repairedCells << ", " << s.longestChain
                   << ") differs from the reference (" << ref.repairedCells << ", "
                   << ref.longestChain << ")";
        return invariantsHold(in, s);
    } catch (const std::runtime_error& e) {
        if (!ref.failedCell)
            return ::testing::AssertionFailure() << "threw, the reference succeeds: " << e.what();
        const std::string named = "cell " + std::to_string(*ref.failedCell) + " ";
        if (std::string(e.what()).find(named) == std::string::npos)
            return ::testing::AssertionFailure()
                   << "error does not name '" << named << "': " << e.what();
        return ::testing::AssertionSuccess();
    }
}

// Faces of cell c in face order.
std::vector<size_t> facesOf(const Input& in, Label c) {
    std::vector<size_t> fs;
    for (size_t f = 0; f < in.nFaces(); ++f)
        if (in.owner[f] == c || in.neighbour[f] == c) fs.push_back(f);
    return fs;
}

Label otherCell(const Input& in, size_t f, Label c) {
    return in.owner[f] == c ? in.neighbour[f] : in.owner[f];
}

// Rewrites `in` so that phase 1 leaves interior cell c empty: c's faces first, each oriented
// out of c, so each goes to its neighbour X while n_X = 0 = n_c (a tie goes to the neighbour).
// With `emptyNeighbours`, X's other faces follow, oriented into their other cell Y, which then
// has n_Y <= 1 = n_X, so X keeps only c's face: all of c's neighbours end with n = 1 and
// phase 2's chain from c must go on from the one it takes (a chain of at least 2).
Input forceEmptyCell(const Input& in, Label c, bool emptyNeighbours) {
    Input out{in.nCells, {}, {}};
    std::vector<bool> done(in.nFaces(), false);
    auto emit = [&](size_t f, Label from) {
        out.owner.push_back(from);
        out.neighbour.push_back(otherCell(in, f, from));
        done[f] = true;
    };
    const std::vector<size_t> cFaces = facesOf(in, c);
    for (size_t f : cFaces)
        emit(f, c);
    if (emptyNeighbours)
        for (size_t f : cFaces) {
            const Label x = otherCell(in, f, c);
            for (size_t g : facesOf(in, x))
                if (!done[g]) emit(g, x);
        }
    for (size_t f = 0; f < in.nFaces(); ++f)
        if (!done[f]) {
            out.owner.push_back(in.owner[f]);
            out.neighbour.push_back(in.neighbour[f]);
        }
    return out;
}

// A path of cells 0 - 1 - ... - k, faces (i, i+1) in that order, then two boundary faces of k:
// phase 1 gives face i to cell i+1 (cell i+1 has n = 0 <= n_i when it comes), so cell 0 is
// empty and its chain must pull every face one cell down the path: a chain of length k.
Input pathOfCells(Label k) {
    Input in{k + 1, {}, {}};
    for (Label i = 0; i < k; ++i) {
        in.owner.push_back(i);
        in.neighbour.push_back(i + 1);
    }
    for (int b = 0; b < 2; ++b) {
        in.owner.push_back(k);
        in.neighbour.push_back(kNoCell);
    }
    return in;
}

// ---- meshes ---------------------------------------------------------------------------------

TEST(FaceSequences, HexBoxesOfManySizesAndJitters) {
    for (int nx = 1; nx <= 6; ++nx)
        for (int ny = 1; ny <= 5; ny += 2)
            for (int nz : {1, 2, 4, 7})
                for (double jitter : {0.0, 0.2}) {
                    const Input in = fromMesh(
                        makeHexBox({.nx = nx, .ny = ny, .nz = nz, .jitter = jitter, .seed = 3}));
                    SCOPED_TRACE(::testing::Message() << nx << "x" << ny << "x" << nz);
                    const FaceSequences s = run(in);
                    ASSERT_TRUE(invariantsHold(in, s));
                    // OpenFOAM order: every cell without boundary faces is the neighbour of its
                    // face to a lower cell, and a neighbour with n = 0 always gets its face.
                    EXPECT_EQ(s.repairedCells, 0);
                    EXPECT_EQ(s.frontCell, phase1Reference(in));
                    if (in.nCells <= 60) {
                        EXPECT_TRUE(matchesReference(in));
                    }
                }
}

TEST(FaceSequences, FanSplitPolyhedra) {
    std::mt19937 rng(11);
    for (int round = 0; round < 12; ++round) {
        const PolyMesh box = makeHexBox({.nx = 2 + round % 3, .ny = 3, .nz = 2 + round % 4});
        std::vector<Label> split;
        for (Label f = 0; f < box.nFaces(); ++f)
            if (rng() % 3 == 0) split.push_back(f);
        const Input in = fromMesh(splitFacesIntoFans(box, split));
        SCOPED_TRACE(::testing::Message() << "round " << round);
        EXPECT_TRUE(matchesReference(in));
        EXPECT_TRUE(matchesReference(shuffled(in, rng, true)));
    }
}

TEST(FaceSequences, FacesInRandomOrderAndOrientation) {
    std::mt19937 rng(5);
    const Input meshes[] = {
        fromMesh(makeHexBox({.nx = 3, .ny = 3, .nz = 3})),
        fromMesh(makeHexBox({.nx = 4, .ny = 2, .nz = 5})),
        fromMesh(splitFacesIntoFans(makeHexBox({.nx = 3, .ny = 3, .nz = 2}),
                                    std::vector<Label>{0, 3, 5, 8, 13, 21})),
    };
    for (const Input& mesh : meshes)
        for (int round = 0; round < 60; ++round) {
            SCOPED_TRACE(::testing::Message() << mesh.nCells << " cells, round " << round);
            EXPECT_TRUE(matchesReference(shuffled(mesh, rng, round % 2 == 1)));
        }
    // larger: the invariants only (the reference phase 2 is quadratic)
    const Input big = fromMesh(makeHexBox({.nx = 20, .ny = 17, .nz = 15}));
    for (int round = 0; round < 6; ++round) {
        const Input in = shuffled(big, rng, round % 2 == 1);
        EXPECT_TRUE(invariantsHold(in, run(in))) << "round " << round;
    }
}

TEST(FaceSequences, RandomCellGraphs) {
    std::mt19937 rng(17);
    for (int round = 0; round < 400; ++round) {
        const Label nCells = 1 + static_cast<Label>(rng() % 40);
        const double pBoundary = (round % 4) * 0.1;
        const Input in = randomCellGraph(rng, nCells, 4, pBoundary, static_cast<int>(rng() % 10));
        SCOPED_TRACE(::testing::Message() << "round " << round);
        ASSERT_TRUE(matchesReference(in));
        // >= 4 faces per cell: every chain ends (a cell it reaches always has a face left)
        EXPECT_NO_THROW(run(in));
    }
}

TEST(FaceSequences, Submeshes) {
    std::mt19937 rng(23);
    const Input box = fromMesh(makeHexBox({.nx = 6, .ny = 5, .nz = 4}));
    for (int round = 0; round < 80; ++round) {
        std::vector<bool> keep(static_cast<size_t>(box.nCells));
        const unsigned percent = 20 + rng() % 70;
        for (size_t c = 0; c < keep.size(); ++c)
            keep[c] = rng() % 100 < percent;
        Input in = submesh(box, keep);
        if (round % 2) in = shuffled(in, rng, true);
        SCOPED_TRACE(::testing::Message() << "round " << round << ", " << in.nCells << " cells");
        EXPECT_TRUE(matchesReference(in));
    }
    // a brick in the middle of a larger mesh: all its boundary is cut faces
    std::vector<bool> keep(static_cast<size_t>(box.nCells), false);
    for (int z = 1; z < 3; ++z)
        for (int y = 1; y < 4; ++y)
            for (int x = 1; x < 5; ++x)
                keep[static_cast<size_t>(x + 6 * (y + 5 * z))] = true;
    const Input brick = submesh(box, keep);
    EXPECT_EQ(brick.nCells, 24);
    EXPECT_TRUE(matchesReference(brick));
}

// ---- inputs that make phase 1 leave empty sequences -----------------------------------------

TEST(FaceSequences, CentralCellLeftEmptyByPhase1) {
    const Input box = fromMesh(makeHexBox({.nx = 3, .ny = 3, .nz = 3}));
    const Input in = forceEmptyCell(box, 13, false);
    ASSERT_EQ(emptiesAfterPhase1(in), 1); // the construction does what it claims
    const FaceSequences s = run(in);
    EXPECT_TRUE(invariantsHold(in, s));
    EXPECT_EQ(s.repairedCells, 1);
    EXPECT_EQ(s.longestChain, 1); // its neighbours have 5 or more faces after phase 1
    EXPECT_TRUE(matchesReference(in));
}

TEST(FaceSequences, ChainThroughAnEmptiedNeighbourInAHexBox) {
    const Input box = fromMesh(makeHexBox({.nx = 5, .ny = 5, .nz = 5, .jitter = 0.1}));
    const Label centre = 2 + 5 * (2 + 5 * 2);
    const Input in = forceEmptyCell(box, centre, true);
    std::vector<long> n;
    phase1Reference(in, &n);
    ASSERT_EQ(n[static_cast<size_t>(centre)], 0);
    for (size_t f : facesOf(in, centre))
        ASSERT_EQ(n[static_cast<size_t>(otherCell(in, f, centre))], 1);
    const FaceSequences s = run(in);
    EXPECT_TRUE(invariantsHold(in, s));
    EXPECT_EQ(s.repairedCells, 1);
    EXPECT_GE(s.longestChain, 2);
    EXPECT_TRUE(matchesReference(in));
}

TEST(FaceSequences, ChainsAlongAPathHaveItsLength) {
    for (Label k = 1; k <= 12; ++k) {
        const Input in = pathOfCells(k);
        const FaceSequences s = run(in);
        ASSERT_TRUE(invariantsHold(in, s)) << "k = " << k;
        EXPECT_EQ(s.repairedCells, 1);
        EXPECT_EQ(s.longestChain, k);
        for (Label i = 0; i < k; ++i) // every face pulled down to its owner
            EXPECT_EQ(s.frontCell[static_cast<size_t>(i)], i);
        EXPECT_TRUE(matchesReference(in));
    }
}

TEST(FaceSequences, SeveralChainsOneReport) {
    // two paths (lengths 3 and 5) side by side, numbered one after the other: two empty cells,
    // the report counts both and keeps the longer chain
    Input in = pathOfCells(3);
    const Input second = pathOfCells(5);
    for (size_t f = 0; f < second.nFaces(); ++f) {
        in.owner.push_back(second.owner[f] + in.nCells);
        in.neighbour.push_back(second.neighbour[f] == kNoCell ? kNoCell
                                                              : second.neighbour[f] + in.nCells);
    }
    in.nCells += second.nCells;
    const FaceSequences s = run(in);
    EXPECT_TRUE(invariantsHold(in, s));
    EXPECT_EQ(s.repairedCells, 2);
    EXPECT_EQ(s.longestChain, 5);
    EXPECT_TRUE(matchesReference(in));
}

// Brute force: random face orders and orientations of small inputs, kept where phase 1 leaves
// empty sequences; each must be repaired, face by face as the reference does it.
TEST(FaceSequences, RandomOrdersThatLeaveEmptySequences) {
    std::mt19937 rng(29);
    int found = 0, foundInMeshes = 0, chainsOver1 = 0;
    for (int round = 0; round < 10000; ++round) {
        const Input in =
            randomCellGraph(rng, 20 + static_cast<Label>(rng() % 40), 4, (round % 3) * 0.05, 0);
        if (emptiesAfterPhase1(in) == 0) continue;
        ++found;
        const FaceSequences s = run(in);
        ASSERT_TRUE(invariantsHold(in, s)) << "round " << round;
        ASSERT_TRUE(matchesReference(in)) << "round " << round;
        chainsOver1 += s.longestChain >= 2;
    }
    // Meshes: a random order leaves a cell empty only if the cell owns all its faces and each
    // neighbour is still empty when their face comes (about 2e-6 per interior cell of a
    // reoriented hex box), so the search orients the faces of a few random cells outward and
    // scatters them among the first faces of a random order.
    const Input box = fromMesh(makeHexBox({.nx = 4, .ny = 4, .nz = 4}));
    for (int round = 0; round < 300; ++round) {
        const Input mixed = shuffled(box, rng, true);
        std::vector<bool> early(mixed.nFaces(), false);
        Input in{mixed.nCells, {}, {}};
        for (int k = 0; k < 1 + round % 3; ++k) {
            const Label c = static_cast<Label>(rng() % static_cast<unsigned>(box.nCells));
            for (size_t f : facesOf(mixed, c))
                if (!early[f]) {
                    early[f] = true;
                    in.owner.push_back(c);
                    in.neighbour.push_back(otherCell(mixed, f, c));
                }
        }
        const size_t nEarly = in.nFaces(), spread = nEarly + rng() % 12;
        for (size_t f = 0; f < mixed.nFaces(); ++f)
            if (!early[f]) {
                in.owner.push_back(mixed.owner[f]);
                in.neighbour.push_back(mixed.neighbour[f]);
            }
        for (size_t f = 0; f < nEarly; ++f) { // the early faces at random places in the front
            const size_t to = f + rng() % (spread - f);
            std::swap(in.owner[f], in.owner[to]);
            std::swap(in.neighbour[f], in.neighbour[to]);
        }
        if (emptiesAfterPhase1(in) == 0) continue;
        ++foundInMeshes;
        const FaceSequences s = run(in);
        chainsOver1 += s.longestChain >= 2;
        ASSERT_TRUE(matchesReference(in)) << "mesh round " << round;
    }
    RecordProperty("emptyAfterPhase1Graphs", found);
    RecordProperty("emptyAfterPhase1Meshes", foundInMeshes);
    EXPECT_GE(found, 20); // the search does reach phase 2
    EXPECT_GE(foundInMeshes, 20);
    RecordProperty("chainsOver1", chainsOver1);
}

// Sparse random graphs (cells with 1 to 3 faces) make long chains and unrepairable cells; the
// implementation must agree with the reference on both, and stop. A chain gets stuck only at a
// cell with a single face (FaceSequences.hpp).
TEST(FaceSequences, SparseRandomGraphsLongChainsAndFailures) {
    std::mt19937 rng(31);
    int repaired = 0, failed = 0, longChains = 0;
    for (int round = 0; round < 1500; ++round) {
        const Input in = randomCellGraph(rng, 2 + static_cast<Label>(rng() % 25),
                                         1 + static_cast<int>(rng() % 3), 0.1, 0);
        ASSERT_TRUE(matchesReference(in)) << "round " << round;
        try {
            const FaceSequences s = run(in);
            repaired += s.repairedCells > 0;
            longChains += s.longestChain >= 3;
            EXPECT_LT(s.longestChain, in.nCells);
        } catch (const std::runtime_error&) {
            ++failed;
            const ReferenceResult ref = referenceSequences(in);
            ASSERT_TRUE(ref.failedCell);
            EXPECT_LE(facesOf(in, *ref.failedCell).size(), 1u) << "round " << round;
        }
    }
    RecordProperty("repaired", repaired);
    RecordProperty("longChains", longChains);
    RecordProperty("failed", failed);
    EXPECT_GE(repaired, 20);
    EXPECT_GE(longChains, 5);
    EXPECT_GE(failed, 5);
}

// Two faces per cell are enough for phase 2, however long its chains.
TEST(FaceSequences, TwoFacesPerCellAlwaysSucceed) {
    std::mt19937 rng(37);
    int repaired = 0, longChains = 0;
    for (int round = 0; round < 1500; ++round) {
        const Input in = randomCellGraph(rng, 2 + static_cast<Label>(rng() % 30), 2,
                                         (round % 3) * 0.05, static_cast<int>(rng() % 3));
        ASSERT_TRUE(matchesReference(in)) << "round " << round;
        const FaceSequences s = run(in); // a throw fails the test
        repaired += s.repairedCells > 0;
        longChains += s.longestChain >= 3;
    }
    RecordProperty("repaired", repaired);
    RecordProperty("longChains", longChains);
    EXPECT_GE(repaired, 50);
    EXPECT_GE(longChains, 5);
}

// ---- refused inputs -------------------------------------------------------------------------

std::string runtimeError(const Input& in) {
    try {
        run(in);
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(FaceSequences, CellWithoutFacesIsNamed) {
    // cells 0 and 1 share a face and have boundary faces; cell 2 has none
    const Input in{3, {0, 0, 1}, {1, kNoCell, kNoCell}};
    const std::string what = runtimeError(in);
    EXPECT_NE(what.find("cell 2 has no faces"), std::string::npos) << what;
    EXPECT_NE(runtimeError({1, {}, {}}).find("cell 0 has no faces"), std::string::npos);
}

TEST(FaceSequences, CellsWhoseFacesAreNeededElsewhereAreNamed) {
    // two cells, one face: phase 1 gives it to cell 1, cell 0 takes it and leaves cell 1 empty
    const std::string two = runtimeError({2, {0}, {1}});
    EXPECT_NE(two.find("cell 1 cannot get a face sequence"), std::string::npos) << two;
    EXPECT_NE(two.find("empty cell 0"), std::string::npos) << two;
    // a tree of 4 cells and 3 faces beside a healthy cell: one sequence short, whatever the order
    std::mt19937 rng(3);
    const Input tree{5, {0, 1, 1, 4, 4}, {1, 2, 3, kNoCell, kNoCell}};
    for (int round = 0; round < 20; ++round) {
        const Input in = shuffled(tree, rng, true);
        EXPECT_THROW(run(in), std::runtime_error);
        EXPECT_TRUE(matchesReference(in));
    }
}

// Phase 2 as §3.2.2 gives it is greedy: a chain never backs out of a neighbour it took a face
// from. Here cell 0's two neighbours tie at n = 1, the lower face index leads to cell 1, then to
// cell 2, whose only face the chain already took; the other way (cell 3, whose neighbour has 2
// faces) would have worked. This pins that behaviour: an error, naming the stuck cell. (Only a
// cell with a single face can be such a dead end, so meshes never meet it.)
TEST(FaceSequences, GreedyChainDoesNotBacktrack) {
    //                 f0      f1      f2      f3      f4
    const Input in{5, {1, 0, 0, 3, 4}, {2, 1, 3, 4, kNoCell}};
    std::vector<long> n;
    phase1Reference(in, &n);
    ASSERT_EQ(n, (std::vector<long>{0, 1, 1, 1, 2}));
    const std::string what = runtimeError(in);
    EXPECT_NE(what.find("cell 2 cannot get a face sequence"), std::string::npos) << what;
    EXPECT_TRUE(matchesReference(in));
    // yet an assignment exists: 0 <- f2, 1 <- f1, 2 <- f0, 3 <- f3, 4 <- f4
}

TEST(FaceSequences, BadLabelsAndSizes) {
    auto invalid = [](Label nCells, std::vector<Label> owner, std::vector<Label> neighbour) {
        EXPECT_THROW(buildFaceSequences(nCells, owner, neighbour), std::invalid_argument)
            << nCells << " cells";
    };
    invalid(2, {0, 1}, {1});           // sizes differ
    invalid(-1, {}, {});               // negative cell count
    invalid(2, {0, 2}, {1, kNoCell});  // owner too large
    invalid(2, {0, -1}, {1, kNoCell}); // owner negative
    invalid(2, {0, kNoCell}, {1, 0});  // owner kNoCell
    invalid(2, {0, 1}, {1, 2});        // neighbour too large
    invalid(3, {0, 1}, {1, -2});       // neighbour below kNoCell
    invalid(2, {0, 1}, {1, 1});        // owner == neighbour
    invalid(0, {0}, {kNoCell});        // no cells at all
    invalid(2, {0, 1}, {1, std::numeric_limits<Label>::max()});
    invalid(2, {0, std::numeric_limits<Label>::min()}, {1, kNoCell});
    // the message names the face
    try {
        buildFaceSequences(3, std::vector<Label>{0, 1, 2}, std::vector<Label>{1, 2, 2});
        ADD_FAILURE() << "no error";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("face 2"), std::string::npos) << e.what();
    }
    // nothing at all is fine
    const FaceSequences none = buildFaceSequences(0, {}, {});
    EXPECT_TRUE(none.frontCell.empty());
    EXPECT_EQ(none.repairedCells, 0);
}

} // namespace
