// The reader checks in the order of formats/tsfsl-format.md, "What a reader checks": header, then
// section table, then the placement of every section (range, alignment, overlap, zero padding),
// then which sections there are, and only then payloads, each against its checksum before it is
// parsed. Every count is compared with the bytes present before anything is allocated from it, so
// no allocation exceeds the file. Payloads are read straight into the arrays handed out (a file
// is not held twice in memory).
#include "tsfsl/formats/TsfslReader.hpp"

#include "BrickCheck.hpp"
#include "ByteOrder.hpp"
#include "KdCheck.hpp"
#include "NumberText.hpp"
#include "Utf8.hpp"
#include "tsfsl/formats/TsfslLayout.hpp"
#include "tsfsl/formats/Xxh64.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <system_error>
#include <thread>
#include <utility>

namespace tsfsl::format {

FormatError::FormatError(std::string where, std::uint64_t offset, std::string what)
    : std::runtime_error(where.empty() ? what : where + ": " + what), offset_(offset) {}

namespace {

using detail::hex;
using detail::num;

namespace L = layout;
using detail::load16;
using detail::load32;
using detail::load64;
using detail::loadF32;
using detail::loadF64;

// Where the bytes come from: memory or a file, read piecewise so that a file is never copied whole.
class Source {
public:
    virtual ~Source() = default;
    [[nodiscard]] virtual std::uint64_t size() const = 0;
    // n bytes at `offset`; the caller has checked offset + n <= size().
    virtual void read(std::uint64_t offset, void* dst, std::size_t n) = 0;
};

class MemorySource final : public Source {
public:
    MemorySource(const void* data, std::size_t size)
        : data_(static_cast<const unsigned char*>(data)), size_(size) {}
    [[nodiscard]] std::uint64_t size() const override { return size_; }
    void read(std::uint64_t offset, void* dst, std::size_t n) override {
        if (n > 0) std::memcpy(dst, data_ + offset, n);
    }

private:
    const unsigned char* data_;
    std::size_t size_;
};

class FileSource final : public Source {
public:
    explicit FileSource(const std::string& path) : path_(path) {
        errno = 0;
        in_.open(path, std::ios::binary);
        if (!in_) {
            const int err = errno;
            throw std::runtime_error(
                path + ": cannot open: " + (err ? std::strerror(err) : "unknown error"));
        }
        std::error_code ec;
        size_ = std::filesystem::file_size(path, ec);
        if (ec) throw std::runtime_error(path + ": cannot get its size: " + ec.message());
    }
    [[nodiscard]] std::uint64_t size() const override { return size_; }
    void read(std::uint64_t offset, void* dst, std::size_t n) override {
        if (n == 0) return;
        in_.seekg(static_cast<std::streamoff>(offset));
        in_.read(static_cast<char*>(dst), static_cast<std::streamsize>(n));
        if (!in_ || static_cast<std::size_t>(in_.gcount()) != n)
            throw std::runtime_error(path_ + ": cannot read " + num(n) + " bytes at byte " +
                                     num(offset) + " (did the file change while being read?)");
    }

private:
    std::string path_;
    std::ifstream in_;
    std::uint64_t size_ = 0;
};

struct Entry {
    std::uint32_t index = 0; // its place in the section table
    std::uint32_t type = 0, brick = 0, field = 0, reserved = 0;
    std::uint64_t offset = 0, size = 0, hash = 0, count = 0;
};

bool isFileLevel(std::uint32_t t) {
    return t == static_cast<std::uint32_t>(SectionType::Metadata) ||
           t == static_cast<std::uint32_t>(SectionType::FieldTable) ||
           t == static_cast<std::uint32_t>(SectionType::KdTree);
}
bool isBrickLevel(std::uint32_t t) {
    return t >= static_cast<std::uint32_t>(SectionType::BrickHeader) &&
           t <= static_cast<std::uint32_t>(SectionType::FieldValues);
}

struct BrickSections {
    const Entry* header = nullptr;
    const Entry* positions = nullptr;
    const Entry* words = nullptr;
    const Entry* boundary = nullptr;
    const Entry* cellIds = nullptr;
    std::vector<const Entry*> fields;
};

// f(i) for i in [0, n) on the hardware's threads (the standard library only: formats uses no
// other). f must not throw.
template <class F> void forEachInParallel(std::size_t n, F&& f) {
    const std::size_t threads =
        std::min<std::size_t>(n, std::max(1u, std::thread::hardware_concurrency()));
    std::atomic<std::size_t> next{0};
    auto work = [&] {
        for (std::size_t i; (i = next.fetch_add(1)) < n;)
            f(i);
    };
    std::vector<std::thread> pool;
    pool.reserve(threads);
    for (std::size_t t = 1; t < threads; ++t) {
        try {
            pool.emplace_back(work);
        } catch (const std::system_error&) {
            break; // (no more threads to be had: the ones there do the rest)
        }
    }
    work();
    for (std::thread& t : pool)
        t.join();
}

class Reader {
public:
    Reader(Source& src, std::string name) : src_(src), name_(std::move(name)) {}

