// kD-tree bricking: property tests on hex grids (regular, jittered, with polyhedral cells) and
// random boxes, against an exact measure written here; limits, errors and determinism.
#include "support/MeshGenerators.hpp"
#include "tsfsl/builder/KdBricking.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <map>
#include <mutex>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <tbb/global_control.h>
#include <vector>

namespace tsfsl {
namespace {

double at(const Vec3& v, int a) {
    return a == 0 ? v.x : (a == 1 ? v.y : v.z);
}
void setAt(Vec3& v, int a, double s) {
    (a == 0 ? v.x : (a == 1 ? v.y : v.z)) = s;
}
double volume(const BoundingBox& b) {
    const Vec3 s = b.size();
    return s.x * s.y * s.z;
}

// A mesh with what the bricking needs of it, and the exact measure.
struct MeshCase {
    PolyMesh mesh;
    CellFaces cellFaces;
    std::vector<BoundingBox> boxes;
    std::vector<double> weight; // sum over the cell's points of 1 / (cells sharing the point)
    mutable std::atomic<int> measureCalls{0};

    explicit MeshCase(PolyMesh m) : mesh(std::move(m)), cellFaces(buildCellFaces(mesh)) {
        const auto nc = static_cast<std::size_t>(mesh.nCells);
        std::vector<std::vector<Label>> points(nc);
        std::vector<int> share(static_cast<std::size_t>(mesh.nPoints()), 0);
        boxes.resize(nc);
        weight.resize(nc, 0.0);
        for (Label c = 0; c < mesh.nCells; ++c) {
            auto& p = points[static_cast<std::size_t>(c)];
            for (const Label f : cellFaces.of(c))
                for (const Label v : mesh.face(f))
                    p.push_back(v);
            std::sort(p.begin(), p.end());
            p.erase(std::unique(p.begin(), p.end()), p.end());
            for (const Label v : p) {
                ++share[static_cast<std::size_t>(v)];
                boxes[static_cast<std::size_t>(c)].add(mesh.points[static_cast<std::size_t>(v)]);
            }
        }
        for (std::size_t c = 0; c < nc; ++c)
            for (const Label v : points[c])
                weight[c] += 1.0 / share[static_cast<std::size_t>(v)];
    }

