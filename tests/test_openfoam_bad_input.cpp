// OpenFOAM reader on broken input: every defect must surface as an ImportError naming the file,
// the line (ASCII) or byte offset (binary) and what was expected, never as a crash, a hang or a
// huge allocation. Inputs are valid cases written by writeOpenFoam into a directory under the
// working directory, then damaged.
#include "support/TestSupport.hpp"
#include "tsfsl/converters/ImportError.hpp"
#include "tsfsl/converters/OpenFoamReader.hpp"
#include "tsfsl/converters/OpenFoamWriter.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <new>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

using namespace tsfsl;
namespace fs = std::filesystem;

// The largest single allocation made through operator new, to prove that an absurd list size
// is refused before anything is sized from it.
static std::atomic<std::size_t> gLargestAlloc{0};

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete" // malloc/free pair up by construction
void* operator new(std::size_t n) {
    std::size_t cur = gLargestAlloc.load(std::memory_order_relaxed);
    while (n > cur && !gLargestAlloc.compare_exchange_weak(cur, n, std::memory_order_relaxed)) {
    }
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
    std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
    std::free(p);
}
#pragma GCC diagnostic pop

namespace {

using test::addFace;
using test::ScratchDir;

// A 2x2x1 hexahedral box: 18 points, 20 faces (4 internal), 4 cells, six patches, fields T, U.
PolyMesh smallBox() {
    constexpr int nx = 2, ny = 2, nz = 1;
    PolyMesh m;
    auto p = [](int i, int j, int k) {
        return static_cast<Label>(i + (nx + 1) * (j + (ny + 1) * k));
    };
    auto c = [](int i, int j, int k) { return static_cast<Label>(i + nx * (j + ny * k)); };
    for (int k = 0; k <= nz; ++k)
        for (int j = 0; j <= ny; ++j)
            for (int i = 0; i <= nx; ++i)
                m.points.push_back({0.5 * i, 0.25 * j + 0.1, 0.125 * k});
    m.nCells = nx * ny * nz;
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            if (i + 1 < nx)
                addFace(m, {p(i + 1, j, 0), p(i + 1, j + 1, 0), p(i + 1, j + 1, 1), p(i + 1, j, 1)},
                        c(i, j, 0), c(i + 1, j, 0));
            if (j + 1 < ny)
                addFace(m, {p(i, j + 1, 0), p(i, j + 1, 1), p(i + 1, j + 1, 1), p(i + 1, j + 1, 0)},
                        c(i, j, 0), c(i, j + 1, 0));
        }
    m.nInternalFaces = m.nFaces();
    auto patch = [&](const char* name, auto body) {
        const Label start = m.nFaces();
        body();
        m.patches.push_back({name, "patch", start, m.nFaces() - start});
    };
    patch("xMin", [&] {
        for (int j = 0; j < ny; ++j)
            addFace(m, {p(0, j, 0), p(0, j, 1), p(0, j + 1, 1), p(0, j + 1, 0)}, c(0, j, 0),
                    kNoCell);
    });
    patch("xMax", [&] {
        for (int j = 0; j < ny; ++j)
            addFace(m, {p(nx, j, 0), p(nx, j + 1, 0), p(nx, j + 1, 1), p(nx, j, 1)},
                    c(nx - 1, j, 0), kNoCell);
    });
    patch("yMin", [&] {
        for (int i = 0; i < nx; ++i)
            addFace(m, {p(i, 0, 0), p(i + 1, 0, 0), p(i + 1, 0, 1), p(i, 0, 1)}, c(i, 0, 0),
                    kNoCell);
    });
    patch("yMax", [&] {
        for (int i = 0; i < nx; ++i)
            addFace(m, {p(i, ny, 0), p(i, ny, 1), p(i + 1, ny, 1), p(i + 1, ny, 0)},
                    c(i, ny - 1, 0), kNoCell);
    });
    patch("zMin", [&] {
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                addFace(m, {p(i, j, 0), p(i, j + 1, 0), p(i + 1, j + 1, 0), p(i + 1, j, 0)},
                        c(i, j, 0), kNoCell);
    });
    patch("zMax", [&] {
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                addFace(m, {p(i, j, 1), p(i + 1, j, 1), p(i + 1, j + 1, 1), p(i, j + 1, 1)},
                        c(i, j, 0), kNoCell);
    });
    Field t{"T", FieldCentring::Cell, 1, {1.5, 2.5, 3.5, 4.5}};
    Field u{"U", FieldCentring::Cell, 3, std::vector<double>(12, 0.25)};
    m.fields = {t, u};
    return m;
}

