// The .tsfsl format library (formats/): XXH64 against libxxhash; hand-built bricks of every record
// kind pass validation; write -> read is exact; the traversal API enumerates each cell's faces
// and crosses faces as encoded; kD front-to-back order against brute-force visibility; the
// writer's atomicity.
#include "support/FileEditor.hpp"
#include "support/ReferenceBrickEncoder.hpp"
#include "support/SampleFiles.hpp"
#include "support/ScratchDir.hpp"
#include "tsfsl/formats/KdOrder.hpp"
#include "tsfsl/formats/TsfslReader.hpp"
#include "tsfsl/formats/TsfslTraversal.hpp"
#include "tsfsl/formats/TsfslWriter.hpp"
#include "tsfsl/formats/Xxh64.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <random>
#include <set>
#include <xxhash.h>

namespace fs = std::filesystem;
using namespace tsfsl::format;
using namespace tsfsl::format::testing;
using tsfsl::test::ScratchDir;

namespace {

// ---- XXH64 ------------------------------------------------------------------------------------

TEST(Xxh64, MatchesLibxxhashForEveryLengthAlignmentAndSeed) {
    std::mt19937_64 rng(1);
    std::vector<unsigned char> buf(2000 + 16);
    for (auto& c : buf)
        c = static_cast<unsigned char>(rng());
    const std::uint64_t seeds[] = {0, 1, 0x9E3779B185EBCA87ull, rng(), ~0ull};
    for (std::uint64_t seed : seeds)
        for (std::size_t start = 0; start < 8; ++start)
            for (std::size_t len = 0; len <= 2000; ++len)
                ASSERT_EQ(xxh64(buf.data() + start, len, seed),
                          XXH64(buf.data() + start, len, seed))
                    << "len " << len << " start " << start << " seed " << seed;
}

TEST(Xxh64, MatchesLibxxhashOnLargeInputs) {
    std::mt19937_64 rng(2);
    std::vector<unsigned char> buf((1 << 20) + 77);
    for (auto& c : buf)
        c = static_cast<unsigned char>(rng());
    for (std::size_t len : {std::size_t{4096}, std::size_t{65535}, buf.size() - 3, buf.size()})
        EXPECT_EQ(xxh64(buf.data(), len, 42), XXH64(buf.data(), len, 42)) << len;
    EXPECT_EQ(xxh64(nullptr, 0), 0xEF46DB3751D8E999ull); // the empty input's hash (the spec's)
    EXPECT_EQ(xxh64(nullptr, 0), XXH64(nullptr, 0, 0));
}

// Prints the throughput (meaningful in a Release build; a sanitized Debug build is ~20x slower).
TEST(Xxh64, Throughput) {
    std::vector<unsigned char> buf(std::size_t{64} << 20);
    std::mt19937_64 rng(3);
    for (std::size_t i = 0; i < buf.size(); i += 8) {
        const std::uint64_t v = rng();
        std::memcpy(buf.data() + i, &v, 8);
    }
    auto gbps = [&](auto&& hash) {
        double best = 0;
        for (int rep = 0; rep < 5; ++rep) {
            const auto t0 = std::chrono::steady_clock::now();
            volatile std::uint64_t h = hash(buf.data(), buf.size());
            (void)h;
            const double s =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            best = std::max(best, static_cast<double>(buf.size()) / s / 1e9);
        }
        return best;
    };
    const double ours = gbps([](const void* p, std::size_t n) { return xxh64(p, n); });
    const double ref = gbps([](const void* p, std::size_t n) { return XXH64(p, n, 0); });
    std::printf("xxh64 over 64 MiB, best of 5: tsfsl %.2f GB/s, libxxhash %.2f GB/s\n", ours, ref);
    RecordProperty("xxh64_GBps", std::to_string(ours));
    RecordProperty("libxxhash_GBps", std::to_string(ref));
}

// ---- bricks of every record kind -------------------------------------------------------------

// One cell with the given outward faces (all boundary faces, facing into the cell).
std::vector<CellSpec> singleCell(const std::vector<std::vector<std::uint32_t>>& outward) {
    CellSpec c;
    for (const auto& f : outward)
        c.push_back(
            {std::vector<std::uint32_t>(f.rbegin(), f.rend()), kOutsideMesh, Record::Auto, {}});
    return {c};
}

// A cycle as a comparable sequence, rotated to start at its smallest (face, side).
std::vector<std::uint32_t> rotateToMin(const std::vector<FaceSide>& cycle) {
    std::vector<std::uint32_t> out;
    for (const FaceSide& s : cycle)
        out.push_back(s.face * 2 + (s.cellInFront ? 1 : 0));
    std::rotate(out.begin(), std::min_element(out.begin(), out.end()), out.end());
    return out;
}

// Everything the traversal API promises, against the builder's input.
void checkTraversal(const BuiltBrick& built) {
    const Brick& b = built.brick;
    BrickWalker walker(b);
    ASSERT_EQ(walker.cellCount(), b.nCells);
    std::size_t nFaces = 0;
    for (const auto& s : built.sequence)
        nFaces += s.size();
    EXPECT_EQ(walker.faceCount(), nFaces);
    std::vector<std::uint32_t> visited;
    walker.forEachFace([&](std::uint32_t f) { visited.push_back(f); });
    std::vector<std::uint32_t> expected;
    for (const auto& s : built.sequence)
        expected.insert(expected.end(), s.begin(), s.end());
    EXPECT_EQ(visited, expected);

    std::vector<FaceSide> cycle;
    std::vector<std::uint32_t> verts;
    std::vector<std::array<std::uint32_t, 3>> tris;
    for (std::uint32_t c = 0; c < b.nCells; ++c) {
        EXPECT_EQ(walker.firstFace(c), (FaceSide{built.sequence[c][0], true}));
        const auto want = rotateToMin(built.cycle[c]);
        // the cycle from every one of its (face, side) pairs is the cell's whole cycle
        for (const FaceSide& start : built.cycle[c]) {
            walker.facesOfCell(start, cycle);
            ASSERT_EQ(cycle.front(), start);
            EXPECT_EQ(rotateToMin(cycle), want) << "cell " << c << " from face " << start.face;
            EXPECT_EQ(walker.cellOf(start), c);
        }
        for (std::size_t k = 0; k < built.sequence[c].size(); ++k) {
            const std::uint32_t face = built.sequence[c][k];
            const FaceSpec& spec = built.cells[c][k];
            // across: to the neighbour and back
            const auto over = walker.across({face, true});
            if (spec.behind >= 0) {
                ASSERT_TRUE(over.has_value());
                EXPECT_EQ(*over, (FaceSide{face, false}));
                EXPECT_EQ(walker.cellOf(*over), static_cast<std::uint32_t>(spec.behind));
                EXPECT_EQ(walker.across(*over), (std::optional<FaceSide>{FaceSide{face, true}}));
                EXPECT_LT(walker.backLinkRaw(face), b.words.size());
            } else {
                EXPECT_FALSE(over.has_value());
                EXPECT_EQ(walker.backLinkRaw(face),
                          spec.behind == kOutsideMesh ? kLinkOutsideMesh : kLinkOutsideBrick);
                EXPECT_THROW((void)walker.cellOf({face, false}), std::invalid_argument);
            }
            // geometry as recorded
            walker.faceVertices(face, verts);
            EXPECT_EQ(verts, spec.vertices);
            walker.triangles(face, tris);
            const std::size_t n = spec.vertices.size();
            const auto& v = spec.vertices;
            std::vector<std::array<std::uint32_t, 3>> wantTris;
            if (spec.record == Record::Triangulated) {
                wantTris = spec.triangles;
                if (wantTris.empty())
                    for (std::size_t i = 1; i + 1 < n; ++i)
                        wantTris.push_back({v[0], v[i], v[i + 1]});
                EXPECT_EQ(walker.shape(face), kShapeTriangulated);
            } else if (n == 3) {
                wantTris = {{v[0], v[1], v[2]}};
                EXPECT_EQ(walker.shape(face), 3u);
            } else if (n == 4) {
                wantTris = {{v[0], v[1], v[2]}, {v[0], v[2], v[3]}};
                EXPECT_EQ(walker.shape(face), 4u);
            } else {
                EXPECT_EQ(walker.shape(face), n <= kMaxShortFan ? n : kShapeLongFan);
            }
            if (n <= 4 && spec.record == Record::Auto) {
                EXPECT_FALSE(walker.centroid(face).has_value());
                EXPECT_EQ(walker.radius2(face), -1.0f);
            } else {
                const auto c0 = walker.centroid(face);
                ASSERT_TRUE(c0.has_value());
                EXPECT_GE(*c0, b.nPoints);
                EXPECT_LT(*c0, b.nVertices);
                if (spec.record == Record::Auto)
                    for (std::size_t i = 0; i < n; ++i)
                        wantTris.push_back({*c0, v[i], v[(i + 1) % n]});
                // r2 bounds every vertex about the centroid
                const float r2 = walker.radius2(face);
                for (std::uint32_t p : v) {
                    float d2 = 0;
                    for (int a = 0; a < 3; ++a) {
                        const float d = b.positions[3 * p + a] - b.positions[3 * *c0 + a];
                        d2 += d * d;
                    }
                    EXPECT_LE(d2, r2);
                }
            }
            EXPECT_EQ(tris, wantTris);
        }
    }
}

void checkValid(const BuiltBrick& built, const std::vector<FieldInfo>& fields = {}) {
    EXPECT_NO_THROW(validateBrick(built.brick, fields.size(), fields, "test"));
    checkTraversal(built);
}

struct Shape {
    const char* name;
    std::vector<Point> points;
    std::vector<std::vector<std::uint32_t>> faces; // outward
};

std::vector<Shape> singleCellShapes() {
    std::vector<Shape> out;
    out.push_back({"tetrahedron",
                   {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
                   {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}});
    std::vector<Point> pts;
    std::vector<std::vector<std::vector<std::uint32_t>>> cells;
    hexGrid(1, 1, 1, pts, cells);
    out.push_back({"hexahedron", pts, cells[0]});
    out.push_back({"prism",
                   {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}},
                   {{0, 2, 1}, {3, 4, 5}, {0, 1, 4, 3}, {1, 2, 5, 4}, {2, 0, 3, 5}}});
    prismColumn(1, 5, pts, cells);
    out.push_back({"pentagonal prism (fans)", pts, cells[0]});
    prismColumn(1, 70, pts, cells);
    out.push_back({"70-gon prism (long fans)", pts, cells[0]});
    prismColumn(1, kMaxShortFan, pts, cells);
    out.push_back({"62-gon prism (the longest short fan)", pts, cells[0]});
    prismColumn(1, kMaxShortFan + 1, pts, cells);
    out.push_back({"63-gon prism (the shortest long fan)", pts, cells[0]});
    return out;
}

TEST(BrickValidation, SingleCellsOfEveryRecordKindIn16And32BitIndices) {
    for (const Shape& s : singleCellShapes())
        for (unsigned bits : {16u, 32u}) {
            SCOPED_TRACE(std::string(s.name) + ", " + std::to_string(bits) + "-bit");
            BuildOptions o;
            o.indexBits = bits;
            o.fields = sampleFields();
            checkValid(buildBrick(s.points, singleCell(s.faces), o), o.fields);
        }
}

TEST(BrickValidation, TriangulatedFaces) {
    // a prism over an L-shaped (non-star-shaped about its centroid) hexagon: its two L faces
    // carry explicit triangles (shape 0), as a constrained triangulation would give them
    const std::vector<std::array<double, 2>> l = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
    std::vector<Point> pts;
    for (double z : {0.0, 1.0})
        for (const auto& p : l)
            pts.push_back({p[0], p[1], z});
    CellSpec cell;
    // bottom seen from inside (+z): counter-clockwise from above; top: clockwise
    FaceSpec bottom{{0, 1, 2, 3, 4, 5},
                    kOutsideMesh,
                    Record::Triangulated,
                    {{0, 1, 2}, {0, 2, 3}, {0, 3, 5}, {3, 4, 5}}};
    FaceSpec top{{11, 10, 9, 8, 7, 6},
                 kOutsideMesh,
                 Record::Triangulated,
                 {{6, 8, 7}, {6, 9, 8}, {6, 11, 9}, {9, 11, 10}}};
    cell.push_back(bottom);
    for (std::uint32_t i = 0; i < 6; ++i) {
        const std::uint32_t j = (i + 1) % 6;
        FaceSpec side{{i, i + 6, j + 6, j}, kOutsideMesh, Record::Auto, {}};
        if (i == 2) side.record = Record::Triangulated; // a quad may be triangulated too
        cell.push_back(side);
    }
    cell.push_back(top);
    for (unsigned bits : {16u, 32u}) {
        BuildOptions o;
        o.indexBits = bits;
        const BuiltBrick built = buildBrick(pts, {cell}, o);
        EXPECT_EQ(built.brick.kind, GeometryKind::General);
        checkValid(built);
    }
}

TEST(BrickValidation, TheSpecificationsWorkedExample) {
    // The words printed in formats/tsfsl-format.md, "Worked example" (32-bit indices).
    const std::vector<std::uint32_t> words = {
        0x0CFFFFFF, 0, 1, 2, // A: face (0,1,2), back outside the mesh
        0x0CFFFFFF, 0, 3, 1, // A: face (0,3,1)
        0x0EFFFFFF, 0, 2, 3, // A: face (0,2,3), last
        0x0000000E, 0,       // A: terminator -> back side of word 14; cell word 0
        0x0D000000, 1, 2, 3, // B: face (1,2,3), back link -> word 0, flag 1 (A in front of it)
        0x0CFFFFFF, 1, 4, 2, // B: face (1,4,2)
        0x0CFFFFFF, 1, 3, 4, // B: face (1,3,4)
        0x0EFFFFFF, 2, 4, 3, // B: face (2,4,3), last
        0x0100000E, 1,       // B: terminator -> front side of word 14 (B's first face); cell 1
    };
    BuildOptions o;
    o.indexBits = 32;
    const BuiltBrick built = buildBrick(twoTetrahedraPoints(), twoTetrahedraCells(), o);
    EXPECT_EQ(built.brick.words, words);
    EXPECT_EQ(built.brick.boundaryFaces, (std::vector<std::uint32_t>{0, 4, 8, 18, 22, 26}));
    EXPECT_EQ(built.brick.kind, GeometryKind::Triangles);
    checkValid(built);
    // and with 16-bit indices: two words per triangle, the odd half padded with 0xFFFF
    o.indexBits = 16;
    const BuiltBrick b16 = buildBrick(twoTetrahedraPoints(), twoTetrahedraCells(), o);
    EXPECT_EQ(b16.brick.words[1], 0x00010000u);
    EXPECT_EQ(b16.brick.words[2], 0xFFFF0002u);
    checkValid(b16);
}

// Property: random face-sequence assignments of grids, with random back-link orders, records,
// outside-the-brick faces and index widths, all validate and traverse as encoded.
TEST(BrickValidation, RandomSequenceAssignmentsOfGrids) {
    for (std::uint64_t seed = 1; seed <= 40; ++seed) {
        SCOPED_TRACE("seed " + std::to_string(seed));
        std::mt19937_64 rng(seed);
        std::vector<Point> pts;
        std::vector<std::vector<std::vector<std::uint32_t>>> cells;
        const int kind = static_cast<int>(seed % 3);
        if (kind == 0)
            hexGrid(1 + static_cast<int>(rng() % 3), 1 + static_cast<int>(rng() % 3), 2, pts,
                    cells);
        else if (kind == 1)
            tetGrid(1 + static_cast<int>(rng() % 2), 2, 1, pts, cells);
        else
            prismColumn(1 + static_cast<int>(rng() % 4), 5 + static_cast<int>(rng() % 70), pts,
                        cells);
        std::vector<CellSpec> seq = assignSequences(cells, rng, 0.3);
        for (auto& c : seq)
            for (auto& f : c)
                if (rng() % 4 == 0) f.record = Record::Triangulated;
        BuildOptions o;
        o.indexBits = rng() % 2 ? 16 : 32;
        o.backOrderSeed = rng() | 1;
        o.fields = sampleFields();
        checkValid(buildBrick(pts, seq, o), o.fields);
    }
}

TEST(BrickValidation, TetrahedralAndHexahedralBricksGetTheCheapestKind) {
    std::mt19937_64 rng(5);
    std::vector<Point> pts;
    std::vector<std::vector<std::vector<std::uint32_t>>> cells;
    tetGrid(2, 2, 2, pts, cells);
    const BuiltBrick tets = buildBrick(pts, assignSequences(cells, rng));
    EXPECT_EQ(tets.brick.kind, GeometryKind::Triangles);
    checkValid(tets);
    hexGrid(3, 3, 3, pts, cells);
    const BuiltBrick hexes = buildBrick(pts, assignSequences(cells, rng));
    EXPECT_EQ(hexes.brick.kind, GeometryKind::TrianglesQuads);
    checkValid(hexes);
    // a brick may always use a more general kind than it needs
    BuildOptions o;
    o.kind = GeometryKind::General;
    checkValid(buildBrick(pts, assignSequences(cells, rng), o));
}

TEST(BrickValidation, EmptyBrick) {
    Brick b;
    EXPECT_NO_THROW(validateBrick(b, 0, {}, "empty"));
    BrickWalker w(b);
    EXPECT_EQ(w.faceCount(), 0u);
}

TEST(BrickValidation, ErrorsNameThePlace) {
    BuildOptions o;
    o.indexBits = 32;
    Brick b = buildBrick(twoTetrahedraPoints(), twoTetrahedraCells(), o).brick;
    b.words[14] = makeHeader(999999, false, false, 3);
    try {
        validateBrick(b, 0, {}, "m.tsfsl: brick 3");
        FAIL() << "no FormatError";
    } catch (const FormatError& e) {
        EXPECT_EQ(e.offset(), 14u);
        EXPECT_EQ(std::string(e.what()), "m.tsfsl: brick 3: word 14: back link 999999 does not "
                                         "land on a face header: word 999999 is beyond the array "
                                         "(32 words)");
    }
    EXPECT_THROW(validateBrick(b, 1, {}, "x"), std::invalid_argument);
}

// ---- files ------------------------------------------------------------------------------------

void expectSameBits(const std::vector<float>& a, const std::vector<float>& b, const char* what) {
    ASSERT_EQ(a.size(), b.size()) << what;
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0) << what;
}

