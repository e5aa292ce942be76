// A corrupt, truncated or hostile .tsfsl file gives a FormatError naming the place, never a
// crash, a hang or an allocation beyond the file (this suite runs under ASan + UBSan). Byte-level
// damage is caught by the checksums and the padding rule; structural damage is planted with the
// checksums recomputed, so that only the structural checks can catch it.
#include "support/FileEditor.hpp"
#include "support/ReferenceBrickEncoder.hpp"
#include "support/SampleFiles.hpp"
#include "support/ScratchDir.hpp"
#include "tsfsl/formats/TsfslReader.hpp"
#include "tsfsl/formats/TsfslTraversal.hpp"
#include "tsfsl/formats/TsfslWriter.hpp"

#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <gtest/gtest.h>
#include <initializer_list>
#include <limits>
#include <random>

namespace fs = std::filesystem;
using namespace tsfsl::format;
using namespace tsfsl::format::testing;
using tsfsl::test::ScratchDir;

namespace {

const std::string kName = "small.tsfsl";

std::vector<unsigned char> slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The bytes of a file, written by the writer (validation optional).
std::vector<unsigned char> bytesOf(const TsfslFile& f, bool validate = true) {
    ScratchDir dir("fmtc");
    const fs::path p = dir.path() / "f.tsfsl";
    TsfslWriter w(p.string(), validate);
    w.writeFields(f.fields);
    for (std::uint32_t b = 0; b < f.bricks.size(); ++b)
        w.writeBrick(b, f.bricks[b]);
    w.finish(f.nodes, f.metadata);
    return slurp(p);
}

// The FormatError's message for these bytes ("" and a test failure if they read fine).
std::string formatError(const std::vector<unsigned char>& b) {
    try {
        (void)readTsfsl(b.data(), b.size(), kName);
    } catch (const FormatError& e) {
        return e.what();
    }
    ADD_FAILURE() << "read without a FormatError";
    return "";
}

void expectError(const std::vector<unsigned char>& b, std::initializer_list<std::string> parts) {
    const std::string msg = formatError(b);
    EXPECT_EQ(msg.rfind(kName + ": byte ", 0), 0u) << msg;
    for (const std::string& p : parts)
        EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
}

class Corruption : public ::testing::Test {
protected:
    void SetUp() override {
        file_ = smallFile();
        bytes_ = bytesOf(file_);
        ASSERT_NO_THROW((void)readTsfsl(bytes_.data(), bytes_.size(), kName));
    }
    FileEditor editor() const { return FileEditor(bytes_); }
    // brick b's word i set to v, checksums recomputed
    std::vector<unsigned char> withWord(std::uint32_t b, std::uint32_t i, std::uint32_t v) const {
        FileEditor ed = editor();
        ed.set<std::uint32_t>(ed.wordAt(b, i), v);
        ed.rehash();
        return ed.bytes();
    }
    // a byte range of a section overwritten, checksums recomputed
    template <class T>
    std::vector<unsigned char> withValue(SectionType t, std::uint32_t brick, std::uint32_t field,
                                         std::uint64_t at, T v) const {
        FileEditor ed = editor();
        ed.set<T>(ed.find(t, brick, field).offset + at, v);
        ed.rehash();
        return ed.bytes();
    }
    template <class T>
    std::vector<unsigned char> withEntry(std::size_t entry, std::size_t field, T v) const {
        FileEditor ed = editor();
        ed.set<T>(ed.entryAt(entry) + field, v);
        ed.rehash();
        return ed.bytes();
    }
    std::size_t entryOf(SectionType t, std::uint32_t brick = kNoIndex,
                        std::uint32_t field = kNoIndex) const {
        return editor().find(t, brick, field).entry;
    }