std::string slurp(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}
void spit(const fs::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
}
// 1-based line of byte `pos`.
int lineAt(const std::string& text, std::size_t pos) {
    return 1 + static_cast<int>(
                   std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(pos), '\n'));
}
// The offset of the first byte of line `n` (1-based).
std::size_t startOfLine(const std::string& text, int n) {
    std::size_t b = 0;
    for (int i = 1; i < n; ++i)
        b = text.find('\n', b) + 1;
    return b;
}
// The line number of the first line equal to `line`.
int lineOf(const std::string& text, const std::string& line) {
    const std::size_t at = text.find("\n" + line + "\n");
    EXPECT_NE(at, std::string::npos) << "no line '" << line << "'";
    return lineAt(text, at + 1);
}
// Replaces the whole of line `n` (1-based).
std::string withLine(const std::string& text, int n, const std::string& replacement) {
    std::size_t b = 0;
    for (int i = 1; i < n; ++i)
        b = text.find('\n', b) + 1;
    const std::size_t e = text.find('\n', b);
    return text.substr(0, b) + replacement + text.substr(e);
}
std::string replaceOnce(std::string text, const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << "no '" << from << "'";
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
}

class BadInput : public ::testing::Test {
protected:
    void writeCase(const OpenFoamWriteOptions& o = {}) {
        writeOpenFoam(smallBox(), dir_.path(), o);
    }
    [[nodiscard]] fs::path file(const std::string& name) const {
        return name.starts_with("0/") ? dir_.path() / name
                                      : dir_.path() / "constant" / "polyMesh" / name;
    }
    [[nodiscard]] std::string text(const std::string& name) const { return slurp(file(name)); }
    void put(const std::string& name, const std::string& t) const { spit(file(name), t); }

    // Reads the case, requires an ImportError and returns it.
    ImportError error(const OpenFoamReadOptions& o = {}) const {
        try {
            (void)readOpenFoam(dir_.path(), o);
        } catch (const ImportError& e) {
            return e;
        }
        ADD_FAILURE() << "no ImportError";
        return ImportError::inFile("none", "none");
    }
    // The error must name `name` with `where` (":LINE:" or ": byte N:") and contain `expected`.
    void expectError(const std::string& name, const std::string& where, const std::string& expected,
                     const OpenFoamReadOptions& o = {}) const {
        const ImportError e = error(o);
        const std::string msg = e.what();
        EXPECT_NE(msg.find(file(name).string() + where), std::string::npos)
            << "want " << name << where << " in: " << msg;
        EXPECT_NE(msg.find(expected), std::string::npos) << "want '" << expected << "' in: " << msg;
    }
    static std::string line(int n) { return ":" + std::to_string(n) + ": "; }
    static std::string byte(std::size_t n) { return ": byte " + std::to_string(n) + ": "; }

    ScratchDir dir_{"tmp-ofbad"};
};

// --- missing and truncated files --------------------------------------------------------------

TEST_F(BadInput, MissingFile) {
    writeCase();
    fs::remove(file("neighbour"));
    const ImportError e = error();
    EXPECT_EQ(e.where(), ImportError::Where::File);
    EXPECT_EQ(std::string(e.what()),
              file("neighbour").string() + ": file not found (nor neighbour.gz)");
}

TEST_F(BadInput, MissingCaseAndNotACase) {
    try {
        (void)readOpenFoam(dir_.path() / "nowhere");
        FAIL();
    } catch (const ImportError& e) {
        EXPECT_NE(std::string(e.what()).find("nowhere: no such file or directory"),
                  std::string::npos)
            << e.what();
    }
    try {
        (void)readOpenFoam(dir_.path());
        FAIL();
    } catch (const ImportError& e) {
        EXPECT_NE(std::string(e.what()).find("not an OpenFOAM case"), std::string::npos)
            << e.what();
    }
}