void expectEqual(const TsfslFile& a, const TsfslFile& b) {
    EXPECT_EQ(a.metadata, b.metadata);
    ASSERT_EQ(a.fields.size(), b.fields.size());
    for (std::size_t f = 0; f < a.fields.size(); ++f) {
        EXPECT_EQ(a.fields[f].name, b.fields[f].name);
        EXPECT_EQ(a.fields[f].centring, b.fields[f].centring);
    }
    ASSERT_EQ(a.nodes.size(), b.nodes.size());
    for (std::size_t i = 0; i < a.nodes.size(); ++i) {
        EXPECT_EQ(a.nodes[i].axis, b.nodes[i].axis);
        EXPECT_EQ(std::bit_cast<std::uint64_t>(a.nodes[i].split),
                  std::bit_cast<std::uint64_t>(b.nodes[i].split));
        EXPECT_EQ(a.nodes[i].low, b.nodes[i].low);
        EXPECT_EQ(a.nodes[i].high, b.nodes[i].high);
    }
    ASSERT_EQ(a.bricks.size(), b.bricks.size());
    for (std::size_t i = 0; i < a.bricks.size(); ++i) {
        SCOPED_TRACE("brick " + std::to_string(i));
        const Brick& x = a.bricks[i];
        const Brick& y = b.bricks[i];
        for (int k = 0; k < 3; ++k) {
            EXPECT_EQ(std::bit_cast<std::uint64_t>(x.lo[k]), std::bit_cast<std::uint64_t>(y.lo[k]));
            EXPECT_EQ(std::bit_cast<std::uint64_t>(x.hi[k]), std::bit_cast<std::uint64_t>(y.hi[k]));
            EXPECT_EQ(std::bit_cast<std::uint64_t>(x.origin[k]),
                      std::bit_cast<std::uint64_t>(y.origin[k]));
        }
        EXPECT_EQ(x.indexBits, y.indexBits);
        EXPECT_EQ(x.kind, y.kind);
        EXPECT_EQ(x.nCells, y.nCells);
        EXPECT_EQ(x.nPoints, y.nPoints);
        EXPECT_EQ(x.nVertices, y.nVertices);
        expectSameBits(x.positions, y.positions, "positions");
        EXPECT_EQ(x.words, y.words);
        EXPECT_EQ(x.boundaryFaces, y.boundaryFaces);
        EXPECT_EQ(x.cellIds, y.cellIds);
        ASSERT_EQ(x.fields.size(), y.fields.size());
        for (std::size_t f = 0; f < x.fields.size(); ++f)
            expectSameBits(x.fields[f], y.fields[f], "field");
        ASSERT_EQ(x.fieldRanges.size(), y.fieldRanges.size());
        for (std::size_t f = 0; f < x.fieldRanges.size(); ++f) {
            EXPECT_EQ(std::bit_cast<std::uint32_t>(x.fieldRanges[f].min),
                      std::bit_cast<std::uint32_t>(y.fieldRanges[f].min));
            EXPECT_EQ(std::bit_cast<std::uint32_t>(x.fieldRanges[f].max),
                      std::bit_cast<std::uint32_t>(y.fieldRanges[f].max));
        }
    }
}

