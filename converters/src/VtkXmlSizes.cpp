#include "VtkXmlSizes.hpp"

#include "ByteOrder.hpp"
#include "FileBuffer.hpp"
#include "VtkMessages.hpp"
#include "tsfsl/converters/ImportError.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>
#include <vtkBase64Utilities.h>
#include <vtkDataCompressor.h>
#include <vtkLZ4DataCompressor.h>
#include <vtkLZMADataCompressor.h>
#include <vtkNew.h>
#include <vtkSmartPointer.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkZLibDataCompressor.h>

namespace tsfsl::detail::vtk {

namespace fs = std::filesystem;

namespace {

using U64 = std::uint64_t;
constexpr U64 kMax = ~U64{0};

// a × b, saturating: a claim that overflows 64 bits exceeds every file.
U64 times(U64 a, U64 b) {
    return b != 0 && a > kMax / b ? kMax : a * b;
}
U64 plus(U64 a, U64 b) {
    return a > kMax - b ? kMax : a + b;
}

enum class Compressor : std::uint8_t { None, Zlib, Lz4, Lzma };

// How far one compressed block can expand: 1032:1 is deflate's limit (a 258-byte match in
// under 2 bits), LZ4's is 255:1 (one length byte per 255 bytes of a run). LZMA has none small
// enough to matter, so its blocks are held only to the machine's memory. The slack covers the
// streams' own headers.
U64 unpackedBound(Compressor c, U64 packed) {
    constexpr U64 slack = 1024;
    switch (c) {
    case Compressor::Zlib:
        return plus(times(packed, 1032), slack);
    case Compressor::Lz4:
        return plus(times(packed, 255), slack);
    default:
        return kMax;
    }
}

// Bytes per value of a DataArray type (0: Bit, not sized here); nullopt for a type VTK's XML
// readers do not know (VTK 9.1 then dereferences the array it could not make).
std::optional<U64> bytesPerValue(std::string_view type) {
    static constexpr std::array<std::pair<std::string_view, U64>, 13> kTypes{{
        {"Int8", 1},
        {"UInt8", 1},
        {"Int16", 2},
        {"UInt16", 2},
        {"Int32", 4},
        {"UInt32", 4},
        {"Int64", 8},
        {"UInt64", 8},
        {"Float32", 4},
        {"Float64", 8},
        {"Char", 1},
        {"String", 1}, // a string takes at least its terminator
        {"Bit", 0},
    }};
    for (const auto& [name, size] : kTypes)
        if (type == name) return size;
    return std::nullopt;
}

std::string_view attribute(vtkXMLDataElement* e, const char* name) {
    const char* v = e->GetAttribute(name);
    return v ? std::string_view(v) : std::string_view();
}

// The first array of `section` with this Name, as VTK takes it (of two, the second is ignored).
vtkXMLDataElement* firstNamed(vtkXMLDataElement* section, std::string_view name) {
    for (int i = 0; i < section->GetNumberOfNestedElements(); ++i)
        if (attribute(section->GetNestedElement(i), "Name") == name)
            return section->GetNestedElement(i);
    return nullptr;
}

class SizeCheck {
public:
    explicit SizeCheck(const fs::path& file) : file_(file), in_(file, std::ios::binary) {
        std::error_code ec;
        fileSize_ = static_cast<U64>(fs::file_size(file, ec));
        if (ec) fileSize_ = 0;
        memory_ = physicalMemoryBytes();
    }

    void run() {
        if (!in_) return;     // VTK says why it cannot open it
        MessageCapture quiet; // a parse error is VTK's reader's to report, once
        vtkNew<vtkXMLDataParser> parser;
        parser->SetStream(&in_);
        parser->SetIgnoreCharacterData(1);
        if (!parser->Parse()) return; // VTK's reader reports the XML error
        vtkXMLDataElement* root = parser->GetRootElement();
        if (!root) return;
        appended_ = parser->GetAppendedDataPosition();
        in_.clear();
        collectStarts(root);
        std::sort(starts_.begin(), starts_.end());

        const std::string_view header = attribute(root, "header_type");
        word_ = header == "UInt64" ? 8 : 4;
        swap_ = (attribute(root, "byte_order") == "BigEndian") != kBigEndianHost;
        const std::string_view c = attribute(root, "compressor");
        compressor_ = c.empty()                                  ? Compressor::None
                      : c.find("ZLib") != std::string_view::npos ? Compressor::Zlib
                      : c.find("LZ4") != std::string_view::npos  ? Compressor::Lz4
                      : c.find("LZMA") != std::string_view::npos ? Compressor::Lzma
                                                                 : Compressor::None;
        for (int i = 0; i < root->GetNumberOfNestedElements(); ++i)
            if (std::string_view(root->GetNestedElement(i)->GetName()) == "AppendedData")
                appendedBase64_ = attribute(root->GetNestedElement(i), "encoding") == "base64";
        walk(root, Counts{}, {});
    }

private:
    // A Piece's counts; kMax where it declares none.
    struct Counts {
        U64 points = kMax, cells = kMax, verts = kMax, lines = kMax, strips = kMax, polys = kMax;
    };