TEST_F(BadInput, TruncatedAsciiAtSeveralPlaces) {
    writeCase();
    const std::string faces = text("faces");
    const std::size_t listStart = faces.find("\n20\n(\n") + 1;
    struct Cut {
        std::size_t at;
        std::string expected;
        int line = 0; // of the error; 0: the end of the cut file
    };
    const std::size_t face8 = startOfLine(faces, lineAt(faces, listStart) + 2 + 8);
    ASSERT_EQ(faces.substr(face8, 2), "4(");
    const std::vector<Cut> cuts = {
        {faces.find("version") + 7,
         "expected a value for FoamFile entry 'version', found end of file"},
        {faces.find("}\n// *"), "expected a FoamFile header keyword or '}', found end of file"},
        // Too few bytes left for 20 faces: refused at the list size.
        {listStart + 4, "list of 20 faces needs at least 3 bytes each, but only 1 bytes are left",
         lineAt(faces, listStart)},
        {face8, "expected the vertex count of face 8 of 20, found end of file"},
        {face8 + 4, "face 8 claims 4 vertices, more than the 3 bytes left in the file can hold"},
        {faces.rfind(')', faces.rfind(')') - 1),
         "expected ')' closing face 19 (4 vertices), found end of file"},
        {faces.rfind(')'), "expected ')' closing the list of 20 faces, found end of file"},
    };
    for (const Cut& c : cuts) {
        const std::string cut = faces.substr(0, c.at);
        put("faces", cut);
        SCOPED_TRACE("cut at " + std::to_string(c.at));
        expectError("faces", line(c.line ? c.line : lineAt(cut, cut.size())), c.expected);
    }
}

TEST_F(BadInput, TruncatedBinaryAtSeveralPlaces) {
    writeCase({.binary = true});
    const std::string points = text("points");
    const std::size_t open = points.find("\n18\n(") + 4; // the '(' of the raw block
    ASSERT_EQ(points[open], '(');
    ASSERT_EQ(points[open + 1 + 18 * 24], ')');
    // Cuts that leave fewer bytes than 18 vectors need are refused at the size ("18" is at
    // open - 3), before the block is looked at.
    for (std::size_t at : {open - 1, open, open + 1, open + 100, open + 18 * 24 - 2}) {
        put("points", points.substr(0, at));
        SCOPED_TRACE("cut at " + std::to_string(at));
        expectError("points", byte(open - 3),
                    "list of 18 points needs at least 24 bytes each, but only " +
                        std::to_string(at - (open - 1)) + " bytes are left");
    }
    // Enough bytes for the size, but the block is one short.
    put("points", points.substr(0, open + 18 * 24));
    expectError(
        "points", byte(open),
        "binary list of 18 points (scalar=64) needs 432 bytes plus ')', only 431 bytes are left");
    // The data is all there, but the closing ')' is not.
    put("points", points.substr(0, open + 1 + 18 * 24));
    expectError(
        "points", byte(open),
        "binary list of 18 points (scalar=64) needs 432 bytes plus ')', only 432 bytes are left");
    put("points", points.substr(0, open + 1 + 18 * 24) + "x");
    expectError(
        "points", byte(open + 1 + 18 * 24),
        "expected ')' closing the binary list of 18 points (scalar=64, 432 bytes), found 'x'");
    // And the owner labels.
    const std::string owner = text("owner");
    const std::size_t ownerOpen = owner.find("\n20\n(") + 4;
    put("points", points);
    put("owner", owner.substr(0, ownerOpen + 41));
    expectError("owner", byte(ownerOpen - 3),
                "list of 20 owner labels needs at least 4 bytes each, but only 42 bytes are left");
}