    TsfslFile read() {
        readHeader();
        readTable();
        checkPlacement();
        classify();
        TsfslFile file;
        file.metadata = readMetadata();
        file.fields = fields_; // read by classify(): field sections need the field count
        file.nodes = readKdTree();
        file.bricks.resize(bricks_.size());
        std::vector<detail::BrickBox> boxes(bricks_.size());
        for (std::size_t b = 0; b < bricks_.size(); ++b) {
            readBrickHeader(static_cast<std::uint32_t>(b), file.bricks[b]);
            boxes[b] = {file.bricks[b].lo, file.bricks[b].hi};
        }
        if (auto fault = detail::checkKdTree(file.nodes, boxes)) {
            const std::uint64_t at =
                kd_->offset + std::min<std::uint64_t>(fault->node, kd_->count) * L::kKdNodeSize;
            failIn(*kd_, at,
                   (fault->node < file.nodes.size() ? "node " + num(fault->node) + ": " : "") +
                       fault->what);
        }
        // The arrays' memory is taken in parallel, the bytes are read in order (one file
        // position), then each brick's checksums and checks run in parallel: they are most of a
        // load. The error reported is the first brick's, as a serial check would find it.
        for (std::size_t b = 0; b < bricks_.size(); ++b) {
            file.bricks[b].fields.resize(fields_.size());
            forEachArray(static_cast<std::uint32_t>(b), file.bricks[b],
                         [&](const Entry& e, std::uint64_t, auto&) { fitsMemory(e); });
        }
        forEachBrickInParallel([&](std::uint32_t b) { allocateBrickArrays(b, file.bricks[b]); });
        for (std::size_t b = 0; b < bricks_.size(); ++b)
            readBrickArrays(static_cast<std::uint32_t>(b), file.bricks[b]);
        forEachBrickInParallel([&](std::uint32_t b) { checkBrickArrays(b, file.bricks[b]); });
        for (const Entry& e : entries_)
            if (!isFileLevel(e.type) && !isBrickLevel(e.type)) (void)payload(e); // checksum only
        return file;
    }

private:
    // f(brick) for every brick on the hardware's threads. Of the bricks that throw, the first
    // one's exception is rethrown, as a loop over the bricks in order would throw it.
    template <class F> void forEachBrickInParallel(F&& f) const {
        std::vector<std::exception_ptr> faults(bricks_.size());
        forEachInParallel(bricks_.size(), [&](std::size_t b) {
            try {
                f(static_cast<std::uint32_t>(b));
            } catch (...) {
                faults[b] = std::current_exception();
            }
        });
        for (const std::exception_ptr& fault : faults)
            if (fault) std::rethrow_exception(fault);
    }

    [[noreturn]] void fail(std::uint64_t offset, const std::string& what) const {
        throw FormatError(name_ + ": byte " + num(offset), offset, what);
    }
    [[noreturn]] void failIn(const Entry& e, std::uint64_t offset, const std::string& what) const {
        throw FormatError(name_ + ": byte " + num(offset) + ": section " + num(e.index) + " (" +
                              label(e) + ")",
                          offset, what);
    }
    [[nodiscard]] std::uint64_t entryByte(const Entry& e, std::size_t field) const {
        return tableOffset_ + static_cast<std::uint64_t>(e.index) * L::kEntrySize + field;
    }

