#include "support/MeshGenerators.hpp"
#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/MeshCheck.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <gtest/gtest.h>
#include <limits>
#include <random>
#include <set>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

using namespace tsfsl;

namespace {

// The libmesh tests run every check, -allGeometry ones included.
const tsfsl::MeshCheckOptions kAllChecks{.allChecks = true};

using Ids = std::vector<std::int64_t>;
using Faces = std::vector<std::vector<Label>>;

const std::vector<std::string> kOrder{
    "indexRange",      "smallFaces",   "repeatedVertices", "duplicateFaces",
    "unusedPoints",    "fewFaceCells", "openCells",        "inconsistentOrientation",
    "negativeVolumes", "facePyramids", "warpedFaces",      "concaveCells"};
const std::set<std::string> kGeometric{"openCells",       "inconsistentOrientation",
                                       "negativeVolumes", "facePyramids",
                                       "warpedFaces",     "concaveCells"};

PolyMesh box(int nx, int ny, int nz, double jitter = 0, std::uint64_t seed = 1) {
    HexBoxOptions o;
    o.nx = nx, o.ny = ny, o.nz = nz, o.jitter = jitter, o.seed = seed;
    return makeHexBox(o);
}

std::set<std::string> firing(const MeshCheckReport& r) {
    std::set<std::string> names;
    for (const CheckFinding& f : r.findings)
        if (f.count > 0) names.insert(f.name);
    return names;
}

Ids idsOf(const MeshCheckReport& r, const std::string& name) {
    return r.find(name)->firstIds;
}

Faces facesOf(const PolyMesh& m) {
    Faces faces;
    for (Label f = 0; f < m.nFaces(); ++f)
        faces.emplace_back(m.face(f).begin(), m.face(f).end());
    return faces;
}

void setFaces(PolyMesh& m, const Faces& faces) {
    m.faceOffsets.assign(1, 0);
    m.faceVertices.clear();
    for (const auto& f : faces) {
        m.faceVertices.insert(m.faceVertices.end(), f.begin(), f.end());
        m.faceOffsets.push_back(static_cast<Offset>(m.faceVertices.size()));
    }
}

void setFace(PolyMesh& m, Label f, std::vector<Label> verts) {
    Faces faces = facesOf(m);
    faces[static_cast<std::size_t>(f)] = std::move(verts);
    setFaces(m, faces);
}

// Removes face f, keeping nInternalFaces and the patch ranges consistent.
void removeFace(PolyMesh& m, Label f) {
    Faces faces = facesOf(m);
    faces.erase(faces.begin() + f);
    m.owner.erase(m.owner.begin() + f);
    m.neighbour.erase(m.neighbour.begin() + f);
    setFaces(m, faces);
    if (f < m.nInternalFaces) --m.nInternalFaces;
    for (Patch& p : m.patches) {
        if (f >= p.start && f < p.start + p.size)
            --p.size;
        else if (p.start > f)
            --p.start;
    }
}

// Appends a boundary face to the last patch.
void appendBoundaryFace(PolyMesh& m, std::vector<Label> verts, Label owner) {
    Faces faces = facesOf(m);
    faces.push_back(std::move(verts));
    setFaces(m, faces);
    m.owner.push_back(owner);
    m.neighbour.push_back(kNoCell);
    ++m.patches.back().size;
}

Label findFace(const PolyMesh& m, Label owner, Label neighbour) {
    for (Label f = 0; f < m.nFaces(); ++f)
        if (m.owner[static_cast<std::size_t>(f)] == owner &&
            m.neighbour[static_cast<std::size_t>(f)] == neighbour)
            return f;
    return -1;
}

void expectGeometrySkipped(const MeshCheckReport& r, bool skipped) {
    for (const CheckFinding& f : r.findings)
        EXPECT_EQ(f.skipped, skipped && kGeometric.count(f.name) > 0) << f.name;
}

// An independent statement of what indexRange must accept, for the fuzz test.
bool indicesValid(const PolyMesh& m) {
    const std::size_t nF = m.owner.size();
    if (m.neighbour.size() != nF || m.faceOffsets.size() != nF + 1) return false;
    if (m.faceOffsets[0] != 0 || m.faceOffsets.back() != static_cast<Offset>(m.faceVertices.size()))
        return false;
    if (m.nCells < 0 || m.nInternalFaces < 0 || static_cast<std::size_t>(m.nInternalFaces) > nF)
        return false;
    for (std::size_t f = 0; f < nF; ++f) {
        if (m.faceOffsets[f] > m.faceOffsets[f + 1] || m.faceOffsets[f] < 0) return false;
        if (m.faceOffsets[f + 1] > static_cast<Offset>(m.faceVertices.size())) return false;
        for (Offset i = m.faceOffsets[f]; i < m.faceOffsets[f + 1]; ++i) {
            const Label v = m.faceVertices[static_cast<std::size_t>(i)];
            if (v < 0 || v >= m.nPoints()) return false;
        }
        const Label o = m.owner[f], n = m.neighbour[f];
        if (o < 0 || o >= m.nCells) return false;
        if (f < static_cast<std::size_t>(m.nInternalFaces)) {
            if (n < 0 || n >= m.nCells || n == o) return false;
        } else if (n != kNoCell) {
            return false;
        }
    }
    return true;
}

} // namespace