    TsfslFile file_;
    std::vector<unsigned char> bytes_;
};

// brick 0 is the worked example with 16-bit indices: faces of A at words 0, 3, 6, A's terminator
// at 9 and cell word at 10; faces of B at 11 (shared, back link 0 flag 1), 14, 17, 20; B's
// terminator at 23, cell word at 24.
TEST_F(Corruption, TheSampleBrickIsAsDocumented) {
    const auto& w = file_.bricks[0].words;
    ASSERT_EQ(w.size(), 25u);
    EXPECT_EQ(w[9], makeTerminator(11, false));
    EXPECT_EQ(w[11], makeHeader(0, true, false, 3));
    EXPECT_EQ(w[23], makeTerminator(11, true));
    EXPECT_EQ(w[24], 1u);
}

// ---- byte damage ------------------------------------------------------------------------------

TEST_F(Corruption, EveryFlippedByteIsCaught) {
    for (std::size_t i = 0; i < bytes_.size(); ++i)
        for (unsigned char mask : {0x01, 0x80, 0xFF}) {
            std::vector<unsigned char> b = bytes_;
            b[i] ^= mask;
            try {
                (void)readTsfsl(b.data(), b.size(), kName);
                ADD_FAILURE() << "byte " << i << " ^ " << int(mask) << " read fine";
            } catch (const FormatError& e) {
                ASSERT_EQ(std::string(e.what()).rfind(kName + ": byte ", 0), 0u) << e.what();
                ASSERT_LT(e.offset(), bytes_.size());
            }
        }
}

TEST_F(Corruption, EveryTruncationAndExtensionIsCaught) {
    for (std::size_t n = 0; n < bytes_.size(); ++n) {
        std::vector<unsigned char> b(bytes_.begin(),
                                     bytes_.begin() + static_cast<std::ptrdiff_t>(n));
        EXPECT_THROW((void)readTsfsl(b.data(), b.size(), kName), FormatError) << n;
    }
    for (std::size_t extra : {1, 63, 64, 4096}) {
        std::vector<unsigned char> b = bytes_;
        b.resize(b.size() + extra, 0);
        expectError(b, {"byte 16", "file size"});
    }
    EXPECT_THROW((void)readTsfsl(nullptr, 0, kName), FormatError);
}

TEST_F(Corruption, FilesOnDisk) {
    ScratchDir dir("fmtc");
    const fs::path p = dir.path() / "cut.tsfsl";
    std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(bytes_.data()), 1000);
    try {
        (void)readTsfsl(p.string());
        FAIL() << "no FormatError";
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find(p.string() + ": byte 16"), std::string::npos)
            << e.what();
    }
    try {
        (void)readTsfsl((dir.path() / "missing.tsfsl").string());
        FAIL() << "no exception";
    } catch (const FormatError&) {
        FAIL() << "a missing file is no format error";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos);
    }
}

TEST_F(Corruption, HeaderAndTable) {
    FileEditor ed = editor();
    ed.set<std::uint16_t>(layout::kVersionMajor, 2);
    ed.rehash();
    expectError(ed.bytes(), {"byte 8", "format version 2.0"});
    ed = editor();
    ed.set<std::uint32_t>(layout::kFlags, 1);
    ed.rehash();
    expectError(ed.bytes(), {"byte 12", "unknown flags 0x1"});
    ed = editor();
    ed.set<std::uint64_t>(layout::kReserved48, 5);
    ed.rehash();
    expectError(ed.bytes(), {"byte 48", "reserved"});
    ed = editor();
    ed.set<std::uint32_t>(layout::kSectionCount, 0xFFFFFFFFu); // hostile count
    ed.rehash();
    expectError(ed.bytes(), {"byte 32", "sectionCount 4294967295"});
    ed = editor();
    ed.set<std::uint64_t>(layout::kTableOffset, ed.tableOffset() + 8);
    ed.rehash();
    expectError(ed.bytes(), {"byte 24", "not a multiple of 64"});
    expectError(withEntry<std::uint32_t>(3, layout::kEntryReserved, 1), {"section 3", "reserved"});
}

TEST_F(Corruption, SectionPlacement) {
    const auto pos1 = editor().find(SectionType::Positions, 1);
    const auto words1 = editor().find(SectionType::Words, 1);
    expectError(withEntry<std::uint64_t>(pos1.entry, layout::kEntryOffset, words1.offset),
                {"overlap"});
    expectError(withEntry<std::uint64_t>(pos1.entry, layout::kEntryOffset, pos1.offset + 4),
                {"(positions of brick 1)", "not a multiple of 64"});
    // hostile sizes: 2^31 vertices claimed, consistently, in a file of a few KB
    FileEditor ed = editor();
    ed.set<std::uint64_t>(ed.entryAt(pos1.entry) + layout::kEntryCount, 1ull << 31);
    ed.set<std::uint64_t>(ed.entryAt(pos1.entry) + layout::kEntryPayloadSize, 12ull << 31);
    ed.rehash();
    expectError(ed.bytes(), {"(positions of brick 1)", "run past"});
    // size and count disagree
    expectError(withEntry<std::uint64_t>(pos1.entry, layout::kEntryCount, pos1.count + 1),
                {"(positions of brick 1)", "count"});
    // padding bytes are zero
    ed = editor();
    const auto ft = ed.find(SectionType::FieldTable);
    ASSERT_NE((ft.offset + ft.size) % kAlignment, 0u);
    ed.bytes()[ft.offset + ft.size] = 1;
    expectError(ed.bytes(), {"byte " + std::to_string(ft.offset + ft.size), "padding"});
}