TEST_F(BadInput, CorruptAndTruncatedGzip) {
    writeCase({.compress = true});
    const std::string gz = text("owner.gz");
    spit(file("owner.gz"), gz.substr(0, gz.size() / 2));
    expectError("owner.gz", ": byte ", "gzip stream ends early (truncated file)");
    std::string bad = gz;
    for (std::size_t i = 12; i < 40; ++i)
        bad[i] = static_cast<char>(bad[i] ^ 0x5a);
    spit(file("owner.gz"), bad);
    expectError("owner.gz", ": byte ", "corrupt gzip data");
}

// --- counts that disagree with the contents ---------------------------------------------------

TEST_F(BadInput, PointCountLargerThanTheList) {
    writeCase();
    const std::string points = text("points");
    const int countLine = lineOf(points, "18");
    put("points", withLine(points, countLine, "19"));
    // The list closes after 18 points, on the line after the last one.
    expectError("points", line(countLine + 2 + 18),
                "the list of 19 points ends after 18 entries (its size says 19)");
}

TEST_F(BadInput, PointCountSmallerThanTheList) {
    writeCase();
    const std::string points = text("points");
    const int countLine = lineOf(points, "18");
    put("points", withLine(points, countLine, "17"));
    // Point 18 (index 17) is where ')' was expected.
    expectError("points", line(countLine + 2 + 17),
                "expected ')' closing the list of 17 points, found '('");
}

TEST_F(BadInput, FaceVertexCountDisagreesWithItsFace) {
    writeCase();
    const std::string faces = text("faces");
    const int first = lineOf(faces, "(") + 1; // face 0
    std::vector<std::string> lines;
    {
        std::stringstream ss(faces);
        for (std::string l; std::getline(ss, l);)
            lines.push_back(l);
    }
    const std::string f5 = lines[static_cast<std::size_t>(first - 1 + 5)];
    ASSERT_EQ(f5.substr(0, 2), "4(");
    put("faces", withLine(faces, first + 5, "5" + f5.substr(1)));
    expectError("faces", line(first + 5), "face 5 ends after 4 vertices (its size says 5)");
    put("faces", withLine(faces, first + 5, "3" + f5.substr(1)));
    expectError("faces", line(first + 5), "expected ')' closing face 5 (3 vertices), found '");
}

TEST_F(BadInput, OwnerCountDisagreesWithFaces) {
    writeCase();
    const std::string owner = text("owner");
    const int countLine = lineOf(owner, "20");
    put("owner", withLine(owner, countLine, "19"));
    expectError("owner", line(countLine), "owner has 19 labels but there are 20 faces");
}

TEST_F(BadInput, BinaryCountDisagreesWithBlock) {
    writeCase({.binary = true});
    const std::string points = text("points");
    const std::size_t open = points.find("\n18\n(") + 4;
    put("points", replaceOnce(points, "\n18\n(", "\n17\n("));
    expectError(
        "points", byte(open + 1 + 17 * 24),
        "expected ')' closing the binary list of 17 points (scalar=64, 408 bytes), found byte 0x");
}

TEST_F(BadInput, PatchCountDisagreesWithPatches) {
    writeCase();
    const std::string boundary = text("boundary");
    const int countLine = lineOf(boundary, "6");
    put("boundary", withLine(boundary, countLine, "7"));
    expectError("boundary", line(lineAt(boundary, boundary.rfind(")\n"))),
                "the list of 7 patches ends after 6 entries");
    put("boundary", withLine(boundary, countLine, "5"));
    expectError("boundary", line(lineOf(boundary, "    zMax")),
                "expected ')' closing the list of 5 patches, found 'zMax'");
}

TEST_F(BadInput, FieldValueCountDisagreesWithCells) {
    writeCase();
    const std::string t = text("0/T");
    put("0/T", replaceOnce(t, "List<scalar> 4\n", "List<scalar> 5\n"));
    expectError("0/T", line(lineAt(t, t.find("List<scalar> 4"))),
                "internalField has 5 values but the mesh has 4 cells");
}

TEST_F(BadInput, OwnerNoteDisagreesWithMesh) {
    writeCase();
    const std::string owner = text("owner");
    put("owner", replaceOnce(owner, "nCells:4", "nCells:5"));
    expectError("owner", line(lineAt(owner, owner.find("nCells:4"))),
                "header note says nCells:5 but the largest owner/neighbour label + 1 gives 4");
}

