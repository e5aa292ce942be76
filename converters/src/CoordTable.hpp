// Points matched by exact coordinates, for importers whose files write a shared point as the
// same values in several places (foamToVTK's patch blocks, a .tsfsl file's bricks). Keys are the
// coordinates' bit patterns (-0 taken as +0). Internal to converters/.
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace tsfsl::detail {

struct CoordKey {
    std::array<std::uint64_t, 3> bits{};
    bool operator==(const CoordKey&) const = default;
};

inline CoordKey keyOf(const Vec3& p) {
    return {{std::bit_cast<std::uint64_t>(p.x + 0.0), std::bit_cast<std::uint64_t>(p.y + 0.0),
             std::bit_cast<std::uint64_t>(p.z + 0.0)}};
}

inline std::uint64_t hashOf(const CoordKey& k) {
    std::uint64_t h = 0x9e3779b97f4a7c15ULL;
    for (std::uint64_t b : k.bits) {
        h ^= b + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
        h *= 0xff51afd7ed558ccdULL;
        h ^= h >> 33;
    }
    return h;
}

// Open-addressing set of coordinate keys, numbered in insertion order.
class CoordTable {
public:
    explicit CoordTable(std::size_t expected) {
        std::size_t n = 16;
        while (n < 2 * expected)
            n *= 2;
        slots_.assign(n, -1);
    }
    // Index of the key, inserting it if new.
    Label insert(const CoordKey& k) {
        for (std::size_t s = hashOf(k) & (slots_.size() - 1);; s = (s + 1) & (slots_.size() - 1)) {
            if (slots_[s] < 0) {
                slots_[s] = static_cast<Label>(keys_.size());
                keys_.push_back(k);
                return slots_[s];
            }
            if (keys_[static_cast<std::size_t>(slots_[s])] == k) return slots_[s];
        }
    }
    [[nodiscard]] Label find(const CoordKey& k) const {
        for (std::size_t s = hashOf(k) & (slots_.size() - 1);; s = (s + 1) & (slots_.size() - 1)) {
            if (slots_[s] < 0) return -1;
            if (keys_[static_cast<std::size_t>(slots_[s])] == k) return slots_[s];
        }
    }
    [[nodiscard]] std::size_t size() const { return keys_.size(); }

private:
    std::vector<Label> slots_;
    std::vector<CoordKey> keys_;
};

} // namespace tsfsl::detail