TEST(MeshCheck, CleanBoxReportsEveryCheckInOrder) {
    const MeshCheckReport r = checkMesh(box(3, 4, 5), kAllChecks);
    ASSERT_EQ(r.findings.size(), kOrder.size());
    for (std::size_t i = 0; i < kOrder.size(); ++i) {
        const CheckFinding& f = r.findings[i];
        EXPECT_EQ(f.name, kOrder[i]);
        EXPECT_EQ(f.count, 0) << f.name;
        EXPECT_TRUE(f.firstIds.empty()) << f.name;
        EXPECT_FALSE(f.skipped) << f.name;
        EXPECT_FALSE(f.description.empty()) << f.name;
        const bool fatal =
            f.name == "indexRange" || f.name == "smallFaces" || f.name == "fewFaceCells";
        EXPECT_EQ(f.severity, fatal ? CheckSeverity::Fatal : CheckSeverity::Warning) << f.name;
    }
    EXPECT_EQ(r.find("unusedPoints")->entity, "point");
    EXPECT_EQ(r.find("openCells")->entity, "cell");
    EXPECT_EQ(r.find("facePyramids")->entity, "face");
    EXPECT_EQ(r.find("noSuchCheck"), nullptr);
    EXPECT_FALSE(r.fatal());
}

class JitteredBoxCheck : public ::testing::TestWithParam<std::tuple<int, int, int, std::uint64_t>> {
};

TEST_P(JitteredBoxCheck, IsClean) {
    const auto [nx, ny, nz, seed] = GetParam();
    const MeshCheckReport r = checkMesh(box(nx, ny, nz, 0.25, seed), kAllChecks);
    // Mildly jittered hexahedra pass every check, concaveCells (face-centre test, as checkMesh)
    // included, although their warped faces make them non-convex by isCellConvex's vertex test.
    for (const CheckFinding& f : r.findings) {
        EXPECT_FALSE(f.skipped) << f.name;
        EXPECT_EQ(f.count, 0) << f.name;
    }
}

INSTANTIATE_TEST_SUITE_P(Sizes, JitteredBoxCheck,
                         ::testing::Values(std::make_tuple(1, 1, 1, 3ULL),
                                           std::make_tuple(4, 4, 4, 1ULL),
                                           std::make_tuple(7, 3, 5, 11ULL),
                                           std::make_tuple(10, 10, 10, 2024ULL)));

TEST(MeshCheck, OutOfRangeVertex) {
    PolyMesh m = box(3, 3, 3);
    const Label f = 17;
    m.faceVertices[static_cast<std::size_t>(m.faceOffsets[f]) + 2] = m.nPoints();
    const MeshCheckReport r = checkMesh(m, kAllChecks);
    EXPECT_EQ(firing(r), std::set<std::string>{"indexRange"});
    EXPECT_EQ(idsOf(r, "indexRange"), Ids{f});
    EXPECT_TRUE(r.fatal());
    expectGeometrySkipped(r, true);

    PolyMesh neg = box(3, 3, 3);
    neg.faceVertices[static_cast<std::size_t>(neg.faceOffsets[40])] = -7;
    const MeshCheckReport rn = checkMesh(neg, kAllChecks);
    EXPECT_EQ(firing(rn), std::set<std::string>{"indexRange"});
    EXPECT_EQ(idsOf(rn, "indexRange"), Ids{40});
}