// --- labels out of range ----------------------------------------------------------------------

TEST_F(BadInput, VertexLabelNotBelowPointCount) {
    writeCase();
    const std::string faces = text("faces");
    const int first = lineOf(faces, "(") + 1;
    put("faces", withLine(faces, first + 2, "4(0 1 18 3)"));
    expectError("faces", line(first + 2),
                "vertex 2 of face 2 is 18, out of range: expected a point label in [0, 18)");
}

TEST_F(BadInput, NegativeOwner) {
    writeCase();
    const std::string owner = text("owner");
    const int first = lineOf(owner, "(") + 1;
    put("owner", withLine(owner, first + 7, "-1"));
    expectError("owner", line(first + 7), "owner of face 7 is -1, expected a cell label >= 0");
}

TEST_F(BadInput, BinaryVertexLabelOutOfRange) {
    writeCase({.binary = true});
    std::string faces = text("faces");
    // faceCompactList: 21 offsets, then 80 vertex labels; corrupt vertex 9 (face 2, vertex 1).
    const std::size_t flatOpen = faces.find("\n80\n(") + 4;
    ASSERT_EQ(faces[flatOpen], '(');
    const std::int32_t bad = 99;
    std::memcpy(faces.data() + flatOpen + 1 + 9 * 4, &bad, 4);
    put("faces", faces);
    expectError(
        "faces", byte(flatOpen + 1 + 9 * 4),
        "vertex label 9 (of face 2) is 99, out of range: expected a point label in [0, 18)");
}

TEST_F(BadInput, BinaryNegativeNeighbour) {
    writeCase({.binary = true, .labelBits = 64});
    std::string nb = text("neighbour");
    const std::size_t open = nb.find("\n4\n(") + 3;
    const std::int64_t bad = -3;
    std::memcpy(nb.data() + open + 1 + 2 * 8, &bad, 8);
    put("neighbour", nb);
    expectError("neighbour", byte(open + 1 + 16),
                "neighbour of internal face 2 is -3, expected a cell label >= 0");
}

TEST_F(BadInput, LabelBeyond32BitsIn64BitFile) {
    writeCase({.binary = true, .labelBits = 64});
    std::string owner = text("owner");
    const std::size_t open = owner.find("\n20\n(") + 4;
    const std::int64_t big = std::int64_t{1} << 31;
    std::memcpy(owner.data() + open + 1 + 3 * 8, &big, 8);
    put("owner", owner);
    expectError("owner", byte(open + 1 + 24),
                "owner label 3 is 2147483648, beyond tsfsl's 32-bit label width");
}

TEST_F(BadInput, AsciiLabelBeyond32Bits) {
    writeCase();
    const std::string owner = text("owner");
    const int first = lineOf(owner, "(") + 1;
    put("owner", withLine(owner, first + 1, "99999999999999999999999"));
    expectError("owner", line(first + 1), "beyond tsfsl's 32-bit label width");
    put("owner", replaceOnce(owner, "\n20\n", "\n3000000000\n"));
    expectError("owner", line(lineOf(owner, "20")),
                "a list of 3000000000 owner labels is beyond tsfsl's 32-bit label width");
}

// --- tokens of the wrong kind -----------------------------------------------------------------

TEST_F(BadInput, NonNumericTokens) {
    writeCase();
    const std::string points = text("points");
    const int first = lineOf(points, "(") + 1;
    put("points", withLine(points, first + 4, "(0.5 abc 0)"));
    expectError("points", line(first + 4),
                "expected the y component of point 4 of 18, found 'abc'");
    put("points", points);

    const std::string owner = text("owner");
    const int ownerFirst = lineOf(owner, "(") + 1;
    put("owner", withLine(owner, ownerFirst + 2, "12x"));
    expectError("owner", line(ownerFirst + 2), "expected owner label 2 of 20, found '12x'");
    put("owner", withLine(owner, ownerFirst + 2, "1.5"));
    expectError("owner", line(ownerFirst + 2), "expected owner label 2 of 20, found '1.5'");
    put("owner", owner);

    const std::string t = text("0/T");
    put("0/T", replaceOnce(t, "nonuniform", "sometimes"));
    expectError("0/T", line(lineAt(t, t.find("nonuniform"))),
                "expected uniform or nonuniform after internalField, found 'sometimes'");
}