TEST_F(Corruption, RequiredSectionsExactlyOnce) {
    const std::uint32_t unknown = 200;
    expectError(
        withEntry<std::uint32_t>(entryOf(SectionType::Words, 1), layout::kEntryType, unknown),
        {"brick 1 has no words section"});
    expectError(
        withEntry<std::uint32_t>(entryOf(SectionType::Metadata), layout::kEntryType, unknown),
        {"no metadata section"});
    expectError(withEntry<std::uint32_t>(entryOf(SectionType::KdTree), layout::kEntryType, unknown),
                {"no kD tree section"});
    expectError(withEntry<std::uint32_t>(entryOf(SectionType::FieldValues, 0, 1),
                                         layout::kEntryType, unknown),
                {"brick 0 has no field 1 ('T') section"});
    expectError(withEntry<std::uint32_t>(entryOf(SectionType::BoundaryFaces, 1), layout::kEntryType,
                                         static_cast<std::uint32_t>(SectionType::Words)),
                {"a second words of brick 1 section"});
    expectError(withEntry<std::uint32_t>(entryOf(SectionType::CellIds, 1), layout::kEntryBrick, 5),
                {"brick 5, but the file has 2 brick headers"});
    expectError(
        withEntry<std::uint32_t>(entryOf(SectionType::FieldValues, 1, 0), layout::kEntryField, 9),
        {"field 9, but the file has 2 fields"});
    expectError(withEntry<std::uint32_t>(entryOf(SectionType::Metadata), layout::kEntryBrick, 0),
                {"(metadata)", "file-level"});
}

TEST_F(Corruption, MetadataAndFieldTable) {
    expectError(withValue<std::uint8_t>(SectionType::Metadata, kNoIndex, kNoIndex, 3, 0xFF),
                {"(metadata)", "not valid UTF-8"});
    // field table: count(4) | 'p': centring 0, 0, len 1, 'p' | 'T': centring 1, 0, len 1, 'T'
    expectError(withValue<char>(SectionType::FieldTable, kNoIndex, kNoIndex, 4 + 5 + 4, 'p'),
                {"(field table)", "both named 'p'"});
    expectError(withValue<std::uint8_t>(SectionType::FieldTable, kNoIndex, kNoIndex, 4, 2),
                {"(field table)", "centring 2"});
    expectError(withValue<std::uint32_t>(SectionType::FieldTable, kNoIndex, kNoIndex, 0, 1u << 31),
                {"(field table)", "2147483648"});
    FileEditor ed = editor();
    const auto ft = ed.find(SectionType::FieldTable);
    ed.set<std::uint32_t>(ft.offset, 1u << 31);
    ed.set<std::uint64_t>(ed.entryAt(ft.entry) + layout::kEntryCount, 1ull << 31);
    ed.rehash();
    expectError(ed.bytes(), {"(field table)", "cannot fit"});
}

// ---- the kD tree ------------------------------------------------------------------------------

