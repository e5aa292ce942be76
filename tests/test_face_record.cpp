// The face-record codec (formats/include/tsfsl/formats/FaceRecord.hpp, FaceCycle.hpp): encode ->
// decode round trips on generated records of every shape and both index widths, the extreme
// sizes the specification allows (formats/tsfsl-format.md, "Geometry records": long fans up to
// the brick's word limit, triangulated faces with 65535 vertices and triangles), the checked
// decoder's refusals, and agreement with the independent encoder
// tests/support/ReferenceBrickEncoder.hpp (the codec re-encodes the oracle's words exactly, and its
// cycle step walks the oracle's cycles).
#include "support/ReferenceBrickEncoder.hpp"
#include "tsfsl/formats/FaceCycle.hpp"
#include "tsfsl/formats/FaceRecord.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <gtest/gtest.h>
#include <random>
#include <vector>

using namespace tsfsl::format;
namespace oracle = tsfsl::format::testing;

namespace {

constexpr std::uint32_t kSentinel = 0xA5A5A5A5u; // fills the words around a record

struct Content {
    std::uint32_t shape = 3, nPolygon = 3, nTriangles = 0, r2Bits = 0;
    std::vector<std::uint32_t> indices; // the stream: [c] v0 .. v(n-1) [triangle corners]
};

Content randomContent(std::mt19937& rng, std::uint32_t shape, std::uint32_t nPolygon,
                      std::uint32_t nTriangles, bool bits16) {
    Content c{shape, nPolygon, nTriangles, 0, {}};
    c.r2Bits = std::bit_cast<std::uint32_t>(std::uniform_real_distribution<float>(0, 10)(rng));
    const std::uint32_t top = bits16 ? 0xFFFFu : 0xFFFFFFFFu;
    std::uniform_int_distribution<std::uint32_t> index(0, top);
    c.indices.resize(indexCount(shape, nPolygon, nTriangles));
    for (auto& i : c.indices)
        i = index(rng);
    if (!c.indices.empty()) c.indices.back() = top; // the largest index, where padding goes
    return c;
}

// Encodes c at word `at` of a sentinel-filled array and checks every decoder on the result.
void roundTrip(const Content& c, bool bits16, std::uint32_t at, std::uint32_t backLink,
               bool backFlag, bool last) {
    SCOPED_TRACE("shape " + std::to_string(c.shape) + ", n " + std::to_string(c.nPolygon) + ", t " +
                 std::to_string(c.nTriangles) + (bits16 ? ", 16-bit" : ", 32-bit"));
    const std::uint32_t words = recordWords(c.shape, c.nPolygon, c.nTriangles, bits16);
    std::vector<std::uint32_t> w(at + words + 3, kSentinel);
    const std::uint32_t header = makeHeader(backLink, backFlag, last, c.shape);
    const std::uint32_t end = encodeRecord(w.data(), at, header, c.nPolygon, c.nTriangles, c.r2Bits,
                                           c.indices.data(), bits16);
    ASSERT_EQ(end, at + words);
    for (std::uint32_t k = 0; k < w.size(); ++k)
        if (k < at || k >= end) {
            ASSERT_EQ(w[k], kSentinel) << "word " << k << " outside the record";
        }

    EXPECT_EQ(linkOf(w[at]), backLink);
    EXPECT_EQ(flagOf(w[at]), backFlag);
    EXPECT_EQ(isLast(w[at]), last);
    EXPECT_EQ(shapeOf(w[at]), c.shape);

    const FaceRecord r = decodeRecord(w.data(), at, bits16);
    EXPECT_EQ(r.shape, c.shape);
    EXPECT_EQ(r.nPolygon, c.nPolygon);
    EXPECT_EQ(r.nTriangles, c.nTriangles);
    EXPECT_EQ(r.nIndices, c.indices.size());
    EXPECT_EQ(r.end, end);
    EXPECT_EQ(recordEnd(w.data(), at, bits16), end);
    EXPECT_EQ(r.stream, at + 1 + wordsBeforeStream(c.shape));
    if (hasCentroid(c.shape)) {
        EXPECT_EQ(w[r.r2Word], c.r2Bits);
        EXPECT_EQ(r.r2Word + 1, r.stream);
    }
    for (std::uint32_t i = 0; i < c.indices.size(); ++i) {
        ASSERT_EQ(recordIndex(w.data(), r.stream, i, bits16), c.indices[i]) << "index " << i;
        ASSERT_LT(recordIndexWord(r.stream, i, bits16), end);
    }
    if (bits16 && c.indices.size() % 2 == 1) {
        EXPECT_EQ(w[end - 1] >> 16, kIndexPad);
    }

    // the checked decoder: the same record when it fits, Truncated when one word is missing
    FaceRecord checked;
    ASSERT_EQ(decodeRecordChecked(w.data(), end, at, bits16, checked), RecordStatus::Ok);
    EXPECT_EQ(checked.end, r.end);
    EXPECT_EQ(checked.stream, r.stream);
    EXPECT_EQ(checked.r2Word, r.r2Word);
    EXPECT_EQ(checked.nIndices, r.nIndices);
    EXPECT_EQ(decodeRecordChecked(w.data(), end - 1, at, bits16, checked), RecordStatus::Truncated);
}

TEST(FaceRecord, RoundTripsGeneratedRecordsOfEveryShape) {
    std::mt19937 rng(12);
    std::uniform_int_distribution<std::uint32_t> link(0, kMaxBrickWords - 1), small(0, 40);
    for (const bool bits16 : {true, false}) {
        for (int trial = 0; trial < 400; ++trial) {
            const std::uint32_t pick = trial % 5;
            std::uint32_t shape = 3, n = 3, t = 0;
            if (pick == 1) shape = n = 4;
            if (pick == 2) shape = n = 5 + trial % (kMaxShortFan - 4); // 5 .. 62
            if (pick == 3) shape = kShapeLongFan, n = kMaxShortFan + 1 + small(rng) * 7;
            if (pick == 4) shape = kShapeTriangulated, n = 3 + small(rng), t = 1 + small(rng);
            const bool outside = trial % 7 == 0;
            roundTrip(randomContent(rng, shape, n, t, bits16), bits16, small(rng),
                      outside ? (trial % 2 ? kLinkOutsideMesh : kLinkOutsideBrick) : link(rng),
                      !outside && trial % 3 == 0, trial % 4 == 0);
        }
    }
}

TEST(FaceRecord, RoundTripsTheExtremeSizesTheSpecificationAllows) {
    std::mt19937 rng(5);
    for (const bool bits16 : {true, false}) {
        roundTrip(randomContent(rng, 5, 5, 0, bits16), bits16, 0, 0, false, false);
        roundTrip(randomContent(rng, kMaxShortFan, kMaxShortFan, 0, bits16), bits16, 1, 0, true,
                  true);
        roundTrip(randomContent(rng, kShapeLongFan, kMaxShortFan + 1, 0, bits16), bits16, 2,
                  kLinkOutsideMesh, false, true);
        roundTrip(randomContent(rng, kShapeTriangulated, 3, 1, bits16), bits16, 0,
                  kLinkOutsideBrick, false, false);
        // n and t at the most a count word holds: the count word is all ones
        const Content big =
            randomContent(rng, kShapeTriangulated, kMaxTriangulated, kMaxTriangulated, bits16);
        roundTrip(big, bits16, 3, kMaxBrickWords - 1, true, false);
        EXPECT_EQ(makeCountWord(kShapeTriangulated, kMaxTriangulated, kMaxTriangulated),
                  0xFFFFFFFFu);
        // the longest long fan a brick can hold: its record is exactly kMaxBrickWords words
        // (header, count, r2, then the stream of c and n vertices)
        const std::uint32_t n = bits16 ? 2 * (kMaxBrickWords - 3) - 1 : kMaxBrickWords - 4;
        ASSERT_EQ(recordWords(kShapeLongFan, n, 0, bits16), kMaxBrickWords);
        ASSERT_GT(recordWords(kShapeLongFan, n + 1, 0, bits16), kMaxBrickWords);
        roundTrip(randomContent(rng, kShapeLongFan, n, 0, bits16), bits16, 0, 0, false, true);
    }
}

TEST(FaceRecord, CheckedDecoderRefusesWhatNoRecordCanBe) {
    FaceRecord r;
    const std::vector<std::uint32_t> shape1 = {makeHeader(0, false, true, 1), 0, 0, 0};
    EXPECT_EQ(decodeRecordChecked(shape1.data(), 4, 0, false, r), RecordStatus::BadShape);
    const std::vector<std::uint32_t> shape2 = {makeHeader(0, false, true, 2), 0, 0, 0};
    EXPECT_EQ(decodeRecordChecked(shape2.data(), 4, 0, true, r), RecordStatus::BadShape);

    std::vector<std::uint32_t> w(200, 0);
    w[0] = makeHeader(0, false, true, kShapeLongFan);
    w[1] = kMaxShortFan; // a fan this short has its own shape
    EXPECT_EQ(decodeRecordChecked(w.data(), 200, 0, false, r), RecordStatus::BadCount);
    EXPECT_EQ(r.nPolygon, kMaxShortFan);
    w[1] = 0xFFFFFFFFu; // would overflow 32-bit sums: refused as not fitting
    EXPECT_EQ(decodeRecordChecked(w.data(), 200, 0, true, r), RecordStatus::Truncated);
    EXPECT_EQ(decodeRecordChecked(w.data(), 1, 0, true, r), RecordStatus::Truncated); // no count

    w[0] = makeHeader(0, false, true, kShapeTriangulated);
    w[1] = makeCountWord(kShapeTriangulated, 2, 1); // fewer than 3 vertices
    EXPECT_EQ(decodeRecordChecked(w.data(), 200, 0, false, r), RecordStatus::BadCount);
    w[1] = makeCountWord(kShapeTriangulated, 5, 0); // no triangle
    EXPECT_EQ(decodeRecordChecked(w.data(), 200, 0, false, r), RecordStatus::BadCount);
    EXPECT_EQ(r.nPolygon, 5u);
    EXPECT_EQ(r.nTriangles, 0u);
    w[1] = makeCountWord(kShapeTriangulated, 5, 1);
    EXPECT_EQ(decodeRecordChecked(w.data(), 200, 0, false, r), RecordStatus::Ok);
    EXPECT_EQ(r.end, 3 + 1 + 5 + 3u);
}

// A brick of the oracle with every record shape: cell 0 holds a triangle, a quad, short fans, a
// long fan and triangulated faces; cell 1 lies behind some of them.
oracle::BuiltBrick oracleBrick(unsigned indexBits, std::uint64_t seed) {
    std::vector<oracle::Point> pts;
    for (int i = 0; i < 100; ++i)
        pts.push_back({std::cos(0.0628 * i), std::sin(0.0628 * i), 0.01 * (i % 3)});
    auto ring = [](std::uint32_t first, std::uint32_t n) {
        std::vector<std::uint32_t> v;
        for (std::uint32_t i = 0; i < n; ++i)
            v.push_back(first + i);
        return v;
    };
    using oracle::FaceSpec;
    using oracle::Record;
    std::vector<oracle::CellSpec> cells(2);
    cells[0] = {FaceSpec{{0, 1, 2}, 1, Record::Auto, {}},
                FaceSpec{{3, 4, 5, 6}, oracle::kOutsideMesh, Record::Auto, {}},
                FaceSpec{ring(7, 5), 1, Record::Auto, {}},
                FaceSpec{ring(12, kMaxShortFan), oracle::kOutsideBrick, Record::Auto, {}},
                FaceSpec{ring(0, 99), 1, Record::Auto, {}},
                FaceSpec{ring(20, 6),
                         oracle::kOutsideMesh,
                         Record::Triangulated,
                         {{20, 22, 21}, {22, 24, 23}, {24, 20, 25}, {20, 24, 22}}},
                FaceSpec{ring(40, 3), oracle::kOutsideMesh, Record::Triangulated, {}}};
    cells[1] = {FaceSpec{{50, 51, 52}, oracle::kOutsideMesh, Record::Auto, {}},
                FaceSpec{{53, 54, 55, 56, 57}, 0, Record::Auto, {}}};
    oracle::BuildOptions o;
    o.indexBits = indexBits;
    o.backOrderSeed = seed;
    return oracle::buildBrick(pts, cells, o);
}

TEST(FaceRecord, AgreesWithTheIndependentEncoder) {
    for (const unsigned bits : {16u, 32u}) {
        for (const std::uint64_t seed : {0u, 3u}) {
            SCOPED_TRACE(std::to_string(bits) + "-bit, seed " + std::to_string(seed));
            const oracle::BuiltBrick built = oracleBrick(bits, seed);
            const Brick& b = built.brick;
            const std::uint32_t* w = b.words.data();
            const bool bits16 = bits == 16;
            const auto n = static_cast<std::uint32_t>(b.words.size());
            for (std::uint32_t c = 0; c < built.cells.size(); ++c) {
                const auto& seq = built.sequence[c];
                for (std::size_t k = 0; k < seq.size(); ++k) {
                    const oracle::FaceSpec& spec = built.cells[c][k];
                    const std::uint32_t face = seq[k];
                    FaceRecord r;
                    ASSERT_EQ(decodeRecordChecked(w, n, face, bits16, r), RecordStatus::Ok);
                    const FaceRecord t = decodeRecord(w, face, bits16);
                    EXPECT_EQ(t.end, r.end);
                    EXPECT_EQ(r.nPolygon, spec.vertices.size());
                    const bool last = k + 1 == seq.size();
                    EXPECT_EQ(isLast(w[face]), last);
                    // the record ends where the oracle put the next face or the terminator
                    if (last) {
                        EXPECT_EQ(sequenceCell(w, face, bits16), c);
                    } else {
                        EXPECT_EQ(r.end, seq[k + 1]);
                    }
                    EXPECT_EQ(nextHeader(w, face, bits16), last ? r.end + 2 : r.end);
                    const std::uint32_t first = hasCentroid(r.shape) ? 1 : 0;
                    for (std::uint32_t i = 0; i < r.nPolygon; ++i)
                        EXPECT_EQ(recordIndex(w, r.stream, first + i, bits16), spec.vertices[i]);
                    if (spec.record == oracle::Record::Triangulated && !spec.triangles.empty()) {
                        ASSERT_EQ(r.nTriangles, spec.triangles.size());
                        for (std::uint32_t i = 0; i < 3 * r.nTriangles; ++i)
                            EXPECT_EQ(recordIndex(w, r.stream, 1 + r.nPolygon + i, bits16),
                                      spec.triangles[i / 3][i % 3]);
                    }
                    // re-encoded from what was decoded: the oracle's words exactly
                    std::vector<std::uint32_t> indices(r.nIndices);
                    for (std::uint32_t i = 0; i < r.nIndices; ++i)
                        indices[i] = recordIndex(w, r.stream, i, bits16);
                    std::vector<std::uint32_t> again(r.end, kSentinel);
                    const std::uint32_t r2 = hasCentroid(r.shape) ? w[r.r2Word] : 0;
                    EXPECT_EQ(encodeRecord(again.data(), face, w[face], r.nPolygon, r.nTriangles,
                                           r2, indices.data(), bits16),
                              r.end);
                    for (std::uint32_t i = face; i < r.end; ++i)
                        EXPECT_EQ(again[i], w[i]) << "word " << i;
                }
            }
            // the cycle step walks the oracle's cycles and closes them
            for (std::uint32_t c = 0; c < built.cycle.size(); ++c) {
                const auto& cycle = built.cycle[c];
                FaceSide s = cycle[0];
                for (std::size_t k = 0; k < cycle.size(); ++k) {
                    ASSERT_EQ(s, cycle[k]) << "cell " << c << ", step " << k;
                    s = nextOnCycle(w, s, bits16);
                }
                EXPECT_EQ(s, cycle[0]) << "the cycle of cell " << c << " closes";
            }
            // outside links, as the oracle wrote them
            EXPECT_TRUE(isOutside(linkOf(w[built.sequence[0][1]])));
            EXPECT_TRUE(isOutside(linkOf(w[built.sequence[0][3]])));
            EXPECT_FALSE(isOutside(linkOf(w[built.sequence[0][0]])));
        }
    }
}

} // namespace