    [[noreturn]] void fail(vtkXMLDataElement* e, const std::string& what) const {
        throw ImportError::atByte(file_, e->GetXMLByteIndex(), what);
    }

    void collectStarts(vtkXMLDataElement* e) {
        starts_.push_back(static_cast<U64>(e->GetXMLByteIndex()));
        for (int i = 0; i < e->GetNumberOfNestedElements(); ++i)
            collectStarts(e->GetNestedElement(i));
    }

    U64 countAttribute(vtkXMLDataElement* e, const char* name) const {
        const std::string_view v = attribute(e, name);
        if (v.empty()) return kMax;
        U64 n = 0;
        const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
        if (ec != std::errc() || ptr != v.data() + v.size())
            fail(e, std::string("expected a count in ") + name + "=\"" + std::string(v) + "\"");
        if (n > static_cast<U64>(INT64_MAX))
            fail(e, std::string(name) + "=\"" + std::string(v) +
                        "\" declares more than any file holds");
        return n;
    }

    void walk(vtkXMLDataElement* e, Counts counts, std::string_view section) {
        const std::string_view name = e->GetName() ? e->GetName() : "";
        if (name == "Piece") {
            counts.points = countAttribute(e, "NumberOfPoints");
            counts.cells = countAttribute(e, "NumberOfCells");
            counts.verts = countAttribute(e, "NumberOfVerts");
            counts.lines = countAttribute(e, "NumberOfLines");
            counts.strips = countAttribute(e, "NumberOfStrips");
            counts.polys = countAttribute(e, "NumberOfPolys");
        } else if (isDataSection(section)) {
            // VTK 9.1 makes an array of every element in a data section, whatever its name,
            // and dereferences it unchecked when its type is unknown
            checkArray(e, tuplesOf(e, counts, section));
            return;
        } else if (name == "AppendedData") {
            return;
        }
        for (int i = 0; i < e->GetNumberOfNestedElements(); ++i)
            walk(e->GetNestedElement(i), counts, name);
        if (name == "Cells") checkFaceStream(e, counts);
        if (name == "Cells" || name == "Verts" || name == "Lines" || name == "Strips" ||
            name == "Polys")
            checkCellOffsets(e);
    }

    static bool isDataSection(std::string_view name) {
        for (const std::string_view s : {"FieldData", "PointData", "CellData", "Points", "Cells",
                                         "Verts", "Lines", "Strips", "Polys"})
            if (name == s) return true;
        return false;
    }

    // The tuples VTK will size the array by before reading it; kMax when it sizes it by the
    // data (connectivity, faces) or the count is not declared.
    U64 tuplesOf(vtkXMLDataElement* e, const Counts& c, std::string_view section) const {
        if (e->GetAttribute("NumberOfTuples")) return countAttribute(e, "NumberOfTuples");
        const std::string_view array = attribute(e, "Name");
        const bool perCell = array == "offsets" || array == "types";
        if (section == "Points" || section == "PointData") return c.points;
        if (section == "CellData") {
            if (c.cells != kMax) return c.cells;
            U64 sum = 0;
            for (U64 n : {c.verts, c.lines, c.strips, c.polys})
                if (n != kMax) sum = plus(sum, n);
            return sum;
        }
        if (!perCell) return kMax;
        if (section == "Cells") return c.cells;
        if (section == "Verts") return c.verts;
        if (section == "Lines") return c.lines;
        if (section == "Strips") return c.strips;
        if (section == "Polys") return c.polys;
        return kMax;
    }