// Every count of the file set near 2^31, 2^32 and 2^63 (issue 18), checksums made right, so
// that the count itself is what is refused: the header's section count, each section's count,
// size and offset, each brick header's counts. ctest runs this under ASan with
// max_allocation_size_mb=1024, so a count that reaches an allocation before its check fails.
TEST_F(Corruption, HugeCountsInEveryField) {
    const std::vector<std::uint64_t> huge = {
        (1ull << 31) - 1, 1ull << 31, (1ull << 32) - 1, 1ull << 32, (1ull << 63) - 1,
        1ull << 63,       ~0ull};
    const auto refused = [&](const std::function<void(FileEditor&, std::uint64_t)>& set) {
        for (const std::uint64_t v : huge) {
            FileEditor ed = editor();
            set(ed, v);
            ed.rehash();
            SCOPED_TRACE(v);
            EXPECT_EQ(formatError(ed.bytes()).rfind(kName + ": byte ", 0), 0u);
        }
    };
    refused([](FileEditor& ed, std::uint64_t v) {
        ed.set<std::uint32_t>(layout::kSectionCount, static_cast<std::uint32_t>(v));
    });
    refused([](FileEditor& ed, std::uint64_t v) { ed.set<std::uint64_t>(layout::kFileSize, v); });
    refused(
        [](FileEditor& ed, std::uint64_t v) { ed.set<std::uint64_t>(layout::kTableOffset, v); });
    const std::vector<FileEditor::Section> sections = editor().sections();
    for (const FileEditor::Section& sec : sections) {
        SCOPED_TRACE("section " + std::to_string(sec.entry));
        for (const std::size_t field :
             {layout::kEntryCount, layout::kEntryPayloadSize, layout::kEntryOffset})
            refused([&](FileEditor& ed, std::uint64_t v) {
                ed.set<std::uint64_t>(ed.entryAt(sec.entry) + field, v);
            });
        if (sec.type != static_cast<std::uint32_t>(SectionType::BrickHeader)) continue;
        for (const std::size_t field :
             {layout::kBrickCells, layout::kBrickPoints, layout::kBrickVertices,
              layout::kBrickWords, layout::kBrickBoundaryFaces, layout::kBrickFields})
            refused([&](FileEditor& ed, std::uint64_t v) {
                ed.set<std::uint32_t>(sec.offset + field,
                                      static_cast<std::uint32_t>(std::min<std::uint64_t>(
                                          v, std::numeric_limits<std::uint32_t>::max())));
            });
    }
}

TEST_F(Corruption, KdTree) {
    auto node = [](std::uint32_t i, std::size_t f) { return i * layout::kKdNodeSize + f; };
    const SectionType kd = SectionType::KdTree;
    expectError(withValue<std::uint32_t>(kd, kNoIndex, kNoIndex, node(0, layout::kKdHigh), 0),
                {"(kD tree)", "node 0", "reached a second time"});
    expectError(withValue<std::uint32_t>(kd, kNoIndex, kNoIndex, node(0, layout::kKdHigh), 1),
                {"node 0", "reached a second time"});
    expectError(withValue<std::uint32_t>(kd, kNoIndex, kNoIndex, node(0, layout::kKdLow), 3),
                {"node 0", "is not a node"});
    expectError(withValue<std::uint32_t>(kd, kNoIndex, kNoIndex, node(1, layout::kKdLow), 7),
                {"node 1", "names brick 7"});
    expectError(withValue<std::uint32_t>(kd, kNoIndex, kNoIndex, node(2, layout::kKdLow), 0),
                {"node 2", "names brick 0, which leaf node 1 names already"});
    expectError(withValue<std::uint8_t>(kd, kNoIndex, kNoIndex, node(0, layout::kKdAxis), 9),
                {"node 0", "axis 9"});
    expectError(withValue<double>(kd, kNoIndex, kNoIndex, node(0, layout::kKdSplit),
                                  std::numeric_limits<double>::quiet_NaN()),
                {"node 0", "not finite"});
    expectError(withValue<double>(kd, kNoIndex, kNoIndex, node(0, layout::kKdSplit), 0.25),
                {"box of brick 0 crosses a split plane"});
    expectError(withValue<std::uint8_t>(kd, kNoIndex, kNoIndex, node(1, 3), 1),
                {"node 1", "reserved"});
    // the root a leaf: nodes 1, 2 unreachable
    FileEditor ed = editor();
    ed.set<std::uint8_t>(ed.find(kd).offset + node(0, layout::kKdAxis), KdNode::kLeaf);
    ed.set<double>(ed.find(kd).offset + node(0, layout::kKdSplit), 0.0);
    ed.set<std::uint32_t>(ed.find(kd).offset + node(0, layout::kKdLow), 0);
    ed.set<std::uint32_t>(ed.find(kd).offset + node(0, layout::kKdHigh), 0);
    ed.rehash();
    expectError(ed.bytes(), {"node 1 is not reachable"});
}

// ---- brick headers and arrays ------------------------------------------------------------------

