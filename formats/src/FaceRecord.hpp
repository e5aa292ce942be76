// Decoding the geometry record after a face header (TsfslFormat.hpp, "face geometry records"):
// where its index stream starts, how long it is, where the record ends. Shared by the validator,
// which checks every record with it, and the walker. Internal to formats/.
#pragma once

#include "tsfsl/format/TsfslFormat.hpp"

#include <cstdint>

namespace tsfsl::format::detail {

struct FaceRecord {
    std::uint32_t shape = 0;
    std::uint32_t nPolygon = 0;   // polygon vertices
    std::uint32_t nTriangles = 0; // explicit triangles (kShapeTriangulated), else 0
    bool hasCentroid = false;     // fans and triangulated faces: index 0 is c, r2 is stored
    std::uint32_t r2Word = 0;     // address of r2 (hasCentroid)
    std::uint32_t streamWord = 0; // address of the index stream's first word
    std::uint32_t nIndices = 0;   // stream length: centroid + polygon + 3 * triangles
    std::uint32_t end = 0;        // the word after the record
};

enum class RecordStatus { Ok, BadShape, Truncated, BadCount };

// The record of the face whose header is w[h], h < n. Checks only that it is a record shape,
// that its counts are sensible and that it fits in w[0, n).
[[nodiscard]] inline RecordStatus decodeRecord(const std::uint32_t* w, std::uint32_t n,
                                               std::uint32_t h, bool bits16, FaceRecord& r) {
    const std::uint32_t shape = shapeOf(w[h]);
    r = FaceRecord{};
    r.shape = shape;
    std::uint64_t pre = 0;  // words between the header and the index stream
    std::uint64_t nIdx = 0; // indices in the stream
    if (shape == 3 || shape == 4) {
        r.nPolygon = shape;
        nIdx = shape;
    } else if (shape >= 5 && shape <= kMaxShortFan) {
        r.nPolygon = shape;
        pre = 1;
        nIdx = 1 + static_cast<std::uint64_t>(shape);
        r.hasCentroid = true;
    } else if (shape == kShapeLongFan || shape == kShapeTriangulated) {
        if (static_cast<std::uint64_t>(h) + 1 >= n) return RecordStatus::Truncated;
        const std::uint32_t count = w[h + 1];
        if (shape == kShapeLongFan) {
            r.nPolygon = count;
            if (count <= kMaxShortFan) return RecordStatus::BadCount;
        } else {
            r.nPolygon = count & 0xFFFFu;
            r.nTriangles = count >> 16;
            if (r.nPolygon < 3 || r.nTriangles < 1) return RecordStatus::BadCount;
        }
        pre = 2;
        nIdx = 1 + static_cast<std::uint64_t>(r.nPolygon) +
               3 * static_cast<std::uint64_t>(r.nTriangles);
        r.hasCentroid = true;
    } else {
        return RecordStatus::BadShape;
    }
    const std::uint64_t streamWords = bits16 ? (nIdx + 1) / 2 : nIdx;
    const std::uint64_t end = static_cast<std::uint64_t>(h) + 1 + pre + streamWords;
    if (end > n) return RecordStatus::Truncated;
    r.r2Word = static_cast<std::uint32_t>(h + pre);
    r.streamWord = static_cast<std::uint32_t>(h + 1 + pre);
    r.nIndices = static_cast<std::uint32_t>(nIdx);
    r.end = static_cast<std::uint32_t>(end);
    return RecordStatus::Ok;
}

// Index i of a record's stream (16-bit: two per word, the first in the low half).
[[nodiscard]] inline std::uint32_t recordIndex(const std::uint32_t* w, std::uint32_t streamWord,
                                               std::uint32_t i, bool bits16) {
    return bits16 ? (w[streamWord + i / 2] >> ((i & 1u) * 16)) & 0xFFFFu : w[streamWord + i];
}

// The word that holds index i of the stream.
[[nodiscard]] inline std::uint32_t recordIndexWord(std::uint32_t streamWord, std::uint32_t i,
                                                   bool bits16) {
    return streamWord + (bits16 ? i / 2 : i);
}

} // namespace tsfsl::format::detail