TEST(MeshCheck, BadOwnerAndNeighbourLabels) {
    const PolyMesh good = box(3, 3, 3);
    const Label boundary = good.nInternalFaces + 5;
    {
        PolyMesh m = good;
        m.owner[static_cast<std::size_t>(boundary)] = -1;
        const MeshCheckReport r = checkMesh(m, kAllChecks);
        EXPECT_EQ(firing(r), std::set<std::string>{"indexRange"});
        EXPECT_EQ(idsOf(r, "indexRange"), Ids{boundary});
        expectGeometrySkipped(r, true);
    }
    {
        PolyMesh m = good;
        m.neighbour[30] = m.nCells;
        const MeshCheckReport r = checkMesh(m, kAllChecks);
        EXPECT_EQ(firing(r), std::set<std::string>{"indexRange"});
        EXPECT_EQ(idsOf(r, "indexRange"), Ids{30});
    }
    {
        // owner == neighbour: the face counts once for its cell; that cell still has 5 faces.
        PolyMesh m = good;
        m.neighbour[12] = m.owner[12];
        const MeshCheckReport r = checkMesh(m, kAllChecks);
        EXPECT_EQ(firing(r), std::set<std::string>{"indexRange"});
        EXPECT_EQ(idsOf(r, "indexRange"), Ids{12});
    }
    {
        // A boundary face among the internal ones, and an internal one among the boundary ones.
        PolyMesh m = good;
        m.neighbour[3] = kNoCell;
        m.neighbour[static_cast<std::size_t>(boundary)] = 0;
        const MeshCheckReport r = checkMesh(m, kAllChecks);
        EXPECT_EQ(firing(r), std::set<std::string>{"indexRange"});
        EXPECT_EQ(idsOf(r, "indexRange"), (Ids{3, boundary}));
    }
}

TEST(MeshCheck, FaceWithTwoVertices) {
    PolyMesh m = box(3, 3, 3);
    const Label f = 20;
    const std::span<const Label> fv = m.face(f);
    setFace(m, f, {fv[0], fv[1]});
    const MeshCheckReport r = checkMesh(m, kAllChecks);
    EXPECT_EQ(firing(r), std::set<std::string>{"smallFaces"});
    EXPECT_EQ(idsOf(r, "smallFaces"), Ids{f});
    EXPECT_TRUE(r.fatal());
    expectGeometrySkipped(r, true);
}

TEST(MeshCheck, RepeatedVertex) {
    // a b c d -> a b b c d: same polygon, same area vector, so nothing else changes.
    PolyMesh m = box(3, 3, 3);
    const Label f = 9;
    const std::vector<Label> fv(m.face(f).begin(), m.face(f).end());
    setFace(m, f, {fv[0], fv[1], fv[1], fv[2], fv[3]});
    const MeshCheckReport r = checkMesh(m, kAllChecks);
    EXPECT_EQ(firing(r), std::set<std::string>{"repeatedVertices"});
    EXPECT_EQ(idsOf(r, "repeatedVertices"), Ids{f});
    EXPECT_FALSE(r.fatal());
    expectGeometrySkipped(r, false);
}

TEST(MeshCheck, DuplicateFaceFromABaffle) {
    // Internal face f split into two boundary faces on the same vertices (a baffle): every cell
    // stays closed and consistent, and the second copy is a duplicate of the first.
    PolyMesh m = box(3, 3, 3);
    const Label f = 25;
    const std::vector<Label> fv(m.face(f).begin(), m.face(f).end());
    const Label own = m.owner[f], nei = m.neighbour[f];
    removeFace(m, f);
    appendBoundaryFace(m, fv, own);
    appendBoundaryFace(m, {fv[0], fv[3], fv[2], fv[1]}, nei);
    const MeshCheckReport r = checkMesh(m, kAllChecks);
    EXPECT_EQ(firing(r), std::set<std::string>{"duplicateFaces"});
    EXPECT_EQ(idsOf(r, "duplicateFaces"), Ids{m.nFaces() - 1});
}

