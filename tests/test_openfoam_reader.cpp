// OpenFOAM reader: round trips through the writer in every format variant, on a hex box and on a
// polyhedral mesh with faces of more than 10 vertices, time directory selection, and hand-written
// files in the less common forms OpenFOAM accepts (comments, multi-line faces, odd whitespace,
// `N{value}` lists). Inputs are generated into a directory under the working directory.
#include "support/MeshGenerators.hpp"
#include "support/TestSupport.hpp"
#include "tsfsl/converters/ImportError.hpp"
#include "tsfsl/converters/OpenFoamReader.hpp"
#include "tsfsl/converters/OpenFoamWriter.hpp"
#include "tsfsl/mesh/FaceOrdering.hpp"
#include "tsfsl/mesh/MeshCheck.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unistd.h>
#include <vector>

using namespace tsfsl;
namespace fs = std::filesystem;

namespace {

using test::addFace;
using test::ScratchDir;

void addFields(PolyMesh& m) {
    Field t{"T", FieldCentring::Cell, 1, {}};
    Field u{"U", FieldCentring::Cell, 3, {}};
    for (Label c = 0; c < m.nCells; ++c) {
        // Values with no short decimal or float representation, so rounding would show.
        t.values.push_back(300.0 + c / 3.0);
        u.values.insert(u.values.end(), {0.1 * c, -c / 7.0, 1.0 / 3.0 + 1e-12 * c});
    }
    m.fields.push_back(std::move(t));
    m.fields.push_back(std::move(u));
}

// An nx*ny*nz hexahedral box in OpenFOAM order (internal faces upper-triangular, boundary faces
// by patch), faces oriented out of their owner, with slightly irregular coordinates.
PolyMesh hexBox(int nx, int ny, int nz) {
    PolyMesh m;
    auto p = [&](int i, int j, int k) {
        return static_cast<Label>(i + (nx + 1) * (j + (ny + 1) * k));
    };
    auto c = [&](int i, int j, int k) { return static_cast<Label>(i + nx * (j + ny * k)); };
    for (int k = 0; k <= nz; ++k)
        for (int j = 0; j <= ny; ++j)
            for (int i = 0; i <= nx; ++i)
                m.points.push_back({0.1 * i + 1e-7 * ((i * 7 + j * 3 + k * 5) % 11),
                                    0.2 * j + 1.0 / 3.0, 0.3 * k - 1e-9 * j});
    m.nCells = nx * ny * nz;
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                if (i + 1 < nx)
                    addFace(m,
                            {p(i + 1, j, k), p(i + 1, j + 1, k), p(i + 1, j + 1, k + 1),
                             p(i + 1, j, k + 1)},
                            c(i, j, k), c(i + 1, j, k));
                if (j + 1 < ny)
                    addFace(m,
                            {p(i, j + 1, k), p(i, j + 1, k + 1), p(i + 1, j + 1, k + 1),
                             p(i + 1, j + 1, k)},
                            c(i, j, k), c(i, j + 1, k));
                if (k + 1 < nz)
                    addFace(m,
                            {p(i, j, k + 1), p(i + 1, j, k + 1), p(i + 1, j + 1, k + 1),
                             p(i, j + 1, k + 1)},
                            c(i, j, k), c(i, j, k + 1));
            }
    m.nInternalFaces = m.nFaces();
    auto patch = [&](const char* name, const char* type, auto body) {
        const Label start = m.nFaces();
        body();
        m.patches.push_back({name, type, start, m.nFaces() - start});
    };
    patch("xMin", "patch", [&] {
        for (int k = 0; k < nz; ++k)
            for (int j = 0; j < ny; ++j)
                addFace(m, {p(0, j, k), p(0, j, k + 1), p(0, j + 1, k + 1), p(0, j + 1, k)},
                        c(0, j, k), kNoCell);
    });
    patch("xMax", "patch", [&] {
        for (int k = 0; k < nz; ++k)
            for (int j = 0; j < ny; ++j)
                addFace(m, {p(nx, j, k), p(nx, j + 1, k), p(nx, j + 1, k + 1), p(nx, j, k + 1)},
                        c(nx - 1, j, k), kNoCell);
    });
    patch("yMin", "wall", [&] {
        for (int k = 0; k < nz; ++k)
            for (int i = 0; i < nx; ++i)
                addFace(m, {p(i, 0, k), p(i + 1, 0, k), p(i + 1, 0, k + 1), p(i, 0, k + 1)},
                        c(i, 0, k), kNoCell);
    });
    patch("yMax", "wall", [&] {
        for (int k = 0; k < nz; ++k)
            for (int i = 0; i < nx; ++i)
                addFace(m, {p(i, ny, k), p(i, ny, k + 1), p(i + 1, ny, k + 1), p(i + 1, ny, k)},
                        c(i, ny - 1, k), kNoCell);
    });
    patch("zMin", "empty", [&] {
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                addFace(m, {p(i, j, 0), p(i, j + 1, 0), p(i + 1, j + 1, 0), p(i + 1, j, 0)},
                        c(i, j, 0), kNoCell);
    });
    patch("zMax", "empty", [&] {
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                addFace(m, {p(i, j, nz), p(i + 1, j, nz), p(i + 1, j + 1, nz), p(i, j + 1, nz)},
                        c(i, j, nz - 1), kNoCell);
    });
    addFields(m);
    return m;
}

