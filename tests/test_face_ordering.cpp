// FaceOrdering: any face order and orientation goes to OpenFOAM's upper-triangular order with the
// same geometry, and an ordered mesh is left alone.
#include "support/MeshGenerators.hpp"
#include "tsfsl/mesh/FaceOrdering.hpp"
#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/MeshCheck.hpp"

#include <algorithm>
#include <gtest/gtest.h>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>

using namespace tsfsl;

namespace {

// A face as (sorted vertex set) -> (owner-side normal sign tested via area vector), for
// comparing meshes whose faces were renumbered.
std::map<std::vector<Label>, std::pair<Vec3, std::pair<Label, Label>>>
faceTable(const PolyMesh& m) {
    std::map<std::vector<Label>, std::pair<Vec3, std::pair<Label, Label>>> t;
    for (Label f = 0; f < m.nFaces(); ++f) {
        const auto face = m.face(f);
        std::vector<Label> key(face.begin(), face.end());
        std::sort(key.begin(), key.end());
        t[key] = {faceGeometry(m.points, face).area,
                  {m.owner[static_cast<std::size_t>(f)], m.neighbour[static_cast<std::size_t>(f)]}};
    }
    return t;
}

// Shuffles the faces of `m`, flips about half of the internal ones (loop reversed, cells
// swapped) and returns the per-face patch index the ordering needs.
std::vector<Label> scramble(PolyMesh& m, std::mt19937& rng) {
    std::vector<Label> patchOf(static_cast<std::size_t>(m.nFaces()), -1);
    for (std::size_t p = 0; p < m.patches.size(); ++p)
        std::fill_n(patchOf.begin() + m.patches[p].start, m.patches[p].size, static_cast<Label>(p));
    std::vector<Label> order(static_cast<std::size_t>(m.nFaces()));
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    PolyMesh s = m;
    s.faceVertices.clear();
    s.faceOffsets = {0};
    s.owner.clear();
    s.neighbour.clear();
    std::vector<Label> facePatch;
    for (Label f : order) {
        auto face = m.face(f);
        std::vector<Label> v(face.begin(), face.end());
        Label o = m.owner[static_cast<std::size_t>(f)],
              n = m.neighbour[static_cast<std::size_t>(f)];
        if (n != kNoCell && rng() % 2) {
            std::reverse(v.begin(), v.end());
            std::swap(o, n);
        }
        s.faceVertices.insert(s.faceVertices.end(), v.begin(), v.end());
        s.faceOffsets.push_back(static_cast<Offset>(s.faceVertices.size()));
        s.owner.push_back(o);
        s.neighbour.push_back(n);
        facePatch.push_back(patchOf[static_cast<std::size_t>(f)]);
    }
    for (Patch& p : s.patches)
        p.start = 0, p.size = 0; // recomputed by the ordering
    s.nInternalFaces = 0;
    m = std::move(s);
    return facePatch;
}

double totalVolume(const PolyMesh& m) {
    const MeshGeometry g = computeMeshGeometry(m);
    double v = 0;
    for (const CellGeometry& c : g.cells)
        v += c.volume;
    return v;
}

} // namespace