TEST(MeshCheck, DuplicateFacesOnACrowdedVertex) {
    // Many faces sharing their smallest vertex take the sorted-bucket path: only exact copies
    // (in any rotation or direction) are duplicates, distinct sets on the same vertex are not.
    PolyMesh m = box(2, 2, 2);
    Faces faces = facesOf(m);
    const Label extraCell = m.nCells;
    const Label base = m.nPoints();
    for (int i = 0; i < 40; ++i)
        m.points.push_back({10.0 + i, 0.1 * i * i, 1});
    const Label hub = 0; // the smallest label, so every new face is bucketed on it
    for (Label i = 0; i + 1 < 40; ++i) {
        faces.push_back({hub, base + i, base + i + 1});
        m.owner.push_back(extraCell);
        m.neighbour.push_back(kNoCell);
    }
    // Copies of the 5th and 20th new face, rotated and reversed.
    const auto first = static_cast<Label>(faces.size());
    faces.push_back({base + 5, base + 6, hub});
    faces.push_back({base + 21, base + 20, hub});
    faces.push_back({hub, base + 6, base + 5});
    for (int i = 0; i < 3; ++i)
        m.owner.push_back(extraCell), m.neighbour.push_back(kNoCell);
    setFaces(m, faces);
    m.patches.back().size += 42;
    m.nCells += 1;
    const MeshCheckReport r = checkMesh(m, kAllChecks);
    EXPECT_EQ(r.find("duplicateFaces")->count, 3);
    EXPECT_EQ(idsOf(r, "duplicateFaces"), (Ids{first, first + 1, first + 2}));
}

TEST(MeshCheck, UnusedPoint) {
    PolyMesh m = box(3, 3, 3);
    m.points.push_back({5, 5, 5});
    const MeshCheckReport r = checkMesh(m, kAllChecks);
    EXPECT_EQ(firing(r), std::set<std::string>{"unusedPoints"});
    EXPECT_EQ(idsOf(r, "unusedPoints"), Ids{m.nPoints() - 1});
}

TEST(MeshCheck, CellWithThreeFaces) {
    // A new cell made of three triangles on four new points: an open tetrahedron.
    PolyMesh m = box(3, 3, 3);
    const Label b = m.nPoints();
    m.points.insert(m.points.end(), {{5, 5, 5}, {6, 5, 5}, {5, 6, 5}, {5, 5, 6}});
    const Label cell = m.nCells++;
    appendBoundaryFace(m, {b, b + 2, b + 1}, cell);
    appendBoundaryFace(m, {b, b + 1, b + 3}, cell);
    appendBoundaryFace(m, {b, b + 3, b + 2}, cell);
    const MeshCheckReport r = checkMesh(m, kAllChecks);
    EXPECT_EQ(firing(r), std::set<std::string>{"fewFaceCells"});
    EXPECT_EQ(idsOf(r, "fewFaceCells"), Ids{cell});
    EXPECT_TRUE(r.fatal());
    expectGeometrySkipped(r, true);
}

TEST(MeshCheck, FlippedInternalFace) {
    // The middle cell's +x face reversed. checkMesh sees it as an incorrectly oriented face and
    // (its area vector no longer cancelling) both cells as open; its edges now run with those of
    // the 4 faces around it in each cell; and its inward "outward" normal makes both concave.
    PolyMesh m = box(3, 3, 3);
    const Label f = findFace(m, 13, 14);
    ASSERT_GE(f, 0);
    const std::vector<Label> fv(m.face(f).begin(), m.face(f).end());
    setFace(m, f, {fv[3], fv[2], fv[1], fv[0]});
    const MeshCheckReport r = checkMesh(m, kAllChecks);
    EXPECT_EQ(firing(r), (std::set<std::string>{"openCells", "inconsistentOrientation",
                                                "facePyramids", "concaveCells"}));
    EXPECT_EQ(idsOf(r, "facePyramids"), Ids{f});
    EXPECT_EQ(idsOf(r, "openCells"), (Ids{13, 14}));
    EXPECT_EQ(idsOf(r, "concaveCells"), (Ids{13, 14}));
    EXPECT_EQ(r.find("inconsistentOrientation")->count, 9);
    const Ids io = idsOf(r, "inconsistentOrientation");
    EXPECT_NE(std::find(io.begin(), io.end(), f), io.end());
    EXPECT_TRUE(std::is_sorted(io.begin(), io.end()));
}

