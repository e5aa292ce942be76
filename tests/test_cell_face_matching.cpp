// CellFaceMatching: cells written as face loops (each face twice, in any rotation, order and
// direction) come back as the face-based mesh they were made from.
#include "support/MeshGenerators.hpp"
#include "support/TestSupport.hpp"
#include "tsfsl/mesh/CellFaceMatching.hpp"
#include "tsfsl/mesh/FaceOrdering.hpp"
#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/MeshCheck.hpp"

#include <algorithm>
#include <gtest/gtest.h>
#include <random>
#include <stdexcept>

using namespace tsfsl;

namespace {

struct LoopOptions {
    bool rotate = false;     // start each loop at a random vertex
    bool shuffle = false;    // list each cell's faces in random order
    double flipFraction = 0; // reverse this fraction of loops (inward-pointing)
    std::uint64_t seed = 1;
};

// The cell-based form of `m`, as a VTK polyhedron file would hold it; counts the cells that got
// at least one reversed loop.
CellFaceLoops toLoops(const PolyMesh& m, const LoopOptions& o, Label* flippedCells = nullptr) {
    std::mt19937_64 rng(o.seed);
    const CellFaces cf = buildCellFaces(m);
    CellFaceLoops loops;
    Label flipped = 0;
    for (Label c = 0; c < m.nCells; ++c) {
        std::vector<Label> faces(cf.of(c).begin(), cf.of(c).end());
        if (o.shuffle) std::shuffle(faces.begin(), faces.end(), rng);
        bool any = false;
        for (Label f : faces) {
            const auto face = m.face(f);
            std::vector<Label> v(face.begin(), face.end());
            if (m.owner[static_cast<std::size_t>(f)] != c) std::reverse(v.begin(), v.end());
            if (o.rotate)
                std::rotate(v.begin(), v.begin() + static_cast<long>(rng() % v.size()), v.end());
            if (std::uniform_real_distribution<double>(0, 1)(rng) < o.flipFraction) {
                std::reverse(v.begin(), v.end());
                any = true;
            }
            loops.addLoop(v);
        }
        loops.endCell();
        flipped += any ? 1 : 0;
    }
    if (flippedCells) *flippedCells = flipped;
    return loops;
}

BoundaryFaceLabels patchLabels(const PolyMesh& m) {
    BoundaryFaceLabels l;
    for (std::size_t p = 0; p < m.patches.size(); ++p) {
        l.patches.push_back({m.patches[p].name, m.patches[p].type, 0, 0});
        for (Label f = m.patches[p].start; f < m.patches[p].start + m.patches[p].size; ++f) {
            const auto face = m.face(f);
            // written in another rotation, to show labels match by vertex set
            l.faceVertices.insert(l.faceVertices.end(), face.rbegin(), face.rend());
            l.faceOffsets.push_back(static_cast<Offset>(l.faceVertices.size()));
            l.facePatch.push_back(static_cast<Label>(p));
        }
    }
    return l;
}

PolyMesh testMesh(int trial) {
    HexBoxOptions o;
    o.nx = 2 + trial % 3, o.ny = 2 + trial % 2, o.nz = 2, o.jitter = 0.2, o.seed = trial + 1;
    PolyMesh m = makeHexBox(o);
    if (trial % 2) {
        std::vector<Label> some;
        for (Label f = 0; f < m.nFaces(); f += 2)
            some.push_back(f);
        m = splitFacesIntoFans(m, some);
    }
    return m;
}

void expectSameMesh(const PolyMesh& ref, const PolyMesh& m, bool samePatches) {
    EXPECT_EQ(m.nCells, ref.nCells);
    EXPECT_EQ(m.nFaces(), ref.nFaces());
    EXPECT_EQ(m.nInternalFaces, ref.nInternalFaces);
    EXPECT_EQ(m.nPoints(), ref.nPoints());
    EXPECT_TRUE(isUpperTriangular(m));
    EXPECT_FALSE(checkMesh(m).fatal());
    // Cells keep their numbers: each cell's volume and centre are the reference's.
    const MeshGeometry a = computeMeshGeometry(ref), b = computeMeshGeometry(m);
    for (Label c = 0; c < ref.nCells; ++c) {
        const auto i = static_cast<std::size_t>(c);
        EXPECT_NEAR(b.cells[i].volume, a.cells[i].volume, 1e-14) << "cell " << c;
        EXPECT_NEAR(norm(b.cells[i].centre - a.cells[i].centre), 0, 1e-13) << "cell " << c;
        EXPECT_GT(b.cells[i].volume, 0);
    }
    if (samePatches) {
        ASSERT_EQ(m.patches.size(), ref.patches.size());
        for (std::size_t p = 0; p < ref.patches.size(); ++p) {
            EXPECT_EQ(m.patches[p].name, ref.patches[p].name);
            EXPECT_EQ(m.patches[p].size, ref.patches[p].size);
            EXPECT_NEAR(test::patchArea(m, m.patches[p]), test::patchArea(ref, ref.patches[p]),
                        1e-12);
        }
    }
}

} // namespace

