// Test support: edits a .tsfsl file's bytes and recomputes its checksums, so that a test can
// plant a structural fault that only the structural checks can catch. Written from the
// specification's byte layout (TsfslLayout.hpp); assumes the file it starts from is valid.
// Header-only, standard library only. Not part of the library.
#pragma once

#include "tsfsl/formats/TsfslFormat.hpp"
#include "tsfsl/formats/TsfslLayout.hpp"
#include "tsfsl/formats/Xxh64.hpp"

#include <bit>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace tsfsl::format::testing {

class FileEditor {
public:
    struct Section {
        std::size_t entry = 0; // index in the section table
        std::uint32_t type = 0, brick = 0, field = 0;
        std::uint64_t offset = 0, size = 0, count = 0;
    };

    explicit FileEditor(std::vector<unsigned char> bytes) : b_(std::move(bytes)) {}

    [[nodiscard]] std::vector<unsigned char>& bytes() { return b_; }

    template <class T> [[nodiscard]] T get(std::uint64_t at) const {
        T v;
        std::memcpy(&v, b_.data() + at, sizeof v); // little-endian hosts only (the tests' hosts)
        return v;
    }
    template <class T> void set(std::uint64_t at, T v) {
        std::memcpy(b_.data() + at, &v, sizeof v);
    }

    [[nodiscard]] std::uint64_t tableOffset() const {
        return get<std::uint64_t>(layout::kTableOffset);
    }
    [[nodiscard]] std::uint32_t sectionCount() const {
        return get<std::uint32_t>(layout::kSectionCount);
    }
    [[nodiscard]] std::uint64_t entryAt(std::size_t entry) const {
        return tableOffset() + entry * layout::kEntrySize;
    }

    [[nodiscard]] std::vector<Section> sections() const {
        std::vector<Section> out;
        for (std::size_t i = 0; i < sectionCount(); ++i) {
            const std::uint64_t e = entryAt(i);
            out.push_back({i, get<std::uint32_t>(e + layout::kEntryType),
                           get<std::uint32_t>(e + layout::kEntryBrick),
                           get<std::uint32_t>(e + layout::kEntryField),
                           get<std::uint64_t>(e + layout::kEntryOffset),
                           get<std::uint64_t>(e + layout::kEntryPayloadSize),
                           get<std::uint64_t>(e + layout::kEntryCount)});
        }
        return out;
    }

    [[nodiscard]] Section find(SectionType type, std::uint32_t brick = kNoIndex,
                               std::uint32_t field = kNoIndex) const {
        for (const Section& s : sections())
            if (s.type == static_cast<std::uint32_t>(type) && s.brick == brick && s.field == field)
                return s;
        throw std::runtime_error("FileEditor: no such section");
    }

    // Word i of brick b's TSFSL array.
    [[nodiscard]] std::uint64_t wordAt(std::uint32_t brick, std::uint32_t i) const {
        return find(SectionType::Words, brick).offset + 4ull * i;
    }

    // Recomputes every section checksum (of the sections in range), the table's and the header's.
    // Recomputes every checksum for the bytes as they are. Safe on any bytes (the fuzz target
    // reseals mutated files with it): a table or section outside the file is left as it is.
    void rehash() {
        if (b_.size() < layout::kHeaderSize) return;
        const std::uint64_t t = tableOffset();
        const std::uint64_t n = sectionCount();
        if (t <= b_.size() && n <= (b_.size() - t) / layout::kEntrySize) {
            for (const Section& s : sections())
                if (s.offset <= b_.size() && s.size <= b_.size() - s.offset)
                    set<std::uint64_t>(entryAt(s.entry) + layout::kEntryHash,
                                       xxh64(b_.data() + s.offset, s.size));
            set<std::uint64_t>(layout::kTableHash, xxh64(b_.data() + t, n * layout::kEntrySize));
        }
        set<std::uint64_t>(layout::kHeaderHash, xxh64(b_.data(), layout::kHeaderHash));
    }

    // Adds a section (placed where the table was; the table moves behind it), then rehashes.
    void appendSection(std::uint32_t type, std::uint32_t brick, std::uint32_t field,
                       const std::vector<unsigned char>& payload, std::uint64_t count) {
        const std::uint64_t t = tableOffset();
        std::vector<unsigned char> table(b_.begin() + static_cast<std::ptrdiff_t>(t), b_.end());
        b_.resize(t);
        const std::uint64_t at = b_.size();
        b_.insert(b_.end(), payload.begin(), payload.end());
        while (b_.size() % kAlignment != 0)
            b_.push_back(0);
        const std::uint64_t newTable = b_.size();
        b_.insert(b_.end(), table.begin(), table.end());
        std::vector<unsigned char> e(layout::kEntrySize, 0);
        auto put = [&](std::size_t off, auto v) { std::memcpy(e.data() + off, &v, sizeof v); };
        put(layout::kEntryType, type);
        put(layout::kEntryBrick, brick);
        put(layout::kEntryField, field);
        put(layout::kEntryOffset, at);
        put(layout::kEntryPayloadSize, static_cast<std::uint64_t>(payload.size()));
        put(layout::kEntryCount, count);
        b_.insert(b_.end(), e.begin(), e.end());
        set<std::uint64_t>(layout::kTableOffset, newTable);
        set<std::uint32_t>(layout::kSectionCount, sectionCount() + 1);
        set<std::uint64_t>(layout::kFileSize, b_.size());
        rehash();
    }

private:
    std::vector<unsigned char> b_;
};

} // namespace tsfsl::format::testing