    [[nodiscard]] std::string label(const Entry& e) const {
        const std::string of = " of brick " + num(e.brick);
        switch (static_cast<SectionType>(e.type)) {
        case SectionType::Metadata:
            return "metadata";
        case SectionType::FieldTable:
            return "field table";
        case SectionType::KdTree:
            return "kD tree";
        case SectionType::BrickHeader:
            return "header" + of;
        case SectionType::Positions:
            return "positions" + of;
        case SectionType::Words:
            return "words" + of;
        case SectionType::BoundaryFaces:
            return "boundary faces" + of;
        case SectionType::CellIds:
            return "cell ids" + of;
        case SectionType::FieldValues:
            return "field " + num(e.field) +
                   (e.field < fields_.size() ? " '" + fields_[e.field].name + "'" : "") + of;
        }
        return "type " + num(e.type) + ", unknown";
    }

    void readHeader() {
        const std::uint64_t size = src_.size();
        if (size < L::kHeaderSize)
            fail(0, "the file is " + num(size) + " bytes, shorter than the " + num(L::kHeaderSize) +
                        "-byte header");
        unsigned char h[L::kHeaderSize];
        src_.read(0, h, sizeof h);
        if (!std::equal(kMagic.begin(), kMagic.end(), h + L::kMagic))
            fail(0, "not a .tsfsl file (its first 8 bytes are not the .tsfsl magic)");
        const std::uint16_t major = load16(h + L::kVersionMajor);
        const std::uint16_t minor = load16(h + L::kVersionMinor);
        if (major != kVersionMajor)
            fail(L::kVersionMajor, "format version " + num(major) + "." + num(minor) +
                                       ": this reader reads version " + num(kVersionMajor) + ".x");
        const std::uint64_t stored = load64(h + L::kHeaderHash);
        const std::uint64_t computed = xxh64(h, L::kHeaderHash);
        if (stored != computed)
            fail(L::kHeaderHash, "header checksum mismatch (stored " + hex(stored) + ", computed " +
                                     hex(computed) + ")");
        if (const std::uint32_t flags = load32(h + L::kFlags); flags != 0)
            fail(L::kFlags, "unknown flags " + hex(flags) + " (version 1 defines none)");
        if (load32(h + L::kReserved36) != 0 || load64(h + L::kReserved48) != 0)
            fail(load32(h + L::kReserved36) != 0 ? L::kReserved36 : L::kReserved48,
                 "reserved header field is not 0");
        fileSize_ = load64(h + L::kFileSize);
        if (fileSize_ != size)
            fail(L::kFileSize, "the header gives the file size as " + num(fileSize_) +
                                   " bytes, but the file has " + num(size) +
                                   (size < fileSize_ ? " (truncated)" : " (extended)"));
        tableOffset_ = load64(h + L::kTableOffset);
        sectionCount_ = load32(h + L::kSectionCount);
        tableHash_ = load64(h + L::kTableHash);
    }

    void readTable() {
        if (tableOffset_ % kAlignment != 0 || tableOffset_ < L::kHeaderSize ||
            tableOffset_ > fileSize_)
            fail(L::kTableOffset, "section table offset " + num(tableOffset_) +
                                      " is not a multiple of 64 in [64, " + num(fileSize_) + "]");
        const std::uint64_t bytes = fileSize_ - tableOffset_;
        if (bytes % L::kEntrySize != 0 || bytes / L::kEntrySize != sectionCount_)
            fail(L::kSectionCount,
                 "sectionCount " + num(sectionCount_) + ", but the table from byte " +
                     num(tableOffset_) + " to the end of the file holds " + num(bytes) +
                     " bytes (" + num(L::kEntrySize) + " per section; the table ends the file)");
        std::vector<unsigned char> t(bytes);
        src_.read(tableOffset_, t.data(), t.size());
        const std::uint64_t computed = xxh64(t.data(), t.size());
        if (computed != tableHash_)
            fail(tableOffset_, "section table checksum mismatch (stored " + hex(tableHash_) +
                                   ", computed " + hex(computed) + ")");
        entries_.resize(sectionCount_);
        for (std::uint32_t i = 0; i < sectionCount_; ++i) {
            const unsigned char* p = t.data() + static_cast<std::size_t>(i) * L::kEntrySize;
            Entry& e = entries_[i];
            e.index = i;
            e.type = load32(p + L::kEntryType);
            e.brick = load32(p + L::kEntryBrick);
            e.field = load32(p + L::kEntryField);
            e.reserved = load32(p + L::kEntryReserved);
            e.offset = load64(p + L::kEntryOffset);
            e.size = load64(p + L::kEntryPayloadSize);
            e.hash = load64(p + L::kEntryHash);
            e.count = load64(p + L::kEntryCount);
        }
    }