    // Exact: unique points; words: (1 + vertices) per unique face and 2 per cell.
    BrickSize measure(std::span<const Label> cells) const {
        ++measureCalls;
        std::vector<Label> pts, faces;
        for (const Label c : cells)
            for (const Label f : cellFaces.of(c))
                faces.push_back(f);
        std::sort(faces.begin(), faces.end());
        faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
        BrickSize s;
        for (const Label f : faces) {
            s.words += 1 + mesh.faceSize(f);
            for (const Label v : mesh.face(f))
                pts.push_back(v);
        }
        s.words += 2 * static_cast<std::int64_t>(cells.size());
        std::sort(pts.begin(), pts.end());
        s.vertices = static_cast<std::int64_t>(std::unique(pts.begin(), pts.end()) - pts.begin());
        return s;
    }
    BrickMeasure measureFn() const {
        return [this](std::span<const Label> cells) { return measure(cells); };
    }
    KdBricks build(const BrickingOptions& o) const {
        return buildKdBricks(boxes, weight, o, measureFn());
    }
};

MeshCase hexCase(int n, double jitter, std::uint64_t seed = 1) {
    HexBoxOptions o;
    o.nx = o.ny = o.nz = n;
    o.jitter = jitter;
    o.seed = seed;
    return MeshCase(makeHexBox(o));
}

// The membership rule, from the brick's box alone (equivalent to following the splits).
bool ruleMember(const BoundingBox& cell, const BoundingBox& brick, const BoundingBox& root) {
    for (int a = 0; a < 3; ++a) {
        if (at(brick.lo, a) != at(root.lo, a) && !(at(cell.hi, a) > at(brick.lo, a))) return false;
        if (at(brick.hi, a) != at(root.hi, a) &&
            !(at(cell.lo, a) < at(brick.hi, a) || at(cell.hi, a) <= at(brick.hi, a)))
            return false;
    }
    return true;
}

// Every property of a correct bricking; returns the cell overhead.
double checkBricks(const KdBricks& kd, std::span<const BoundingBox> boxes, const BrickingOptions& o,
                   const BrickMeasure& measure) {
    const std::size_t nb = kd.nBricks();
    const auto nc = static_cast<Label>(boxes.size());
    EXPECT_GE(nb, 1u);
    EXPECT_EQ(kd.cellOffsets.size(), nb + 1);
    EXPECT_EQ(kd.sizes.size(), nb);
    EXPECT_EQ(kd.cellOffsets.front(), 0);
    EXPECT_EQ(kd.cellOffsets.back(), static_cast<Offset>(kd.cells.size()));
    if (::testing::Test::HasFailure()) return 0;

    BoundingBox root;
    for (const BoundingBox& b : boxes)
        if (!b.empty()) root.add(b.lo), root.add(b.hi);
    EXPECT_EQ(kd.bounds.lo, root.lo);
    EXPECT_EQ(kd.bounds.hi, root.hi);

    // tree: every node reached once, depth-first numbering, leaves <-> bricks in order
    std::vector<int> seen(kd.nodes.size(), 0);
    std::size_t nextBrick = 0;
    int depth = 0;
    struct Item {
        std::uint32_t node;
        BoundingBox box;
        int depth;
    };
    std::vector<Item> stack{{0, root, 0}};
    std::uint32_t expectIndex = 0;
    while (!stack.empty()) {
        const Item it = stack.back();
        stack.pop_back();
        EXPECT_EQ(it.node, expectIndex) << "nodes not numbered depth-first";
        ++expectIndex;
        if (it.node >= kd.nodes.size() || seen[it.node]++) {
            ADD_FAILURE() << "node " << it.node << " out of range or reached twice";
            return 0;
        }
        const KdTreeNode& t = kd.nodes[it.node];
        if (t.axis == KdTreeNode::kLeaf) {
            EXPECT_EQ(t.low, nextBrick) << "bricks not in leaf order";
            if (t.low < nb) {
                EXPECT_EQ(kd.boxes[t.low].lo, it.box.lo) << "brick " << t.low;
                EXPECT_EQ(kd.boxes[t.low].hi, it.box.hi) << "brick " << t.low;
            }
            ++nextBrick;
            depth = std::max(depth, it.depth);
            continue;
        }
        EXPECT_LT(t.axis, 3);
        if (t.axis >= 3) return 0;
        EXPECT_GT(t.split, at(it.box.lo, t.axis));
        EXPECT_LT(t.split, at(it.box.hi, t.axis));
        BoundingBox lo = it.box, hi = it.box;
        setAt(lo.hi, t.axis, t.split);
        setAt(hi.lo, t.axis, t.split);
        for (const BoundingBox* ch : {&lo, &hi})
            for (int a = 0; a < 3; ++a) // the parent box contains the child's
                EXPECT_TRUE(at(ch->lo, a) >= at(it.box.lo, a) && at(ch->hi, a) <= at(it.box.hi, a));
        stack.push_back({t.high, hi, it.depth + 1});
        stack.push_back({t.low, lo, it.depth + 1});
    }
    EXPECT_EQ(expectIndex, kd.nodes.size()) << "unreachable nodes";
    EXPECT_EQ(nextBrick, nb);
    EXPECT_EQ(kd.depth, depth);

    // leaf boxes tile the root box
    double vol = 0;
    for (std::size_t b = 0; b < nb; ++b) {
        vol += volume(kd.boxes[b]);
        for (std::size_t c = b + 1; c < nb; ++c) {
            bool overlap = true;
            for (int a = 0; a < 3; ++a)
                overlap = overlap && std::min(at(kd.boxes[b].hi, a), at(kd.boxes[c].hi, a)) >
                                         std::max(at(kd.boxes[b].lo, a), at(kd.boxes[c].lo, a));
            EXPECT_FALSE(overlap) << "bricks " << b << " and " << c << " overlap";
        }
    }
    EXPECT_NEAR(vol, volume(root), 1e-9 * volume(root));

    // cells: sorted, unique, within the limits, exactly the cells the rule puts in the brick
    std::vector<int> count(boxes.size(), 0);
    std::vector<char> in(boxes.size());
    for (std::size_t b = 0; b < nb; ++b) {
        const auto cells = kd.cellsOf(b);
        EXPECT_TRUE(std::adjacent_find(cells.begin(), cells.end(), std::greater_equal<>()) ==
                    cells.end())
            << "brick " << b << " cells not sorted or duplicated";
        EXPECT_LE(static_cast<std::int64_t>(cells.size()), o.maxCells) << "brick " << b;
        const BrickSize s = measure(cells);
        EXPECT_EQ(kd.sizes[b], s) << "brick " << b << " size not as measured";
        if (o.maxVertices > 0) {
            EXPECT_LE(s.vertices, o.maxVertices) << "brick " << b;
        }
        if (o.maxWords > 0) {
            EXPECT_LE(s.words, o.maxWords) << "brick " << b;
        }
        std::fill(in.begin(), in.end(), 0);
        for (const Label c : cells) {
            EXPECT_TRUE(c >= 0 && c < nc);
            if (c < 0 || c >= nc) return 0;
            in[static_cast<std::size_t>(c)] = 1;
            ++count[static_cast<std::size_t>(c)];
        }
        int wrong = 0;
        for (std::size_t c = 0; c < boxes.size(); ++c)
            if ((in[c] != 0) != ruleMember(boxes[c], kd.boxes[b], root) && wrong++ < 5)
                ADD_FAILURE() << "cell " << c << (in[c] ? " in" : " not in") << " brick " << b
                              << " against the membership rule";
        if (wrong) return 0;
    }
    for (std::size_t c = 0; c < boxes.size(); ++c)
        EXPECT_GE(count[c], 1) << "cell " << c << " in no brick";
    return kd.cellOverhead(nc);
}

double meanFill(const KdBricks& kd, const BrickingOptions& o) {
    double f = 0;
    for (std::size_t b = 0; b < kd.nBricks(); ++b) {
        double x = static_cast<double>(kd.cellsOf(b).size()) / static_cast<double>(o.maxCells);
        if (o.maxVertices > 0)
            x = std::max(x, static_cast<double>(kd.sizes[b].vertices) / o.maxVertices);
        if (o.maxWords > 0) x = std::max(x, static_cast<double>(kd.sizes[b].words) / o.maxWords);
        f += x;
    }
    return f / static_cast<double>(kd.nBricks());
}

bool sameBricks(const KdBricks& a, const KdBricks& b) {
    if (a.nBricks() != b.nBricks()) return false;
    for (std::size_t i = 0; i < a.nBricks(); ++i)
        if (!(a.boxes[i].lo == b.boxes[i].lo && a.boxes[i].hi == b.boxes[i].hi)) return false;
    return a.nodes == b.nodes && a.cells == b.cells && a.cellOffsets == b.cellOffsets &&
           a.sizes == b.sizes && a.depth == b.depth;
}

TEST(KdBricking, RegularHexGridSplitsBetweenLayers) {
    const MeshCase m = hexCase(48, 0);
    BrickingOptions o;
    o.maxCells = 4096;
    const KdBricks kd = m.build(o);
    const double ovh = checkBricks(kd, m.boxes, o, m.measureFn());
    EXPECT_EQ(ovh, 0.0);
    // 27 would be 16^3 blocks, exactly full; splits only between whole layers round some up
    EXPECT_GE(kd.nBricks(), 27u);
    EXPECT_LE(kd.nBricks(), 30u);
    std::printf("regular 48^3, maxCells 4096: %zu bricks, overhead %.4f, depth %d, fill %.3f\n",
                kd.nBricks(), ovh, kd.depth, meanFill(kd, o));
}

// Jittered boxes interleave across every face plane, so the best plane runs through the middle of
// one cell layer and cuts that layer: kappa = 1 cell per cross-section cell. Tiling a K^3 grid
// with m^3-cell leaves then duplicates 3 (1/m - 1/K) of the cells; with 4096-cell leaves (m = 16)
// of a 48^3 grid that is 12.5%. The model takes m from the leaves' actual mean fill; the bound
// allows 25% more for leaves that are not cubes (a kD tree halves boxes: 2:1 sides) and for the
// leaf boundaries that are not where the model puts them.
TEST(KdBricking, JitteredHexGridOverheadNearOneLayerPerPlane) {
    const MeshCase m = hexCase(48, 0.2, 7);
    BrickingOptions o;
    o.maxCells = 4096;
    const KdBricks kd = m.build(o);
    const int calls = m.measureCalls.load();
    const double ovh = checkBricks(kd, m.boxes, o, m.measureFn());
    const double m3 = std::cbrt(4096.0 * meanFill(kd, o));
    const double model = 3 * (1 / m3 - 1 / 48.0);
    std::printf("jittered 48^3, maxCells 4096: %zu bricks, overhead %.4f (model %.4f), depth %d, "
                "fill %.3f, %d measures\n",
                kd.nBricks(), ovh, model, kd.depth, meanFill(kd, o), calls);
    EXPECT_GT(ovh, 0.0);
    EXPECT_LT(ovh, 1.25 * model);
    EXPECT_GT(meanFill(kd, o), 0.8);
    EXPECT_LE(calls, static_cast<int>(kd.nBricks() * 5 / 4 + 2));
}

TEST(KdBricking, VertexLimitBinds) {
    const MeshCase m = hexCase(28, 0.2, 3);
    BrickingOptions o;
    o.maxCells = 1 << 20;
    o.maxVertices = 1500;
    const KdBricks kd = m.build(o);
    const int calls = m.measureCalls.load();
    const double ovh = checkBricks(kd, m.boxes, o, m.measureFn());
    std::int64_t maxCells = 0, total = 0;
    for (std::size_t b = 0; b < kd.nBricks(); ++b) {
        maxCells =
            std::max<std::int64_t>(maxCells, static_cast<std::int64_t>(kd.cellsOf(b).size()));
        total += kd.sizes[b].vertices;
    }
    std::printf(
        "jittered 28^3, maxVertices 1500: %zu bricks, overhead %.4f, fill %.3f, %d measures\n",
        kd.nBricks(), ovh, meanFill(kd, o), calls);
    EXPECT_GE(total, 29 * 29 * 29); // every point is in a brick
    EXPECT_LT(maxCells, 1500);      // far from maxCells: the vertices decided
    EXPECT_GT(meanFill(kd, o), 0.75);
    EXPECT_LE(calls, static_cast<int>(kd.nBricks() * 3 / 2 + 2));
}

TEST(KdBricking, VertexLimitOnPolyhedra) {
    // fan-split faces: polyhedra of 6 to 14 points, the centroids shared by two cells
    HexBoxOptions ho;
    ho.nx = ho.ny = ho.nz = 16;
    ho.jitter = 0.15;
    const PolyMesh hex = makeHexBox(ho);
    std::vector<Label> split;
    for (Label f = 0; f < hex.nFaces(); f += 3)
        split.push_back(f);
    const MeshCase m(splitFacesIntoFans(hex, split));
    BrickingOptions o;
    o.maxCells = 1 << 20;
    o.maxVertices = 800;
    const KdBricks kd = m.build(o);
    const double ovh = checkBricks(kd, m.boxes, o, m.measureFn());
    std::printf("fan-split 16^3, maxVertices 800: %zu bricks, overhead %.4f, fill %.3f\n",
                kd.nBricks(), ovh, meanFill(kd, o));
    EXPECT_GT(meanFill(kd, o), 0.7);
}

TEST(KdBricking, WordLimitBinds) {
    const MeshCase m = hexCase(20, 0.1, 5);
    BrickingOptions o;
    o.maxCells = 1 << 20;
    o.maxVertices = 0;
    o.maxWords = 4000;
    const KdBricks kd = m.build(o);
    const int calls = m.measureCalls.load();
    const double ovh = checkBricks(kd, m.boxes, o, m.measureFn());
    std::printf("jittered 20^3, maxWords 4000: %zu bricks, overhead %.4f, fill %.3f, %d measures\n",
                kd.nBricks(), ovh, meanFill(kd, o), calls);
    std::vector<Label> all(static_cast<std::size_t>(m.mesh.nCells));
    std::iota(all.begin(), all.end(), Label{0});
    EXPECT_GE(static_cast<std::int64_t>(kd.nBricks()) * o.maxWords, m.measure(all).words);
    // Bricks of ~230 cells have most cells at their surface, whose faces are not shared: words per
    // cell (estimated from one probe brick) vary more than vertex estimates do.
    EXPECT_GT(meanFill(kd, o), 0.65);
}

TEST(KdBricking, AllLimitsTogether) {
    const MeshCase m = hexCase(24, 0.2, 11);
    BrickingOptions o;
    o.maxCells = 700;
    o.maxVertices = 1000;
    o.maxWords = 20000;
    const KdBricks kd = m.build(o);
    checkBricks(kd, m.boxes, o, m.measureFn());
}

TEST(KdBricking, RootFitsInOneBrick) {
    const MeshCase m = hexCase(6, 0.2);
    const KdBricks kd = m.build({});
    checkBricks(kd, m.boxes, {}, m.measureFn());
    EXPECT_EQ(kd.nBricks(), 1u);
    EXPECT_EQ(kd.nodes.size(), 1u);
    EXPECT_EQ(kd.depth, 0);
    EXPECT_EQ(m.measureCalls.load(), 2); // the build's and the check's
}

// Random boxes of mixed sizes, with flat and duplicated boxes; an additive measure.
struct BoxCase {
    std::vector<BoundingBox> boxes;
    std::vector<double> weight;
    std::vector<std::int64_t> verts;
    BrickSize measure(std::span<const Label> cells) const {
        BrickSize s;
        for (const Label c : cells)
            s.vertices += verts[static_cast<std::size_t>(c)],
                s.words += 3 * verts[static_cast<std::size_t>(c)];
        return s;
    }
    BrickMeasure measureFn() const {
        return [this](std::span<const Label> c) { return measure(c); };
    }
};

BoxCase randomBoxes(int n, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    const auto unit = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
    BoxCase bc;
    for (int i = 0; i < n; ++i) {
        BoundingBox b;
        if (i > 0 && unit() < 0.03) {
            b = bc.boxes[static_cast<std::size_t>(rng() %
                                                  static_cast<std::uint64_t>(i))]; // duplicate
        } else {
            const double scale = unit() < 0.05 ? 0.3 : 0.03;
            Vec3 p, q;
            for (int a = 0; a < 3; ++a) {
                // coordinates on a coarse lattice now and then, so faces coincide
                double lo = unit(), ext = scale * unit();
                if (unit() < 0.3) lo = std::floor(lo * 16) / 16, ext = std::floor(ext * 64) / 64;
                if (unit() < 0.03) ext = 0; // flat
                setAt(p, a, lo);
                setAt(q, a, lo + ext);
            }
            b.add(p), b.add(q);
        }
        bc.boxes.push_back(b);
        const std::int64_t v = 4 + static_cast<std::int64_t>(rng() % 12);
        bc.verts.push_back(v);
        bc.weight.push_back(static_cast<double>(v) * (0.5 + 0.5 * unit()));
    }
    return bc;
}

TEST(KdBricking, RandomBoxesProperties) {
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        SCOPED_TRACE("seed " + std::to_string(seed));
        const BoxCase bc = randomBoxes(6000, seed);
        BrickingOptions o;
        o.maxCells = 250 + 50 * static_cast<std::int64_t>(seed);
        o.maxVertices = seed % 2 ? 3000 : 0;
        o.maxWords = seed % 3 == 0 ? 6000 : 0;
        const KdBricks kd = buildKdBricks(bc.boxes, bc.weight, o, bc.measureFn());
        const double ovh = checkBricks(kd, bc.boxes, o, bc.measureFn());
        std::printf("random boxes seed %d: %zu bricks, overhead %.3f, depth %d\n",
                    static_cast<int>(seed), kd.nBricks(), ovh, kd.depth);
    }
}

TEST(KdBricking, TouchingCellsGoToTheirSideFlatCellsGoLow) {
    // two cells meeting at x = 0.5 and a flat one at x = 0.5; 2 cells per brick
    std::vector<BoundingBox> boxes(3);
    boxes[0].add({0, 0, 0}), boxes[0].add({0.5, 1, 1});
    boxes[1].add({0.5, 0, 0}), boxes[1].add({1, 1, 1});
    boxes[2].add({0.5, 0, 0}), boxes[2].add({0.5, 1, 1});
    const std::vector<double> w(3, 1.0);
    const BrickMeasure measure = [](std::span<const Label> c) {
        return BrickSize{static_cast<std::int64_t>(c.size()), 0};
    };
    BrickingOptions o;
    o.maxCells = 2;
    const KdBricks kd = buildKdBricks(boxes, w, o, measure);
    checkBricks(kd, boxes, o, measure);
    ASSERT_EQ(kd.nBricks(), 2u);
    EXPECT_EQ(kd.nodes[0].axis, 0);
    EXPECT_EQ(kd.nodes[0].split, 0.5);
    EXPECT_EQ(std::vector<Label>(kd.cellsOf(0).begin(), kd.cellsOf(0).end()),
              (std::vector<Label>{0, 2}));
    EXPECT_EQ(std::vector<Label>(kd.cellsOf(1).begin(), kd.cellsOf(1).end()),
              (std::vector<Label>{1}));
}

TEST(KdBricking, EmptyBoxCellsGoLow) {
    BoxCase bc = randomBoxes(2000, 42);
    for (std::size_t i = 0; i < bc.boxes.size(); i += 97)
        bc.boxes[i] = BoundingBox{};
    BrickingOptions o;
    o.maxCells = 300;
    o.maxVertices = 0;
    const KdBricks kd = buildKdBricks(bc.boxes, bc.weight, o, bc.measureFn());
    checkBricks(kd, bc.boxes, o, bc.measureFn());
    const auto first = kd.cellsOf(0);
    EXPECT_TRUE(std::binary_search(first.begin(), first.end(), Label{97}));
}

TEST(KdBricking, NoCells) {
    const KdBricks kd =
        buildKdBricks({}, {}, {}, [](std::span<const Label>) { return BrickSize{}; });
    EXPECT_EQ(kd.nBricks(), 1u);
    EXPECT_EQ(kd.nodes.size(), 1u);
    EXPECT_TRUE(kd.cells.empty());
    EXPECT_EQ(kd.cellOverhead(0), 0.0);
}

TEST(KdBricking, CellAboveVertexLimitIsNamed) {
    // cell 9 of a 4^3 grid gets all six faces fanned: 14 points; the others have at most 11
    HexBoxOptions ho;
    ho.nx = ho.ny = ho.nz = 4;
    const PolyMesh hex = makeHexBox(ho);
    const CellFaces cf = buildCellFaces(hex);
    const std::vector<Label> faces(cf.of(9).begin(), cf.of(9).end());
    const MeshCase m(splitFacesIntoFans(hex, faces));
    BrickingOptions o;
    o.maxCells = 1000;
    o.maxVertices = 12;
    try {
        m.build(o);
        FAIL() << "no error";
    } catch (const std::runtime_error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("cell 9 alone has 14 vertices"), std::string::npos) << msg;
        EXPECT_NE(msg.find("TsfslBuildOptions::indexBits 32"), std::string::npos) << msg;
    }
}