TEST(FaceOrdering, ScrambledMeshesComeBackInOrder) {
    std::mt19937 rng(7);
    for (int trial = 0; trial < 20; ++trial) {
        HexBoxOptions o;
        o.nx = 2 + trial % 4, o.ny = 3, o.nz = 1 + trial % 3, o.jitter = 0.2, o.seed = trial;
        PolyMesh ref = makeHexBox(o);
        if (trial % 2) { // polyhedra: some faces split into fans (same face between two cells)
            std::vector<Label> some;
            for (Label f = 0; f < ref.nFaces(); f += 3)
                some.push_back(f);
            ref = splitFacesIntoFans(ref, some);
        }
        PolyMesh m = ref;
        const std::vector<Label> facePatch = scramble(m, rng);
        const FaceOrderingReport r = orderFacesUpperTriangular(m, facePatch);
        EXPECT_TRUE(r.changed);
        EXPECT_TRUE(isUpperTriangular(m)) << "trial " << trial;
        EXPECT_EQ(m.nInternalFaces, ref.nInternalFaces);
        ASSERT_EQ(m.patches.size(), ref.patches.size());
        for (std::size_t p = 0; p < m.patches.size(); ++p) {
            EXPECT_EQ(m.patches[p].name, ref.patches[p].name);
            EXPECT_EQ(m.patches[p].start, ref.patches[p].start);
            EXPECT_EQ(m.patches[p].size, ref.patches[p].size);
        }
        // Same faces with the same owner, neighbour and area vector (so normals out of owner).
        const auto a = faceTable(ref), b = faceTable(m);
        ASSERT_EQ(a.size(), b.size());
        for (const auto& [key, val] : a) {
            const auto it = b.find(key);
            ASSERT_NE(it, b.end());
            EXPECT_EQ(it->second.second, val.second);
            EXPECT_NEAR(norm(it->second.first - val.first), 0, 1e-14);
        }
        const MeshCheckReport check = checkMesh(m);
        EXPECT_FALSE(check.fatal());
        EXPECT_NEAR(totalVolume(m), totalVolume(ref), 1e-12);
        // The generator's internal faces are in OpenFOAM's order: the same cells in each place
        // (boundary faces keep their input order within a patch, which was shuffled).
        const auto nInt = static_cast<std::ptrdiff_t>(ref.nInternalFaces);
        EXPECT_TRUE(std::equal(m.owner.begin(), m.owner.begin() + nInt, ref.owner.begin()));
        EXPECT_TRUE(
            std::equal(m.neighbour.begin(), m.neighbour.begin() + nInt, ref.neighbour.begin()));
    }
}

TEST(FaceOrdering, OrderedMeshIsLeftAlone) {
    HexBoxOptions o;
    o.nx = 3, o.ny = 2, o.nz = 2;
    PolyMesh m = makeHexBox(o);
    const PolyMesh before = m;
    ASSERT_TRUE(isUpperTriangular(m));
    const FaceOrderingReport r = orderFacesUpperTriangular(m);
    EXPECT_FALSE(r.changed);
    EXPECT_EQ(r.flippedFaces, 0);
    EXPECT_EQ(m.faceVertices, before.faceVertices);
    EXPECT_EQ(m.faceOffsets, before.faceOffsets);
    EXPECT_EQ(m.owner, before.owner);
}

TEST(FaceOrdering, FlipKeepsFirstVertexAndCountsFlips) {
    HexBoxOptions o;
    o.nx = 2, o.ny = 1, o.nz = 1;
    PolyMesh m = makeHexBox(o);
    ASSERT_EQ(m.nInternalFaces, 1);
    const std::vector<Label> orig(m.face(0).begin(), m.face(0).end());
    // Flip the one internal face by hand: loop reversed, owner and neighbour swapped.
    std::reverse(m.faceVertices.begin(), m.faceVertices.begin() + 4);
    std::swap(m.owner[0], m.neighbour[0]);
    const FaceOrderingReport r = orderFacesUpperTriangular(m);
    EXPECT_EQ(r.flippedFaces, 1);
    EXPECT_EQ(m.owner[0], 0);
    EXPECT_EQ(m.neighbour[0], 1);
    const std::vector<Label> now(m.face(0).begin(), m.face(0).end());
    // The hand-flipped loop was (o3 o2 o1 o0); flipping back keeps its first vertex (as
    // OpenFOAM's face::reverseFace does): (o3 o0 o1 o2), the original loop rotated.
    EXPECT_EQ(now, (std::vector<Label>{orig[3], orig[0], orig[1], orig[2]}));
    EXPECT_FALSE(checkMesh(m).fatal());
}

TEST(FaceOrdering, DetectsDisorder) {
    HexBoxOptions o;
    o.nx = 3, o.ny = 1, o.nz = 1;
    PolyMesh m = makeHexBox(o);
    ASSERT_TRUE(isUpperTriangular(m));
    std::swap(m.owner[0], m.neighbour[0]);
    EXPECT_FALSE(isUpperTriangular(m));
}

TEST(FaceOrdering, BadPatchIndexThrows) {
    HexBoxOptions o;
    PolyMesh m = makeHexBox(o);
    std::vector<Label> facePatch(static_cast<std::size_t>(m.nFaces()), 99);
    EXPECT_THROW(orderFacesUpperTriangular(m, facePatch), std::invalid_argument);
    facePatch.pop_back();
    EXPECT_THROW(orderFacesUpperTriangular(m, facePatch), std::invalid_argument);
}