TEST_F(BadInput, NonNumericCountInBinaryFile) {
    writeCase({.binary = true});
    const std::string owner = text("owner");
    const std::size_t count = owner.find("\n20\n(") + 1;
    put("owner", replaceOnce(owner, "\n20\n(", "\n2x\n("));
    expectError("owner", byte(count), "expected the size of the list of owner labels, found '2x'");
}

TEST_F(BadInput, HeaderProblems) {
    writeCase();
    const std::string points = text("points");
    put("points", replaceOnce(points, "vectorField", "labelList"));
    expectError("points", line(1),
                "expected a FoamFile of class vectorField, found class 'labelList'");
    put("points", replaceOnce(points, "    format      ascii;\n", ""));
    expectError("points", "", "FoamFile header has no 'format' entry");
    put("points", replaceOnce(points, "ascii;", "text;"));
    expectError("points", line(lineAt(points, points.find("ascii;"))),
                "expected format ascii or binary, found 'text'");
    put("points", replaceOnce(points, "FoamFile", "FoamFil"));
    expectError("points", line(lineAt(points, points.find("FoamFile"))),
                "expected the 'FoamFile' header dictionary, found 'FoamFil'");
    put("points", replaceOnce(points, "// * * *", "/* * * *"));
    expectError("points", line(lineAt(points, points.find("// * * *"))), "unterminated /* comment");
    put("points", replaceOnce(points, "scalar=64", "scalar=16"));
    expectError("points", line(lineAt(points, points.find("scalar=64"))),
                "expected scalar=32 or scalar=64");
}

// --- binary headers that lie ------------------------------------------------------------------

TEST_F(BadInput, ArchSaysLabel64ButDataIs32) {
    writeCase({.binary = true});
    const std::string owner = text("owner");
    const std::size_t open = owner.find("\n20\n(") + 4;
    put("owner", replaceOnce(owner, "label=32", "label=64"));
    expectError(
        "owner", byte(open),
        "binary list of 20 owner labels: the header's arch says label=64 (8 bytes each, 160 bytes) "
        "but the block is 80 bytes long, as for label=32");
}

TEST_F(BadInput, ArchSaysLabel32ButDataIs64) {
    writeCase({.binary = true, .labelBits = 64});
    const std::string nb = text("neighbour");
    const std::size_t open = nb.find("\n4\n(") + 3;
    put("neighbour", replaceOnce(nb, "label=64", "label=32"));
    expectError("neighbour", byte(open),
                "the header's arch says label=32 (4 bytes each, 16 bytes) but the block is 32 "
                "bytes long, as for label=64");
}

TEST_F(BadInput, ArchLiesAboutScalarSize) {
    writeCase({.binary = true});
    const std::string points = text("points");
    const std::size_t open = points.find("\n18\n(") + 4;
    put("points", replaceOnce(points, "scalar=64", "scalar=32"));
    expectError(
        "points", byte(open),
        "binary list of 18 points: the header's arch says scalar=32 (12 bytes each, 216 bytes) "
        "but the block is 432 bytes long, as for scalar=64");
    put("points", points);
    const std::string t = text("0/T");
    put("0/T", replaceOnce(t, "scalar=64", "scalar=32"));
    expectError("0/T", ": byte ", "as for scalar=64");
}

// --- sizes no file could back -----------------------------------------------------------------