TEST(KdBricking, IdenticalBoxesCannotBeSplit) {
    for (const int n : {1000, 5000}) { // 5000: more than the sample
        std::vector<BoundingBox> boxes(static_cast<std::size_t>(n));
        for (BoundingBox& b : boxes)
            b.add({0, 0, 0}), b.add({1, 2, 3});
        const std::vector<double> w(boxes.size(), 1.0);
        BrickingOptions o;
        o.maxCells = 100;
        try {
            buildKdBricks(boxes, w, o, [](std::span<const Label> c) {
                return BrickSize{static_cast<std::int64_t>(c.size()), 0};
            });
            FAIL() << "no error";
        } catch (const std::runtime_error& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(std::to_string(n) + " cells cannot be split"), std::string::npos)
                << msg;
            EXPECT_NE(msg.find("TsfslBuildOptions::maxBrickCells"), std::string::npos) << msg;
        }
    }
}

TEST(KdBricking, BigBoxesOverlappingEverythingFail) {
    // 150 boxes spanning the domain are in every brick: no brick can hold <= 100 cells (and the
    // first failure stops the build of what comes after it)
    BoxCase bc = randomBoxes(3000, 9);
    for (std::size_t i = 0; i < 150; ++i) {
        bc.boxes[i * 20] = BoundingBox{};
        bc.boxes[i * 20].add({-0.1, -0.1, -0.1}), bc.boxes[i * 20].add({1.5, 1.5, 1.5});
    }
    BrickingOptions o;
    o.maxCells = 100;
    o.maxVertices = 0;
    EXPECT_THROW(buildKdBricks(bc.boxes, bc.weight, o, bc.measureFn()), std::runtime_error);
}

