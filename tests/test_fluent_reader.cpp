// Fluent importer: meshes generated here are written as Fluent files in the dialects met in
// practice (foamMeshToFluent's; per-zone typed sections with interleaved zones, either orientation
// of a record, comments and .cas settings; binary, also big-endian and with 8-byte integers; gzip;
// a 2D TGrid mesh, extruded), read back and compared with their source. Then bad input, each
// refused with an ImportError that names the file, the line or byte and what was expected; and
// truncated and corrupted files, which must give an ImportError or a valid mesh, never a crash.
#include "support/MeshGenerators.hpp"
#include "support/TestSupport.hpp"
#include "tsfsl/converters/FluentReader.hpp"
#include "tsfsl/converters/ImportError.hpp"
#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/MeshCheck.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

using namespace tsfsl;
namespace fs = std::filesystem;

namespace {

using test::ScratchDir;

std::string hx(std::int64_t v) {
    char b[32];
    std::snprintf(b, sizeof b, "%llx", static_cast<unsigned long long>(v));
    return b;
}

void writeFile(const fs::path& p, const std::string& s) {
    std::ofstream(p, std::ios::binary) << s;
}

// --- sources ---------------------------------------------------------------------------------

PolyMesh box(int nx, int ny, int nz, double jitter = 0.2) {
    HexBoxOptions o;
    o.nx = nx, o.ny = ny, o.nz = nz;
    o.lo = {-1, 0, 0.5}, o.hi = {2, 1.5, 1.25};
    o.jitter = jitter;
    o.seed = 7;
    PolyMesh m = makeHexBox(o);
    m.fields.clear();
    return m;
}

// Fluent zone types for the box's six patches, and the patch types they should give.
const std::vector<std::string> kZoneTypes = {"wall",           "symmetry",       "pressure-outlet",
                                             "velocity-inlet", "pressure-inlet", "interface"};
const std::vector<std::string> kPatchTypes = {"wall",  "symmetryPlane", "patch",
                                              "patch", "patch",         "patch"};
// Fluent's boundary-condition codes for those types (hex in face headers).
const std::vector<int> kBcCodes = {3, 7, 5, 10, 4, 24};

// A single hexagonal prism: two hexagons and six quads, all boundary faces of cell 0.
PolyMesh hexagonalPrism() {
    std::vector<Vec3> pts;
    for (int k = 0; k < 2; ++k)
        for (int i = 0; i < 6; ++i) {
            const double a = i * 3.14159265358979323846 / 3;
            pts.push_back({std::cos(a), std::sin(a), 0.75 * k});
        }
    std::vector<std::vector<Label>> faces;
    faces.push_back({5, 4, 3, 2, 1, 0});   // bottom, normal -z
    faces.push_back({6, 7, 8, 9, 10, 11}); // top, normal +z
    for (Label i = 0; i < 6; ++i) {
        const Label j = (i + 1) % 6;
        faces.push_back({i, j, static_cast<Label>(j + 6), static_cast<Label>(i + 6)});
    }
    return test::singleCell(pts, faces);
}

int cellType(int nFaces) {
    return nFaces == 4 ? 2 : nFaces == 6 ? 4 : 7;
}

std::vector<int> cellTypes(const PolyMesh& m) {
    std::vector<int> n(static_cast<std::size_t>(m.nCells), 0);
    for (Label f = 0; f < m.nFaces(); ++f) {
        ++n[static_cast<std::size_t>(m.owner[f])];
        if (m.isInternal(f)) ++n[static_cast<std::size_t>(m.neighbour[f])];
    }
    for (int& v : n)
        v = cellType(v);
    return n;
}

std::string record(const std::vector<Label>& loop, bool withCount, Label c0, Label c1) {
    // (appended piecewise: " " + hx(...) trips GCC 12's false -Wrestrict, PR 105329)
    std::string s = "   ";
    auto field = [&s](std::int64_t x) { s.append(" ").append(hx(x)); };
    if (withCount) field(static_cast<std::int64_t>(loop.size()));
    for (Label v : loop)
        field(v + 1);
    field(c0);
    field(c1);
    return s + "\n";
}

std::vector<Label> loopOf(const PolyMesh& m, Label f) {
    const auto s = m.face(f);
    return {s.begin(), s.end()};
}
std::vector<Label> reversed(std::vector<Label> v) {
    std::reverse(v.begin(), v.end());
    return v;
}

// --- writers ---------------------------------------------------------------------------------

// What foamMeshToFluent (OpenFOAM v1912) writes: ASCII, declarations first, one node section,
// mixed face sections (internal faces as they are, c0 = neighbour + 1, c1 = owner + 1; boundary
// faces reversed, c0 = owner + 1, c1 = 0), one face zone per patch, the cell types, (39 ...).
std::string foamDialect(const PolyMesh& m, const std::vector<std::string>& zoneTypes = kZoneTypes) {
    std::ostringstream o;
    o << "(0 \"FOAM to Fluent Mesh File\")\n\n(0 \"Dimension:\")\n(2 3)\n\n"
      << "(0 \"Grid dimensions:\")\n"
      << "(10 (0 1 " << hx(m.nPoints()) << " 0 3))\n"
      << "(12 (0 1 " << hx(m.nCells) << " 0 0))\n"
      << "(13 (0 1 " << hx(m.nFaces()) << " 0 0))\n\n";
    o << "(10 (1 1 " << hx(m.nPoints()) << " 1 3)\n(\n";
    char buf[128];
    for (const Vec3& p : m.points) {
        std::snprintf(buf, sizeof buf, "    %.10e %.10e %.10e\n", p.x, p.y, p.z);
        o << buf;
    }
    o << "))\n\n";
    if (m.nInternalFaces > 0) {
        o << "(13 (2 1 " << hx(m.nInternalFaces) << " 2 0)\n(\n";
        for (Label f = 0; f < m.nInternalFaces; ++f)
            o << record(loopOf(m, f), true, m.neighbour[f] + 1, m.owner[f] + 1);
        o << "))\n\n";
    }
    for (std::size_t p = 0; p < m.patches.size(); ++p) {
        const Patch& patch = m.patches[p];
        o << "(13 (" << hx(10 + static_cast<int>(p)) << " " << hx(patch.start + 1) << " "
          << hx(patch.start + patch.size) << " 3 0)\n(\n";
        for (Label f = patch.start; f < patch.start + patch.size; ++f)
            o << record(reversed(loopOf(m, f)), true, m.owner[f] + 1, 0);
        o << "))\n\n";
    }
    o << "(12 (1 1 " << hx(m.nCells) << " 1 0)(\n";
    for (int t : cellTypes(m))
        o << " " << t;
    o << ")())\n\n";
    o << "(39 (1 fluid fluid-1)())\n(39 (2 interior interior-1)())\n";
    for (std::size_t p = 0; p < m.patches.size(); ++p)
        o << "(39 (" << 10 + p << " " << zoneTypes[p % zoneTypes.size()] << " " << m.patches[p].name
          << ")())\n";
    return o.str();
}

// Another dialect: header and comments, a .cas settings section with nested lists and strings
// holding parentheses, node sections out of order, per-zone typed quad sections with internal
// zones and boundary zones interleaved, records of either orientation (c0/c1 swapped with the
// loop reversed), (45 ...) and (39 ...) zone entries (one with settings), one zone left unnamed.
// The mesh must have quadrilateral faces only.
std::string typedDialect(const PolyMesh& m) {
    std::ostringstream o;
    o << "(1 \"tsfsl test writer, typed dialect\")\n"
      << "(0 \"a comment with ) and ( in its text\")\n"
      << "(0 grid written by a test\n   nodes: (10 (id start end type) (x y z ...))\n"
      << "   faces: (13 (id start end type elemType)\n     (v-0 v-1 .. v-n right-cell "
         "left-cell))\n)\n"
      << "(2 3)\n"
      << "(37 (\n (rp-seed 42)\n (\"string with (unbalanced parens\" . #t)\n"
      << " (text \"a \\\" quote and ) paren\")\n ((nested (lists (deep))) #\\( #\\))\n))\n";
    o << "(10 (0 1 " << hx(m.nPoints()) << " 0 3))\n(13 (0 1 " << hx(m.nFaces()) << " 0))\n"
      << "(12 (0 1 " << hx(m.nCells) << " 0))\n";
    const Label half = m.nPoints() / 2;
    char buf[160];
    auto nodes = [&](int zone, Label first, Label last) {
        o << "(10 (" << hx(zone) << " " << hx(first + 1) << " " << hx(last) << " 1 3)(\n";
        for (Label i = first; i < last; ++i) {
            const Vec3& p = m.points[static_cast<std::size_t>(i)];
            std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g\n", p.x, p.y, p.z);
            o << buf;
        }
        o << "))\n";
    };
    nodes(31, half, m.nPoints());
    nodes(30, 0, half);
    std::int64_t next = 1;
    auto internal = [&](int zone, Label b, Label e) {
        if (b == e) return;
        o << "(13 (" << hx(zone) << " " << hx(next) << " " << hx(next + (e - b) - 1) << " 2 4)(\n";
        for (Label f = b; f < e; ++f)
            o << ((f % 2 == 0)
                      ? record(loopOf(m, f), false, m.neighbour[f] + 1, m.owner[f] + 1)
                      : record(reversed(loopOf(m, f)), false, m.owner[f] + 1, m.neighbour[f] + 1));
        o << "))\n";
        next += e - b;
    };
    auto boundary = [&](int zone, std::size_t p) {
        const Patch& patch = m.patches[p];
        o << "(13 (" << hx(zone) << " " << hx(next) << " " << hx(next + patch.size - 1) << " "
          << hx(kBcCodes[p % kBcCodes.size()]) << " 4)\n(\n";
        for (Label f = patch.start; f < patch.start + patch.size; ++f)
            o << ((f % 2 == 0) ? record(reversed(loopOf(m, f)), false, m.owner[f] + 1, 0)
                               : record(loopOf(m, f), false, 0, m.owner[f] + 1));
        o << "))\n";
        next += patch.size;
    };
    const Label mid = m.nInternalFaces / 2;
    internal(3, 0, mid);
    boundary(10, 0);
    internal(4, mid, m.nInternalFaces);
    for (std::size_t p = 1; p < m.patches.size(); ++p)
        boundary(10 + static_cast<int>(p), p);
    o << "(12 (5 1 " << hx(m.nCells) << " 1 4))\n";
    o << "(0 \"Zone sections\")\n(45 (5 fluid fluid)())\n(45 (3 interior int-a)())\n"
      << "(45 (4 interior int-b)())\n";
    for (std::size_t p = 0; p < m.patches.size(); ++p) {
        if (p == 2) continue; // left unnamed: "zone12", typed by its bc code
        if (p == 1)
            o << "(39 (11 " << kZoneTypes[p] << " " << m.patches[p].name
              << " 1)(\n (sym-settings (a . 1) (b \"()\")) (flag #f)))\n";
        else
            o << "(45 (" << 10 + p << " " << kZoneTypes[p % kZoneTypes.size()] << " "
              << m.patches[p].name << ")())\n";
    }
    o << "(40 ((partition 1 2 3) (\"p\" . \")\")))\n";
    return o.str();
}

struct BinaryOptions {
    bool bigEndian = false;
    int intBytes = 4;
    const char* prefix = "30"; // 30: double-precision nodes, 20: single
};

template <class T> void put(std::string& s, T v, bool big) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big) std::reverse(b, b + sizeof(T));
    s.append(b, sizeof(T));
}