TEST_F(BadInput, HugeCountsFailFastWithoutAllocating) {
    writeCase();
    const std::string points = text("points");
    const int countLine = lineOf(points, "18");
    const std::string tiny =
        withLine(points.substr(0, points.find("\n(\n") + 3), countLine, "2000000000");
    put("points", tiny + "(0 0 0)\n)\n");
    gLargestAlloc = 0;
    const auto t0 = std::chrono::steady_clock::now();
    expectError("points", line(countLine),
                "list of 2000000000 points needs at least 7 bytes each, but only");
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(2));
    EXPECT_LT(gLargestAlloc.load(), std::size_t{1} << 20) << "a large buffer was allocated";
    put("points", points);

    // A face claiming two billion vertices.
    const std::string faces = text("faces");
    const int first = lineOf(faces, "(") + 1;
    put("faces", withLine(faces, first, "2000000000(0 1 2 3)"));
    gLargestAlloc = 0;
    expectError("faces", line(first), "face 0 claims 2000000000 vertices, more than the");
    EXPECT_LT(gLargestAlloc.load(), std::size_t{1} << 20);
    put("faces", faces);

    // A uniform list may be short, but not longer than the mesh needs.
    const std::string t = text("0/T");
    put("0/T", t.substr(0, t.find("List<scalar>")) + "List<scalar> 2000000000{1};\n");
    gLargestAlloc = 0;
    expectError("0/T", line(lineAt(t, t.find("List<scalar>"))),
                "internalField has 2000000000 values but the mesh has 4 cells");
    EXPECT_LT(gLargestAlloc.load(), std::size_t{1} << 20);
}

TEST_F(BadInput, HugeBinaryCountFailsFast) {
    writeCase({.binary = true});
    const std::string owner = text("owner");
    const std::size_t count = owner.find("\n20\n(") + 1;
    put("owner", replaceOnce(owner, "\n20\n(", "\n2000000000\n("));
    gLargestAlloc = 0;
    // The faces say 20, so the owner count is refused before its list is even looked at...
    expectError("owner", byte(count),
                "list of 2000000000 owner labels needs at least 4 bytes each");
    EXPECT_LT(gLargestAlloc.load(), std::size_t{1} << 20);
    // ... and a faces file claiming 2e9 faces cannot hold their offsets.
    put("owner", owner);
    const std::string faces = text("faces");
    const std::size_t fc = faces.find("\n21\n(") + 1;
    put("faces", replaceOnce(faces, "\n21\n(", "\n2000000000\n("));
    gLargestAlloc = 0;
    expectError("faces", byte(fc), "list of 2000000000 face offsets needs at least 4 bytes each");
    EXPECT_LT(gLargestAlloc.load(), std::size_t{1} << 20);
}

// --- brackets ---------------------------------------------------------------------------------

TEST_F(BadInput, UnbalancedParentheses) {
    writeCase();
    const std::string boundary = text("boundary");
    const std::size_t groups = boundary.find("type            patch;");
    put("boundary", boundary.substr(0, groups) + "inGroups 1(wall; " + boundary.substr(groups));
    expectError("boundary", line(lineAt(boundary, groups)),
                "unbalanced '(': expected ')' before the ';' ending the entry");

    put("boundary", boundary);
    const std::string t = text("0/T");
    put("0/T", replaceOnce(t, "[0 0 0 0 0 0 0]", "[0 0 0 0 0 0 0]]"));
    expectError("0/T", line(lineAt(t, t.find("dimensions"))),
                "unbalanced ']': no matching '[' before it");
    put("0/T", replaceOnce(t, "[0 0 0 0 0 0 0];", "[0 (0 0 0 0 0 0];"));
    expectError("0/T", line(lineAt(t, t.find("dimensions"))),
                "unbalanced ']': the innermost open bracket is '('");
    put("0/T", replaceOnce(t, "[0 0 0 0 0 0 0];", "[0 0 0 0 0 0 0;"));
    expectError("0/T", line(lineAt(t, t.find("dimensions"))),
                "unbalanced '[': expected ']' before the ';' ending the entry");
    put("0/T", t);

    const std::string points = text("points");
    const int first = lineOf(points, "(") + 1;
    put("points", withLine(points, first + 3, "(0 0.1 0"));
    expectError("points", line(first + 4),
                "expected ')' closing point 3 (3 components), found '('");
    put("points", withLine(points, first + 3, "(0 0.1 0))"));
    expectError("points", line(first + 3), "the list of 18 points ends after 4 entries");
}

// --- boundary patches -------------------------------------------------------------------------