std::vector<unsigned char> slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::string> leftovers(const fs::path& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename().string().find(".tsfsl-tmp.") != std::string::npos)
            out.push_back(e.path().filename().string());
    return out;
}

// A bigger file: random grids in a kD tree of 4 bricks, far from the origin.
TsfslFile randomFile(std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    TsfslFile f;
    f.fields = {{"pressure", Centring::Cell}, {"|U|", Centring::Point}, {"k", Centring::Cell}};
    f.metadata = R"({"format": "tsfsl", "formatVersion": "1.0", "units": {"length": "m"}, )"
                 R"("note": "ünïcödé ✓"})";
    // root: x at 1e6 + 2; low: leaf 0; high: y split at 1 -> leaves 1, 2 ... (4 bricks)
    f.nodes.resize(7);
    f.nodes[0] = {0, 1e6 + 2, 1, 2};
    f.nodes[1] = {1, 1.0, 3, 4};
    f.nodes[2] = {2, 0.5, 5, 6};
    const std::uint32_t brickOfLeaf[4] = {2, 0, 3, 1};
    for (int l = 0; l < 4; ++l)
        f.nodes[3 + l] = {KdNode::kLeaf, 0, brickOfLeaf[l], 0};
    f.bricks.resize(4);
    for (std::uint32_t b = 0; b < 4; ++b) {
        std::vector<Point> pts;
        std::vector<std::vector<std::vector<std::uint32_t>>> cells;
        if (b == 0) tetGrid(2, 1, 1, pts, cells);
        if (b == 1) hexGrid(2, 2, 1, pts, cells);
        if (b == 2) prismColumn(3, 7, pts, cells);
        if (b == 3) prismColumn(1, 80, pts, cells);
        for (auto& p : pts)
            p[0] += 1e6; // precision follows the brick, not the absolute position
        auto seq = assignSequences(cells, rng, 0.25);
        BuildOptions o;
        o.indexBits = b % 2 ? 32 : 16;
        o.fields = f.fields;
        o.backOrderSeed = seed + b;
        o.firstCellId = 1000 * b;
        f.bricks[b] = buildBrick(pts, seq, o).brick;
    }
    // boxes from the splits
    const double inf = 1e30;
    auto box = [&](std::uint32_t b, Point lo, Point hi) {
        f.bricks[b].lo = lo;
        f.bricks[b].hi = hi;
    };
    box(2, {-inf, -inf, -inf}, {1e6 + 2, 1.0, inf});
    box(0, {-inf, 1.0, -inf}, {1e6 + 2, inf, inf});
    box(3, {1e6 + 2, -inf, -inf}, {inf, inf, 0.5});
    box(1, {1e6 + 2, -inf, 0.5}, {inf, inf, inf});
    return f;
}