    // Range, alignment, no overlap, zero padding: after this every payload can be read safely.
    void checkPlacement() {
        for (const Entry& e : entries_) {
            if (e.reserved != 0)
                failIn(e, entryByte(e, L::kEntryReserved),
                       "reserved field " + num(e.reserved) + ", must be 0");
            if (e.offset % kAlignment != 0 || e.offset < L::kHeaderSize)
                failIn(e, entryByte(e, L::kEntryOffset),
                       "offset " + num(e.offset) + " is not a multiple of 64 after the header");
            if (e.offset > tableOffset_ || e.size > tableOffset_ - e.offset)
                failIn(e, entryByte(e, L::kEntryPayloadSize),
                       num(e.size) + " bytes at byte " + num(e.offset) + " run past byte " +
                           num(tableOffset_) + ", where the section table starts");
        }
        std::vector<const Entry*> byOffset(entries_.size());
        for (std::size_t i = 0; i < entries_.size(); ++i)
            byOffset[i] = &entries_[i];
        std::sort(byOffset.begin(), byOffset.end(), [](const Entry* a, const Entry* b) {
            return a->offset != b->offset ? a->offset < b->offset
                   : a->size != b->size   ? a->size < b->size
                                          : a->index < b->index;
        });
        std::uint64_t end = L::kHeaderSize; // bytes before `end` are accounted for
        const Entry* previous = nullptr;
        for (const Entry* e : byOffset) {
            if (e->offset < end)
                failIn(*e, entryByte(*e, L::kEntryOffset),
                       "bytes [" + num(e->offset) + ", " + num(e->offset + e->size) +
                           ") overlap section " + num(previous->index) + " (" + label(*previous) +
                           ")");
            end = e->offset + e->size;
            previous = e;
        }
        end = L::kHeaderSize; // then the padding between them
        for (const Entry* e : byOffset) {
            checkZero(end, e->offset);
            end = e->offset + e->size;
        }
        checkZero(end, tableOffset_);
    }

    void checkZero(std::uint64_t from, std::uint64_t to) {
        unsigned char buf[4096];
        while (from < to) {
            const std::size_t n =
                static_cast<std::size_t>(std::min<std::uint64_t>(sizeof buf, to - from));
            src_.read(from, buf, n);
            for (std::size_t i = 0; i < n; ++i)
                if (buf[i] != 0)
                    fail(from + i, "padding byte " + hex(buf[i]) +
                                       " outside every section: padding must be 0");
            from += n;
        }
    }

    // size == fixed + elementSize * count, without overflow
    static bool sized(const Entry& e, std::uint64_t elementSize, std::uint64_t fixed = 0) {
        return e.size >= fixed && (e.size - fixed) % elementSize == 0 &&
               (e.size - fixed) / elementSize == e.count;
    }

    void checkSized(const Entry& e, std::uint64_t elementSize, std::uint64_t fixed,
                    const char* unit) const {
        if (!sized(e, elementSize, fixed))
            failIn(e, entryByte(e, L::kEntryCount),
                   "count " + num(e.count) + " " + unit + ", but its size is " + num(e.size) +
                       " bytes, not " + (fixed ? num(fixed) + " + " : "") + num(elementSize) +
                       " per " + unit);
    }