// Binary sections: nodes as doubles (floats with prefix 20), cell types and faces as integers of
// intBytes, internal faces in a typed section where all are quads, boundary faces mixed.
std::string binaryDialect(const PolyMesh& m, const BinaryOptions& b) {
    std::string s;
    const std::string pre = b.prefix;
    auto integer = [&](std::int64_t v) {
        if (b.intBytes == 4)
            put<std::int32_t>(s, static_cast<std::int32_t>(v), b.bigEndian);
        else
            put<std::int64_t>(s, v, b.bigEndian);
    };
    s += "(1 \"tsfsl test writer, binary\")\n";
    s += b.bigEndian ? "(4 (23 1 0 1 2 4 4 4 8 4 4))\n" : "(4 (60 0 0 1 2 4 4 4 8 4 8))\n";
    s += "(2 3)\n(10 (0 1 " + hx(m.nPoints()) + " 0 3))\n(12 (0 1 " + hx(m.nCells) +
         " 0))\n(13 (0 1 " + hx(m.nFaces()) + " 0))\n";
    s += "(" + pre + "10 (1 1 " + hx(m.nPoints()) + " 1 3)(";
    for (const Vec3& p : m.points)
        for (double c : {p.x, p.y, p.z}) {
            if (pre == "20")
                put<float>(s, static_cast<float>(c), b.bigEndian);
            else
                put<double>(s, c, b.bigEndian);
        }
    s += ")\nEnd of Binary Section " + pre + "10)\n";
    s += "(" + pre + "12 (1 1 " + hx(m.nCells) + " 1 0)(";
    for (int t : cellTypes(m))
        integer(t);
    s += ")\nEnd of Binary Section   " + pre + "12)\n";
    bool quads = true;
    for (Label f = 0; f < m.nInternalFaces; ++f)
        quads = quads && m.faceSize(f) == 4;
    if (m.nInternalFaces > 0) {
        s += "(" + pre + "13 (2 1 " + hx(m.nInternalFaces) + " 2 " + (quads ? "4" : "0") + ")(";
        for (Label f = 0; f < m.nInternalFaces; ++f) {
            if (!quads) integer(m.faceSize(f));
            for (Label v : m.face(f))
                integer(v + 1);
            integer(m.neighbour[f] + 1);
            integer(m.owner[f] + 1);
        }
        s += ")\nEnd of Binary Section " + pre + "13)\n";
    }
    for (std::size_t p = 0; p < m.patches.size(); ++p) {
        const Patch& patch = m.patches[p];
        s += "(" + pre + "13 (" + hx(10 + static_cast<int>(p)) + " " + hx(patch.start + 1) + " " +
             hx(patch.start + patch.size) + " 3 0)\n(";
        for (Label f = patch.start; f < patch.start + patch.size; ++f) {
            integer(m.faceSize(f));
            for (Label v : reversed(loopOf(m, f)))
                integer(v + 1);
            integer(m.owner[f] + 1);
            integer(0);
        }
        s += ")\nEnd of Binary Section " + pre + "13)\n";
    }
    for (std::size_t p = 0; p < m.patches.size(); ++p)
        s += "(45 (" + std::to_string(10 + p) + " " + kZoneTypes[p % kZoneTypes.size()] + " " +
             m.patches[p].name + ")())\n";
    // A binary section this reader does not use, its data holding parentheses and quotes.
    s += "(2018 (1 2 3 4)(";
    s += std::string("((\"\0)", 5);
    put<std::int32_t>(s, 0x29282928, b.bigEndian);
    s += ")\nEnd of Binary Section 2018)\n";
    return s;
}