TEST(TsfslFile, WriteReadIsExact) {
    ScratchDir dir("fmt");
    for (std::uint64_t seed : {1, 2, 3}) {
        const TsfslFile file = randomFile(seed);
        const fs::path path = dir.path() / "random.tsfsl";
        writeTsfsl(path.string(), file);
        const TsfslFile back = readTsfsl(path.string());
        expectEqual(file, back);
        const auto bytes = slurp(path);
        expectEqual(file, readTsfsl(bytes.data(), bytes.size(), "memory"));
        // every section 64-aligned; the header's file size is the size
        FileEditor ed(bytes);
        EXPECT_EQ(ed.get<std::uint64_t>(layout::kFileSize), bytes.size());
        for (const auto& s : ed.sections())
            EXPECT_EQ(s.offset % kAlignment, 0u);
        EXPECT_EQ(ed.tableOffset() % kAlignment, 0u);
        EXPECT_TRUE(leftovers(dir.path()).empty());
    }
    const TsfslFile small = smallFile();
    const fs::path path = dir.path() / "small.tsfsl";
    writeTsfsl(path.string(), small);
    expectEqual(small, readTsfsl(path.string()));
}

TEST(TsfslFile, StreamingWriterInAnyBrickOrder) {
    ScratchDir dir("fmt");
    const TsfslFile file = randomFile(9);
    const fs::path path = dir.path() / "streamed.tsfsl";
    {
        TsfslWriter w(path.string());
        EXPECT_EQ(w.bytesWritten(), layout::kHeaderSize);
        w.writeFields(file.fields);
        for (std::uint32_t b : {2u, 0u, 3u, 1u})
            w.writeBrick(b, file.bricks[b]);
        EXPECT_FALSE(fs::exists(path)); // nothing appears before finish()
        w.finish(file.nodes, file.metadata);
        EXPECT_EQ(w.bytesWritten(), fs::file_size(path));
    }
    expectEqual(file, readTsfsl(path.string()));
}