    // Which sections there are: each required one exactly once, nothing pointing nowhere.
    void classify() {
        std::uint32_t nBricks = 0;
        for (const Entry& e : entries_) {
            if (isFileLevel(e.type)) {
                const Entry*& slot =
                    e.type == static_cast<std::uint32_t>(SectionType::Metadata)     ? metadata_
                    : e.type == static_cast<std::uint32_t>(SectionType::FieldTable) ? fieldTable_
                                                                                    : kd_;
                if (slot)
                    failIn(e, entryByte(e, L::kEntryType),
                           "a second " + label(e) + " section (the first is section " +
                               num(slot->index) + ")");
                if (e.brick != kNoIndex || e.field != kNoIndex)
                    failIn(e, entryByte(e, L::kEntryBrick),
                           "brick and field must be " + hex(kNoIndex) +
                               " for a file-level section");
                slot = &e;
            } else if (e.type == static_cast<std::uint32_t>(SectionType::BrickHeader)) {
                ++nBricks;
            }
        }
        if (!metadata_) fail(tableOffset_, "the file has no metadata section");
        if (!fieldTable_) fail(tableOffset_, "the file has no field table section");
        if (!kd_) fail(tableOffset_, "the file has no kD tree section");
        checkSized(*metadata_, 1, 0, "bytes");
        checkSized(*kd_, L::kKdNodeSize, 0, "nodes");
        fields_ = readFieldTable();
        // every brick needs a section per field: compare before allocating per-brick field slots
        const std::uint64_t fieldSections = static_cast<std::uint64_t>(nBricks) * fields_.size();
        if (fieldSections > entries_.size() - nBricks)
            fail(tableOffset_, num(nBricks) + " bricks with " + num(fields_.size()) +
                                   " fields need " + num(fieldSections) +
                                   " field sections, but the table has " + num(entries_.size()) +
                                   " sections in all");
        bricks_.resize(nBricks);
        for (auto& b : bricks_)
            b.fields.assign(fields_.size(), nullptr);
        for (const Entry& e : entries_) {
            if (!isBrickLevel(e.type)) continue;
            const auto type = static_cast<SectionType>(e.type);
            if (e.brick >= nBricks)
                failIn(e, entryByte(e, L::kEntryBrick),
                       "brick " + num(e.brick) + ", but the file has " + num(nBricks) +
                           " brick headers (bricks 0.." + num(nBricks) + "-1)");
            BrickSections& b = bricks_[e.brick];
            const Entry** slot = nullptr;
            switch (type) {
            case SectionType::BrickHeader:
                slot = &b.header;
                checkSized(e, L::kFieldRangeSize, L::kBrickHeaderSize, "field ranges");
                break;
            case SectionType::Positions:
                slot = &b.positions;
                checkSized(e, 12, 0, "vertices");
                break;
            case SectionType::Words:
                slot = &b.words;
                checkSized(e, 4, 0, "words");
                break;
            case SectionType::BoundaryFaces:
                slot = &b.boundary;
                checkSized(e, 4, 0, "faces");
                break;
            case SectionType::CellIds:
                slot = &b.cellIds;
                checkSized(e, 4, 0, "cells");
                break;
            case SectionType::FieldValues:
                if (e.field >= fields_.size())
                    failIn(e, entryByte(e, L::kEntryField),
                           "field " + num(e.field) + ", but the file has " + num(fields_.size()) +
                               " fields");
                slot = &b.fields[e.field];
                checkSized(e, 4, 0, "values");
                break;
            default:
                break;
            }
            if (type != SectionType::FieldValues && e.field != kNoIndex)
                failIn(e, entryByte(e, L::kEntryField), "field must be " + hex(kNoIndex));
            if (*slot)
                failIn(e, entryByte(e, L::kEntryType),
                       "a second " + label(e) + " section (the first is section " +
                           num((*slot)->index) + ")");
            *slot = &e;
        }
        for (std::uint32_t i = 0; i < nBricks; ++i) {
            const BrickSections& b = bricks_[i];
            auto missing = [&](const std::string& what) {
                fail(tableOffset_, "brick " + num(i) + " has no " + what + " section");
            };
            if (!b.positions) missing("positions");
            if (!b.words) missing("words");
            if (!b.boundary) missing("boundary faces");
            if (!b.cellIds) missing("cell ids");
            for (std::size_t f = 0; f < fields_.size(); ++f)
                if (!b.fields[f]) missing("field " + num(f) + " ('" + fields_[f].name + "')");
        }
    }