// --- comparison ------------------------------------------------------------------------------

void expectClean(const PolyMesh& m) {
    const MeshCheckReport r = checkMesh(m);
    for (const CheckFinding& f : r.findings)
        EXPECT_EQ(f.count, 0) << f.name << ": " << f.description;
}

double patchArea(const MeshGeometry& g, const Patch& p) {
    double a = 0;
    for (Label f = p.start; f < p.start + p.size; ++f)
        a += norm(g.faces[static_cast<std::size_t>(f)].area);
    return a;
}

// Same mesh up to coordinates rounded in the file (tol, relative to the box size): counts,
// patches, volume, patch areas, cell centres (by cell and as a multiset), checkMesh clean.
void expectSameMesh(const PolyMesh& got, const PolyMesh& want,
                    const std::vector<std::string>& types, double tol) {
    ASSERT_EQ(got.nPoints(), want.nPoints());
    ASSERT_EQ(got.nFaces(), want.nFaces());
    EXPECT_EQ(got.nInternalFaces, want.nInternalFaces);
    ASSERT_EQ(got.nCells, want.nCells);
    ASSERT_EQ(got.patches.size(), want.patches.size());
    for (std::size_t p = 0; p < want.patches.size(); ++p) {
        EXPECT_EQ(got.patches[p].name, want.patches[p].name);
        EXPECT_EQ(got.patches[p].type, types[p % types.size()]) << got.patches[p].name;
        EXPECT_EQ(got.patches[p].size, want.patches[p].size) << got.patches[p].name;
    }
    for (std::size_t i = 0; i < want.points.size(); ++i)
        EXPECT_LE(norm(got.points[i] - want.points[i]), tol) << "point " << i;
    expectClean(got);
    const MeshGeometry gg = computeMeshGeometry(got), gw = computeMeshGeometry(want);
    double vg = 0, vw = 0;
    for (Label c = 0; c < want.nCells; ++c) {
        vg += gg.cells[static_cast<std::size_t>(c)].volume;
        vw += gw.cells[static_cast<std::size_t>(c)].volume;
        EXPECT_LE(norm(gg.cells[static_cast<std::size_t>(c)].centre -
                       gw.cells[static_cast<std::size_t>(c)].centre),
                  tol)
            << "cell " << c;
    }
    EXPECT_NEAR(vg, vw, 1e-9 * std::abs(vw) + tol);
    for (std::size_t p = 0; p < want.patches.size(); ++p)
        EXPECT_NEAR(patchArea(gg, got.patches[p]), patchArea(gw, want.patches[p]), 1e-9 + tol)
            << want.patches[p].name;
    auto centres = [](const MeshGeometry& g) {
        std::vector<std::array<double, 3>> c;
        for (const CellGeometry& cg : g.cells)
            c.push_back({cg.centre.x, cg.centre.y, cg.centre.z});
        std::sort(c.begin(), c.end());
        return c;
    };
    const auto cg = centres(gg), cw = centres(gw);
    for (std::size_t i = 0; i < cw.size(); ++i)
        for (int k = 0; k < 3; ++k)
            EXPECT_NEAR(cg[i][static_cast<std::size_t>(k)], cw[i][static_cast<std::size_t>(k)],
                        tol + 1e-12)
                << "sorted centre " << i;
}

// Every face exactly as in the source: same loop, owner and neighbour, in the same order.
void expectIdenticalFaces(const PolyMesh& got, const PolyMesh& want) {
    EXPECT_EQ(got.faceOffsets, want.faceOffsets);
    EXPECT_EQ(got.faceVertices, want.faceVertices);
    EXPECT_EQ(got.owner, want.owner);
    EXPECT_EQ(got.neighbour, want.neighbour);
}

// --- errors ----------------------------------------------------------------------------------

std::string errorOf(const fs::path& p, const FluentReadOptions& o = {}) {
    try {
        readFluent(p, o);
    } catch (const ImportError& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "not an ImportError: " << e.what();
        return {};
    }
    ADD_FAILURE() << "no ImportError for " << p;
    return {};
}

int lineOf(const std::string& text, const std::string& needle) {
    const std::size_t at = text.find(needle);
    EXPECT_NE(at, std::string::npos) << needle;
    return 1 +
           static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

void expectHas(const std::string& msg, std::initializer_list<std::string> words) {
    for (const std::string& w : words)
        EXPECT_NE(msg.find(w), std::string::npos) << "'" << w << "' not in: " << msg;
}

class FluentBad : public ::testing::Test {
protected:
    ScratchDir dir{"fluent-bad"};
    // The unit cube, one cell: 8 nodes, 6 boundary faces in zones a to f.
    std::string text = foamDialect(makeHexBox({1, 1, 1}));

    // Writes `t` as bad.msh and returns the error; expects it at `line` (0: anywhere).
    std::string error(const std::string& t, int line, std::initializer_list<std::string> words) {
        const fs::path p = dir.path() / "bad.msh";
        writeFile(p, t);
        const std::string msg = errorOf(p);
        expectHas(msg, words);
        expectHas(msg, {p.string()});
        if (line > 0) expectHas(msg, {p.string() + ":" + std::to_string(line) + ":"});
        return msg;
    }
    static std::string replaced(std::string t, const std::string& from, const std::string& to) {
        const std::size_t at = t.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        if (at != std::string::npos) t.replace(at, from.size(), to);
        return t;
    }
};

} // namespace

// --- positive --------------------------------------------------------------------------------

TEST(FluentReader, FoamMeshToFluentDialectRoundTrips) {
    ScratchDir dir("fluent");
    const PolyMesh src = box(3, 2, 2);
    const fs::path p = dir.path() / "box.msh";
    writeFile(p, foamDialect(src));
    FluentFileInfo info;
    const PolyMesh got = readFluent(p, {}, &info);
    EXPECT_EQ(info.dimension, 3);
    EXPECT_FALSE(info.binary);
    EXPECT_FALSE(info.extruded);
    expectSameMesh(got, src, kPatchTypes, 1e-9);
    // foamMeshToFluent keeps OpenFOAM's face order and loops: they come back unchanged.
    expectIdenticalFaces(got, src);
}

TEST(FluentReader, TypedInterleavedDialectRoundTrips) {
    ScratchDir dir("fluent");
    const PolyMesh src = box(3, 3, 2);
    const fs::path p = dir.path() / "typed.cas";
    writeFile(p, typedDialect(src));
    FluentFileInfo info;
    const PolyMesh got = readFluent(p, {}, &info);
    EXPECT_EQ(info.header, "tsfsl test writer, typed dialect");
    std::vector<std::string> types = kPatchTypes;
    types[2] = "patch"; // unnamed zone with bc code 5 (pressure-outlet)
    PolyMesh want = src;
    want.patches[2].name = "zone12";
    // Flipped records come back with another first vertex: geometry equal to rounding.
    expectSameMesh(got, want, types, 1e-12);
    EXPECT_EQ(got.points, src.points);
}