TEST_F(Corruption, BrickHeaders) {
    const SectionType h = SectionType::BrickHeader;
    expectError(
        withValue<std::uint32_t>(h, 0, kNoIndex, layout::kBrickVertices, 1u << 31),
        {"(header of brick 0)", "nVertices = 2147483648", "(positions of brick 0) holds 5"});
    expectError(withValue<std::uint32_t>(h, 1, kNoIndex, layout::kBrickWords, 0xFFFFFFFFu),
                {"(header of brick 1)", "nWords = 4294967295"});
    expectError(withValue<std::uint32_t>(h, 1, kNoIndex, layout::kBrickCells, 1u << 30),
                {"(header of brick 1)", "nCells"});
    expectError(withValue<std::uint8_t>(h, 0, kNoIndex, layout::kBrickIndexBits, 8),
                {"(header of brick 0)", "header", "index width 8 bits"});
    expectError(withValue<std::uint8_t>(h, 1, kNoIndex, layout::kBrickKind, 0),
                {"(header of brick 1)", "geometry kind 0"});
    expectError(withValue<std::uint8_t>(h, 1, kNoIndex, layout::kBrickKind, 2),
                {"(words of brick 1)", "in a brick of kind 2"});
    expectError(withValue<std::uint32_t>(h, 0, kNoIndex, layout::kBrickPoints, 6),
                {"(header of brick 0)", "nPoints = 6 exceeds nVertices = 5"});
    expectError(withValue<double>(h, 0, kNoIndex, layout::kBrickOrigin + 8,
                                  std::numeric_limits<double>::infinity()),
                {"(header of brick 0)", "origin[1] is not finite"});
    expectError(withValue<double>(h, 1, kNoIndex, layout::kBrickLo, 10.0),
                {"(header of brick 1)", "exceeds hi[0]"});
    expectError(withValue<std::uint16_t>(h, 1, kNoIndex, layout::kBrickReserved74, 1),
                {"reserved"});
    expectError(withValue<std::uint32_t>(h, 1, kNoIndex, layout::kBrickFields, 3),
                {"nFields = 3, but the file has 2 fields"});
    // 16-bit indices with more than 65536 vertices
    Brick big;
    big.indexBits = 16;
    big.nVertices = big.nPoints = 70000;
    big.positions.assign(3 * 70000, 0.0f);
    EXPECT_THROW(validateBrick(big, 0, {}, "big"), FormatError);
}

TEST_F(Corruption, BrickArrays) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    expectError(withValue<float>(SectionType::Positions, 1, kNoIndex, 12 * 3 + 8, nan),
                {"(positions of brick 1)", "vertex 3", "coordinate 2 is not finite"});
    expectError(withValue<float>(SectionType::FieldValues, 0, 0, 4, nan),
                {"(field 0 'p' of brick 0)", "field 'p' value 1", "not finite"});
    expectError(withValue<float>(SectionType::FieldValues, 1, 1, 0, 1e6f),
                {"(header of brick 1)", "field 'T' range", "values span"});
    expectError(
        withValue<float>(SectionType::BrickHeader, 0, kNoIndex, layout::kBrickHeaderSize, -100.f),
        {"field 'p' range", "stored range [-100"});
    expectError(
        withValue<std::uint32_t>(SectionType::CellIds, 1, kNoIndex, 4, file_.bricks[1].cellIds[0]),
        {"(cell ids of brick 1)", "cell 1", "repeats"});
    // the boundary face list: in array order, exactly the faces with an outside back link
    const auto& bf = file_.bricks[0].boundaryFaces; // 0, 3, 6, 14, 17, 20
    expectError(withValue<std::uint32_t>(SectionType::BoundaryFaces, 0, kNoIndex, 0, bf[1]),
                {"(boundary faces of brick 0)", "boundary face entry 0", "entry 3, expected 0"});
    expectError(withValue<std::uint32_t>(SectionType::BoundaryFaces, 0, kNoIndex, 4 * 5, 11),
                {"boundary face entry 5", "entry 11, expected 20"});
}

// The bricks are checked on several threads; of several bad bricks the first is reported, as a
// serial check would, whichever thread finds its fault first: a checksum fault and a structural
// one, each way round.
TEST_F(Corruption, OfSeveralBadBricksTheFirstIsReported) {
    ASSERT_GE(file_.bricks.size(), 2u);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::uint32_t structural : {0u, 1u}) {
        const std::uint32_t damaged = 1 - structural;
        FileEditor ed = editor();
        ed.set<float>(ed.find(SectionType::Positions, structural, kNoIndex).offset + 8, nan);
        ed.rehash();
        const std::uint64_t at = ed.wordAt(damaged, 1);
        ed.set<std::uint32_t>(at, ed.get<std::uint32_t>(at) ^ 0x100u); // (no rehash)
        if (structural == 0)
            expectError(ed.bytes(), {"(positions of brick 0)", "not finite"});
        else
            expectError(ed.bytes(), {"(words of brick 0)", "checksum mismatch"});
    }
}