    // (only on hosts whose size_t is narrower than the file's offsets)
    void fitsMemory(const Entry& e) const {
        if (e.size > std::numeric_limits<std::size_t>::max())
            failIn(e, e.offset, num(e.size) + " bytes do not fit this host's address space");
    }

    // The payload, checked against its checksum.
    std::vector<unsigned char> payload(const Entry& e) {
        fitsMemory(e);
        std::vector<unsigned char> bytes(static_cast<std::size_t>(e.size));
        src_.read(e.offset, bytes.data(), bytes.size());
        verify(e, bytes.data());
        return bytes;
    }

    void verify(const Entry& e, const void* data) const {
        const std::uint64_t computed = xxh64(data, static_cast<std::size_t>(e.size));
        if (computed != e.hash)
            failIn(e, e.offset,
                   "checksum mismatch (stored " + hex(e.hash) + ", computed " + hex(computed) +
                       ")");
    }

    // The array's checksum, then (on a big-endian host) its byte order.
    template <class T> void verifyArray(const Entry& e, std::vector<T>& v) const {
        verify(e, v.data());
        if constexpr (!detail::kLittleEndianHost) {
            for (T& x : v) {
                std::uint32_t u;
                std::memcpy(&u, &x, 4);
                u = detail::byteSwap32(u);
                std::memcpy(&x, &u, 4);
            }
        }
    }

    std::string readMetadata() {
        const std::vector<unsigned char> bytes = payload(*metadata_);
        std::string text(bytes.begin(), bytes.end());
        std::size_t bad = 0;
        if (!detail::isValidUtf8(text, &bad))
            failIn(*metadata_, metadata_->offset + bad,
                   "the metadata is not valid UTF-8 (at its byte " + num(bad) + ")");
        return text;
    }

    std::vector<FieldInfo> readFieldTable() {
        const Entry& e = *fieldTable_;
        const std::vector<unsigned char> b = payload(e);
        if (b.size() < 4) failIn(e, e.offset, "the field table is shorter than its count");
        const std::uint32_t count = load32(b.data() + L::kFieldTableCount);
        if (count != e.count)
            failIn(e, e.offset,
                   "it counts " + num(count) + " fields, its table entry " + num(e.count));
        if (count > (b.size() - 4) / L::kFieldEntryPrefix)
            failIn(e, e.offset, num(count) + " fields cannot fit in " + num(b.size()) + " bytes");
        std::vector<FieldInfo> fields(count);
        std::size_t pos = 4;
        for (std::uint32_t f = 0; f < count; ++f) {
            if (b.size() - pos < L::kFieldEntryPrefix)
                failIn(e, e.offset + pos, "field " + num(f) + " runs past the end of the table");
            const unsigned centring = b[pos];
            const unsigned reserved = b[pos + 1];
            const std::size_t len = load16(b.data() + pos + 2);
            if (centring > 1)
                failIn(e, e.offset + pos,
                       "field " + num(f) + ": centring " + num(centring) + " (0: cell, 1: point)");
            if (reserved != 0)
                failIn(e, e.offset + pos + 1, "field " + num(f) + ": reserved byte is not 0");
            if (len == 0) failIn(e, e.offset + pos + 2, "field " + num(f) + " has an empty name");
            pos += L::kFieldEntryPrefix;
            if (b.size() - pos < len)
                failIn(e, e.offset + pos, "the name of field " + num(f) + " runs past the end");
            fields[f].name.assign(reinterpret_cast<const char*>(b.data() + pos), len);
            fields[f].centring = centring == 0 ? Centring::Cell : Centring::Point;
            std::size_t bad = 0;
            if (!detail::isValidUtf8(fields[f].name, &bad))
                failIn(e, e.offset + pos + bad,
                       "the name of field " + num(f) + " is not valid UTF-8");
            for (std::uint32_t g = 0; g < f; ++g)
                if (fields[g].name == fields[f].name)
                    failIn(e, e.offset + pos,
                           "fields " + num(g) + " and " + num(f) + " are both named '" +
                               fields[f].name + "'");
            pos += len;
        }
        if (pos != b.size())
            failIn(e, e.offset + pos, num(b.size() - pos) + " bytes after the last field");
        return fields;
    }