// Sections big enough to be parsed in parallel chunks; then with every face record broken over
// two lines, so that chunks start inside records and the reader falls back to one thread; then
// with a bad record deep inside, which must be named by its exact line.
TEST(FluentReader, BigSectionsInParallelChunks) {
    ScratchDir dir("fluent");
    const PolyMesh src = box(45, 45, 45, 0.1);
    const std::string text = foamDialect(src);
    const fs::path p = dir.path() / "big.msh";
    writeFile(p, text);
    PolyMesh got = readFluent(p);
    ASSERT_EQ(got.nCells, src.nCells);
    expectIdenticalFaces(got, src);
    for (std::size_t i = 0; i < src.points.size(); ++i)
        ASSERT_LE(norm(got.points[i] - src.points[i]), 1e-9) << "point " << i;
    EXPECT_EQ(got.patches.size(), src.patches.size());

    std::string broken;
    broken.reserve(text.size() + text.size() / 8);
    std::istringstream in(text);
    bool inFaces = false;
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("(13 (", 0) == 0) inFaces = line.rfind("(13 (0 ", 0) != 0;
        if (line.rfind("))", 0) == 0) inFaces = false;
        const std::size_t cut = line.find(' ', 8);
        if (inFaces && line.rfind("    ", 0) == 0 && cut != std::string::npos) line[cut] = '\n';
        broken += line + "\n";
    }
    writeFile(p, broken);
    got = readFluent(p);
    expectIdenticalFaces(got, src);

    std::string bad = text;
    const std::size_t at = bad.find("\n    4 ", bad.size() * 3 / 4) + 1;
    bad.insert(at + 7, "x");
    writeFile(p, bad);
    const std::string msg = errorOf(p);
    const int line =
        1 + static_cast<int>(std::count(bad.begin(), bad.begin() + static_cast<long>(at), '\n'));
    expectHas(msg, {p.string() + ":" + std::to_string(line) + ":", "bad hexadecimal number"});
}

TEST(FluentReader, UnnamedZonesTakeTheirBoundaryConditionCode) {
    ScratchDir dir("fluent");
    const PolyMesh src = box(2, 1, 1);
    std::string t = typedDialect(src);
    // Drop every zone name: patches are then zone<ID>, typed by the bc codes 3 (wall), 7
    // (symmetry) and others.
    std::string stripped;
    std::istringstream in(t);
    for (std::string line; std::getline(in, line);)
        if (line.rfind("(45 (1", 0) != 0) stripped += line + "\n";
    const std::size_t sym = stripped.find("(39 (11");
    ASSERT_NE(sym, std::string::npos);
    stripped.erase(sym, stripped.find("(40 ((") - sym);
    const fs::path p = dir.path() / "unnamed.msh";
    writeFile(p, stripped);
    const PolyMesh got = readFluent(p);
    ASSERT_EQ(got.patches.size(), 6u);
    EXPECT_EQ(got.patches[0].name, "zone10");
    EXPECT_EQ(got.patches[0].type, "wall");
    EXPECT_EQ(got.patches[1].name, "zone11");
    EXPECT_EQ(got.patches[1].type, "symmetryPlane");
    EXPECT_EQ(got.patches[3].name, "zone13");
    EXPECT_EQ(got.patches[3].type, "patch");
    expectClean(got);
}

TEST(FluentReader, BinarySectionsRoundTrip) {
    ScratchDir dir("fluent");
    const PolyMesh src = box(3, 2, 2);
    struct Case {
        const char* name;
        BinaryOptions o;
    };
    for (const Case& c : {Case{"double", {false, 4, "30"}}, Case{"single", {false, 4, "20"}},
                          Case{"bigendian", {true, 4, "30"}}, Case{"int64", {false, 8, "30"}}}) {
        SCOPED_TRACE(c.name);
        const fs::path p = dir.path() / (std::string(c.name) + ".msh");
        writeFile(p, binaryDialect(src, c.o));
        FluentFileInfo info;
        const PolyMesh got = readFluent(p, {}, &info);
        EXPECT_TRUE(info.binary);
        const bool single = std::string(c.o.prefix) == "20";
        expectSameMesh(got, src, kPatchTypes, single ? 1e-6 : 0);
        if (!single) {
            EXPECT_EQ(got.points, src.points);
            expectIdenticalFaces(got, src);
        }
    }
}

TEST(FluentReader, PolygonalAndMixedFaceSections) {
    ScratchDir dir("fluent");
    const PolyMesh src = hexagonalPrism();
    // Face type 5 (polygonal: each record starts with its vertex count) for the hexagons, type
    // 4 for the quads, the cell a polyhedron (7).
    std::ostringstream o;
    o << "(2 3)\n(10 (0 1 c 0 3))\n(10 (1 1 c 1 3)(\n";
    for (const Vec3& p : src.points)
        o << p.x << " " << p.y << " " << p.z << "\n";
    o << "))\n(13 (3 1 2 3 5)(\n"
      << record(reversed(loopOf(src, 0)), true, 1, 0) << record(loopOf(src, 1), true, 0, 1)
      << "))\n(13 (4 3 8 3 4)(\n";
    for (Label f = 2; f < 8; ++f)
        o << record(reversed(loopOf(src, f)), false, 1, 0);
    o << "))\n(12 (1 1 1 1 7))\n(45 (3 wall caps)())\n(45 (4 wall sides)())\n";
    const fs::path p = dir.path() / "prism.msh";
    writeFile(p, o.str());
    const PolyMesh got = readFluent(p);
    ASSERT_EQ(got.nCells, 1);
    ASSERT_EQ(got.nFaces(), 8);
    ASSERT_EQ(got.patches.size(), 2u);
    EXPECT_EQ(got.patches[0].name, "caps");
    EXPECT_EQ(got.patches[0].size, 2);
    EXPECT_EQ(got.patches[1].size, 6);
    EXPECT_EQ(got.faceSize(0), 6);
    expectClean(got);
    const MeshGeometry g = computeMeshGeometry(got), w = computeMeshGeometry(src);
    EXPECT_NEAR(g.cells[0].volume, w.cells[0].volume, 1e-5);
    EXPECT_GT(g.cells[0].volume, 0);

    // The same prism in binary, the hexagons in a polygonal (5) section.
    std::string b = "(2 3)\n(10 (0 1 c 0 3))\n(3010 (1 1 c 1 3)(";
    for (const Vec3& q : src.points)
        for (double c : {q.x, q.y, q.z})
            put<double>(b, c, false);
    b += ")\nEnd of Binary Section 3010)\n(3013 (3 1 8 3 5)(";
    for (Label f = 0; f < 8; ++f) {
        put<std::int32_t>(b, src.faceSize(f), false);
        for (Label v : reversed(loopOf(src, f)))
            put<std::int32_t>(b, v + 1, false);
        put<std::int32_t>(b, 1, false);
        put<std::int32_t>(b, 0, false);
    }
    b += ")\nEnd of Binary Section 3013)\n(3012 (1 1 1 1 7)(\n)\nEnd of Binary Section 3012)\n";
    writeFile(dir.path() / "prism-binary.msh", b);
    const PolyMesh bin = readFluent(dir.path() / "prism-binary.msh");
    EXPECT_EQ(bin.points, src.points);
    EXPECT_EQ(bin.nFaces(), 8);
    EXPECT_EQ(bin.patches.size(), 1u);
    EXPECT_EQ(bin.patches[0].name, "zone3");
    EXPECT_EQ(bin.patches[0].type, "wall");
    expectClean(bin);
}