    // The first byte after the element's start tag (and the whitespace after it), where its
    // inline data begins; and where the next element starts, which its data cannot pass.
    std::pair<U64, U64> inlineSpan(vtkXMLDataElement* e) {
        const auto start = static_cast<U64>(e->GetXMLByteIndex());
        const auto next = std::upper_bound(starts_.begin(), starts_.end(), start);
        const U64 end = next == starts_.end() ? fileSize_ : *next;
        std::string tag = readAt(start, std::min<U64>(end - std::min(end, start), 1 << 16));
        const std::size_t close = tag.find('>');
        if (close == std::string::npos) return {end, end};
        std::size_t i = close + 1;
        while (i < tag.size() && std::isspace(static_cast<unsigned char>(tag[i])))
            ++i;
        return {std::min(end, start + i), end};
    }

    void checkArray(vtkXMLDataElement* e, U64 tuples) {
        const std::optional<U64> size = bytesPerValue(attribute(e, "type"));
        if (!size)
            fail(e, "the array '" + std::string(attribute(e, "Name")) + "' has type '" +
                        std::string(attribute(e, "type")) +
                        "', expected one of Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, "
                        "UInt64, Float32, Float64, String, Bit");
        const U64 valueBytes = *size;
        U64 components = 1;
        if (e->GetAttribute("NumberOfComponents"))
            components = std::max<U64>(countAttribute(e, "NumberOfComponents"), 1);
        const U64 values = tuples == kMax ? 0 : times(tuples, components);
        const U64 claimed = times(values, valueBytes);
        const std::string_view format = attribute(e, "format");

        const std::string arrayName(attribute(e, "Name"));
        const std::string declared =
            std::to_string(tuples) + (tuples == 1 ? " tuple" : " tuples") +
            (components > 1 ? " of " + std::to_string(components) + " values" : "");
        // VTK 9.1 stores each string it finds in a String array's data without checking the
        // array holds that many: more strings than NumberOfTuples write past its end.
        const bool strings = attribute(e, "type") == "String" && values > 0;
        const auto tooManyStrings = [&](U64 found) {
            fail(e, "the string array '" + arrayName + "' declares " + std::to_string(values) +
                        " strings, but its data holds more (" + std::to_string(found) + ")");
        };

        if (format == "ascii") {
            const auto [begin, end] = inlineSpan(e);
            const U64 room = asciiRoom(begin, end);
            if (values > room)
                fail(e, "the array '" + arrayName + "' declares " + declared +
                            ", but its text holds at most " + std::to_string(room) + " values");
            if (strings)
                if (const U64 n = countAsciiStrings(begin, end); n > values) tooManyStrings(n);
            return;
        }
        if (format == "appended" && appended_ <= 0)
            fail(e, "the array is appended but the file has no AppendedData");
        const std::optional<Blocks> found = binaryBlocks(e);
        // VTK 9.1 reads an array of any other format as ASCII, sized as declared but unchecked
        // against what it then reads.
        if (!found)
            fail(e, "the array '" + arrayName + "' has format '" + std::string(format) +
                        "', expected ascii, binary or appended");
        const Blocks& blocks = *found;
        if (claimed > blocks.total)
            fail(e,
                 "the array '" + arrayName + "' declares " + declared + " (" +
                     (claimed == kMax ? std::string("more than 2^64") : std::to_string(claimed)) +
                     " bytes), but its data holds " + std::to_string(blocks.total) + " bytes");
        if (strings)
            if (const U64 n = countStrings(blocks, values); n > values) tooManyStrings(n);
    }

    // Calls sink(v) on each value of an integer array (ASCII or binary, any compressor; its
    // sizes checked by checkArray) in order, until it returns false. False for a type or format
    // this check does not decode.
    template <class Sink> bool forEachInteger(vtkXMLDataElement* e, Sink&& sink) {
        const std::string_view type = attribute(e, "type");
        const U64 size = bytesPerValue(type).value_or(0);
        const bool isSigned = type.starts_with("Int");
        if (size == 0 || type.starts_with("Float") || type == "String" || type == "Char")
            return false;
        const std::string_view format = attribute(e, "format");
        if (format == "ascii") {
            const auto [begin, end] = inlineSpan(e);
            forEachAsciiInteger(begin, end, sink);
            return true;
        }
        const std::optional<Blocks> blocks = binaryBlocks(e);
        if (!blocks) return false;
        unsigned char carry[8] = {}; // a value cut between two pieces
        std::size_t carried = 0;
        const auto value = [&](const unsigned char* p) {
            return loadAnyInt(reinterpret_cast<const char*>(p), size, isSigned, swap_);
        };
        forEachBlock(*blocks, [&](std::string_view piece) {
            const auto* p = reinterpret_cast<const unsigned char*>(piece.data());
            const unsigned char* end = p + piece.size();
            while (carried > 0 && carried < sizeof carry && p < end) {
                carry[carried++] = *p++;
                if (carried == size) {
                    carried = 0;
                    if (!sink(value(carry))) return false;
                }
            }
            for (; end - p >= static_cast<std::ptrdiff_t>(size); p += size)
                if (!sink(value(p))) return false;
            if (p < end) { // (fewer than `size` bytes left, and nothing carried)
                carried = std::min(static_cast<std::size_t>(end - p), sizeof carry - 1);
                std::memcpy(carry, p, carried);
            }
            return true;
        });
        return true;
    }

