// Counts that claim more memory than the machine has (issue 18): in every input format, a count
// near 2^31 or 2^63 is refused with an error naming the file and where, before anything that
// size is allocated. ctest runs this under ASan with max_allocation_size_mb=1024
// (tests/CMakeLists.txt), so an attempt to allocate what a count claims ends the test there.
// (.tsfsl files: test_format_corruption.cpp, HugeCountsInEveryField.)
#include "support/FluentSample.hpp"
#include "support/MeshGenerators.hpp"
#include "support/TestSupport.hpp"
#include "tsfsl/converters/FluentReader.hpp"
#include "tsfsl/converters/ImportError.hpp"
#include "tsfsl/converters/OpenFoamReader.hpp"
#include "tsfsl/converters/OpenFoamWriter.hpp"
#include "tsfsl/converters/VtkReader.hpp"
#include "tsfsl/converters/VtuWriter.hpp"
#include "tsfsl/render/ImageIO.hpp"

#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <gtest/gtest.h>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>
#include <zlib.h>

namespace {

using namespace tsfsl;
namespace fs = std::filesystem;
using test::ScratchDir;

// Decimal counts around 2^31, 2^32, 2^62 and 2^63, and the largest 64-bit value.
const std::vector<std::string> kHuge = {
    "2147483647",          "2147483648",          "4294967295",          "4294967296",
    "4611686018427387904", "9223372036854775807", "9223372036854775808", "18446744073709551615"};
// The same in hex (Fluent).
const std::vector<std::string> kHugeHex = {
    "7fffffff",         "80000000",         "ffffffff",         "100000000",
    "4000000000000000", "7fffffffffffffff", "8000000000000000", "ffffffffffffffff"};

std::string slurp(const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}
void put(const fs::path& f, const std::string& text) {
    std::ofstream(f, std::ios::binary | std::ios::trunc) << text;
}
// `text` with its first `from` after `after` replaced by `to`.
std::string replaced(std::string text, const std::string& from, const std::string& to,
                     std::size_t after = 0) {
    const std::size_t at = text.find(from, after);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
}

// Runs `read`, expecting an ImportError naming `file`; returns its message.
std::string refusal(const fs::path& file, const std::function<void()>& read) {
    try {
        read();
    } catch (const ImportError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
        return msg;
    } catch (const std::exception& e) {
        ADD_FAILURE() << file << ": not an ImportError: " << e.what();
        return {};
    }
    ADD_FAILURE() << file << ": read";
    return {};
}

PolyMesh smallBox() {
    HexBoxOptions o;
    o.nx = o.ny = o.nz = 2;
    return makeHexBox(o);
}

TEST(HugeCounts, OpenFoamListSizes) {
    ScratchDir dir("tmp-huge");
    for (const bool binary : {false, true}) {
        const fs::path c = dir.path() / (binary ? "binary" : "ascii");
        OpenFoamWriteOptions o;
        o.binary = binary;
        HexBoxOptions box; // 27 cells: a field of more than 10 values, a list on its own lines
        box.nx = box.ny = box.nz = 3;
        writeOpenFoam(makeHexBox(box), c, o);
        // the mesh's lists
        for (const fs::path& file :
             {c / "constant" / "polyMesh" / "points", c / "constant" / "polyMesh" / "faces",
              c / "constant" / "polyMesh" / "owner", c / "constant" / "polyMesh" / "neighbour"}) {
            const std::string original = slurp(file);
            // the list's size: the first line after the FoamFile header that is a number
            const std::size_t header = original.find('}');
            std::size_t begin = original.find('\n', header);
            while (begin != std::string::npos &&
                   !std::isdigit(static_cast<unsigned char>(original[begin + 1])))
                begin = original.find('\n', begin + 1);
            ASSERT_NE(begin, std::string::npos) << file;
            ++begin;
            const std::size_t end = original.find('\n', begin);
            for (const std::string& n : kHuge) {
                SCOPED_TRACE(file.string() + " " + n);
                std::string bad = original;
                bad.replace(begin, end - begin, n);
                put(file, bad);
                const std::string msg = refusal(file, [&] { (void)readOpenFoam(c); });
                // the count itself, or (past 2^63, where a reader saturates) that it is beyond
                EXPECT_TRUE(msg.find(n) != std::string::npos ||
                            msg.find("beyond") != std::string::npos)
                    << msg;
            }
            put(file, original);
        }
        // a field's internalField (the box's cellId, in 0/): "List<scalar> 27" and its values
        const fs::path field = c / "0" / "cellId";
        const std::string original = slurp(field);
        for (const std::string& n : kHuge) {
            SCOPED_TRACE(field.string() + " " + n);
            put(field, replaced(original, "List<scalar> 27", "List<scalar> " + n));
            const std::string msg = refusal(field, [&] { (void)readOpenFoam(c); });
            EXPECT_TRUE(msg.find(n) != std::string::npos || msg.find("beyond") != std::string::npos)
                << msg;
        }
        put(field, original);
        EXPECT_EQ(readOpenFoam(c).nCells, 27);
    }
}

TEST(HugeCounts, FluentSectionRanges) {
    ScratchDir dir("tmp-huge");
    const fs::path f = dir.path() / "tet.msh";
    put(f, test::kFluentTetrahedron);
    EXPECT_EQ(readFluent(f).nCells, 1);
    // the declarations' and the sections' last indices ('%' stands for the count)
    for (const auto& [from, pattern] :
         std::vector<std::pair<std::string, std::string>>{{"(10 (0 1 4 0 3))", "(10 (0 1 % 0 3))"},
                                                          {"(12 (0 1 1 0))", "(12 (0 1 % 0))"},
                                                          {"(13 (0 1 4 0))", "(13 (0 1 % 0))"},
                                                          {"(10 (1 1 4 1 3)", "(10 (1 1 % 1 3)"},
                                                          {"(12 (2 1 1 1 2))", "(12 (2 1 % 1 2))"},
                                                          {"(13 (3 1 4 3 0)", "(13 (3 1 % 3 0)"}})
        for (const std::string& n : kHugeHex) {
            const std::string to = replaced(pattern, "%", n);
            SCOPED_TRACE(to);
            put(f, replaced(test::kFluentTetrahedron, from, to));
            (void)refusal(f, [&] { (void)readFluent(f); });
        }
}

constexpr const char* kLegacyHead =
    "# vtk DataFile Version 3.0\nhuge\nASCII\nDATASET UNSTRUCTURED_GRID\n";
constexpr const char* kLegacyHex = "POINTS 8 float\n"
                                   "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\n"
                                   "CELLS 1 9\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 1\n12\n"
                                   "CELL_DATA 1\nSCALARS T float 1\nLOOKUP_TABLE default\n1\n";

TEST(HugeCounts, VtkLegacyCounts) {
    ScratchDir dir("tmp-huge");
    const fs::path f = dir.path() / "hex.vtk";
    const std::string good = std::string(kLegacyHead) + kLegacyHex;
    put(f, good);
    EXPECT_EQ(readVtk(f).nCells, 1);
    for (const auto& [from, pattern] :
         std::vector<std::pair<std::string, std::string>>{{"POINTS 8 float", "POINTS % float"},
                                                          {"CELLS 1 9", "CELLS % 9"},
                                                          {"CELLS 1 9", "CELLS 1 %"},
                                                          {"CELL_TYPES 1\n", "CELL_TYPES %\n"},
                                                          {"CELL_DATA 1\n", "CELL_DATA %\n"}})
        for (const std::string& n : kHuge) {
            const std::string to = replaced(pattern, "%", n);
            SCOPED_TRACE(to);
            put(f, replaced(good, from, to));
            (void)refusal(f, [&] { (void)readVtk(f); });
        }
}

TEST(HugeCounts, VtuPieceCountsAndBlockHeaders) {
    ScratchDir dir("tmp-huge");
    for (const auto& [name, ascii, compress] : std::vector<std::tuple<std::string, bool, bool>>{
             {"ascii", true, false}, {"raw", false, false}, {"zlib", false, true}}) {
        const fs::path f = dir.path() / (name + ".vtu");
        VtuWriteOptions o;
        o.ascii = ascii;
        o.compress = compress;
        writeVtu(smallBox(), f, o);
        const std::string good = slurp(f);
        EXPECT_EQ(readVtk(f).nCells, 8);
        for (const std::string attr : {"NumberOfPoints", "NumberOfCells"})
            for (const std::string& n : kHuge) {
                SCOPED_TRACE(name + " " + attr + "=" + n);
                const std::size_t at = good.find(attr + "=\"");
                ASSERT_NE(at, std::string::npos);
                const std::size_t begin = at + attr.size() + 2;
                std::string bad = good;
                bad.replace(begin, good.find('"', begin) - begin, n);
                put(f, bad);
                const std::string msg = refusal(f, [&] { (void)readVtk(f); });
                EXPECT_TRUE(msg.find("declares") != std::string::npos) << msg;
            }
        if (ascii) continue;
        // The first array's block header: its byte count (raw) or block count (zlib), 8 bytes
        // after the AppendedData's '_'.
        const std::size_t data = good.find('_', good.find("<AppendedData")) + 1;
        for (const std::string& n : kHuge) {
            SCOPED_TRACE(name + " block header " + n);
            const std::uint64_t v = std::stoull(n);
            std::string bad = good;
            for (int k = 0; k < 8; ++k)
                bad[data + k] = static_cast<char>((v >> (8 * k)) & 0xff);
            put(f, bad);
            const std::string msg = refusal(f, [&] { (void)readVtk(f); });
            EXPECT_NE(msg.find(compress ? "compression header" : "block header"), std::string::npos)
                << msg;
        }
    }
}

TEST(HugeCounts, ImageSizes) {
    ScratchDir dir("tmp-huge");
    const fs::path pfm = dir.path() / "a.pfm";
    for (const std::string& n : kHuge)
        for (const bool wide : {true, false}) {
            SCOPED_TRACE(n);
            put(pfm, "PF\n" + (wide ? n + " 1" : "1 " + n) + "\n-1\n" + std::string(12, '\0'));
            try {
                (void)render::readImage(pfm);
                ADD_FAILURE() << "read";
            } catch (const std::exception& e) {
                EXPECT_NE(std::string(e.what()).find(pfm.string()), std::string::npos) << e.what();
            }
        }
    // PNG: a valid 1×1 file's IHDR width and height set to 2^31 - 1 (PNG's largest), its CRC
    // made right, so that the size itself is what is refused.
    const fs::path png = dir.path() / "a.png";
    const std::vector<float> grey{0.5f, 0.5f, 0.5f};
    render::writePng(png, 1, 1, 3, grey);
    std::string bad = slurp(png);
    for (const std::size_t at : {std::size_t{16}, std::size_t{20}}) { // IHDR width, height
        bad[at] = '\x7f';
        bad[at + 1] = bad[at + 2] = bad[at + 3] = '\xff';
    }
    // the IHDR chunk's CRC (over its type and data, bytes 12..28) made right again
    const auto crc = static_cast<std::uint32_t>(
        crc32(0, reinterpret_cast<const unsigned char*>(bad.data()) + 12, 17));
    for (int k = 0; k < 4; ++k)
        bad[29 + k] = static_cast<char>((crc >> (24 - 8 * k)) & 0xff);
    put(png, bad);
    try {
        (void)render::readImage(png);
        ADD_FAILURE() << "read";
    } catch (const std::exception& e) {
        EXPECT_NE(std::string(e.what()).find(png.string()), std::string::npos) << e.what();
    }
}

} // namespace