TEST(MeshCheck, InvertedCell) {
    // Three cells in a row along x; folding the plane between the middle and the last cell back
    // past the first plane turns the middle cell inside out. All six of its face pyramids then
    // have the wrong sign, and its (now inward) face normals make it concave as well.
    // makeHexBox spans [0,1]: the planes are x = 1/3 and x = 2/3; fold 2/3 back to 1/6.
    PolyMesh m = box(3, 1, 1);
    for (Vec3& p : m.points)
        if (std::abs(p.x - 2.0 / 3.0) < 1e-12) p.x = 1.0 / 6.0;
    const MeshCheckReport r = checkMesh(m, kAllChecks);
    EXPECT_EQ(firing(r),
              (std::set<std::string>{"negativeVolumes", "facePyramids", "concaveCells"}));
    EXPECT_EQ(idsOf(r, "negativeVolumes"), Ids{1});
    EXPECT_EQ(idsOf(r, "concaveCells"), Ids{1});
    Ids middle;
    for (Label f = 0; f < m.nFaces(); ++f)
        if (m.owner[static_cast<std::size_t>(f)] == 1 ||
            m.neighbour[static_cast<std::size_t>(f)] == 1)
            middle.push_back(f);
    ASSERT_EQ(middle.size(), 6u);
    EXPECT_EQ(idsOf(r, "facePyramids"), middle);
}

TEST(MeshCheck, OpenCellByRemovingAFace) {
    PolyMesh m = box(3, 3, 3);
    const Label f = m.patches[2].start + 4; // a yMin face
    const Label own = m.owner[static_cast<std::size_t>(f)];
    removeFace(m, f);
    const MeshCheckReport r = checkMesh(m, kAllChecks);
    EXPECT_EQ(firing(r), std::set<std::string>{"openCells"});
    EXPECT_EQ(idsOf(r, "openCells"), Ids{own});
}

TEST(MeshCheck, WarpedFace) {
    // Points 0 (0,0,0) and 3 (1,1,0) lowered by 1.5: the zMin face (face 4) folds along its
    // diagonal to flatness 0.555; the side faces they share move within their own planes.
    PolyMesh m = box(1, 1, 1);
    m.points[0].z = -1.5;
    m.points[3].z = -1.5;
    const MeshCheckReport r = checkMesh(m, kAllChecks);
    EXPECT_EQ(idsOf(r, "warpedFaces"), Ids{4});
    EXPECT_NEAR(faceFlatness(m.points, m.face(4)), 0.5547001962252291, 1e-12);
    for (const char* name :
         {"negativeVolumes", "openCells", "facePyramids", "inconsistentOrientation"})
        EXPECT_EQ(r.find(name)->count, 0) << name;
}

TEST(MeshCheck, NonFiniteCoordinatesAreNotClean) {
    // The centre point of a 2x2x2 box (x fastest: 1 + 3 (1 + 3)) is a vertex of all 8 cells.
    PolyMesh m = box(2, 2, 2);
    m.points[13].y = std::nan("");
    const MeshCheckReport r = checkMesh(m, kAllChecks);
    EXPECT_EQ(r.find("negativeVolumes")->count, 8);
    EXPECT_EQ(r.find("openCells")->count, 8);
    EXPECT_GT(r.find("facePyramids")->count, 0);
    EXPECT_FALSE(r.fatal());
}

TEST(MeshCheck, ReportedIdsAreCappedAndAscending) {
    PolyMesh m = box(2, 2, 2);
    const Label first = m.nPoints();
    for (int i = 0; i < 25; ++i)
        m.points.push_back({10.0 + i, 0, 0});
    const MeshCheckReport r = checkMesh(m, kAllChecks);
    EXPECT_EQ(r.find("unusedPoints")->count, 25);
    Ids expected;
    for (Label i = 0; i < 10; ++i)
        expected.push_back(first + i);
    EXPECT_EQ(idsOf(r, "unusedPoints"), expected);
    MeshCheckOptions few;
    few.maxReportedIds = 3;
    EXPECT_EQ(idsOf(checkMesh(m, few), "unusedPoints"), (Ids{first, first + 1, first + 2}));
}