// ---- the TSFSL array -------------------------------------------------------------------------

TEST_F(Corruption, LinksMustLandOnFaceHeaders) {
    expectError(withWord(0, 11, makeHeader(1, true, false, 3)),
                {"(words of brick 0)", "word 11", "back link 1 does not land on a face header",
                 "geometry of the face at word 0"});
    expectError(withWord(0, 11, makeHeader(9, true, false, 3)),
                {"word 11", "back link 9", "the terminator of cell 0"});
    expectError(withWord(0, 11, makeHeader(10, true, false, 3)),
                {"word 11", "back link 10", "the cell word of cell 0"});
    expectError(withWord(0, 11, makeHeader(25, true, false, 3)), {"word 11", "beyond the array"});
    expectError(withWord(0, 9, makeTerminator(12, false)),
                {"word 9", "terminator link 12 does not land on a face header",
                 "geometry of the face at word 11"});
    expectError(withWord(0, 9, makeTerminator(kLinkOutsideMesh, false)),
                {"word 9", "terminator of cell 0 links outside the mesh"});
    expectError(withWord(0, 23, makeTerminator(kLinkOutsideBrick, true)),
                {"word 23", "links outside the brick"});
    expectError(withWord(0, 0, makeHeader(kLinkOutsideMesh, true, false, 3)),
                {"word 0", "back flag is set"});
}

TEST_F(Corruption, CyclesMustClose) {
    // A's cycle: 0, 3, 6, terminator -> back of 11 -> (link to 3 instead of A's first face 0)
    expectError(
        withWord(0, 11, makeHeader(3, true, false, 3)),
        {"word 11", "front side of the face at word 3", "must close at its first face, word 0"});
    // to the back of a boundary face
    expectError(withWord(0, 9, makeTerminator(14, false)),
                {"word 9", "back side of the face at word 14", "no cell behind it"});
    // B's terminator to the back of B's own face 11: the face would have B on both sides
    expectError(withWord(0, 23, makeTerminator(11, false)), {"word 23", "on both sides"});
    // A's terminator to A's first face: the back side of 11 is on no cycle
    expectError(withWord(0, 9, makeTerminator(0, true)), {"word 11", "on no cell's cycle"});

    // Property: in brick 1, rewiring any internal back link to any other face header breaks
    // the cycles, and is caught.
    const Brick& b = file_.bricks[1];
    BrickWalker walker(b);
    std::vector<std::uint32_t> faces;
    walker.forEachFace([&](std::uint32_t f) { faces.push_back(f); });
    int rewired = 0;
    for (std::uint32_t x : faces) {
        const std::uint32_t link = walker.backLinkRaw(x);
        if (link == kLinkOutsideMesh || link == kLinkOutsideBrick) continue;
        for (std::uint32_t y : faces) {
            if (y == link) continue;
            const std::uint32_t header = b.words[x];
            expectError(withWord(1, x, (header & ~kLinkMask) | y), {"(words of brick 1)", "word"});
            ++rewired;
        }
    }
    EXPECT_GT(rewired, 0);
    // and every terminator
    for (std::uint32_t c = 0; c < b.nCells; ++c) {
        FaceSide s = walker.firstFace(c);
        std::uint32_t last = s.face;
        while (!isLast(b.words[last]))
            last = walker.recordEnd(last);
        const std::uint32_t t = walker.recordEnd(last);
        for (std::uint32_t y : faces)
            for (bool flag : {false, true})
                if (makeTerminator(y, flag) != b.words[t])
                    expectError(withWord(1, t, makeTerminator(y, flag)), {"(words of brick 1)"});
    }
}