TEST(FluentReader, EmptyZonesAreSkipped) {
    ScratchDir dir("fluent");
    const PolyMesh src = box(2, 1, 1);
    std::string t = foamDialect(src);
    t += "(13 (20 1 0 3 0)())\n(13 (21 5 4 3 0))\n(3013 (22 1 0 3 0)(\n)\nEnd of Binary "
         "Section 3013)\n(12 (23 1 0 1 0))\n(10 (24 1 0 1 3)())\n";
    writeFile(dir.path() / "empty.msh", t);
    const PolyMesh got = readFluent(dir.path() / "empty.msh");
    expectSameMesh(got, src, kPatchTypes, 1e-9);
}

TEST(FluentReader, GzipCompressed) {
    ScratchDir dir("fluent");
    const PolyMesh src = box(2, 2, 2);
    const fs::path plain = dir.path() / "box.msh";
    writeFile(plain, foamDialect(src));
    const std::string cmd = "gzip -n -f '" + plain.string() + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << "gzip is needed for this test";
    const fs::path gz = dir.path() / "box.msh.gz";
    ASSERT_TRUE(fs::exists(gz));
    ASSERT_FALSE(fs::exists(plain));
    EXPECT_TRUE(isFluentPath(gz));
    expectSameMesh(readFluent(gz), src, kPatchTypes, 1e-9);
    // Asking for the plain name finds the .gz too.
    EXPECT_EQ(readFluent(plain).nCells, src.nCells);
    // A compressed file under a plain name is explained.
    fs::copy_file(gz, dir.path() / "packed.msh");
    expectHas(errorOf(dir.path() / "packed.msh"), {"gzip-compressed", "packed.msh.gz"});
}

TEST(FluentReader, ExtrudeDepthIsIgnoredFor3D) {
    ScratchDir dir("fluent");
    const PolyMesh src = box(1, 1, 2);
    writeFile(dir.path() / "b.msh", foamDialect(src));
    FluentReadOptions o;
    o.extrudeDepth = 2.0;
    FluentFileInfo info;
    const PolyMesh got = readFluent(dir.path() / "b.msh", o, &info);
    EXPECT_FALSE(info.extruded);
    EXPECT_EQ(got.nCells, src.nCells);
    o.extrudeDepth = -1;
    expectHas(errorOf(dir.path() / "b.msh", o), {"extrude depth", "positive"});
}

// --- 2D --------------------------------------------------------------------------------------

namespace {

struct Mesh2D {
    std::vector<std::array<double, 2>> nodes;
    std::vector<std::vector<int>> cells; // counter-clockwise node loops, 0-based
};

// A 3 x 2 grid of unit squares (x spacing 1, y spacing 0.5), the top-right one split into two
// triangles: 5 quads and 2 triangles.
Mesh2D grid2D() {
    Mesh2D m;
    for (int j = 0; j <= 2; ++j)
        for (int i = 0; i <= 3; ++i)
            m.nodes.push_back({1.0 * i, 0.5 * j});
    auto n = [](int i, int j) { return i + 4 * j; };
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 3; ++i) {
            if (i == 2 && j == 1) {
                m.cells.push_back({n(2, 1), n(3, 1), n(3, 2)});
                m.cells.push_back({n(2, 1), n(3, 2), n(2, 2)});
            } else {
                m.cells.push_back({n(i, j), n(i + 1, j), n(i + 1, j + 1), n(i, j + 1)});
            }
        }
    return m;
}

struct Edge2D {
    int a, b;        // a -> b with `left` on its left
    int left, right; // 0-based cells, -1 none
};

std::vector<Edge2D> edges2D(const Mesh2D& m) {
    std::map<std::pair<int, int>, std::size_t> at;
    std::vector<Edge2D> edges;
    for (int c = 0; c < static_cast<int>(m.cells.size()); ++c) {
        const auto& loop = m.cells[static_cast<std::size_t>(c)];
        for (std::size_t k = 0; k < loop.size(); ++k) {
            const int a = loop[k], b = loop[(k + 1) % loop.size()];
            const auto key = std::minmax(a, b);
            const auto it = at.find(key);
            if (it == at.end()) {
                at[key] = edges.size();
                edges.push_back({a, b, c, -1});
            } else {
                edges[it->second].right = c;
            }
        }
    }
    return edges;
}

// Which side of the grid a boundary edge is on: 0 bottom, 1 right, 2 top, 3 left.
int side2D(const Mesh2D& m, const Edge2D& e) {
    const auto& p = m.nodes[static_cast<std::size_t>(e.a)];
    const auto& q = m.nodes[static_cast<std::size_t>(e.b)];
    if (p[1] == 0 && q[1] == 0) return 0;
    if (p[0] == 3 && q[0] == 3) return 1;
    if (p[1] == 1 && q[1] == 1) return 2;
    return 3;
}

// As TGrid writes 2D meshes: (2 2), nodes with ND 2 in two sections out of order, 2-node faces
// "n0 n1 c0 c1" with c0 on the left of n0 -> n1 (seen from +z), boundary faces with c1 = 0
// (and, for variety, some the other way round), (45 ...) zones, a cell zone without element type.
std::string tgrid2D(const Mesh2D& m) {
    const std::vector<Edge2D> edges = edges2D(m);
    std::vector<const Edge2D*> interior, side[4];
    for (const Edge2D& e : edges)
        (e.right >= 0 ? interior : side[side2D(m, e)]).push_back(&e);
    std::ostringstream o;
    o << "(1 \"TGrid 2D test\")\n(2 2)\n(0 unstructured grid\n   nodes: (10 (id start end type) "
         "(x y ...))\n)\n";
    const int nn = static_cast<int>(m.nodes.size());
    o << "(10 (0 1 " << hx(nn) << " 0))\n(13 (0 1 " << hx(static_cast<int>(edges.size()))
      << " 0))\n(12 (0 1 " << hx(static_cast<int>(m.cells.size())) << " 0))\n";
    const int split = 5;
    o << "(10 (1 " << hx(split + 1) << " " << hx(nn) << " 1 2) (\n";
    for (int i = split; i < nn; ++i)
        o << m.nodes[static_cast<std::size_t>(i)][0] << " "
          << m.nodes[static_cast<std::size_t>(i)][1] << "\n";
    o << "))\n(10 (2 1 " << hx(split) << " 2 2) (\n";
    for (int i = 0; i < split; ++i)
        o << m.nodes[static_cast<std::size_t>(i)][0] << " "
          << m.nodes[static_cast<std::size_t>(i)][1] << "\n";
    o << "))\n";
    int next = 1;
    auto zone = [&](int id, int bc, const std::vector<const Edge2D*>& es) {
        o << "(13 (" << hx(id) << " " << hx(next) << " "
          << hx(next + static_cast<int>(es.size()) - 1) << " " << hx(bc) << " 2)(\n";
        for (std::size_t k = 0; k < es.size(); ++k) {
            const Edge2D& e = *es[k];
            if (e.right >= 0)
                o << hx(e.a + 1) << " " << hx(e.b + 1) << " " << hx(e.left + 1) << " "
                  << hx(e.right + 1) << "\n";
            else if (k % 2 == 0)
                o << hx(e.a + 1) << " " << hx(e.b + 1) << " " << hx(e.left + 1) << " 0\n";
            else
                o << hx(e.b + 1) << " " << hx(e.a + 1) << " 0 " << hx(e.left + 1) << "\n";
        }
        o << "))\n";
        next += static_cast<int>(es.size());
    };
    zone(3, 2, interior);
    zone(4, 3, side[0]);
    zone(5, 10, side[1]);
    zone(6, 5, side[2]);
    zone(7, 7, side[3]);
    o << "(12 (8 1 " << hx(static_cast<int>(m.cells.size())) << " 1))\n";
    o << "(45 (3 interior internal-3)())\n(45 (4 wall bottom)())\n(45 (5 velocity-inlet right)())\n"
         "(45 (6 pressure-outlet top)())\n(45 (7 symmetry left)())\n(45 (8 fluid fluid-8)())\n";
    return o.str();
}

} // namespace