    std::vector<KdNode> readKdTree() {
        const Entry& e = *kd_;
        const std::vector<unsigned char> b = payload(e);
        std::vector<KdNode> nodes(static_cast<std::size_t>(e.count));
        for (std::size_t i = 0; i < nodes.size(); ++i) {
            const unsigned char* p = b.data() + i * L::kKdNodeSize;
            for (std::size_t k = 1; k < L::kKdSplit; ++k)
                if (p[k] != 0)
                    failIn(e, e.offset + i * L::kKdNodeSize + k,
                           "node " + num(i) + ": reserved bytes 1..7 are not 0");
            nodes[i].axis = p[L::kKdAxis];
            nodes[i].split = loadF64(p + L::kKdSplit);
            nodes[i].low = load32(p + L::kKdLow);
            nodes[i].high = load32(p + L::kKdHigh);
        }
        return nodes;
    }

    void readBrickHeader(std::uint32_t index, Brick& brick) {
        const BrickSections& s = bricks_[index];
        const Entry& e = *s.header;
        if (e.count != fields_.size())
            failIn(e, entryByte(e, L::kEntryCount),
                   num(e.count) + " field ranges, but the file has " + num(fields_.size()) +
                       " fields");
        const std::vector<unsigned char> b = payload(e);
        const unsigned char* p = b.data();
        for (int a = 0; a < 3; ++a) {
            brick.lo[a] = loadF64(p + L::kBrickLo + 8 * a);
            brick.hi[a] = loadF64(p + L::kBrickHi + 8 * a);
            brick.origin[a] = loadF64(p + L::kBrickOrigin + 8 * a);
        }
        brick.indexBits = p[L::kBrickIndexBits];
        brick.kind = static_cast<GeometryKind>(p[L::kBrickKind]);
        brick.nCells = load32(p + L::kBrickCells);
        brick.nPoints = load32(p + L::kBrickPoints);
        brick.nVertices = load32(p + L::kBrickVertices);
        const std::uint32_t nWords = load32(p + L::kBrickWords);
        const std::uint32_t nBoundary = load32(p + L::kBrickBoundaryFaces);
        const std::uint32_t nFields = load32(p + L::kBrickFields);
        if (load16(p + L::kBrickReserved74) != 0)
            failIn(e, e.offset + L::kBrickReserved74, "reserved bytes 74..75 are not 0");
        if (load32(p + L::kBrickReserved100) != 0)
            failIn(e, e.offset + L::kBrickReserved100, "reserved bytes 100..103 are not 0");
        if (nFields != fields_.size())
            failIn(e, e.offset + L::kBrickFields,
                   "nFields = " + num(nFields) + ", but the file has " + num(fields_.size()) +
                       " fields");
        brick.fieldRanges.resize(fields_.size());
        for (std::size_t f = 0; f < fields_.size(); ++f) {
            const unsigned char* r = p + L::kBrickHeaderSize + f * L::kFieldRangeSize;
            brick.fieldRanges[f] = {loadF32(r), loadF32(r + 4)};
        }
        // The counts of the brick's arrays: the header and the section table must agree (both
        // are checked against the bytes present before anything is allocated).
        auto agree = [&](const Entry* a, std::size_t at, std::uint64_t n, const char* what) {
            if (a->count != n)
                failIn(e, e.offset + at,
                       std::string(what) + " = " + num(n) + ", but section " + num(a->index) +
                           " (" + label(*a) + ") holds " + num(a->count));
        };
        agree(s.positions, L::kBrickVertices, brick.nVertices, "nVertices");
        agree(s.words, L::kBrickWords, nWords, "nWords");
        agree(s.boundary, L::kBrickBoundaryFaces, nBoundary, "nBoundaryFaces");
        agree(s.cellIds, L::kBrickCells, brick.nCells, "nCells");
        for (std::size_t f = 0; f < fields_.size(); ++f) {
            const bool cell = fields_[f].centring == Centring::Cell;
            agree(s.fields[f], cell ? L::kBrickCells : L::kBrickVertices,
                  cell ? brick.nCells : brick.nVertices,
                  cell ? "nCells (values of a cell field)" : "nVertices (values of a point field)");
        }
    }