TEST(KdBricking, InvalidInput) {
    const BrickMeasure measure = [](std::span<const Label>) { return BrickSize{}; };
    std::vector<BoundingBox> boxes(2);
    boxes[0].add({0, 0, 0}), boxes[1].add({1, 1, 1});
    const std::vector<double> w(2, 1.0);
    EXPECT_THROW(buildKdBricks(boxes, std::vector<double>(1, 1.0), {}, measure),
                 std::invalid_argument);
    BrickingOptions bad;
    bad.maxCells = 0;
    EXPECT_THROW(buildKdBricks(boxes, w, bad, measure), std::invalid_argument);
    EXPECT_THROW(buildKdBricks(boxes, w, {}, BrickMeasure{}), std::invalid_argument);
    std::vector<BoundingBox> nan = boxes;
    nan[1].hi.y = std::nan("");
    EXPECT_THROW(buildKdBricks(nan, w, {}, measure), std::invalid_argument);
}

TEST(KdBricking, MeasureErrorsPassOn) {
    const MeshCase m = hexCase(20, 0.2);
    BrickingOptions o;
    o.maxCells = 500;
    EXPECT_THROW(
        buildKdBricks(m.boxes, m.weight, o,
                      [](std::span<const Label>) -> BrickSize { throw std::logic_error("boom"); }),
        std::logic_error);
}