TEST_F(Corruption, SequenceStructure) {
    // A's last face not marked last: the terminator is read as a header
    expectError(withWord(0, 6, makeHeader(kLinkOutsideMesh, false, false, 3)),
                {"(words of brick 0)", "if the face at word 6 should end its sequence, its last "
                                       "bit is missing"});
    // a terminator with high bits: not a terminator
    expectError(withWord(0, 9, makeTerminator(11, false) | (1u << 27)),
                {"word 9", "has bits 25..31 set"});
    expectError(withWord(0, 10, 1), {"word 10", "cell word 1, expected 0"});
    expectError(withWord(0, 24, 0), {"word 24", "cell word 0, expected 1"});
    // B's last face not last: the array ends inside B's sequence
    expectError(withWord(0, 20, makeHeader(kLinkOutsideMesh, false, false, 3)),
                {"(words of brick 0)"});
    // every cell of brick 1: clearing the last bit is caught
    const Brick& b = file_.bricks[1];
    BrickWalker walker(b);
    walker.forEachFace([&](std::uint32_t f) {
        if (isLast(b.words[f]))
            expectError(withWord(1, f, b.words[f] & ~kLastBit), {"(words of brick 1)"});
    });
    // a terminator and cell word removed (rewritten unvalidated, so the sizes shift)
    TsfslFile f = file_;
    auto& w = f.bricks[0].words;
    w.erase(w.begin() + 9, w.begin() + 11);
    expectError(bytesOf(f, false), {"(words of brick 0)"});
    f = file_;
    f.bricks[0].words.pop_back(); // the last cell word
    expectError(bytesOf(f, false), {"(words of brick 0)", "terminator and cell word of cell 1"});
    f = file_;
    f.bricks[0].nCells = 3; // one sequence short
    f.bricks[0].cellIds.push_back(999);
    f.bricks[0].fields[0].push_back(f.bricks[0].fields[0][0]); // within the range
    expectError(bytesOf(f, false), {"(words of brick 0)", "2 sequences, but nCells = 3"});
}

TEST_F(Corruption, Records) {
    // brick 0 (kind Triangles, 16-bit): face 0 is (0,1,2): words 1 = 0 | 1<<16, 2 = 2 | 0xFFFF<<16
    expectError(withWord(0, 0, makeHeader(kLinkOutsideMesh, false, false, 4)),
                {"word 0", "a quad (shape 4) in a brick of kind 1"});
    expectError(withWord(0, 0, makeHeader(kLinkOutsideMesh, false, false, 1)),
                {"word 0", "shape 1, which is no record shape"});
    expectError(withWord(0, 1, 5u | (1u << 16)), {"word 1", "vertex index 5", "nVertices = 5"});
    expectError(withWord(0, 2, 2u), {"word 2", "must be 0xFFFF"});

    // brick 1 (kind General, 32-bit): a fan and the triangulated face
    const Brick& b = file_.bricks[1];
    BrickWalker walker(b);
    constexpr std::uint32_t kNone = 0xFFFFFFFFu;
    std::uint32_t fan = kNone, tri = kNone;
    walker.forEachFace([&](std::uint32_t f) {
        if (walker.shape(f) == 5) fan = f;
        if (walker.shape(f) == kShapeTriangulated) tri = f;
    });
    ASSERT_NE(fan, kNone);
    ASSERT_NE(tri, kNone);
    // fan: header, r2, c, v0..v4
    expectError(withWord(1, fan + 1, std::bit_cast<std::uint32_t>(-1.0f)),
                {"word " + std::to_string(fan + 1), "squared radius r2 = -1"});
    expectError(
        withWord(1, fan + 1, std::bit_cast<std::uint32_t>(std::numeric_limits<float>::infinity())),
        {"squared radius"});
    expectError(withWord(1, fan + 2, 0), {"word " + std::to_string(fan + 2), "centroid index 0"});
    expectError(withWord(1, fan + 3, b.nPoints),
                {"word " + std::to_string(fan + 3), "is a centroid vertex"});
    expectError(withWord(1, fan + 3, b.nVertices), {"is not below nVertices"});
    // triangulated quad: header, n | t << 16, r2, c, v0..v3, 3t corners
    expectError(withWord(1, tri + 1, 4u | (0u << 16)),
                {"word " + std::to_string(tri + 1), "4 vertices and 0 triangles"});
    expectError(withWord(1, tri + 1, 2u | (1u << 16)), {"2 vertices and 1 triangles"});
    std::uint32_t notOfFace = 0;
    std::vector<std::uint32_t> verts;
    walker.faceVertices(tri, verts);
    while (std::find(verts.begin(), verts.end(), notOfFace) != verts.end())
        ++notOfFace;
    expectError(withWord(1, tri + 8, notOfFace),
                {"word " + std::to_string(tri + 8), "corner 0 of triangle 0",
                 "not one of the face's vertices"});
    // a record running past the end of the array
    expectError(withWord(1, tri + 1, 4u | (60000u << 16)), {"runs past the end of the array"});
    // long fans: at least 63 vertices
    std::vector<Point> pts;
    std::vector<std::vector<std::vector<std::uint32_t>>> cells;
    prismColumn(1, 70, pts, cells);
    std::mt19937_64 rng(1);
    Brick lf = buildBrick(pts, assignSequences(cells, rng)).brick;
    BrickWalker lw(lf);
    lw.forEachFace([&](std::uint32_t f) {
        if (lw.shape(f) == kShapeLongFan) lf.words[f + 1] = 62;
    });
    EXPECT_THROW(validateBrick(lf, 0, {}, "long"), FormatError);
}