TEST(FluentReader, TwoDimensionalMeshIsRefusedWithoutExtrude) {
    ScratchDir dir("fluent");
    const std::string t = tgrid2D(grid2D());
    const fs::path p = dir.path() / "flat.msh";
    writeFile(p, t);
    const std::string msg = errorOf(p);
    expectHas(msg, {p.string() + ":" + std::to_string(lineOf(t, "(2 2)")) + ":", "2D mesh",
                    "dimension 2", "not a volume mesh", "FluentReadOptions::extrudeDepth"});
}

TEST(FluentReader, TwoDimensionalMeshIsExtruded) {
    ScratchDir dir("fluent");
    const Mesh2D m2 = grid2D();
    const fs::path p = dir.path() / "flat.msh";
    writeFile(p, tgrid2D(m2));
    FluentReadOptions o;
    o.extrudeDepth = 0.25;
    FluentFileInfo info;
    const PolyMesh got = readFluent(p, o, &info);
    EXPECT_EQ(info.dimension, 2);
    EXPECT_TRUE(info.extruded);
    EXPECT_EQ(info.header, "TGrid 2D test");
    const auto nCells = static_cast<Label>(m2.cells.size());
    const std::vector<Edge2D> edges = edges2D(m2);
    Label nInterior = 0;
    for (const Edge2D& e : edges)
        nInterior += e.right >= 0 ? 1 : 0;
    EXPECT_EQ(got.nPoints(), 2 * static_cast<Label>(m2.nodes.size()));
    EXPECT_EQ(got.nCells, nCells);
    EXPECT_EQ(got.nFaces(), static_cast<Label>(edges.size()) + 2 * nCells);
    EXPECT_EQ(got.nInternalFaces, nInterior);
    const std::vector<std::pair<std::string, std::string>> patches = {
        {"bottom", "wall"},
        {"right", "patch"},
        {"top", "patch"},
        {"left", "symmetryPlane"},
        {"frontAndBackPlanes", "empty"}};
    ASSERT_EQ(got.patches.size(), patches.size());
    for (std::size_t i = 0; i < patches.size(); ++i) {
        EXPECT_EQ(got.patches[i].name, patches[i].first);
        EXPECT_EQ(got.patches[i].type, patches[i].second);
    }
    EXPECT_EQ(got.patches[0].size, 3);
    EXPECT_EQ(got.patches[1].size, 2);
    EXPECT_EQ(got.patches[2].size, 3);
    EXPECT_EQ(got.patches[3].size, 2);
    EXPECT_EQ(got.patches[4].size, 2 * nCells);
    // z from -depth/2 to +depth/2, the file's nodes first (front plane), then their copies.
    for (std::size_t i = 0; i < m2.nodes.size(); ++i) {
        EXPECT_EQ(got.points[i], (Vec3{m2.nodes[i][0], m2.nodes[i][1], 0.125}));
        EXPECT_EQ(got.points[i + m2.nodes.size()], (Vec3{m2.nodes[i][0], m2.nodes[i][1], -0.125}));
    }
    expectClean(got);
    const MeshGeometry g = computeMeshGeometry(got);
    double volume = 0;
    for (Label c = 0; c < nCells; ++c) {
        const CellGeometry& cg = g.cells[static_cast<std::size_t>(c)];
        volume += cg.volume;
        // The centroid of the 2D cell, at z = 0.
        const auto& loop = m2.cells[static_cast<std::size_t>(c)];
        double a = 0, cx = 0, cy = 0;
        for (std::size_t k = 0; k < loop.size(); ++k) {
            const auto& p0 = m2.nodes[static_cast<std::size_t>(loop[k])];
            const auto& p1 = m2.nodes[static_cast<std::size_t>(loop[(k + 1) % loop.size()])];
            const double w = p0[0] * p1[1] - p1[0] * p0[1];
            a += w / 2, cx += (p0[0] + p1[0]) * w / 6, cy += (p0[1] + p1[1]) * w / 6;
        }
        EXPECT_NEAR(cg.volume, a * 0.25, 1e-12) << "cell " << c;
        EXPECT_NEAR(cg.centre.x, cx / a, 1e-12);
        EXPECT_NEAR(cg.centre.y, cy / a, 1e-12);
        EXPECT_NEAR(cg.centre.z, 0, 1e-12);
    }
    EXPECT_NEAR(volume, 3.0 * 1.0 * 0.25, 1e-12);
    // Every face's normal points out of its owner: boundary faces out of the domain.
    for (Label f = got.nInternalFaces; f < got.nFaces(); ++f) {
        const FaceGeometry& fg = g.faces[static_cast<std::size_t>(f)];
        const Vec3 out = fg.centre - g.cells[static_cast<std::size_t>(got.owner[f])].centre;
        EXPECT_GT(dot(fg.area, out), 0) << "face " << f;
    }
}

// --- isFluentPath ----------------------------------------------------------------------------