TEST(KdBricking, DeterministicWhateverTheThreads) {
    // big enough for parallel partitions (> 2^17 cells) and parallel subtrees
    const MeshCase m = hexCase(56, 0.2, 13);
    BrickingOptions o;
    o.maxCells = 3000;
    o.maxVertices = 4000;
    const KdBricks a = m.build(o);
    const KdBricks b = m.build(o);
    KdBricks one, two;
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        one = m.build(o);
    }
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
        two = m.build(o);
    }
    EXPECT_TRUE(sameBricks(a, b));
    EXPECT_TRUE(sameBricks(a, one));
    EXPECT_TRUE(sameBricks(a, two));
    checkBricks(a, m.boxes, o, m.measureFn());
}

// Overhead against maxCells on a 1M-cell jittered grid, and the time spent outside `measure`
// (a second build answers `measure` from the first's results).
TEST(KdBricking, DISABLED_OverheadTable) {
    const int n = 100;
    const MeshCase m = hexCase(n, 0.2, 1);
    std::printf("%-28s %7s %9s %6s %6s %9s %9s\n", "limits", "bricks", "overhead", "depth", "fill",
                "measures", "build s");
    struct Row {
        std::int64_t cells, verts;
    };
    for (const Row r :
         {Row{1024, 0}, Row{2048, 0}, Row{4096, 0}, Row{8192, 0}, Row{16384, 0}, Row{32768, 0},
          Row{65536, 0}, Row{65536, 65536}, Row{1 << 22, 65536}, Row{1 << 22, 16384}}) {
        BrickingOptions o;
        o.maxCells = r.cells;
        o.maxVertices = r.verts;
        std::map<std::vector<Label>, BrickSize> cache;
        std::mutex mu;
        int calls = 0;
        const BrickMeasure record = [&](std::span<const Label> c) {
            const BrickSize s = m.measure(c);
            std::lock_guard lock(mu);
            ++calls;
            cache[std::vector<Label>(c.begin(), c.end())] = s;
            return s;
        };
        const KdBricks kd = buildKdBricks(m.boxes, m.weight, o, record);
        const BrickMeasure replay = [&](std::span<const Label> c) {
            // (a hash of the ids would be faster; the lookup is a small part of the time)
            const std::vector<Label> key(c.begin(), c.end());
            std::lock_guard lock(mu);
            return cache.at(key);
        };
        double best = 1e30;
        for (int rep = 0; rep < 3; ++rep) {
            const auto t0 = std::chrono::steady_clock::now();
            const KdBricks again = buildKdBricks(m.boxes, m.weight, o, replay);
            best = std::min(
                best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
            EXPECT_TRUE(sameBricks(kd, again));
        }
        const std::string limits =
            "cells " + std::to_string(r.cells) +
            (r.verts ? ", vertices " + std::to_string(r.verts) : std::string());
        std::printf("%-28s %7zu %9.4f %6d %6.3f %9d %9.3f\n", limits.c_str(), kd.nBricks(),
                    kd.cellOverhead(m.mesh.nCells), kd.depth, meanFill(kd, o), calls, best);
    }
}

// A given root (one MPI rank's region, TsfslPart): the leaves tile that box, not the cells'
// union, and still hold every cell their box overlaps; cells reaching beyond it are refused.
TEST(KdBricking, GivenRootIsTiled) {
    const MeshCase m = hexCase(12, 0.2, 3);
    BoundingBox cells;
    for (const BoundingBox& b : m.boxes)
        cells.add(b.lo), cells.add(b.hi);
    BoundingBox root = cells;
    root.lo = root.lo - Vec3{0.5, 0.25, 0.125};
    root.hi = root.hi + Vec3{0.125, 0.5, 0.25};
    BrickingOptions o;
    o.maxCells = 200;
    o.root = root;
    const KdBricks kd = m.build(o);
    EXPECT_EQ(kd.bounds.lo, root.lo);
    EXPECT_EQ(kd.bounds.hi, root.hi);
    ASSERT_GT(kd.nBricks(), 4u);
    double tiled = 0;
    std::vector<int> held(m.boxes.size(), 0);
    for (std::size_t b = 0; b < kd.nBricks(); ++b) {
        const BoundingBox& box = kd.boxes[b];
        tiled += volume(box);
        for (int a = 0; a < 3; ++a) {
            EXPECT_GE(at(box.lo, a), at(root.lo, a));
            EXPECT_LE(at(box.hi, a), at(root.hi, a));
        }
        for (const Label c : kd.cellsOf(b))
            ++held[static_cast<std::size_t>(c)];
    }
    EXPECT_NEAR(tiled, volume(root), 1e-9 * volume(root));
    for (std::size_t c = 0; c < held.size(); ++c)
        EXPECT_GE(held[c], 1) << "cell " << c << " is in no brick";

    BoundingBox tooSmall = cells;
    tooSmall.hi.x -= 0.25;
    o.root = tooSmall;
    EXPECT_THROW(m.build(o), std::invalid_argument);
}

} // namespace
} // namespace tsfsl