    // The values of an integer array, as forEachInteger gives them (for arrays of a value per
    // cell: offsets).
    std::optional<std::vector<std::int64_t>> integers(vtkXMLDataElement* e) {
        std::vector<std::int64_t> out;
        if (!forEachInteger(e, [&](std::int64_t v) {
                out.push_back(v);
                return true;
            }))
            return std::nullopt;
        return out;
    }

    // The most values an array's data can hold (checkArray has checked its header).
    U64 valuesHeld(vtkXMLDataElement* e) {
        const U64 size = std::max<U64>(bytesPerValue(attribute(e, "type")).value_or(1), 1);
        const std::string_view format = attribute(e, "format");
        if (format == "ascii") {
            const auto [begin, end] = inlineSpan(e);
            return asciiRoom(begin, end);
        }
        const std::optional<Blocks> blocks = binaryBlocks(e);
        return blocks ? blocks->total / size : kMax;
    }

    // The cells' connectivity, which VTK 9.1 sizes by the last offset before reading it.
    void checkCellOffsets(vtkXMLDataElement* section) {
        vtkXMLDataElement* connectivity = firstNamed(section, "connectivity");
        vtkXMLDataElement* offsets = firstNamed(section, "offsets");
        if (!connectivity || !offsets) return;
        const auto ends = integers(offsets);
        if (!ends || ends->empty()) return;
        const U64 held = valuesHeld(connectivity);
        std::int64_t last = 0;
        for (std::size_t c = 0; c < ends->size(); ++c) {
            const std::int64_t end = (*ends)[c];
            if (end < last || static_cast<U64>(end) > held)
                fail(offsets, "cell " + std::to_string(c) + " ends at " + std::to_string(end) +
                                  " in the connectivity, outside [" + std::to_string(last) + ", " +
                                  std::to_string(held) + "] (what its data holds)");
            last = end;
        }
    }

    // A polyhedron's faces as VTK 9.1's ReadFaceArray walks them: it sizes the faces array by
    // the last face offset and walks each polyhedron's stream (its face count, then each face's
    // point count and points) without checking either against the arrays.
    void checkFaceStream(vtkXMLDataElement* cells, const Counts& counts) {
        vtkXMLDataElement* faces = firstNamed(cells, "faces");
        vtkXMLDataElement* offsets = firstNamed(cells, "faceoffsets");
        if (!faces || !offsets) return;
        const auto ends = integers(offsets);
        if (!ends) return;
        if (counts.cells != kMax && ends->size() < counts.cells)
            fail(offsets, "faceoffsets holds " + std::to_string(ends->size()) +
                              " values, but the piece has " + std::to_string(counts.cells) +
                              " cells");
        // The stream walked as it is decoded, never held: each polyhedron's face count, then
        // each face's point count and its points, up to the cell's end offset.
        std::size_t c = 0;            // the cell whose stream is being walked
        std::int64_t at = 0;          // the index of the next value in the stream
        std::int64_t cellEnd = 0;     // where cell c's stream ends
        std::int64_t facesLeft = 0;   // faces of cell c still to come
        std::int64_t pointsLeft = -1; // points of the current face still to come; -1: none
        bool wantFaces = false;       // the next value is cell c's face count
        const auto where = [&](const std::string& what) {
            fail(faces, "cell " + std::to_string(c) + "'s faces " + what);
        };
        const auto nextCell = [&] { // from `at`, the next polyhedron, or false
            for (; c < ends->size(); ++c) {
                const std::int64_t end = (*ends)[c];
                if (end < 0) continue; // not a polyhedron
                if (end < at)
                    where("end at " + std::to_string(end) + ", before they start (" +
                          std::to_string(at) + ")");
                if (end == at) where("are empty");
                cellEnd = end, wantFaces = true;
                return true;
            }
            return false;
        };
        bool more = nextCell();
        if (!forEachInteger(faces, [&](std::int64_t v) {
                if (!more) return false; // VTK walks no further either
                if (wantFaces) {
                    if (v < 0) where("have a count of " + std::to_string(v));
                    facesLeft = v, wantFaces = false;
                } else if (pointsLeft < 0) {
                    if (v < 0 || v > cellEnd - at - 1)
                        where("run past the cell's stream (a face of " + std::to_string(v) +
                              " points)");
                    pointsLeft = v;
                } else {
                    --pointsLeft;
                }
                ++at;
                if (pointsLeft == 0) pointsLeft = -1, --facesLeft;
                if (!wantFaces && facesLeft == 0 && pointsLeft < 0) {
                    if (at != cellEnd)
                        where("do not fill the cell's stream (they end at " + std::to_string(at) +
                              ", the cell at " + std::to_string(cellEnd) + ")");
                    ++c;
                    more = nextCell();
                } else if (at == cellEnd) {
                    where("run past the cell's stream");
                }
                return true;
            }))
            return;
        if (more)
            where("end at " + std::to_string(cellEnd) + ", past the faces array (" +
                  std::to_string(at) + " values)");
    }