// Three stacked 13-gonal prisms: internal and boundary faces of 13 vertices (OpenFOAM writes
// faces of more than 10 vertices over several lines) next to quadrilateral side faces.
PolyMesh polyStack() {
    constexpr int n = 13, levels = 4;
    PolyMesh m;
    auto q = [](int level, int s) { return static_cast<Label>(level * n + (s % n)); };
    for (int l = 0; l < levels; ++l)
        for (int s = 0; s < n; ++s) {
            const double a = 2 * std::numbers::pi * s / n;
            m.points.push_back({std::cos(a), std::sin(a), 0.7 * l});
        }
    m.nCells = levels - 1;
    auto ring = [&](int level, bool ccw) {
        std::vector<Label> v;
        for (int s = 0; s < n; ++s)
            v.push_back(q(level, ccw ? s : n - s));
        return v;
    };
    for (int l = 1; l + 1 < levels; ++l)
        addFace(m, ring(l, true), l - 1, l);
    m.nInternalFaces = m.nFaces();
    m.patches.push_back({"bottom", "wall", m.nFaces(), 1});
    addFace(m, ring(0, false), 0, kNoCell);
    const Label sidesStart = m.nFaces();
    for (int l = 0; l + 1 < levels; ++l)
        for (int s = 0; s < n; ++s)
            addFace(m, {q(l, s), q(l, s + 1), q(l + 1, s + 1), q(l + 1, s)}, l, kNoCell);
    m.patches.push_back({"sides", "patch", sidesStart, m.nFaces() - sidesStart});
    m.patches.push_back({"top", "symmetryPlane", m.nFaces(), 1});
    addFace(m, ring(levels - 1, true), levels - 2, kNoCell);
    addFields(m);
    return m;
}

// Through a volatile float: GCC 12 was seen to vectorize a plain double -> float -> double round
// trip away in loops.
double asFloat(double v) {
    volatile float f = static_cast<float>(v);
    return static_cast<double>(f);
}

void expectSameTopology(const PolyMesh& a, const PolyMesh& b) {
    EXPECT_EQ(a.faceOffsets, b.faceOffsets);
    EXPECT_EQ(a.faceVertices, b.faceVertices);
    EXPECT_EQ(a.owner, b.owner);
    EXPECT_EQ(a.neighbour, b.neighbour);
    EXPECT_EQ(a.nInternalFaces, b.nInternalFaces);
    EXPECT_EQ(a.nCells, b.nCells);
    ASSERT_EQ(a.patches.size(), b.patches.size());
    for (std::size_t i = 0; i < a.patches.size(); ++i) {
        EXPECT_EQ(a.patches[i].name, b.patches[i].name);
        EXPECT_EQ(a.patches[i].type, b.patches[i].type);
        EXPECT_EQ(a.patches[i].start, b.patches[i].start);
        EXPECT_EQ(a.patches[i].size, b.patches[i].size);
    }
}

// Values as a file with `scalarBits` holds them.
std::vector<double> stored(const std::vector<double>& v, int scalarBits) {
    std::vector<double> out = v;
    if (scalarBits == 32)
        for (double& x : out)
            x = asFloat(x);
    return out;
}

void expectSamePoints(const PolyMesh& orig, const PolyMesh& read, int scalarBits) {
    ASSERT_EQ(orig.points.size(), read.points.size());
    for (std::size_t i = 0; i < orig.points.size(); ++i) {
        const Vec3& o = orig.points[i];
        const Vec3& r = read.points[i];
        if (scalarBits == 64) {
            // Bit-exact: memcmp also tells -0.0 from 0.0.
            EXPECT_EQ(std::memcmp(&o, &r, sizeof o), 0) << "point " << i;
        } else {
            EXPECT_EQ(r.x, asFloat(o.x)) << "point " << i;
            EXPECT_EQ(r.y, asFloat(o.y)) << "point " << i;
            EXPECT_EQ(r.z, asFloat(o.z)) << "point " << i;
        }
    }
}