TEST(CellFaceMatching, RecoversTheFaceMeshFromOutwardLoops) {
    for (int trial = 0; trial < 12; ++trial) {
        SCOPED_TRACE(trial);
        const PolyMesh ref = testMesh(trial);
        LoopOptions lo;
        lo.rotate = trial % 3 != 0, lo.shuffle = trial % 2 == 0, lo.seed = trial;
        const BoundaryFaceLabels labels = patchLabels(ref);
        CellFaceMatchReport rep;
        const PolyMesh m = matchCellFaces(ref.points, toLoops(ref, lo), &labels, {}, &rep);
        expectSameMesh(ref, m, true);
        EXPECT_EQ(rep.reorientedCells, 0);
        EXPECT_EQ(rep.unorientableCells, 0);
        EXPECT_EQ(rep.unmatchedLabels, 0);
        EXPECT_EQ(rep.defaultPatchFaces, 0);
        // Hex boxes are generated in OpenFOAM's order: the very same faces in the same places.
        if (!lo.rotate && trial % 2 == 0) {
            EXPECT_EQ(m.owner, ref.owner);
            EXPECT_EQ(m.neighbour, ref.neighbour);
        }
    }
}

TEST(CellFaceMatching, RepairsInwardAndMixedLoops) {
    for (int trial = 0; trial < 12; ++trial) {
        SCOPED_TRACE(trial);
        const PolyMesh ref = testMesh(trial);
        LoopOptions lo;
        lo.rotate = true, lo.shuffle = true, lo.flipFraction = 0.3, lo.seed = 100 + trial;
        Label flippedCells = 0;
        const CellFaceLoops loops = toLoops(ref, lo, &flippedCells);
        ASSERT_GT(flippedCells, 0);
        CellFaceMatchReport rep;
        const PolyMesh m = matchCellFaces(ref.points, loops, nullptr, {}, &rep);
        expectSameMesh(ref, m, false);
        EXPECT_EQ(rep.reorientedCells, flippedCells);
        EXPECT_EQ(rep.unorientableCells, 0);
        // No labels: every boundary face in the one default patch.
        ASSERT_EQ(m.patches.size(), 1u);
        EXPECT_EQ(m.patches[0].name, "defaultFaces");
        EXPECT_EQ(m.patches[0].size, ref.nBoundaryFaces());
        EXPECT_EQ(rep.defaultPatchFaces, ref.nBoundaryFaces());
    }
}

TEST(CellFaceMatching, AllLoopsInwardIsOneFlip) {
    const PolyMesh ref = testMesh(1);
    LoopOptions lo;
    lo.flipFraction = 1.0; // every loop reversed: consistent, but negative volume
    Label flipped = 0;
    CellFaceMatchReport rep;
    const PolyMesh m = matchCellFaces(ref.points, toLoops(ref, lo, &flipped), nullptr, {}, &rep);
    EXPECT_EQ(rep.reorientedCells, ref.nCells);
    expectSameMesh(ref, m, false);
}