    // Reads `words` header words at `pos`, base64-decoded if `base64`.
    std::vector<U64> headerWords(U64 pos, U64 words, bool base64) {
        std::string raw, text;
        const std::string_view bytes = dataAt(pos, 0, words * word_, base64, raw, text);
        std::vector<U64> out;
        for (std::size_t i = 0; i + word_ <= bytes.size() && out.size() < words; i += word_)
            out.push_back(static_cast<U64>(loadAnyInt(bytes.data() + i, word_, false, swap_)));
        return out;
    }

    // An array's binary data: its header's block table. Uncompressed data is one block.
    struct Blocks {
        U64 dataStart = 0;         // where the run of bytes holding the data starts
        U64 skip = 0;              // the run's bytes before the data (chars if base64)
        std::vector<U64> packed;   // each block's bytes in the file
        std::vector<U64> unpacked; // and unpacked
        U64 total = 0;             // the unpacked bytes, all blocks
        bool base64 = false;       // the run is base64 text
    };

    // An array's binary data (format binary or appended): where it lies and its block table;
    // nullopt for another format.
    std::optional<Blocks> binaryBlocks(vtkXMLDataElement* e) {
        const std::string_view format = attribute(e, "format");
        U64 start = 0, end = fileSize_;
        bool base64 = true;
        if (format == "appended") {
            const U64 offset = countAttribute(e, "offset");
            start = plus(static_cast<U64>(appended_), offset == kMax ? 0 : offset);
            base64 = appendedBase64_;
        } else if (format == "binary") {
            std::tie(start, end) = inlineSpan(e);
        } else {
            return std::nullopt;
        }
        if (start >= end)
            fail(e, "the array's data starts at byte " + std::to_string(start) +
                        ", past the end (" + std::to_string(end) + ")");
        const U64 room = base64 ? (end - start) / 4 * 3 + 3 : end - start;
        Blocks blocks = readBlocks(e, start, room, base64);
        blocks.base64 = base64;
        return blocks;
    }