void writeText(const fs::path& path, const std::string& text) {
    fs::create_directories(path.parent_path());
    std::ofstream out(path, std::ios::binary);
    out << text;
    ASSERT_TRUE(out.good()) << path;
}

// --- the format matrix ------------------------------------------------------------------------

using Variant =
    std::tuple<bool /*binary*/, int /*label*/, int /*scalar*/, bool /*gz*/, bool /*compact*/>;

class RoundTrip : public ::testing::TestWithParam<Variant> {
protected:
    OpenFoamWriteOptions options() const {
        const auto [binary, label, scalar, gz, compact] = GetParam();
        OpenFoamWriteOptions o;
        o.binary = binary;
        o.labelBits = label;
        o.scalarBits = scalar;
        o.compress = gz;
        o.compactFaces = compact;
        o.compactAsciiFaces = compact;
        return o;
    }

    void check(const PolyMesh& mesh) {
        ScratchDir dir("tmp-ofreader");
        const OpenFoamWriteOptions o = options();
        writeOpenFoam(mesh, dir.path(), o);
        const fs::path poly = dir.path() / "constant" / "polyMesh";
        // The files really are in the requested form.
        EXPECT_EQ(fs::exists(poly / "faces.gz"), o.compress);
        EXPECT_EQ(fs::exists(poly / "faces"), !o.compress);

        OpenFoamCaseInfo info;
        const PolyMesh read = readOpenFoam(dir.path(), {}, &info);
        expectSameTopology(mesh, read);
        expectSamePoints(mesh, read, o.scalarBits);
        EXPECT_EQ(info.binary, o.binary);
        EXPECT_EQ(info.labelBits, o.labelBits);
        EXPECT_EQ(info.scalarBits, o.scalarBits);
        EXPECT_EQ(info.timeDir.filename(), "0");
        ASSERT_EQ(read.fields.size(), 2u);
        // Fields come sorted by name: T before U.
        EXPECT_EQ(read.fields[0].name, "T");
        EXPECT_EQ(read.fields[0].components, 1);
        EXPECT_EQ(read.fields[0].centring, FieldCentring::Cell);
        EXPECT_EQ(read.fields[0].values, stored(mesh.fields[0].values, o.scalarBits));
        EXPECT_EQ(read.fields[1].name, "U");
        EXPECT_EQ(read.fields[1].components, 3);
        EXPECT_EQ(read.fields[1].values, stored(mesh.fields[1].values, o.scalarBits));

        // The polyMesh directory itself reads the same mesh, and finds the case's fields.
        const PolyMesh viaPolyMesh = readOpenFoam(poly, {.time = "", .fields = {"U"}});
        expectSameTopology(mesh, viaPolyMesh);
        ASSERT_EQ(viaPolyMesh.fields.size(), 1u);
        EXPECT_EQ(viaPolyMesh.fields[0].name, "U");
    }
};

TEST_P(RoundTrip, HexBox) {
    check(hexBox(3, 2, 2));
}
TEST_P(RoundTrip, PolyhedraWithThirteenVertexFaces) {
    check(polyStack());
}

std::string variantName(const ::testing::TestParamInfo<Variant>& p) {
    const auto& [binary, label, scalar, gz, compact] = p.param;
    return std::string(binary ? "binary" : "ascii") + "_label" + std::to_string(label) + "_scalar" +
           std::to_string(scalar) + (gz ? "_gz" : "") + (compact ? "_compact" : "_faceList");
}

INSTANTIATE_TEST_SUITE_P(AllFormats, RoundTrip,
                         ::testing::Combine(::testing::Bool(), ::testing::Values(32, 64),
                                            ::testing::Values(32, 64), ::testing::Bool(),
                                            ::testing::Bool()),
                         variantName);