// Property: random mutations of the TSFSL arrays (checksums recomputed) are either refused with a
// FormatError or leave a file whose every cell cycle the walker can follow to its end.
TEST_F(Corruption, RandomWordMutationsNeverCrash) {
    // what each word of the valid bricks is: topology (header, terminator, cell word) or geometry
    std::vector<std::vector<bool>> topology(2);
    for (std::uint32_t b = 0; b < 2; ++b) {
        const Brick& br = file_.bricks[b];
        topology[b].assign(br.words.size(), false);
        BrickWalker walker(br);
        walker.forEachFace([&](std::uint32_t f) {
            topology[b][f] = true;
            if (isLast(br.words[f])) {
                topology[b][walker.recordEnd(f)] = true;
                topology[b][walker.recordEnd(f) + 1] = true;
            }
        });
    }
    std::mt19937_64 rng(99);
    int refused = 0, accepted = 0;
    for (int t = 0; t < 3000; ++t) {
        const std::uint32_t brick = static_cast<std::uint32_t>(rng() % 2);
        const auto& w = file_.bricks[brick].words;
        const auto i = static_cast<std::uint32_t>(rng() % w.size());
        std::uint32_t v = w[i];
        switch (rng() % 4) {
        case 0:
            v ^= 1u << (rng() % 32);
            break;
        case 1:
            v = static_cast<std::uint32_t>(rng());
            break;
        case 2:
            v = (v & ~kLinkMask) | static_cast<std::uint32_t>(rng() % (w.size() + 2));
            break;
        default:
            v = static_cast<std::uint32_t>(rng() % 70);
            break;
        }
        const auto b = withWord(brick, i, v);
        try {
            const TsfslFile f = readTsfsl(b.data(), b.size(), kName);
            ++accepted;
            // no change to the topology words survives validation, except one between the two
            // outside values (which side of a boundary face is the mesh's edge is not topology)
            auto outside = [](std::uint32_t x) {
                return linkOf(x) == kLinkOutsideMesh || linkOf(x) == kLinkOutsideBrick;
            };
            const bool outsideSwap =
                outside(v) && outside(w[i]) && (v & ~kLinkMask) == (w[i] & ~kLinkMask);
            EXPECT_TRUE(v == w[i] || !topology[brick][i] || outsideSwap)
                << "brick " << brick << " word " << i << ": " << w[i] << " -> " << v;
            for (const Brick& br : f.bricks) {
                BrickWalker walker(br);
                std::vector<FaceSide> cycle;
                for (std::uint32_t c = 0; c < br.nCells; ++c)
                    walker.facesOfCell(walker.firstFace(c), cycle);
            }
        } catch (const FormatError&) {
            ++refused;
        }
    }
    EXPECT_GT(refused, 2000);
    std::printf("random word mutations: %d refused, %d accepted (e.g. an index changed to another "
                "valid index, or a word set to its own value)\n",
                refused, accepted);
}

TEST(HostileBricks, ValidateBrickAllocatesNothingFromCounts) {
    Brick b;
    b.indexBits = 32;
    b.nVertices = b.nPoints = 1u << 31; // no positions behind it
    EXPECT_THROW(validateBrick(b, 0, {}, "hostile"), FormatError);
    b = Brick{};
    b.nCells = 0xFFFFFFFFu;
    EXPECT_THROW(validateBrick(b, 0, {}, "hostile"), FormatError);
    b = Brick{};
    b.indexBits = 32;
    b.words = {makeHeader(0, false, true, kShapeLongFan), 0xFFFFFFFFu};
    EXPECT_THROW(validateBrick(b, 0, {}, "hostile"), FormatError);
    EXPECT_THROW(BrickWalker{b}, std::invalid_argument);
}

} // namespace