TEST(MeshCheck, OpenCellToleranceIsAnOption) {
    // Moving a point moves every face on it: a cell is closed by topology, whatever the warp.
    PolyMesh m = box(1, 1, 1);
    m.points[7] = {1.2, 0.9, 1.3};
    EXPECT_EQ(checkMesh(m, kAllChecks).find("openCells")->count, 0);
    // Vertex 7 dropped from one of its faces: the missing triangle leaves |sum| = 1/2 against
    // sum |area| = 5.5, open by default but not at a tolerance of 0.5.
    const PolyMesh cube = box(1, 1, 1);
    PolyMesh open = cube;
    for (Label f = 0; f < open.nFaces(); ++f) {
        std::vector<Label> fv(open.face(f).begin(), open.face(f).end());
        const auto it = std::find(fv.begin(), fv.end(), 7);
        if (it == fv.end()) continue;
        fv.erase(it);
        setFace(open, f, fv);
        break;
    }
    EXPECT_EQ(checkMesh(open, kAllChecks).find("openCells")->count, 1);
    MeshCheckOptions loose;
    loose.openCellTol = 0.5;
    EXPECT_EQ(checkMesh(open, loose).find("openCells")->count, 0);
}

TEST(MeshCheckHostile, HandMadeBreakages) {
    const PolyMesh good = box(2, 2, 2);
    std::vector<std::pair<std::string, PolyMesh>> cases;
    const auto add = [&](const std::string& what, auto&& edit) {
        PolyMesh m = good;
        edit(m);
        cases.emplace_back(what, std::move(m));
    };
    add("empty faceOffsets", [](PolyMesh& m) { m.faceOffsets.clear(); });
    add("short faceOffsets", [](PolyMesh& m) { m.faceOffsets.resize(5); });
    add("long faceOffsets", [](PolyMesh& m) { m.faceOffsets.push_back(m.faceOffsets.back()); });
    add("short neighbour", [](PolyMesh& m) { m.neighbour.resize(3); });
    add("long neighbour", [](PolyMesh& m) { m.neighbour.push_back(0); });
    add("short owner", [](PolyMesh& m) { m.owner.pop_back(); });
    add("offsets not monotone", [](PolyMesh& m) { m.faceOffsets[3] = m.faceOffsets[5]; });
    add("negative offset", [](PolyMesh& m) { m.faceOffsets[2] = -100; });
    add("offset past the end", [](PolyMesh& m) { m.faceOffsets[4] = 1'000'000'000'000; });
    add("first offset not 0", [](PolyMesh& m) { m.faceOffsets[0] = 1; });
    add("faceVertices truncated", [](PolyMesh& m) { m.faceVertices.resize(10); });
    add("stray faceVertices", [](PolyMesh& m) { m.faceVertices.push_back(0); });
    add("nInternalFaces negative", [](PolyMesh& m) { m.nInternalFaces = -3; });
    add("nInternalFaces too big", [](PolyMesh& m) { m.nInternalFaces = m.nFaces() + 5; });
    add("nCells negative", [](PolyMesh& m) { m.nCells = -1; });
    add("nCells huge", [](PolyMesh& m) { m.nCells = std::numeric_limits<Label>::max(); });
    add("vertex INT_MIN",
        [](PolyMesh& m) { m.faceVertices[7] = std::numeric_limits<Label>::min(); });
    add("vertex INT_MAX",
        [](PolyMesh& m) { m.faceVertices[8] = std::numeric_limits<Label>::max(); });
    add("no points", [](PolyMesh& m) { m.points.clear(); });
    add("owner huge", [](PolyMesh& m) { m.owner[1] = std::numeric_limits<Label>::max(); });

    for (const auto& [what, m] : cases) {
        const MeshCheckReport r = checkMesh(m, kAllChecks);
        ASSERT_EQ(r.findings.size(), kOrder.size()) << what;
        for (std::size_t i = 0; i < kOrder.size(); ++i)
            EXPECT_EQ(r.findings[i].name, kOrder[i]);
        // Every label of "nCells huge" is in range; what is wrong is that its cells are empty.
        EXPECT_GT(r.find(what == "nCells huge" ? "fewFaceCells" : "indexRange")->count, 0) << what;
        EXPECT_TRUE(r.fatal()) << what;
        expectGeometrySkipped(r, true);
        for (const CheckFinding& f : r.findings) {
            EXPECT_LE(f.firstIds.size(), 10u) << what;
            EXPECT_TRUE(std::is_sorted(f.firstIds.begin(), f.firstIds.end())) << what;
            EXPECT_GE(f.count, static_cast<std::int64_t>(f.firstIds.size())) << what;
        }
    }
    // A huge nCells is counted without a per-cell allocation: all but the 8 real cells are empty.
    const auto hugeCase = std::find_if(cases.begin(), cases.end(),
                                       [](const auto& c) { return c.first == "nCells huge"; });
    const MeshCheckReport huge = checkMesh(hugeCase->second, kAllChecks);
    EXPECT_EQ(huge.find("indexRange")->count, 0);
    EXPECT_EQ(huge.find("fewFaceCells")->count, std::numeric_limits<Label>::max() - 8);
    EXPECT_EQ(idsOf(huge, "fewFaceCells"), (Ids{8, 9, 10, 11, 12, 13, 14, 15, 16, 17}));
    // The empty mesh is valid and clean.
    const MeshCheckReport empty = checkMesh(PolyMesh{}, kAllChecks);
    EXPECT_TRUE(firing(empty).empty());
    expectGeometrySkipped(empty, false);
}