    // Reads the block header at `pos` (room: the bytes the file has for header and data).
    // Fails when the header claims more than the room, or more than its compressor can give.
    Blocks readBlocks(vtkXMLDataElement* e, U64 pos, U64 room, bool base64) {
        const std::string where = " at byte " + std::to_string(pos);
        // In base64, uncompressed data follows its header in one run; compressed data starts a
        // run of its own after the header's (VTK rewrites that header once the blocks are
        // known, so it is encoded apart).
        Blocks out;
        if (compressor_ == Compressor::None) {
            const std::vector<U64> h = headerWords(pos, 1, base64);
            if (h.size() != 1) fail(e, "the array's block header" + where + " is cut short");
            if (h[0] > room - std::min<U64>(room, word_))
                fail(e, "the array's block header" + where + " claims " + std::to_string(h[0]) +
                            " bytes, but the file has " + std::to_string(room) + " left");
            out.dataStart = pos;
            out.skip = word_;
            out.packed = out.unpacked = {h[0]};
            out.total = h[0];
            return out;
        }
        const std::vector<U64> h = headerWords(pos, 3, base64);
        if (h.size() != 3) fail(e, "the array's compression header" + where + " is cut short");
        const U64 blocks = h[0], blockSize = h[1], lastSize = h[2];
        const U64 headerBytes = times(plus(blocks, 3), word_);
        if (headerBytes > room)
            fail(e, "the array's compression header" + where + " claims " + std::to_string(blocks) +
                        " blocks, but the file has " + std::to_string(room) + " bytes left");
        out.dataStart = pos + (base64 ? (headerBytes + 2) / 3 * 4 : headerBytes);
        // VTK sizes a block by the header's block size even where no block has that size (no
        // blocks, or one partial block, asked for more data than they hold): then it must be
        // one the file could unpack to, or small.
        const bool sizeUnused = blocks == 0 || (blocks == 1 && lastSize != 0);
        if (lastSize > blockSize ||
            (sizeUnused &&
             blockSize > std::max<U64>(U64{1} << 20, unpackedBound(compressor_, room))))
            fail(e, "the array's compression header" + where + " claims blocks of " +
                        std::to_string(blockSize) + " bytes (the last " + std::to_string(lastSize) +
                        "), more than the file's " + std::to_string(room) + " bytes can unpack to");
        if (blocks == 0) return out;
        const std::vector<U64> all = headerWords(pos, blocks + 3, base64);
        if (all.size() != blocks + 3)
            fail(e, "the array's compression header" + where + " is cut short");
        U64 packed = headerBytes;
        for (U64 b = 0; b < blocks; ++b) {
            const U64 size = b + 1 == blocks && lastSize != 0 ? lastSize : blockSize;
            const U64 csize = all[3 + b];
            packed = plus(packed, csize);
            out.total = plus(out.total, size);
            if (packed > room)
                fail(e, "the array's compressed blocks" + where + " claim " +
                            std::to_string(packed) + " bytes, but the file has " +
                            std::to_string(room) + " left");
            if (size > unpackedBound(compressor_, csize))
                fail(e, "the array's block " + std::to_string(b) + where + " claims " +
                            std::to_string(size) + " bytes from " + std::to_string(csize) +
                            " compressed, more than its compressor can expand them to");
            out.packed.push_back(csize);
            out.unpacked.push_back(size);
        }
        if (out.total > memory_)
            fail(e, "the array's blocks" + where + " claim " + std::to_string(out.total) +
                        " bytes unpacked, more than this machine's memory (" +
                        std::to_string(memory_) + " bytes)");
        return out;
    }

    // Bytes [at, at + n) of a data run starting at `run` in the file, base64-decoded if
    // `base64` (the caller keeps n small: a block at most), in `raw` (`text`: scratch).
    std::string_view dataAt(U64 run, U64 at, U64 n, bool base64, std::string& raw,
                            std::string& text) {
        if (!base64) {
            readInto(plus(run, at), n, raw);
            return raw;
        }
        const U64 skip = at % 3;
        readInto(plus(run, at / 3 * 4), (skip + n + 2) / 3 * 4, text);
        raw.resize(text.size() / 4 * 3 + 3);
        const std::size_t got = vtkBase64Utilities::DecodeSafely(
            reinterpret_cast<const unsigned char*>(text.data()), text.size(),
            reinterpret_cast<unsigned char*>(raw.data()), raw.size());
        if (got <= skip) return {};
        return std::string_view(raw).substr(skip, std::min<U64>(n, got - skip));
    }