TEST(FluentReader, IsFluentPath) {
    ScratchDir dir("fluent");
    EXPECT_TRUE(isFluentPath(dir.path() / "missing.msh"));
    EXPECT_TRUE(isFluentPath(dir.path() / "missing.cas"));
    EXPECT_TRUE(isFluentPath(dir.path() / "missing.msh.gz"));
    EXPECT_TRUE(isFluentPath(dir.path() / "missing.CAS.GZ"));
    EXPECT_FALSE(isFluentPath(dir.path() / "missing.vtk"));
    writeFile(dir.path() / "mesh.data", "  \n(0 \"comment\")\n(2 3)\n");
    EXPECT_TRUE(isFluentPath(dir.path() / "mesh.data"));
    writeFile(dir.path() / "noext", "(1 \"TGrid\")\n");
    EXPECT_TRUE(isFluentPath(dir.path() / "noext"));
    writeFile(dir.path() / "gmsh.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
    EXPECT_FALSE(isFluentPath(dir.path() / "gmsh.msh"));
    writeFile(dir.path() / "text.txt", "hello (0 world)\n");
    EXPECT_FALSE(isFluentPath(dir.path() / "text.txt"));
    EXPECT_FALSE(isFluentPath(dir.path()));
}

// --- bad input -------------------------------------------------------------------------------

TEST_F(FluentBad, TruncatedNodeSection) {
    // The last node line removed: the section ends early.
    const std::string t =
        replaced(text, "    1.0000000000e+00 1.0000000000e+00 1.0000000000e+00\n", "");
    error(t, lineOf(t, "))\n\n(13 (a"),
          {"node section", "ends after 7 nodes (found ')')", "header gives 8"});
}

TEST_F(FluentBad, TruncatedFile) {
    // Too few bytes left for the faces a header announces.
    const std::string t = text.substr(0, text.find("(13 (b") + 26);
    error(t, lineOf(t, "(13 (b"), {"claims 1 faces", "bytes left", "truncated"});
    // Cut inside the internal faces of a bigger box: in a record, between records, after them.
    const std::string big = foamDialect(makeHexBox({2, 2, 2}));
    const std::size_t end = big.find("))\n\n(13 (a");
    error(big.substr(0, end - 5), 0,
          {"the file ends inside face 0xc (12) (zone 2)", "found the end of the file"});
    const std::size_t last = big.rfind("\n    4 ", end) + 1;
    error(big.substr(0, last), 0, {"ends after 11 faces (found the end of the file)"});
    error(big.substr(0, end), 0, {"expected ')' closing the data", "found the end of the file"});
}

TEST_F(FluentBad, FaceNamesCellOutOfRange) {
    const std::string t = replaced(text, "    4 3 7 5 1 1 0\n", "    4 3 7 5 1 2 0\n");
    error(t, lineOf(t, "    4 3 7 5 1 2 0"), {"names cell", "0x2 (2)", "out of range"});
}

TEST_F(FluentBad, FaceNamesNodeOutOfRange) {
    const std::string t = replaced(text, "    4 3 7 5 1 1 0\n", "    4 3 9 5 1 1 0\n");
    error(t, lineOf(t, "    4 3 9 5"), {"names node", "0x9 (9)", "out of range", "1 to 0x8"});
}

TEST_F(FluentBad, BadHexDigits) {
    const std::string t = replaced(text, "    4 3 7 5 1 1 0\n", "    4 3g 7 5 1 1 0\n");
    error(t, lineOf(t, "3g"), {"bad hexadecimal number '3g'", "vertex"});
}

TEST_F(FluentBad, BadNumber) {
    const std::string t = replaced(text, "0.0000000000e+00 0.0000000000e+00 0.0000000000e+00",
                                   "0.0000000000e+00 0.0x0e+00 0.0000000000e+00");
    error(t, lineOf(t, "0.0x0e"), {"expected coordinate 2 of 3 of node 0x1", "found '0.0x0e+00'"});
}

TEST_F(FluentBad, UnbalancedSection) {
    const std::string t = text + "(37 (settings (a 1) (b \"(\")\n";
    error(t, lineOf(t, "(37 (settings"), {"(37 ...)", "not closed", "2 ')' missing"});
}

TEST_F(FluentBad, UnterminatedString) {
    const std::string t = text + "(0 \"no end\n";
    error(t, lineOf(t, "\"no end"), {"unterminated string"});
}

TEST_F(FluentBad, StrayCloseParenthesis) {
    const std::string t = replaced(text, "(2 3)\n", "(2 3))\n");
    error(t, lineOf(t, "(2 3))"), {"expected '(' starting a section", "one ')' too many"});
}

TEST_F(FluentBad, FaceCountDisagreesWithDeclaration) {
    const std::string t = replaced(text, "(13 (0 1 6 0 0))", "(13 (0 1 7 0 0))");
    error(t, lineOf(t, "(13 (0 1 7 0 0))"), {"declares 7 faces", "face sections hold 6"});
}

TEST_F(FluentBad, NodeCountDisagreesWithDeclaration) {
    std::string t = replaced(text, "(10 (0 1 8 0 3))", "(10 (0 1 9 0 3))");
    error(t, lineOf(t, "(10 (0 1 9 0 3))"), {"declares 9 nodes", "define 8"});
}

TEST_F(FluentBad, SectionBeyondDeclaration) {
    const std::string t = replaced(text, "(13 (f 6 6 3 0)", "(13 (f 6 7 3 0)");
    error(t, lineOf(t, "(13 (f 6 7 3 0)"), {"covers faces 0x6 (6) to 0x7 (7)", "declares 6 faces"});
}

TEST_F(FluentBad, ZoneDefinedTwice) {
    const std::string t = replaced(text, "(13 (b 2 2 3 0)", "(13 (a 2 2 3 0)");
    error(t, lineOf(t, "(13 (a 2 2 3 0)"), {"face zone 10 is defined twice", "first at line"});
}

TEST_F(FluentBad, ZoneNamedTwice) {
    const std::string t = text + "(45 (10 wall again)())\n";
    error(t, lineOf(t, "10 wall again"), {"zone 10 is named twice"});
}

TEST_F(FluentBad, CellNeverReferenced) {
    // Two cells declared, the faces name one: with the cell zone made to match.
    std::string t = replaced(text, "(12 (0 1 1 0 0))", "(12 (0 1 2 0 0))");
    t = replaced(t, "(12 (1 1 1 1 0)(\n 4)())", "(12 (1 1 2 1 0)(\n 4 4)())");
    error(t, lineOf(t, "(12 (1 1 2 1 0)"), {"cell 0x2 (2) is named by no face"});
    // With a face tree (mesh adaption) in the file, the message says why that may be.
    t += "(59 (1 1 a b)(\n 2 1 2))\n";
    error(t, lineOf(t, "(12 (1 1 2 1 0)"), {"is named by no face", "tree sections 58/59"});
}

TEST_F(FluentBad, ZoneIdOfFaceAndCellZone) {
    const std::string t = replaced(text, "(12 (1 1 1 1 0)", "(12 (a 1 1 1 0)");
    error(t, lineOf(t, "(12 (a 1 1 1 0)"), {"zone id 10 names both a face zone", "cell zone"});
}

TEST_F(FluentBad, CellWithTooFewFaces) {
    // Three faces of the cube given to a second cell: both have three.
    std::string t = replaced(text, "(12 (0 1 1 0 0))", "(12 (0 1 2 0 0))");
    t = replaced(t, "(12 (1 1 1 1 0)(\n 4)())", "(12 (1 1 2 1 0)(\n 4 4)())");
    for (const char* r : {"    4 3 7 5 1 1 0\n", "    4 6 8 4 2 1 0\n", "    4 5 6 2 1 1 0\n"}) {
        std::string with2 = r;
        with2.replace(with2.size() - 4, 1, "2");
        t = replaced(t, r, with2);
    }
    error(t, lineOf(t, "(12 (1 1 2 1 0)"), {"cell 0x1 (1) has 3 faces", "at least 4"});
}

TEST_F(FluentBad, CellCountBeyondFaces) {
    std::string t = replaced(text, "(12 (0 1 1 0 0))", "(12 (0 1 100 0 0))");
    error(t, lineOf(t, "(12 (0 1 100 0 0))"), {"declares 256 cells", "cell zones hold 1"});
    t = replaced(t, "(12 (1 1 1 1 0)(\n 4)())\n", "");
    error(t, lineOf(t, "(12 (0 1 100 0 0))"), {"declares 256 cells", "at most 12"});
}

TEST_F(FluentBad, FaceWithoutCells) {
    const std::string t = replaced(text, "    4 3 7 5 1 1 0\n", "    4 3 7 5 1 0 0\n");
    error(t, lineOf(t, "    4 3 7 5 1 0 0"), {"no cell on either side", "c0 = c1 = 0"});
}

TEST_F(FluentBad, FaceWithOneCellTwice) {
    const std::string t = replaced(text, "    4 3 7 5 1 1 0\n", "    4 3 7 5 1 1 1\n");
    error(t, lineOf(t, "    4 3 7 5 1 1 1"), {"cell 0x1 (1) on both sides"});
}

TEST_F(FluentBad, FaceWithTooFewVertices) {
    const std::string t = replaced(text, "    4 3 7 5 1 1 0\n", "    2 3 7 1 0\n");
    error(t, lineOf(t, "    2 3 7 1 0"), {"has 2 vertices", "3 or more"});
}

TEST_F(FluentBad, HugeVertexCount) {
    const std::string t = replaced(text, "    4 3 7 5 1 1 0\n", "    7fffffff 3 7 5 1 1 0\n");
    error(t, lineOf(t, "7fffffff"), {"has 2147483647 vertices"});
}

TEST_F(FluentBad, DeclaredCountsBeyondTheFileSize) {
    std::string t = replaced(text, "(10 (0 1 8 0 3))", "(10 (0 1 7fffffff 0 3))");
    error(t, lineOf(t, "(10 (0 1 7fffffff"), {"declares 2147483647 nodes", "bytes can hold"});
    t = replaced(text, "(13 (a 1 1 3 0)", "(13 (a 1 7ffffff0 3 0)");
    t = replaced(t, "(13 (0 1 6 0 0))", "(13 (0 1 7fffffff 0 0))");
    error(t, lineOf(t, "(13 (0 1 7fffffff"), {"declares 2147483647 faces", "bytes can hold"});
    t = replaced(text, "(13 (0 1 6 0 0))", "");
    t = replaced(t, "(13 (a 1 1 3 0)", "(13 (a 1 7ffffff0 3 0)");
    error(t, lineOf(t, "(13 (a 1 7ffffff0"), {"claims 2147483632 faces", "bytes left"});
    t = replaced(text, "(10 (0 1 8 0 3))", "(10 (0 1 1ffffffff 0 3))");
    error(t, lineOf(t, "(10 (0 1 1ffffffff"), {"beyond tsfsl's 32-bit label width"});
}

TEST_F(FluentBad, WrongFaceTypeFor3D) {
    const std::string t = replaced(text, "(13 (a 1 1 3 0)", "(13 (a 1 1 3 2)");
    error(t, lineOf(t, "(13 (a 1 1 3 2)"), {"2-node (linear) faces", "3D"});
    const std::string u = replaced(text, "(13 (a 1 1 3 0)", "(13 (a 1 1 3 9)");
    error(u, lineOf(u, "(13 (a 1 1 3 9)"), {"face type 9", "unknown"});
}

TEST_F(FluentBad, NoFaceSections) {
    // What meshio writes: nodes and cells by their nodes, no faces.
    std::string t = "(1 \"meshio\")\n(2 3)\n(10 (0 1 8 0))\n(12 (0 1 1 0))\n";
    t += text.substr(text.find("(10 (1 1 8 1 3)"),
                     text.find("(13 (a") - text.find("(10 (1 1 8 1 3)"));
    error(t, 0, {"no face sections (13)", "face-based"});
}

TEST_F(FluentBad, NotFluentAtAll) {
    error("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n", 1,
          {"expected '(' starting a section", "'$MeshFormat'"});
}

TEST_F(FluentBad, BinarySectionOfWrongLength) {
    const PolyMesh m = box(1, 1, 1, 0);
    const std::string good = binaryDialect(m, {});
    // One double short in the node data.
    const std::string open = "(3010 (1 1 8 1 3)(";
    const std::size_t at = good.find(open) + open.size();
    std::string t = good;
    t.erase(at, 8);
    const fs::path p = dir.path() / "bad.msh";
    writeFile(p, t);
    const std::string msg = errorOf(p);
    expectHas(msg, {p.string() + ": byte " + std::to_string(at) + ":", "wrong length",
                    "8 nodes of 3 x 8 bytes take 192 bytes", "data run 184 bytes"});
    // A face record naming a node beyond the mesh, in binary: the byte offset of that integer.
    t = good;
    const std::size_t fa = good.find("(3013 (a 1 1 3 0)\n(") + std::strlen("(3013 (a 1 1 3 0)\n(");
    const std::int32_t bad = 99;
    std::memcpy(t.data() + fa + 8, &bad, 4); // the second vertex of the first boundary face
    writeFile(p, t);
    expectHas(errorOf(p), {p.string() + ": byte " + std::to_string(fa + 8) + ":", "names node 99",
                           "out of range"});
    // Truncated inside the data.
    writeFile(p, good.substr(0, at + 50));
    expectHas(errorOf(p), {"claims 8 nodes", "51 bytes left"});
}

TEST_F(FluentBad, BinarySectionWithoutTrailer) {
    const PolyMesh m = box(1, 1, 1, 0);
    std::string t = binaryDialect(m, {});
    const std::size_t at = t.find("End of Binary Section 3010)");
    t.replace(at, 27, "End of Binary Sektion 3010)");
    const fs::path p = dir.path() / "bad.msh";
    writeFile(p, t);
    expectHas(errorOf(p), {"byte", "wrong length", "End of Binary Section 3010)"});
}

// --- robustness ------------------------------------------------------------------------------

namespace {

// Reads p: an ImportError or a mesh whose labels are all valid; anything else fails the test.
void readOrRefuse(const fs::path& p, const std::string& what) {
    try {
        FluentReadOptions o;
        o.extrudeDepth = 1.0;
        const PolyMesh m = readFluent(p, o);
        const MeshCheckReport r = checkMesh(m);
        EXPECT_FALSE(r.fatal()) << what << ": a mesh with fatal check findings";
    } catch (const ImportError&) {
    } catch (const std::exception& e) {
        ADD_FAILURE() << what << ": " << e.what();
    }
}

std::vector<std::pair<std::string, std::string>> smallFiles() {
    const PolyMesh m = box(2, 1, 1);
    return {{"foam", foamDialect(m)},
            {"typed", typedDialect(m)},
            {"binary", binaryDialect(m, {})},
            {"binary-int64", binaryDialect(m, {false, 8, "30"})},
            {"tgrid2d", tgrid2D(grid2D())}};
}

} // namespace

TEST(FluentRobustness, TruncatedAtEveryByte) {
    ScratchDir dir("fluent-fuzz");
    const fs::path p = dir.path() / "cut.msh";
    for (const auto& [name, text] : smallFiles()) {
        const std::size_t step = std::max<std::size_t>(1, text.size() / 1500);
        for (std::size_t n = 0; n < text.size(); n += step) {
            writeFile(p, text.substr(0, n));
            readOrRefuse(p, name + " cut at " + std::to_string(n));
        }
    }
}

TEST(FluentRobustness, CorruptedBytes) {
    ScratchDir dir("fluent-fuzz");
    const fs::path p = dir.path() / "bad.msh";
    const std::string replacements = "()\"0f7z \n-\xff\x01#";
    std::uint64_t rng = 12345;
    for (const auto& [name, text] : smallFiles()) {
        for (int k = 0; k < 600; ++k) {
            rng = rng * 6364136223846793005ULL + 1442695040888963407ULL;
            std::string t = text;
            const std::size_t at = static_cast<std::size_t>(rng >> 33) % t.size();
            t[at] = replacements[static_cast<std::size_t>(rng >> 20) % replacements.size()];
            writeFile(p, t);
            readOrRefuse(p, name + " byte " + std::to_string(at) + " changed");
        }
    }
}
