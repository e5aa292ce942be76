// The writer appends sections to a temporary file as they come (field table, then bricks in the
// caller's order, then kD tree and metadata), keeps only the section table in memory, writes the
// table last and the header over its placeholder, and renames the file over the target: readers
// never see a half-written file, and a failure leaves the target untouched. Only std::FILE and
// std::filesystem are used (formats/ is standard C++ only), so there is no fsync: the rename is
// atomic, not durable across a power failure.
#include "tsfsl/formats/TsfslWriter.hpp"

#include "ByteOrder.hpp"
#include "KdCheck.hpp"
#include "Utf8.hpp"
#include "tsfsl/formats/OutputTemporary.hpp"
#include "tsfsl/formats/TsfslLayout.hpp"
#include "tsfsl/formats/TsfslReader.hpp"
#include "tsfsl/formats/Xxh64.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <system_error>

namespace tsfsl::format {

namespace L = layout;
using detail::store16;
using detail::store32;
using detail::store64;
using detail::storeF32;
using detail::storeF64;

struct TsfslWriter::Impl {
    struct Entry {
        std::uint32_t type, brick, field;
        std::uint64_t offset, size, hash, count;
    };
    enum class State { Open, Finished, Failed };

    std::string path, temp;
    std::FILE* file = nullptr;
    bool validate = true;
    State state = State::Open;
    bool fieldsWritten = false;
    std::vector<FieldInfo> fields;
    std::uint64_t pos = 0;
    std::vector<Entry> entries;
    std::map<std::uint32_t, detail::BrickBox> bricks;
    std::vector<unsigned char> scratch;

    void cleanup() noexcept {
        if (file) std::fclose(file);
        file = nullptr;
        std::error_code ec;
        if (!temp.empty()) std::filesystem::remove(temp, ec);
        state = State::Failed;
    }
    [[noreturn]] void fail(const std::string& what) {
        cleanup();
        throw std::runtime_error(path + ": " + what);
    }
    // I/O failures are std::system_error (a runtime_error), so that callers can tell a full
    // disk from a mesh the format cannot hold.
    [[noreturn]] void ioFail(const std::string& what, int err) {
        cleanup();
        throw std::system_error(err ? err : EIO, std::generic_category(), path + ": " + what);
    }
    void requireOpen(const char* call) const {
        if (state != State::Open)
            throw std::logic_error(std::string("TsfslWriter::") + call + ": the writer of " + path +
                                   (state == State::Finished ? " has finished" : " has failed"));
    }

    void writeRaw(const void* data, std::size_t n) {
        if (n == 0) return;
        errno = 0;
        if (std::fwrite(data, 1, n, file) != n) ioFail("cannot write " + temp, errno);
        pos += n;
    }
    void pad() {
        static constexpr unsigned char zeros[kAlignment] = {};
        writeRaw(zeros, static_cast<std::size_t>((kAlignment - pos % kAlignment) % kAlignment));
    }
    void section(SectionType type, std::uint32_t brick, std::uint32_t field, const void* data,
                 std::size_t size, std::uint64_t count) {
        pad();
        entries.push_back(
            {static_cast<std::uint32_t>(type), brick, field, pos, size, xxh64(data, size), count});
        writeRaw(data, size);
    }
    // A section of 4-byte elements (u32, f32), written in place on little-endian hosts.
    template <class T>
    void arraySection(SectionType type, std::uint32_t brick, std::uint32_t field,
                      const std::vector<T>& v, std::uint64_t count) {
        static_assert(sizeof(T) == 4);
        if constexpr (detail::kLittleEndianHost) {
            section(type, brick, field, v.data(), v.size() * 4, count);
        } else {
            scratch.resize(v.size() * 4);
            for (std::size_t i = 0; i < v.size(); ++i) {
                std::uint32_t u;
                std::memcpy(&u, &v[i], 4);
                store32(scratch.data() + 4 * i, u);
            }
            section(type, brick, field, scratch.data(), scratch.size(), count);
        }
    }