TEST_F(BadInput, PatchesNotCoveringTheBoundaryFaces) {
    writeCase();
    const std::string boundary = text("boundary");
    // zMax is the last patch: 4 faces from 16.
    put("boundary", replaceOnce(boundary, "nFaces          4;\n        startFace       16;",
                                "nFaces          3;\n        startFace       16;"));
    expectError("boundary", line(lineOf(boundary, "6")),
                "the patches cover the faces [4, 19) but the boundary faces are [4, 20)");
    put("boundary", replaceOnce(boundary, "startFace       6;", "startFace       7;"));
    expectError("boundary", line(lineOf(boundary, "    xMax")),
                "patch 'xMax' starts at face 7, expected 6");
    put("boundary", replaceOnce(boundary, "nFaces          4;\n        startFace       16;",
                                "nFaces          5;\n        startFace       16;"));
    expectError("boundary", line(lineOf(boundary, "    zMax")),
                "patch 'zMax' ends at face 21, beyond the 20 faces");
    put("boundary", replaceOnce(boundary, "        startFace       4;\n", ""));
    expectError("boundary", line(lineOf(boundary, "    xMin")),
                "patch 'xMin' lacks its startFace entry");
}

// --- truncation everywhere
// ------------------------------------------------------------------------

// Cuts every mesh file (and the field files up to their internalField) at many places: a cut
// before the end of the data must be an ImportError, a cut in the trailing comment may read, and
// nothing may crash (the asan preset runs this under AddressSanitizer).
void truncateEverywhere(const fs::path& caseDir, const std::vector<fs::path>& files,
                        bool everyByte) {
    for (const fs::path& f : files) {
        const std::string full = slurp(f);
        const bool gz = f.extension() == ".gz";
        // The data ends at the last ')' (mesh lists) or the ';' of internalField (fields).
        const std::size_t tfield = full.find("boundaryField");
        const std::size_t dataEnd =
            gz ? full.size() - 8
               : (tfield != std::string::npos ? full.rfind(';', tfield) + 1 : full.rfind(')') + 1);
        // A time-directory file cut before its FoamFile keyword is not an OpenFOAM file and is
        // skipped like any other stray file.
        const std::size_t firstMust = tfield != std::string::npos ? full.find("FoamFile") + 8 : 0;
        const std::size_t step = everyByte ? 1 : std::max<std::size_t>(1, full.size() / 300);
        std::size_t failures = 0;
        for (std::size_t at = 0; at < full.size(); at += step) {
            spit(f, full.substr(0, at));
            bool threw = false;
            try {
                (void)readOpenFoam(caseDir);
            } catch (const ImportError& e) {
                threw = true;
                EXPECT_NE(std::string(e.what()).find(f.filename().string()), std::string::npos)
                    << e.what();
            }
            if (at >= firstMust && at < dataEnd && !threw) {
                ADD_FAILURE() << f << " cut at " << at << " of " << full.size()
                              << " read without error";
                if (++failures > 5) break;
            }
        }
        spit(f, full);
        EXPECT_NO_THROW((void)readOpenFoam(caseDir)) << f;
    }
}

TEST_F(BadInput, TruncatedAsciiEverywhere) {
    writeCase();
    truncateEverywhere(dir_.path(),
                       {file("points"), file("faces"), file("owner"), file("neighbour"),
                        file("boundary"), file("0/T"), file("0/U")},
                       true);
}

TEST_F(BadInput, TruncatedBinaryEverywhere) {
    writeCase({.binary = true});
    truncateEverywhere(
        dir_.path(),
        {file("points"), file("faces"), file("owner"), file("neighbour"), file("0/T"), file("0/U")},
        true);
}

TEST_F(BadInput, TruncatedBinaryFaceListAndLabel64) {
    writeCase({.binary = true, .labelBits = 64, .scalarBits = 32, .compactFaces = false});
    truncateEverywhere(dir_.path(), {file("faces"), file("owner"), file("points")}, true);
}

TEST_F(BadInput, TruncatedGzipAtManyPlaces) {
    writeCase({.binary = true, .compress = true});
    truncateEverywhere(dir_.path(), {file("faces.gz"), file("points.gz")}, false);
}

} // namespace