TEST(TsfslFile, MinorVersionsAndUnknownSectionsAreAccepted) {
    const TsfslFile small = smallFile();
    ScratchDir dir("fmt");
    const fs::path path = dir.path() / "small.tsfsl";
    writeTsfsl(path.string(), small);
    FileEditor ed(slurp(path));
    ed.set<std::uint16_t>(layout::kVersionMinor, 9);
    ed.appendSection(77, kNoIndex, kNoIndex, {1, 2, 3, 4, 5}, 5); // a later minor's section
    ed.appendSection(78, 1, 0, {}, 0);
    expectEqual(small, readTsfsl(ed.bytes().data(), ed.bytes().size(), "future.tsfsl"));
}

TEST(TsfslFile, FilesWithoutBricksOrFields) {
    ScratchDir dir("fmt");
    const fs::path path = dir.path() / "empty.tsfsl";
    {
        TsfslWriter w(path.string());
        w.finish({}, "{}");
    }
    const TsfslFile f = readTsfsl(path.string());
    EXPECT_TRUE(f.bricks.empty());
    EXPECT_TRUE(f.fields.empty());
    EXPECT_EQ(f.metadata, "{}");
}

// ---- the writer's atomicity --------------------------------------------------------------------

TEST(TsfslWriter, NoTempFileWhenTheDirectoryDoesNotExist) {
    ScratchDir dir("fmt");
    const std::string path = (dir.path() / "no" / "such" / "x.tsfsl").string();
    try {
        TsfslWriter w(path);
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos)
            << e.what();
    }
    EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(TsfslWriter, AFailedRenameLeavesNothingBehind) {
    ScratchDir dir("fmt");
    const fs::path target = dir.path() / "target.tsfsl";
    fs::create_directory(target); // a non-empty directory cannot be renamed over
    std::ofstream(target / "keep") << "x";
    const TsfslFile file = smallFile();
    try {
        writeTsfsl(target.string(), file);
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
    }
    EXPECT_TRUE(fs::is_directory(target));
    EXPECT_TRUE(fs::exists(target / "keep"));
    EXPECT_TRUE(leftovers(dir.path()).empty());
}