    void writeFieldTable(const std::vector<FieldInfo>& f) {
        std::vector<unsigned char> b(4);
        store32(b.data(), static_cast<std::uint32_t>(f.size()));
        for (std::size_t i = 0; i < f.size(); ++i) {
            const std::string& name = f[i].name;
            if (name.empty() || name.size() > 0xFFFF || !detail::isValidUtf8(name))
                throw std::invalid_argument(path + ": field " + std::to_string(i) +
                                            ": a name must be 1..65535 bytes of UTF-8");
            if (f[i].centring != Centring::Cell && f[i].centring != Centring::Point)
                throw std::invalid_argument(path + ": field '" + name + "': bad centring");
            for (std::size_t k = 0; k < i; ++k)
                if (f[k].name == name)
                    throw std::invalid_argument(path + ": two fields named '" + name + "'");
            const std::size_t at = b.size();
            b.resize(at + L::kFieldEntryPrefix + name.size());
            b[at] = static_cast<unsigned char>(f[i].centring);
            b[at + 1] = 0;
            store16(b.data() + at + 2, static_cast<std::uint16_t>(name.size()));
            std::memcpy(b.data() + at + L::kFieldEntryPrefix, name.data(), name.size());
        }
        section(SectionType::FieldTable, kNoIndex, kNoIndex, b.data(), b.size(), f.size());
        fields = f;
        fieldsWritten = true;
    }
};

TsfslWriter::TsfslWriter(std::string path, bool validateBricks) : impl_(std::make_unique<Impl>()) {
    Impl& m = *impl_;
    m.path = std::move(path);
    m.validate = validateBricks;
    // A fresh name beside the target (OutputTemporary.hpp); "x" (C11 exclusive create) makes
    // sure the file is ours.
    for (int attempt = 0;; ++attempt) {
        m.temp = outputTemporary(m.path).string();
        errno = 0;
        m.file = std::fopen(m.temp.c_str(), "wbx");
        if (m.file) break;
        const int err = errno;
        if (err != EEXIST || attempt == 15) {
            m.temp.clear(); // nothing of ours to remove
            m.state = Impl::State::Failed;
            throw std::system_error(err ? err : EIO, std::generic_category(),
                                    m.path + ": cannot create a temporary file next to it");
        }
    }
    std::setvbuf(m.file, nullptr, _IOFBF, std::size_t{1} << 20);
    const unsigned char placeholder[L::kHeaderSize] = {};
    m.writeRaw(placeholder, sizeof placeholder);
}

TsfslWriter::~TsfslWriter() {
    if (impl_ && impl_->state != Impl::State::Finished) impl_->cleanup();
}

void TsfslWriter::writeFields(const std::vector<FieldInfo>& fields) {
    Impl& m = *impl_;
    m.requireOpen("writeFields");
    if (m.fieldsWritten)
        throw std::logic_error("TsfslWriter::writeFields: called twice, or after a brick");
    m.writeFieldTable(fields);
}

void TsfslWriter::writeBrick(std::uint32_t index, const Brick& brick) {
    Impl& m = *impl_;
    m.requireOpen("writeBrick");
    if (!m.fieldsWritten) m.writeFieldTable({});
    if (m.bricks.count(index))
        throw std::invalid_argument(m.path + ": brick " + std::to_string(index) +
                                    " is written a second time");
    if (m.validate)
        validateBrick(brick, m.fields.size(), m.fields,
                      m.path + ": brick " + std::to_string(index));

    const std::size_t nFields = m.fields.size();
    std::vector<unsigned char> h(L::kBrickHeaderSize + L::kFieldRangeSize * nFields, 0);
    for (int a = 0; a < 3; ++a) {
        storeF64(h.data() + L::kBrickLo + 8 * a, brick.lo[a]);
        storeF64(h.data() + L::kBrickHi + 8 * a, brick.hi[a]);
        storeF64(h.data() + L::kBrickOrigin + 8 * a, brick.origin[a]);
    }
    h[L::kBrickIndexBits] = brick.indexBits;
    h[L::kBrickKind] = static_cast<unsigned char>(brick.kind);
    store32(h.data() + L::kBrickCells, brick.nCells);
    store32(h.data() + L::kBrickPoints, brick.nPoints);
    store32(h.data() + L::kBrickVertices, brick.nVertices);
    store32(h.data() + L::kBrickWords, static_cast<std::uint32_t>(brick.words.size()));
    store32(h.data() + L::kBrickBoundaryFaces,
            static_cast<std::uint32_t>(brick.boundaryFaces.size()));
    store32(h.data() + L::kBrickFields, static_cast<std::uint32_t>(nFields));
    for (std::size_t f = 0; f < nFields; ++f) {
        // (unvalidated bricks may lack ranges or fields: the reader refuses such files)
        const FieldRange r = f < brick.fieldRanges.size() ? brick.fieldRanges[f] : FieldRange{};
        storeF32(h.data() + L::kBrickHeaderSize + L::kFieldRangeSize * f, r.min);
        storeF32(h.data() + L::kBrickHeaderSize + L::kFieldRangeSize * f + 4, r.max);
    }
    m.section(SectionType::BrickHeader, index, kNoIndex, h.data(), h.size(), nFields);
    m.arraySection(SectionType::Positions, index, kNoIndex, brick.positions,
                   brick.positions.size() / 3);
    m.arraySection(SectionType::Words, index, kNoIndex, brick.words, brick.words.size());
    m.arraySection(SectionType::BoundaryFaces, index, kNoIndex, brick.boundaryFaces,
                   brick.boundaryFaces.size());
    m.arraySection(SectionType::CellIds, index, kNoIndex, brick.cellIds, brick.cellIds.size());
    static const std::vector<float> none;
    for (std::size_t f = 0; f < nFields; ++f) {
        const auto& v = f < brick.fields.size() ? brick.fields[f] : none;
        m.arraySection(SectionType::FieldValues, index, static_cast<std::uint32_t>(f), v, v.size());
    }
    m.bricks[index] = {brick.lo, brick.hi};
}

void TsfslWriter::finish(const std::vector<KdNode>& nodes, const std::string& metadataJson) {
    Impl& m = *impl_;
    m.requireOpen("finish");
    if (!m.fieldsWritten) m.writeFieldTable({});

    const std::size_t n = m.bricks.size();
    if (n > 0 && m.bricks.rbegin()->first != n - 1) {
        std::uint32_t missing = 0;
        for (const auto& [index, box] : m.bricks) {
            if (index != missing) break;
            ++missing;
        }
        m.fail("brick " + std::to_string(missing) + " was not written (" + std::to_string(n) +
               " bricks were, the highest index is " + std::to_string(m.bricks.rbegin()->first) +
               "; bricks 0..n-1 must each be written once)");
    }
    std::vector<detail::BrickBox> boxes;
    boxes.reserve(n);
    for (const auto& [index, box] : m.bricks)
        boxes.push_back(box);
    if (auto fault = detail::checkKdTree(nodes, boxes))
        m.fail("kD tree" +
               (fault->node < nodes.size() ? " node " + std::to_string(fault->node) : "") + ": " +
               fault->what);
    std::size_t bad = 0;
    if (!detail::isValidUtf8(metadataJson, &bad))
        m.fail("the metadata is not valid UTF-8 (byte " + std::to_string(bad) + ")");

    std::vector<unsigned char> kd(nodes.size() * L::kKdNodeSize, 0);
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        unsigned char* p = kd.data() + i * L::kKdNodeSize;
        p[L::kKdAxis] = nodes[i].axis;
        storeF64(p + L::kKdSplit, nodes[i].split);
        store32(p + L::kKdLow, nodes[i].low);
        store32(p + L::kKdHigh, nodes[i].high);
    }
    m.section(SectionType::KdTree, kNoIndex, kNoIndex, kd.data(), kd.size(), nodes.size());
    m.section(SectionType::Metadata, kNoIndex, kNoIndex, metadataJson.data(), metadataJson.size(),
              metadataJson.size());