    // Calls `sink` on each block of an array's binary data, unpacked (uncompressed data in
    // pieces of 1 MiB), until it returns false.
    template <class Sink> void forEachBlock(const Blocks& blocks, Sink&& sink) {
        const bool base64 = blocks.base64;
        vtkSmartPointer<vtkDataCompressor> unpacker;
        if (compressor_ == Compressor::Zlib)
            unpacker = vtkSmartPointer<vtkZLibDataCompressor>::New();
        if (compressor_ == Compressor::Lz4) unpacker = vtkSmartPointer<vtkLZ4DataCompressor>::New();
        if (compressor_ == Compressor::Lzma)
            unpacker = vtkSmartPointer<vtkLZMADataCompressor>::New();
        constexpr U64 kPiece = U64{1} << 20;
        std::string raw, text, bytes; // reused from piece to piece
        U64 at = blocks.skip;
        for (std::size_t b = 0; b < blocks.packed.size(); at += blocks.packed[b++]) {
            if (unpacker) {
                const std::string_view packed =
                    dataAt(blocks.dataStart, at, blocks.packed[b], base64, raw, text);
                bytes.resize(blocks.unpacked[b]);
                bytes.resize(unpacker->Uncompress(
                    reinterpret_cast<const unsigned char*>(packed.data()), packed.size(),
                    reinterpret_cast<unsigned char*>(bytes.data()), bytes.size()));
                if (!sink(std::string_view(bytes))) return;
                continue;
            }
            for (U64 done = 0; done < blocks.packed[b]; done += kPiece)
                if (!sink(dataAt(blocks.dataStart, at + done,
                                 std::min(kPiece, blocks.packed[b] - done), base64, raw, text)))
                    return;
        }
    }

    // The strings in a String array's binary data (their terminators); stops counting past
    // `limit`.
    U64 countStrings(const Blocks& blocks, U64 limit) {
        U64 strings = 0;
        forEachBlock(blocks, [&](std::string_view bytes) {
            strings += static_cast<U64>(std::count(bytes.begin(), bytes.end(), '\0'));
            return strings <= limit;
        });
        return strings;
    }

    // The strings in a String array's ASCII data: character codes read as VTK reads them (as
    // integers, until one does not parse), each code 0 modulo 256 ending a string.
    U64 countAsciiStrings(U64 begin, U64 end) {
        U64 strings = 0;
        forEachAsciiInteger(begin, end, [&](std::int64_t v) {
            strings += static_cast<unsigned char>(v) == 0;
            return true;
        });
        return strings;
    }

    // The most values ASCII text in [begin, end) holds: a digit and a separator each.
    static U64 asciiRoom(U64 begin, U64 end) { return (end - begin + 1) / 2; }

    // Calls sink(v) on each integer of the text in [begin, end), read as VTK reads ASCII data
    // (until one does not parse), until it returns false.
    template <class Sink> void forEachAsciiInteger(U64 begin, U64 end, Sink&& sink) {
        std::istringstream text(readAt(begin, end - begin));
        for (std::int64_t v = 0; text >> v;)
            if (!sink(v)) return;
    }

    // Bytes [pos, pos + n) of the file (fewer at its end) into `out`.
    void readInto(U64 pos, U64 n, std::string& out) {
        out.clear();
        if (pos >= fileSize_) return;
        n = std::min(n, fileSize_ - pos);
        out.resize(n);
        in_.clear();
        in_.seekg(static_cast<std::streamoff>(pos));
        in_.read(out.data(), static_cast<std::streamsize>(n));
        out.resize(static_cast<std::size_t>(std::max<std::streamsize>(in_.gcount(), 0)));
    }
    std::string readAt(U64 pos, U64 n) {
        std::string out;
        readInto(pos, n, out);
        return out;
    }

    const fs::path& file_;
    std::ifstream in_;
    U64 fileSize_ = 0;
    U64 memory_ = 0;
    vtkTypeInt64 appended_ = -1;
    std::vector<U64> starts_;
    bool appendedBase64_ = false; // AppendedData encoding="base64" (VTK's default is raw)
    std::size_t word_ = 4;
    bool swap_ = false; // the file's byte order is not this machine's
    Compressor compressor_ = Compressor::None;
};

} // namespace

void checkXmlSizes(const fs::path& file) {
    SizeCheck(file).run();
}

namespace {
void checkDataSets(vtkXMLDataElement* e, const fs::path& dir) {
    if (std::string_view(e->GetName() ? e->GetName() : "") == "DataSet")
        if (const char* name = e->GetAttribute("file"))
            if (const fs::path piece = dir / name; isFile(piece)) checkXmlSizes(piece);
    for (int i = 0; i < e->GetNumberOfNestedElements(); ++i)
        checkDataSets(e->GetNestedElement(i), dir);
}
} // namespace

void checkMultiblockSizes(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    MessageCapture quiet;
    vtkNew<vtkXMLDataParser> parser;
    parser->SetStream(&in);
    if (!in || !parser->Parse() || !parser->GetRootElement()) return; // VTK's reader says why
    checkDataSets(parser->GetRootElement(), file.parent_path());
}

} // namespace tsfsl::detail::vtk