TEST(TsfslWriter, AFailedFinishKeepsTheExistingFile) {
    ScratchDir dir("fmt");
    const fs::path path = dir.path() / "f.tsfsl";
    const TsfslFile file = smallFile();
    writeTsfsl(path.string(), file);
    const auto before = slurp(path);
    auto expectIntact = [&] {
        EXPECT_EQ(slurp(path), before);
        EXPECT_TRUE(leftovers(dir.path()).empty());
    };
    { // a brick missing
        TsfslWriter w(path.string());
        w.writeFields(file.fields);
        w.writeBrick(1, file.bricks[1]);
        try {
            w.finish(file.nodes, file.metadata);
            FAIL() << "no exception";
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find("brick 0 was not written"), std::string::npos)
                << e.what();
        }
        expectIntact();
        EXPECT_THROW(w.finish(file.nodes, file.metadata), std::logic_error); // dead now
    }
    expectIntact();
    { // a leaf naming a brick that was not written
        TsfslWriter w(path.string());
        w.writeFields(file.fields);
        w.writeBrick(0, file.bricks[0]);
        EXPECT_THROW(w.finish({KdNode{KdNode::kLeaf, 0, 1, 0}}, "{}"), std::runtime_error);
        expectIntact();
    }
    { // a kD tree with a cycle
        TsfslWriter w(path.string());
        w.writeFields(file.fields);
        w.writeBrick(0, file.bricks[0]);
        w.writeBrick(1, file.bricks[1]);
        auto nodes = file.nodes;
        nodes[0].high = 0;
        EXPECT_THROW(w.finish(nodes, "{}"), std::runtime_error);
        expectIntact();
    }
    { // metadata that is not UTF-8
        TsfslWriter w(path.string());
        w.writeFields(file.fields);
        w.writeBrick(0, file.bricks[0]);
        w.writeBrick(1, file.bricks[1]);
        EXPECT_THROW(w.finish(file.nodes, "{\"a\": \"\xC0\xAF\"}"), std::runtime_error);
        expectIntact();
    }
    { // destroyed before finish()
        TsfslWriter w(path.string());
        w.writeFields(file.fields);
        w.writeBrick(0, file.bricks[0]);
        EXPECT_FALSE(leftovers(dir.path()).empty()); // the temporary file is there meanwhile
    }
    expectIntact();
}

TEST(TsfslWriter, RefusesInvalidBricksAndRepeatedIndicesButStaysUsable) {
    ScratchDir dir("fmt");
    const fs::path path = dir.path() / "f.tsfsl";
    const TsfslFile file = smallFile();
    TsfslWriter w(path.string());
    w.writeFields(file.fields);
    Brick broken = file.bricks[0];
    broken.words[5] ^= 0x7; // a cell word, or an index
    try {
        w.writeBrick(0, broken);
        FAIL() << "no FormatError";
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find(path.string() + ": brick 0: word"), std::string::npos)
            << e.what();
    }
    w.writeBrick(0, file.bricks[0]);
    EXPECT_THROW(w.writeBrick(0, file.bricks[0]), std::invalid_argument);
    w.writeBrick(1, file.bricks[1]);
    w.finish(file.nodes, file.metadata);
    expectEqual(file, readTsfsl(path.string()));
    EXPECT_THROW(
        TsfslWriter(path.string()).writeFields({{"a", Centring::Cell}, {"a", Centring::Cell}}),
        std::invalid_argument);
}