TEST(OpenFoamWriter, RenumbersFacesIntoUpperTriangularOrder) {
    HexBoxOptions o;
    o.nx = 3, o.ny = 2, o.nz = 2;
    const PolyMesh ref = makeHexBox(o);
    // Reverse the internal faces' order and flip every other one: owner > neighbour there.
    PolyMesh m = ref;
    for (Label f = 0; f < m.nInternalFaces; ++f) {
        const Label g = m.nInternalFaces - 1 - f;
        const auto src = ref.face(g);
        std::vector<Label> v(src.begin(), src.end());
        Label own = ref.owner[static_cast<std::size_t>(g)];
        Label nei = ref.neighbour[static_cast<std::size_t>(g)];
        if (f % 2) std::reverse(v.begin(), v.end()), std::swap(own, nei);
        std::copy(v.begin(), v.end(),
                  m.faceVertices.begin() + m.faceOffsets[static_cast<std::size_t>(f)]);
        m.owner[static_cast<std::size_t>(f)] = own;
        m.neighbour[static_cast<std::size_t>(f)] = nei;
    }
    ASSERT_FALSE(isUpperTriangular(m));
    ScratchDir dir("tmp-ofreader");
    writeOpenFoam(m, dir.path());
    const PolyMesh back = readOpenFoam(dir.path());
    EXPECT_TRUE(isUpperTriangular(back));
    EXPECT_EQ(back.owner, ref.owner);
    EXPECT_EQ(back.neighbour, ref.neighbour);
    EXPECT_FALSE(checkMesh(back).fatal());

    // renumber = false writes the faces as given.
    ScratchDir raw("tmp-ofreader-raw");
    OpenFoamWriteOptions asGiven;
    asGiven.renumber = false;
    writeOpenFoam(m, raw.path(), asGiven);
    EXPECT_EQ(readOpenFoam(raw.path()).owner, m.owner);
}

// --- layout details the reader must cope with -------------------------------------------------

TEST(OpenFoamWriter, AsciiFacesOfMoreThanTenVerticesSpanSeveralLines) {
    ScratchDir dir("tmp-ofreader");
    writeOpenFoam(polyStack(), dir.path());
    std::ifstream in(dir.path() / "constant" / "polyMesh" / "faces");
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    EXPECT_NE(text.find("faceList"), std::string::npos);
    EXPECT_NE(text.find("\n13\n(\n"), std::string::npos); // the multi-line form
    EXPECT_NE(text.find("\n4("), std::string::npos);      // short faces on one line
    std::ifstream own(dir.path() / "constant" / "polyMesh" / "owner");
    std::stringstream os;
    os << own.rdbuf();
    EXPECT_NE(os.str().find("note        \"nPoints:52  nCells:3  nFaces:43  nInternalFaces:2\""),
              std::string::npos);
}

TEST(OpenFoamReader, BinaryEmptyListsAndNoInternalFaces) {
    // A single cell: the neighbour list is empty, written in binary as just its size.
    PolyMesh m = hexBox(1, 1, 1);
    ASSERT_EQ(m.nInternalFaces, 0);
    ScratchDir dir("tmp-ofreader");
    writeOpenFoam(m, dir.path(), {.binary = true});
    const PolyMesh read = readOpenFoam(dir.path());
    expectSameTopology(m, read);
    EXPECT_EQ(read.nCells, 1);
    EXPECT_EQ(read.neighbour, std::vector<Label>(6, kNoCell));
}