TEST(CellFaceMatching, UnlabelledBoundaryFacesGoToTheDefaultPatch) {
    const PolyMesh ref = testMesh(0);
    BoundaryFaceLabels labels = patchLabels(ref);
    // Keep only the first patch's labels, plus one label that matches no boundary face.
    const Label n0 = ref.patches[0].size;
    labels.facePatch.resize(static_cast<std::size_t>(n0));
    labels.faceOffsets.resize(static_cast<std::size_t>(n0) + 1);
    labels.faceVertices.resize(static_cast<std::size_t>(labels.faceOffsets.back()));
    const auto internal = ref.face(0);
    labels.faceVertices.insert(labels.faceVertices.end(), internal.begin(), internal.end());
    labels.faceOffsets.push_back(static_cast<Offset>(labels.faceVertices.size()));
    labels.facePatch.push_back(0);
    CellFaceMatchReport rep;
    const PolyMesh m = matchCellFaces(ref.points, toLoops(ref, {}), &labels, {}, &rep);
    ASSERT_EQ(m.patches.size(), ref.patches.size() + 1); // all named patches kept, + default
    EXPECT_EQ(m.patches[0].size, n0);
    for (std::size_t p = 1; p < ref.patches.size(); ++p)
        EXPECT_EQ(m.patches[p].size, 0);
    EXPECT_EQ(m.patches.back().name, "defaultFaces");
    EXPECT_EQ(m.patches.back().size, ref.nBoundaryFaces() - n0);
    EXPECT_EQ(rep.unmatchedLabels, 1);
    EXPECT_EQ(rep.defaultPatchFaces, ref.nBoundaryFaces() - n0);
}

TEST(CellFaceMatching, OpenCellIsUnorientableAndReported) {
    // A cube with its top face missing: the loops are not a closed surface.
    const std::vector<Vec3> pts{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    CellFaceLoops loops;
    for (const std::vector<Label>& f : std::vector<std::vector<Label>>{
             {0, 3, 2, 1}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {0, 4, 7, 3}})
        loops.addLoop(f);
    loops.endCell();
    CellFaceMatchReport rep;
    const PolyMesh m = matchCellFaces(pts, loops, nullptr, {}, &rep);
    EXPECT_EQ(rep.unorientableCells, 1);
    EXPECT_EQ(m.nFaces(), 5);
    const MeshCheckReport check = checkMesh(m);
    const CheckFinding* open = check.find("openCells"); // checkMesh sees the open cell
    ASSERT_NE(open, nullptr);
    EXPECT_EQ(open->count, 1);
}

TEST(CellFaceMatching, FaceSharedByThreeCellsIsReported) {
    // Three tetrahedra on one triangle (0 1 2): a non-manifold face.
    const std::vector<Vec3> pts{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, -1}, {1, 1, 1}};
    CellFaceLoops loops;
    for (Label apex : {3, 4, 5}) {
        loops.addLoop(std::vector<Label>{0, 2, 1});
        loops.addLoop(std::vector<Label>{0, 1, apex});
        loops.addLoop(std::vector<Label>{1, 2, apex});
        loops.addLoop(std::vector<Label>{2, 0, apex});
        loops.endCell();
    }
    CellFaceMatchReport rep;
    const PolyMesh m = matchCellFaces(pts, loops, nullptr, {}, &rep);
    EXPECT_EQ(rep.overSharedFaces, 1);
    EXPECT_EQ(m.nInternalFaces, 1);
    EXPECT_EQ(m.nCells, 3);
}

TEST(CellFaceMatching, BadLoopsThrowNamingTheCell) {
    const std::vector<Vec3> pts{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    CellFaceLoops ok;
    ok.addLoop(std::vector<Label>{0, 2, 1});
    ok.endCell();
    CellFaceLoops bad = ok;
    bad.addLoop(std::vector<Label>{0, 1, 7});
    bad.endCell();
    try {
        (void)matchCellFaces(pts, bad);
        FAIL() << "expected std::invalid_argument";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("cell 1, face 0"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
    }
    CellFaceLoops tiny = ok;
    tiny.addLoop(std::vector<Label>{0, 1});
    tiny.endCell();
    EXPECT_THROW((void)matchCellFaces(pts, tiny), std::invalid_argument);
}