// ---- kD front-to-back order ------------------------------------------------------------------

struct Box {
    Point lo, hi;
};

// A random kD tree over a random box: nodes in random order (root 0), bricks a random
// permutation, boxes from the splits.
void randomTree(std::mt19937_64& rng, std::vector<KdNode>& nodes, std::vector<Box>& boxes) {
    std::uniform_real_distribution<double> u(0, 1);
    struct Item {
        Box box;
        int depth;
        std::uint32_t node;
    };
    Box root;
    for (int a = 0; a < 3; ++a) {
        root.lo[a] = -10 * u(rng);
        root.hi[a] = root.lo[a] + 0.1 + 10 * u(rng);
    }
    const int maxDepth = 1 + static_cast<int>(rng() % 6);
    // first build with sequential ids, then permute
    std::vector<KdNode> seqNodes(1);
    std::vector<Box> leafBoxes;
    std::vector<std::uint32_t> leafNode;
    std::vector<Item> stack{{root, 0, 0}};
    while (!stack.empty()) {
        Item it = stack.back();
        stack.pop_back();
        if (it.depth >= maxDepth || (it.depth > 0 && u(rng) < 0.25)) {
            seqNodes[it.node].axis = KdNode::kLeaf;
            seqNodes[it.node].low = static_cast<std::uint32_t>(leafBoxes.size());
            leafBoxes.push_back(it.box);
            continue;
        }
        const auto axis = static_cast<std::uint8_t>(rng() % 3);
        const double split =
            it.box.lo[axis] + (0.1 + 0.8 * u(rng)) * (it.box.hi[axis] - it.box.lo[axis]);
        const auto low = static_cast<std::uint32_t>(seqNodes.size());
        seqNodes.resize(seqNodes.size() + 2);
        seqNodes[it.node].axis = axis;
        seqNodes[it.node].split = split;
        seqNodes[it.node].low = low;
        seqNodes[it.node].high = low + 1;
        Box lo = it.box, hi = it.box;
        lo.hi[axis] = split;
        hi.lo[axis] = split;
        stack.push_back({lo, it.depth + 1, low});
        stack.push_back({hi, it.depth + 1, low + 1});
    }
    std::vector<std::uint32_t> perm(seqNodes.size()), brickPerm(leafBoxes.size());
    for (std::uint32_t i = 0; i < perm.size(); ++i)
        perm[i] = i;
    std::shuffle(perm.begin() + 1, perm.end(), rng);
    for (std::uint32_t i = 0; i < brickPerm.size(); ++i)
        brickPerm[i] = i;
    std::shuffle(brickPerm.begin(), brickPerm.end(), rng);
    nodes.assign(seqNodes.size(), KdNode{});
    boxes.assign(leafBoxes.size(), Box{});
    for (std::uint32_t i = 0; i < seqNodes.size(); ++i) {
        KdNode n = seqNodes[i];
        if (n.axis == KdNode::kLeaf) {
            boxes[brickPerm[n.low]] = leafBoxes[n.low];
            n.low = brickPerm[n.low];
        } else {
            n.low = perm[n.low];
            n.high = perm[n.high];
        }
        nodes[perm[i]] = n;
    }
}

// Brute force: can a ray along d pass through the interior of B and later through the interior
// of A (B occludes A)? Equivalently, does {t d : t > 0} meet the open box A − B?
bool occludes(const Box& b, const Box& a, const Point& d) {
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) {
        const double lo = a.lo[k] - b.hi[k], hi = a.hi[k] - b.lo[k]; // open interval (lo, hi)
        if (d[k] == 0) {
            if (!(lo < 0 && 0 < hi)) return false;
            continue;
        }
        double e0 = lo / d[k], e1 = hi / d[k];
        if (e0 > e1) std::swap(e0, e1);
        t0 = std::max(t0, e0);
        t1 = std::min(t1, e1);
    }
    return t0 < t1;
}

bool isPermutation(std::vector<std::uint32_t> order, std::size_t n) {
    std::sort(order.begin(), order.end());
    for (std::size_t i = 0; i < order.size(); ++i)
        if (order[i] != i) return false;
    return order.size() == n;
}

// Whether `order` never draws a brick after one it occludes, along d.
bool visibilityOrdered(const std::vector<std::uint32_t>& order, const std::vector<Box>& boxes,
                       const Point& d) {
    for (std::size_t i = 0; i < order.size(); ++i)
        for (std::size_t j = i + 1; j < order.size(); ++j)
            if (occludes(boxes[order[j]], boxes[order[i]], d)) return false;
    return true;
}