std::string readAll(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

TEST(OpenFoamReader, BinaryDictionariesWithListEntries) {
    // In binary files a `List<T> N(...)` entry that is skipped holds raw bytes (here ')' and ';'
    // among them) for contiguous T, but text for others such as List<word>.
    ScratchDir dir("tmp-ofreader");
    writeOpenFoam(hexBox(1, 1, 2), dir.path(), {.binary = true});
    const fs::path poly = dir.path() / "constant" / "polyMesh";
    std::string boundary = readAll(poly / "boundary");
    boundary.replace(boundary.find("format      ascii;"), 18, "format      binary;");
    boundary.replace(boundary.find("        nFaces"), 0,
                     "        inGroups        List<word> 2(wall xSide);\n");
    writeText(poly / "boundary", boundary);

    const std::string t = readAll(dir.path() / "0" / "T");
    const std::string head = t.substr(0, t.find("dimensions"));
    const double values[2] = {1.5, -2.25};
    std::string raw(reinterpret_cast<const char*>(values), sizeof values);
    const std::string junk = ");}) ;{(;)";
    std::string body =
        "boundaryField\n{\n    xMin\n    {\n        type fixedValue;\n        value nonuniform "
        "List<scalar> 2(" +
        junk + "123456)" +
        ";\n    }\n    \".*\" { type calculated; value uniform 0; }\n}\n"
        "dimensions [0 0 0 0 0 0 0];\ninternalField nonuniform List<scalar> 2(" +
        raw + ");\n";
    ASSERT_EQ(junk.size() + 6, 2 * sizeof(double));
    writeText(dir.path() / "0" / "T", head + body);

    const PolyMesh m = readOpenFoam(dir.path(), {.time = "0", .fields = {"T"}});
    ASSERT_EQ(m.fields.size(), 1u);
    EXPECT_EQ(m.fields[0].values, (std::vector<double>{1.5, -2.25}));
    EXPECT_EQ(m.patches.size(), 6u);
}

TEST(OpenFoamWriter, RefusesNamesOpenFoamCannotRead) {
    ScratchDir dir("tmp-ofreader");
    PolyMesh m = hexBox(1, 1, 1);
    // OpenFOAM's tokenizer reads these as a number or punctuation followed by something else.
    for (const char* bad : {"1stWall", "12", "-x", "a;b", "a b", "x{y", "(z"}) {
        m.patches[0].name = bad;
        EXPECT_THROW(writeOpenFoam(m, dir.path()), std::invalid_argument) << bad;
    }
    m.patches[0].name = "wall-4_(a)";
    writeOpenFoam(m, dir.path());
    EXPECT_EQ(readOpenFoam(dir.path()).patches[0].name, "wall-4_(a)");
    m.fields[0].name = "T;";
    EXPECT_THROW(writeOpenFoam(m, dir.path()), std::invalid_argument);
}

// --- time directories -------------------------------------------------------------------------

class TimeDirs : public ::testing::Test {
protected:
    void SetUp() override {
        mesh_ = hexBox(2, 2, 1);
        // Times 0, 2 and 10 with different T; 10 is the latest although "2" sorts after "10".
        for (const char* t : {"0", "2", "10"}) {
            PolyMesh m = mesh_;
            for (double& v : m.fields[0].values)
                v += std::stod(t);
            writeOpenFoam(m, dir_.path(), {.time = t});
        }
        // Not times, or times without fields: ignored by the default choice.
        fs::create_directories(dir_.path() / "20" / "uniform");
        writeText(dir_.path() / "20" / "uniform" / "time", "not a field\n");
        writeText(dir_.path() / "30" / "README", "FoamFile { format ascii; class dictionary; }\n");
        fs::create_directories(dir_.path() / "0.orig");
        writeText(dir_.path() / "100abc" / "T", "garbage");
    }
    double firstT(const PolyMesh& m) const { return m.findField("T")->values.at(0); }

    ScratchDir dir_{"tmp-ofreader"};
    PolyMesh mesh_;
};

TEST_F(TimeDirs, LatestNumericTimeWithFieldsByDefault) {
    OpenFoamCaseInfo info;
    const PolyMesh m = readOpenFoam(dir_.path(), {}, &info);
    EXPECT_EQ(info.timeDir.filename(), "10");
    ASSERT_NE(m.findField("T"), nullptr);
    EXPECT_EQ(firstT(m), mesh_.fields[0].values[0] + 10);
    EXPECT_EQ(m.fields.size(), 2u);
}

TEST_F(TimeDirs, ExplicitTimeAndFieldSelection) {
    const PolyMesh m = readOpenFoam(dir_.path(), {.time = "2", .fields = {"T"}});
    ASSERT_EQ(m.fields.size(), 1u);
    EXPECT_EQ(firstT(m), mesh_.fields[0].values[0] + 2);
    // Numerically equal names match too.
    const PolyMesh m0 = readOpenFoam(dir_.path(), {.time = "0.0", .fields = {}});
    EXPECT_EQ(firstT(m0), mesh_.fields[0].values[0]);
}

TEST_F(TimeDirs, NoneReadsNoFields) {
    OpenFoamCaseInfo info;
    const PolyMesh m = readOpenFoam(dir_.path(), {.time = "none", .fields = {}}, &info);
    EXPECT_TRUE(m.fields.empty());
    EXPECT_TRUE(info.timeDir.empty());
    expectSameTopology(mesh_, m);
}

TEST_F(TimeDirs, MissingTimeOrFieldIsAnError) {
    try {
        (void)readOpenFoam(dir_.path(), {.time = "7", .fields = {}});
        FAIL() << "no ImportError";
    } catch (const ImportError& e) {
        EXPECT_NE(std::string(e.what()).find("time directory '7' not found"), std::string::npos)
            << e.what();
    }
    try {
        (void)readOpenFoam(dir_.path(), {.time = "", .fields = {"p"}});
        FAIL() << "no ImportError";
    } catch (const ImportError& e) {
        EXPECT_NE(std::string(e.what()).find("no time directory holds the requested field 'p'"),
                  std::string::npos)
            << e.what();
    }
    try {
        (void)readOpenFoam(dir_.path(), {.time = "2", .fields = {"p"}});
        FAIL() << "no ImportError";
    } catch (const ImportError& e) {
        EXPECT_NE(std::string(e.what()).find("2/p"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("requested field 'p' not found"), std::string::npos);
    }
}

// A field that lives in constant/ is never taken for a time's values, but the error says where
// it is (it used to be dropped without a word when no time directory had fields).
TEST_F(TimeDirs, FieldOnlyInConstantIsNamed) {
    writeText(dir_.path() / "constant" / "p", "FoamFile { class volScalarField; }\n");
    try {
        (void)readOpenFoam(dir_.path(), {.time = "", .fields = {"p"}});
        FAIL() << "no ImportError";
    } catch (const ImportError& e) {
        EXPECT_NE(std::string(e.what()).find("constant/p exists"), std::string::npos) << e.what();
    }
}

// --field without --time: the latest time that holds the field, not the latest time.
TEST_F(TimeDirs, FieldSelectionTakesTheLatestTimeHoldingIt) {
    PolyMesh m = mesh_;
    m.fields[0].name = "q";
    writeOpenFoam(m, dir_.path(), {.time = "5"});
    OpenFoamCaseInfo info;
    const PolyMesh r = readOpenFoam(dir_.path(), {.time = "", .fields = {"q"}}, &info);
    EXPECT_EQ(info.timeDir.filename(), "5");
    EXPECT_EQ(r.time, "5");
    ASSERT_EQ(r.fields.size(), 1u);
    EXPECT_EQ(r.fields[0].name, "q");
}

TEST(OpenFoamReader, NoTimeDirectoryMeansNoFields) {
    ScratchDir dir("tmp-ofreader");
    writeOpenFoam(hexBox(1, 1, 2), dir.path(), {.time = "none"});
    OpenFoamCaseInfo info;
    const PolyMesh m = readOpenFoam(dir.path(), {}, &info);
    EXPECT_TRUE(m.fields.empty());
    EXPECT_TRUE(info.timeDir.empty());
    EXPECT_EQ(m.nCells, 2);
}

TEST(OpenFoamReader, PolyMeshOutsideACaseReadsNoFields) {
    ScratchDir dir("tmp-ofreader");
    writeOpenFoam(hexBox(1, 1, 2), dir.path() / "case");
    fs::rename(dir.path() / "case" / "constant" / "polyMesh", dir.path() / "loose");
    EXPECT_TRUE(isOpenFoamPath(dir.path() / "loose"));
    const PolyMesh m = readOpenFoam(dir.path() / "loose");
    EXPECT_EQ(m.nCells, 2);
    EXPECT_TRUE(m.fields.empty());
}

// A case whose mesh is missing is still a case: its reader says what is missing, not "unknown
// format" (issue 11: an empty constant/polyMesh was told it had none).
TEST(OpenFoamReader, CaseWithoutAMeshSaysWhatIsMissing) {
    ScratchDir dir("tmp-ofreader");
    writeOpenFoam(hexBox(1, 1, 2), dir.path() / "case");
    const fs::path polyMesh = dir.path() / "case" / "constant" / "polyMesh";
    for (const char* f : {"points", "faces", "owner", "neighbour", "boundary"})
        fs::remove(polyMesh / f);
    std::ofstream(dir.path() / "case" / "case.foam").close(); // what ParaView users make
    for (const fs::path& input : {dir.path() / "case", dir.path() / "case" / "case.foam"}) {
        EXPECT_TRUE(isOpenFoamPath(input)) << input;
        try {
            (void)readOpenFoam(input);
            FAIL() << "no ImportError";
        } catch (const ImportError& e) {
            EXPECT_NE(
                std::string(e.what()).find("constant/polyMesh: holds no mesh (no faces file)"),
                std::string::npos)
                << e.what();
        }
    }
    fs::remove_all(polyMesh);
    try {
        (void)readOpenFoam(dir.path() / "case");
        FAIL() << "no ImportError";
    } catch (const ImportError& e) {
        EXPECT_NE(std::string(e.what()).find("an OpenFOAM case without a mesh"), std::string::npos)
            << e.what();
    }
}

TEST(OpenFoamReader, DetectsCaseAndPolyMeshPaths) {
    ScratchDir dir("tmp-ofreader");
    writeOpenFoam(hexBox(1, 1, 1), dir.path(), {.compress = true});
    EXPECT_TRUE(isOpenFoamPath(dir.path()));
    EXPECT_TRUE(isOpenFoamPath(dir.path() / "constant" / "polyMesh"));
    EXPECT_TRUE(isOpenFoamPath(dir.path().string() + "/constant/polyMesh/"));
    EXPECT_FALSE(isOpenFoamPath(dir.path() / "constant"));
    EXPECT_FALSE(isOpenFoamPath(dir.path() / "nonexistent"));
    OpenFoamCaseInfo info;
    (void)readOpenFoam(dir.path().string() + "/constant/polyMesh/", {}, &info);
    EXPECT_EQ(info.timeDir.filename(), "0");
}

// --- hand-written files -----------------------------------------------------------------------

std::string header(const std::string& cls, const std::string& object,
                   const std::string& extra = "") {
    return "/*--------------------------------*- C++ -*----------------------------------*\\\n"
           "  hand-written, // not a comment end\n"
           "\\*---------------------------------------------------------------------------*/\n"
           "FoamFile\n{\n\tversion 2.0;\n    format ascii;\n  class   " +
           cls + ";   object " + object + ";\n" + extra + "}\n// * * * //\n";
}

// Two stacked 12-gonal prisms written the way a person (or an old tool) might: comments
// everywhere, tabs, CRLF line ends, several items per line, faces in the multi-line form and
// `N{value}` lists.
class HandWritten : public ::testing::Test {
protected:
    void SetUp() override {
        const fs::path poly = dir_.path() / "constant" / "polyMesh";
        constexpr int n = 12;
        std::string pts = header("vectorField", "points") + "\r\n// points\r\n" +
                          std::to_string(3 * n) + "\r\n(\r\n";
        for (int l = 0; l < 3; ++l)
            for (int s = 0; s < n; ++s) {
                const double a = 2 * std::numbers::pi * s / n;
                char buf[128];
                std::snprintf(buf, sizeof buf, "(%.17g\t%.17g  %d)%s", std::cos(a), std::sin(a), l,
                              s % 3 == 2 ? "\r\n" : " ");
                pts += buf;
                expectedPoints_.push_back({std::cos(a), std::sin(a), static_cast<double>(l)});
            }
        pts += ")\r\n/* trailing\r\n comment */\r\n";
        writeText(poly / "points", pts);

        auto ringFace = [&](int level, bool ccw, bool multiLine) {
            std::string f = multiLine ? "\n\n12\n(\n" : "12 ( ";
            for (int s = 0; s < n; ++s) {
                const int v = level * n + (ccw ? s : (n - s) % n);
                f += std::to_string(v) + (multiLine ? "\n" : (s % 4 == 3 ? "\t// four\n " : " "));
            }
            return f + ")\n";
        };
        std::string faces = header("faceList", "faces") + "\n27 // faces\n(\n";
        faces += ringFace(1, true, true); // internal face, multi-line form
        faces += ringFace(0, false, false);
        for (int l = 0; l < 2; ++l)
            for (int s = 0; s < n; ++s)
                faces += "4(" + std::to_string(l * n + s) + " " +
                         std::to_string(l * n + (s + 1) % n) + " " +
                         std::to_string((l + 1) * n + (s + 1) % n) + " " +
                         std::to_string((l + 1) * n + s) + ")" + (s % 2 ? "\n" : "");
        faces += ringFace(2, true, true) + ")\n";
        writeText(poly / "faces", faces);

        std::string owner =
            header("labelList", "owner", "    note \"nCells:2 nFaces:27\";\n") + "27\n(\n0 0\n";
        for (int s = 0; s < 2 * n; ++s)
            owner += s < n ? "0 " : "1 ";
        owner += "\n1)\n";
        writeText(poly / "owner", owner);
        writeText(poly / "neighbour", header("labelList", "neighbour") + "1{1}\n");
        writeText(
            poly / "boundary",
            header("polyBoundaryMesh", "boundary") +
                "3\n(\n  bottom { type wall; inGroups 1 ( wall ); nFaces 1; startFace 1;\n"
                "    transform { dummy (1 2 3); } }\n"
                "  sides\n  {\n\ttype patch;\n\tnFaces 24; // the side quads\n\tstartFace 2;\n"
                "\tphysicalType \"side walls\";\n  }\n"
                "  top { startFace 26; nFaces 1; type symmetryPlane; }\n)\n");
        const std::string dims = "dimensions      [0 1 -1 0 0 0 0];\n\n";
        const std::string bf =
            "\nboundaryField\n{\n    \".*\" { type calculated; value uniform 0; }\n}\n";
        writeText(dir_.path() / "0" / "p",
                  header("volScalarField", "p") + dims + "internalField   uniform 1.5e+2;\n" + bf);
        writeText(dir_.path() / "0" / "U",
                  header("volVectorField", "U") + dims +
                      "internalField   nonuniform List<vector> 2((1 2 3)\t(-4e-3 .5 6));" + bf);
        writeText(dir_.path() / "0" / "k", header("volScalarField", "k") +
                                               "boundaryField { wall { type zeroGradient; } }\n" +
                                               dims +
                                               "internalField nonuniform List<scalar> 2{7};\n");
        writeText(dir_.path() / "0" / "phi",
                  header("surfaceScalarField", "phi") + dims + "internalField uniform 0;\n");
    }

    ScratchDir dir_{"tmp-ofreader"};
    std::vector<Vec3> expectedPoints_;
};

TEST_F(HandWritten, ReadsEveryForm) {
    const PolyMesh m = readOpenFoam(dir_.path());
    ASSERT_EQ(m.nPoints(), 36);
    for (std::size_t i = 0; i < expectedPoints_.size(); ++i) {
        // %.17g round-trips, so the parse must give back the exact doubles.
        EXPECT_EQ(m.points[i].x, expectedPoints_[i].x) << i;
        EXPECT_EQ(m.points[i].y, expectedPoints_[i].y) << i;
        EXPECT_EQ(m.points[i].z, expectedPoints_[i].z) << i;
    }
    ASSERT_EQ(m.nFaces(), 27);
    EXPECT_EQ(m.nInternalFaces, 1);
    EXPECT_EQ(m.nCells, 2);
    EXPECT_EQ(m.faceSize(0), 12);
    EXPECT_EQ(m.face(0)[11], 23);
    EXPECT_EQ(m.faceSize(1), 12);
    EXPECT_EQ(m.face(1)[1], 11); // the clockwise bottom ring
    EXPECT_EQ(m.faceSize(2), 4);
    EXPECT_EQ(m.faceSize(26), 12);
    EXPECT_EQ(m.face(26)[0], 24);
    EXPECT_EQ(m.faceVertices.size(), 3u * 12 + 24u * 4);
    EXPECT_EQ(m.owner[0], 0);
    EXPECT_EQ(m.owner[26], 1);
    EXPECT_EQ(m.neighbour[0], 1);
    EXPECT_EQ(m.neighbour[1], kNoCell);
    ASSERT_EQ(m.patches.size(), 3u);
    EXPECT_EQ(m.patches[0].name, "bottom");
    EXPECT_EQ(m.patches[0].type, "wall");
    EXPECT_EQ(m.patches[1].type, "patch");
    EXPECT_EQ(m.patches[1].size, 24);
    EXPECT_EQ(m.patches[2].name, "top");
    EXPECT_EQ(m.patches[2].start, 26);
    EXPECT_EQ(m.patches[2].type, "symmetryPlane");

    // k, p and U (sorted); phi is a surface field and is skipped.
    ASSERT_EQ(m.fields.size(), 3u);
    EXPECT_EQ(m.fields[0].name, "U");
    EXPECT_EQ(m.fields[0].values, (std::vector<double>{1, 2, 3, -4e-3, 0.5, 6}));
    EXPECT_EQ(m.fields[1].name, "k");
    EXPECT_EQ(m.fields[1].values, (std::vector<double>{7, 7}));
    EXPECT_EQ(m.fields[2].name, "p");
    EXPECT_EQ(m.fields[2].values, (std::vector<double>{150, 150}));
    for (const Field& f : m.fields) // from their dimensions, wherever the entry stands
        EXPECT_EQ(f.units, "m s^-1") << f.name;
}

TEST_F(HandWritten, RequestingANonVolFieldIsAnError) {
    try {
        (void)readOpenFoam(dir_.path(), {.time = "0", .fields = {"phi"}});
        FAIL() << "no ImportError";
    } catch (const ImportError& e) {
        EXPECT_NE(std::string(e.what()).find("0/phi:1: expected a FoamFile of class volScalarField "
                                             "or volVectorField, found class 'surfaceScalarField'"),
                  std::string::npos)
            << e.what();
    }
}

TEST_F(HandWritten, SinglePrecisionAsciiKeepsFloats) {
    // An ASCII file from a single-precision build: values are what a float holds.
    const fs::path poly = dir_.path() / "constant" / "polyMesh";
    std::ifstream in(poly / "points");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    text.replace(text.find("format ascii;"), 13, "format ascii; arch \"LSB;label=32;scalar=32\";");
    writeText(poly / "points", text);
    const PolyMesh m = readOpenFoam(dir_.path());
    for (std::size_t i = 0; i < expectedPoints_.size(); ++i)
        EXPECT_EQ(m.points[i].y, asFloat(expectedPoints_[i].y)) << i;
}

} // namespace