    m.pad();
    const std::uint64_t tableOffset = m.pos;
    std::vector<unsigned char> table(m.entries.size() * L::kEntrySize, 0);
    for (std::size_t i = 0; i < m.entries.size(); ++i) {
        const Impl::Entry& e = m.entries[i];
        unsigned char* p = table.data() + i * L::kEntrySize;
        store32(p + L::kEntryType, e.type);
        store32(p + L::kEntryBrick, e.brick);
        store32(p + L::kEntryField, e.field);
        store64(p + L::kEntryOffset, e.offset);
        store64(p + L::kEntryPayloadSize, e.size);
        store64(p + L::kEntryHash, e.hash);
        store64(p + L::kEntryCount, e.count);
    }
    m.writeRaw(table.data(), table.size());

    unsigned char h[L::kHeaderSize] = {};
    std::memcpy(h + L::kMagic, kMagic.data(), kMagic.size());
    store16(h + L::kVersionMajor, kVersionMajor);
    store16(h + L::kVersionMinor, kVersionMinor);
    store64(h + L::kFileSize, m.pos);
    store64(h + L::kTableOffset, tableOffset);
    store32(h + L::kSectionCount, static_cast<std::uint32_t>(m.entries.size()));
    store64(h + L::kTableHash, xxh64(table.data(), table.size()));
    store64(h + L::kHeaderHash, xxh64(h, L::kHeaderHash));
    errno = 0;
    if (std::fflush(m.file) != 0 || std::fseek(m.file, 0, SEEK_SET) != 0 ||
        std::fwrite(h, 1, sizeof h, m.file) != sizeof h || std::fflush(m.file) != 0)
        m.ioFail("cannot write " + m.temp, errno);
    std::FILE* f = m.file;
    m.file = nullptr;
    errno = 0;
    if (std::fclose(f) != 0) m.ioFail("cannot close " + m.temp, errno);
    std::error_code ec;
    std::filesystem::rename(m.temp, m.path, ec);
    if (ec) {
        m.cleanup();
        throw std::system_error(ec, m.path + ": cannot rename " + m.temp + " over it");
    }
    m.state = Impl::State::Finished;
}

std::uint64_t TsfslWriter::bytesWritten() const {
    return impl_->pos;
}

void writeTsfsl(const std::string& path, const TsfslFile& file) {
    TsfslWriter w(path);
    w.writeFields(file.fields);
    for (std::size_t b = 0; b < file.bricks.size(); ++b)
        w.writeBrick(static_cast<std::uint32_t>(b), file.bricks[b]);
    w.finish(file.nodes, file.metadata);
}

} // namespace tsfsl::format