TEST(KdOrder, OrthographicOrderAgreesWithBruteForceVisibility) {
    std::mt19937_64 rng(11);
    std::normal_distribution<double> g(0, 1);
    int reversedCaught = 0, multiLeaf = 0;
    for (int t = 0; t < 300; ++t) {
        std::vector<KdNode> nodes;
        std::vector<Box> boxes;
        randomTree(rng, nodes, boxes);
        std::vector<Point> dirs = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {0, -1, 0}, {1, 1, 0}};
        for (int k = 0; k < 12; ++k)
            dirs.push_back({g(rng), g(rng), g(rng)});
        for (const Point& d : dirs) {
            const auto order = bricksFrontToBack(nodes, d);
            ASSERT_TRUE(isPermutation(order, boxes.size()));
            ASSERT_TRUE(visibilityOrdered(order, boxes, d)) << "tree " << t;
            if (boxes.size() > 1 && d[0] * d[1] * d[2] != 0) {
                ++multiLeaf;
                // the check can fail: the reversed order breaks it
                if (!visibilityOrdered({order.rbegin(), order.rend()}, boxes, d)) ++reversedCaught;
            }
        }
    }
    EXPECT_EQ(reversedCaught, multiLeaf);
}

TEST(KdOrder, PerspectiveOrderFromEyePoints) {
    std::mt19937_64 rng(12);
    std::uniform_real_distribution<double> u(-15, 15);
    std::normal_distribution<double> g(0, 1);
    int reversedCaught = 0, multiLeaf = 0;
    for (int t = 0; t < 200; ++t) {
        std::vector<KdNode> nodes;
        std::vector<Box> boxes;
        randomTree(rng, nodes, boxes);
        for (int k = 0; k < 10; ++k) {
            const Point eye{u(rng), u(rng), u(rng)}; // inside or outside the tree's box
            const auto order = bricksFrontToBackFromEye(nodes, eye);
            ASSERT_TRUE(isPermutation(order, boxes.size()));
            std::vector<std::size_t> rank(boxes.size());
            for (std::size_t i = 0; i < order.size(); ++i)
                rank[order[i]] = i;
            // (1) every earlier brick is separated from every later one by a plane with the eye
            // on the earlier brick's side
            for (std::size_t i = 0; i < order.size(); ++i)
                for (std::size_t j = i + 1; j < order.size(); ++j) {
                    const Box& a = boxes[order[i]];
                    const Box& b = boxes[order[j]];
                    bool separated = false;
                    for (int ax = 0; ax < 3; ++ax)
                        separated = separated || (a.hi[ax] <= b.lo[ax] && eye[ax] <= b.lo[ax]) ||
                                    (b.hi[ax] <= a.lo[ax] && eye[ax] >= b.hi[ax]);
                    ASSERT_TRUE(separated) << "tree " << t;
                }
            // (2) rays from the eye enter the bricks they cross in the order's order
            bool reversedWrong = false;
            for (int r = 0; r < 30; ++r) {
                // toward a random point of a random brick, so that most rays cross bricks
                const Box& aim = boxes[rng() % boxes.size()];
                Point d;
                for (int ax = 0; ax < 3; ++ax) {
                    const double s = std::uniform_real_distribution<double>(0, 1)(rng);
                    d[ax] = aim.lo[ax] + s * (aim.hi[ax] - aim.lo[ax]) - eye[ax] + 1e-3 * g(rng);
                }
                std::vector<std::pair<double, std::uint32_t>> hits;
                for (std::uint32_t b = 0; b < boxes.size(); ++b) {
                    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
                    for (int ax = 0; ax < 3; ++ax) {
                        double e0 = (boxes[b].lo[ax] - eye[ax]) / d[ax];
                        double e1 = (boxes[b].hi[ax] - eye[ax]) / d[ax];
                        if (e0 > e1) std::swap(e0, e1);
                        t0 = std::max(t0, e0);
                        t1 = std::min(t1, e1);
                    }
                    if (t0 < t1) hits.push_back({t0, b});
                }
                std::sort(hits.begin(), hits.end());
                for (std::size_t h = 1; h < hits.size(); ++h) {
                    EXPECT_LT(rank[hits[h - 1].second], rank[hits[h].second]) << "tree " << t;
                    reversedWrong = true; // the reversed order puts these two the wrong way
                }
            }
            if (boxes.size() > 1) {
                ++multiLeaf;
                if (reversedWrong) ++reversedCaught;
            }
        }
    }
    EXPECT_GT(reversedCaught, multiLeaf * 9 / 10); // the ray check has teeth
}

TEST(KdOrder, MalformedTreesThrowInsteadOfLooping) {
    EXPECT_TRUE(bricksFrontToBack({}, {0, 0, 1}).empty());
    std::vector<KdNode> cyc = {{0, 0.0, 1, 0}, {KdNode::kLeaf, 0, 0, 0}};
    EXPECT_THROW((void)bricksFrontToBack(cyc, {1, 1, 1}), std::invalid_argument);
    std::vector<KdNode> out = {{0, 0.0, 1, 9}, {KdNode::kLeaf, 0, 0, 0}};
    EXPECT_THROW((void)bricksFrontToBackFromEye(out, {1, 1, 1}), std::invalid_argument);
    std::vector<KdNode> axis = {{7, 0.0, 1, 2}, {KdNode::kLeaf, 0, 0, 0}, {KdNode::kLeaf, 0, 1, 0}};
    EXPECT_THROW((void)bricksFrontToBack(axis, {1, 1, 1}), std::invalid_argument);
    std::vector<KdNode> shared = {{0, 0.0, 1, 1}, {KdNode::kLeaf, 0, 0, 0}};
    EXPECT_THROW((void)bricksFrontToBack(shared, {1, 1, 1}), std::invalid_argument);
}

} // namespace