TEST(MeshCheckHostile, RandomCorruptionNeverCrashes) {
    std::mt19937_64 rng(20240601);
    const auto pick = [&](std::int64_t lo, std::int64_t hi) {
        return std::uniform_int_distribution<std::int64_t>(lo, hi)(rng);
    };
    const PolyMesh base = box(3, 2, 2, 0.2, 5);
    for (int iter = 0; iter < 400; ++iter) {
        PolyMesh m = base;
        const int edits = static_cast<int>(pick(1, 3));
        for (int e = 0; e < edits; ++e) {
            const auto label = [&](std::int64_t size) {
                switch (pick(0, 5)) {
                case 0:
                    return Label{-1};
                case 1:
                    return static_cast<Label>(size);
                case 2:
                    return std::numeric_limits<Label>::min();
                case 3:
                    return std::numeric_limits<Label>::max();
                default:
                    return static_cast<Label>(pick(0, std::max<std::int64_t>(size - 1, 0)));
                }
            };
            switch (pick(0, 13)) {
            case 0:
                if (!m.faceVertices.empty())
                    m.faceVertices[static_cast<std::size_t>(
                        pick(0, static_cast<std::int64_t>(m.faceVertices.size()) - 1))] =
                        label(m.nPoints());
                break;
            case 1:
                if (!m.owner.empty())
                    m.owner[static_cast<std::size_t>(
                        pick(0, static_cast<std::int64_t>(m.owner.size()) - 1))] = label(m.nCells);
                break;
            case 2:
                if (!m.neighbour.empty())
                    m.neighbour[static_cast<std::size_t>(pick(
                        0, static_cast<std::int64_t>(m.neighbour.size()) - 1))] = label(m.nCells);
                break;
            case 3:
                if (!m.faceOffsets.empty())
                    m.faceOffsets[static_cast<std::size_t>(
                        pick(0, static_cast<std::int64_t>(m.faceOffsets.size()) - 1))] =
                        pick(-5, static_cast<std::int64_t>(m.faceVertices.size()) + 5);
                break;
            case 4: {
                const std::int64_t which = pick(0, 4);
                if (which == 0 && !m.owner.empty()) m.owner.pop_back();
                if (which == 1 && !m.neighbour.empty()) m.neighbour.pop_back();
                if (which == 2 && !m.faceOffsets.empty()) m.faceOffsets.pop_back();
                if (which == 3 && !m.faceVertices.empty()) m.faceVertices.pop_back();
                if (which == 4 && !m.points.empty()) m.points.pop_back();
                break;
            }
            case 5: {
                const std::int64_t which = pick(0, 3);
                if (which == 0) m.owner.push_back(label(m.nCells));
                if (which == 1) m.neighbour.push_back(label(m.nCells));
                if (which == 2)
                    m.faceOffsets.push_back(
                        pick(-2, static_cast<std::int64_t>(m.faceVertices.size()) + 2));
                if (which == 3) m.faceVertices.push_back(label(m.nPoints()));
                break;
            }
            case 6:
                m.nInternalFaces = static_cast<Label>(pick(-2, m.nFaces() + 2));
                break;
            case 7:
                m.nCells = label(m.nCells);
                break;
            case 8: { // a face with its vertices rotated or reversed: valid labels, odd geometry
                if (!indicesValid(m) || m.nFaces() == 0) break;
                const auto f = static_cast<Label>(pick(0, m.nFaces() - 1));
                std::vector<Label> fv(m.face(f).begin(), m.face(f).end());
                std::reverse(fv.begin(), fv.end());
                setFace(m, f, fv);
                break;
            }
            case 9:
                if (!m.points.empty()) {
                    Vec3& p = m.points[static_cast<std::size_t>(pick(0, m.nPoints() - 1))];
                    const std::int64_t how = pick(0, 2);
                    p = how == 0   ? Vec3{}
                        : how == 1 ? Vec3{std::nan(""), 0, 1}
                                   : Vec3{1e300, -1e300, 0};
                }
                break;
            case 10: { // a face shrunk or emptied
                if (!indicesValid(m) || m.nFaces() == 0) break;
                const auto f = static_cast<Label>(pick(0, m.nFaces() - 1));
                std::vector<Label> fv(m.face(f).begin(), m.face(f).end());
                fv.resize(static_cast<std::size_t>(pick(0, 2)));
                setFace(m, f, fv);
                break;
            }
            case 11:
                if (!m.owner.empty() && m.owner.size() == m.neighbour.size()) {
                    const auto f = static_cast<std::size_t>(
                        pick(0, static_cast<std::int64_t>(m.owner.size()) - 1));
                    std::swap(m.owner[f], m.neighbour[f]);
                }
                break;
            case 12:
                m.points.push_back({9, 9, 9});
                break;
            default: // drop the last face
                if (!m.owner.empty() && indicesValid(m)) removeFace(m, m.nFaces() - 1);
                break;
            }
        }
        const MeshCheckReport r = checkMesh(m, kAllChecks);
        ASSERT_EQ(r.findings.size(), kOrder.size());
        EXPECT_EQ(r.find("indexRange")->count == 0, indicesValid(m)) << "iteration " << iter;
        const bool fatal = r.fatal();
        for (const CheckFinding& f : r.findings) {
            EXPECT_EQ(f.skipped, fatal && kGeometric.count(f.name) > 0) << f.name;
            EXPECT_TRUE(std::is_sorted(f.firstIds.begin(), f.firstIds.end()));
            EXPECT_LE(f.firstIds.size(), 10u);
        }
        // The converter's gate (fatalOnly): the same fatal findings, nothing else run.
        MeshCheckOptions gate = kAllChecks;
        gate.fatalOnly = true;
        const MeshCheckReport g = checkMesh(m, gate);
        ASSERT_EQ(g.findings.size(), r.findings.size());
        EXPECT_EQ(g.fatal(), fatal) << "iteration " << iter;
        for (std::size_t i = 0; i < g.findings.size(); ++i) {
            const CheckFinding &a = g.findings[i], &b = r.findings[i];
            if (b.severity == CheckSeverity::Fatal) {
                EXPECT_EQ(a.count, b.count) << a.name << ", iteration " << iter;
                EXPECT_EQ(a.firstIds, b.firstIds) << a.name;
            } else {
                EXPECT_TRUE(a.skipped) << a.name;
                EXPECT_EQ(a.count, 0) << a.name;
            }
        }
    }
}

namespace {

TEST(MeshCheckOptions, AllGeometryChecksOnlyOnRequest) {
    // A flipped internal face makes its cells concave; by default the two -allGeometry checks
    // are skipped (and say so), with allChecks they run.
    tsfsl::PolyMesh m = tsfsl::makeHexBox({.nx = 3, .ny = 3, .nz = 3});
    const auto fv = m.faceVertices.begin() + m.faceOffsets[0];
    std::reverse(fv, m.faceVertices.begin() + m.faceOffsets[1]);
    const tsfsl::MeshCheckReport quick = tsfsl::checkMesh(m);
    EXPECT_TRUE(quick.find("warpedFaces")->skipped);
    EXPECT_TRUE(quick.find("concaveCells")->skipped);
    EXPECT_EQ(quick.find("concaveCells")->count, 0);
    EXPECT_GT(quick.find("inconsistentOrientation")->count, 0);
    const tsfsl::MeshCheckReport all = tsfsl::checkMesh(m, kAllChecks);
    EXPECT_FALSE(all.find("concaveCells")->skipped);
    EXPECT_GT(all.find("concaveCells")->count, 0);
}

} // namespace