    // Each u32 or f32 array of a brick in turn: f(its entry, its element count, its vector).
    // (brick.fields must hold one vector per field already)
    template <class F> void forEachArray(std::uint32_t index, Brick& brick, F&& f) const {
        const BrickSections& s = bricks_[index];
        f(*s.positions, 3 * s.positions->count, brick.positions);
        f(*s.words, s.words->count, brick.words);
        f(*s.boundary, s.boundary->count, brick.boundaryFaces);
        f(*s.cellIds, s.cellIds->count, brick.cellIds);
        for (std::size_t k = 0; k < fields_.size(); ++k)
            f(*s.fields[k], s.fields[k]->count, brick.fields[k]);
    }
    // The arrays' memory, zeroed (e.size == 4 n and fitsMemory checked). Safe to run for
    // several bricks at once: the first touch of fresh memory (a page fault per 4 KiB page,
    // which on a virtual machine costs more than reading the bytes) is then spread over the
    // cores.
    void allocateBrickArrays(std::uint32_t index, Brick& brick) const {
        forEachArray(index, brick, [](const Entry&, std::uint64_t n, auto& v) {
            v.resize(static_cast<std::size_t>(n));
        });
    }
    // The arrays read in place, not yet checked against their checksums (verifyArray).
    void readBrickArrays(std::uint32_t index, Brick& brick) {
        forEachArray(index, brick, [&](const Entry& e, std::uint64_t, auto& v) {
            src_.read(e.offset, v.data(), static_cast<std::size_t>(e.size));
        });
    }

    // The checksums of a brick's arrays (as stored: before any byte swap), then every check of
    // validateBrick. Reads nothing: safe to run for several bricks at once.
    void checkBrickArrays(std::uint32_t index, Brick& brick) const {
        const BrickSections& s = bricks_[index];
        verifyArray(*s.positions, brick.positions);
        verifyArray(*s.words, brick.words);
        verifyArray(*s.boundary, brick.boundaryFaces);
        verifyArray(*s.cellIds, brick.cellIds);
        for (std::size_t f = 0; f < fields_.size(); ++f)
            verifyArray(*s.fields[f], brick.fields[f]);
        try {
            detail::checkBrick(brick, fields_);
        } catch (const detail::BrickFault& fault) {
            using detail::BrickPlace;
            const Entry* e = s.header;
            std::uint64_t at = 0;
            switch (fault.place) {
            case BrickPlace::Header:
                at = e->offset + fault.index;
                break;
            case BrickPlace::Positions:
                e = s.positions;
                at = e->offset + 12 * fault.index;
                break;
            case BrickPlace::Words:
                e = s.words;
                at = e->offset + 4 * fault.index;
                break;
            case BrickPlace::BoundaryFaces:
                e = s.boundary;
                at = e->offset + 4 * fault.index;
                break;
            case BrickPlace::CellIds:
                e = s.cellIds;
                at = e->offset + 4 * fault.index;
                break;
            case BrickPlace::FieldValues:
                e = s.fields[fault.field];
                at = e->offset + 4 * fault.index;
                break;
            case BrickPlace::FieldRanges:
                at = e->offset + L::kBrickHeaderSize + L::kFieldRangeSize * fault.field;
                break;
            }
            failIn(*e, at, detail::placeText(fault, fields_) + ": " + fault.what);
        }
    }

    Source& src_;
    std::string name_;
    std::uint64_t fileSize_ = 0, tableOffset_ = 0, tableHash_ = 0;
    std::uint32_t sectionCount_ = 0;
    std::vector<Entry> entries_;
    const Entry* metadata_ = nullptr;
    const Entry* fieldTable_ = nullptr;
    const Entry* kd_ = nullptr;
    std::vector<FieldInfo> fields_;
    std::vector<BrickSections> bricks_;
};

} // namespace

TsfslFile readTsfsl(const std::string& path) {
    FileSource src(path);
    return Reader(src, path).read();
}

TsfslFile readTsfsl(const void* data, std::size_t size, const std::string& name) {
    MemorySource src(data, size);
    return Reader(src, name).read();
}

} // namespace tsfsl::format
