// The walker follows the paper's Fig. 6 to the letter: in front of a face, continue along the
// sequence (the next record) or, after the last face, through the terminator; behind a face,
// through its back link. The only precomputation is the first face of each cell (one scan).
#include "tsfsl/format/TsfslTraversal.hpp"

#include "FaceRecord.hpp"

#include <algorithm>
#include <bit>
#include <stdexcept>
#include <string>

namespace tsfsl::format {

using detail::decodeRecord;
using detail::FaceRecord;
using detail::RecordStatus;

BrickWalker::BrickWalker(const Brick& brick) : brick_(&brick), bits16_(brick.indexBits == 16) {
    const auto& w = brick.words;
    const auto n = static_cast<std::uint32_t>(w.size());
    if (w.size() > kMaxBrickWords) throw std::invalid_argument("BrickWalker: too many words");
    first_.reserve(std::min<std::size_t>(brick.nCells, w.size()));
    bool startOfSequence = true;
    for (std::uint32_t pos = 0; pos < n;) {
        FaceRecord r;
        if (decodeRecord(w.data(), n, pos, bits16_, r) != RecordStatus::Ok)
            throw std::invalid_argument("BrickWalker: malformed face record at word " +
                                        std::to_string(pos) + " (validate the brick first)");
        if (startOfSequence) first_.push_back(pos);
        ++faceCount_;
        startOfSequence = isLast(w[pos]);
        pos = r.end + (startOfSequence ? 2 : 0);
        if (pos > n || (pos == n && !startOfSequence))
            throw std::invalid_argument("BrickWalker: the array ends inside a sequence");
    }
}

std::uint32_t BrickWalker::recordEnd(std::uint32_t face) const {
    const std::uint32_t* w = brick_->words.data();
    const std::uint32_t shape = shapeOf(w[face]);
    auto streamWords = [&](std::uint32_t nIndices) {
        return bits16_ ? (nIndices + 1) / 2 : nIndices;
    };
    switch (shape) {
    case 3:
        return face + 1 + (bits16_ ? 2 : 3);
    case 4:
        return face + 1 + (bits16_ ? 2 : 4);
    case kShapeLongFan:
        return face + 3 + streamWords(1 + w[face + 1]);
    case kShapeTriangulated: {
        const std::uint32_t nt = w[face + 1];
        return face + 3 + streamWords(1 + (nt & 0xFFFFu) + 3 * (nt >> 16));
    }
    default:
        return face + 2 + streamWords(1 + shape); // short fan
    }
}

FaceSide BrickWalker::firstFace(std::uint32_t cell) const {
    return {first_.at(cell), true};
}

FaceSide BrickWalker::next(FaceSide s) const {
    const std::uint32_t* w = brick_->words.data();
    const std::uint32_t header = w[s.face];
    if (s.cellInFront) { // Fig. 6 lines 13-18
        const std::uint32_t end = recordEnd(s.face);
        if (!isLast(header)) return {end, true};
        return {linkOf(w[end]), flagOf(w[end])};
    }
    const std::uint32_t link = linkOf(header); // lines 19-21
    if (link == kLinkOutsideMesh || link == kLinkOutsideBrick)
        throw std::invalid_argument("BrickWalker::next: no cell behind the face at word " +
                                    std::to_string(s.face));
    return {link, flagOf(header)};
}

std::optional<FaceSide> BrickWalker::across(FaceSide s) const {
    if (!s.cellInFront) return FaceSide{s.face, true}; // the cell in front is always here
    const std::uint32_t link = backLinkRaw(s.face);
    if (link == kLinkOutsideMesh || link == kLinkOutsideBrick) return std::nullopt;
    return FaceSide{s.face, false};
}

std::uint32_t BrickWalker::backLinkRaw(std::uint32_t face) const {
    return linkOf(brick_->words[face]);
}

std::uint32_t BrickWalker::cellOf(FaceSide s) const {
    const std::uint32_t* w = brick_->words.data();
    // Behind a face, the back links lead (Fig. 6 lines 19-21) to the cell's first face, the only
    // link with the flag set on a cycle's back-side part.
    for (std::size_t steps = 0; !s.cellInFront; ++steps) {
        if (steps > faceCount_) throw std::invalid_argument("BrickWalker::cellOf: no cycle");
        s = next(s);
    }
    std::uint32_t pos = s.face;
    for (std::size_t steps = 0; !isLast(w[pos]); ++steps) {
        if (steps > faceCount_) throw std::invalid_argument("BrickWalker::cellOf: no terminator");
        pos = recordEnd(pos);
    }
    return w[recordEnd(pos) + 1];
}

void BrickWalker::facesOfCell(FaceSide start, std::vector<FaceSide>& out) const {
    out.clear();
    FaceSide s = start;
    do {
        out.push_back(s);
        if (out.size() > 2 * faceCount_)
            throw std::invalid_argument("BrickWalker::facesOfCell: the cycle does not close");
        s = next(s);
    } while (!(s == start));
}

std::uint32_t BrickWalker::index(std::uint32_t streamWord, std::uint32_t i) const {
    return detail::recordIndex(brick_->words.data(), streamWord, i, bits16_);
}

namespace {

// Where a face's polygon starts in its stream, and its size, without bounds checks (the brick is
// validated): tri/quad at 0, otherwise after the centroid.
struct Polygon {
    std::uint32_t stream, first, n, nTriangles;
    bool centroid;
};

Polygon polygonOf(const std::uint32_t* w, std::uint32_t face) {
    const std::uint32_t shape = shapeOf(w[face]);
    switch (shape) {
    case 3:
    case 4:
        return {face + 1, 0, shape, 0, false};
    case kShapeLongFan:
        return {face + 3, 1, w[face + 1], 0, true};
    case kShapeTriangulated:
        return {face + 3, 1, w[face + 1] & 0xFFFFu, w[face + 1] >> 16, true};
    default:
        return {face + 2, 1, shape, 0, true};
    }
}

} // namespace

void BrickWalker::faceVertices(std::uint32_t face, std::vector<std::uint32_t>& out) const {
    const Polygon p = polygonOf(brick_->words.data(), face);
    out.resize(p.n);
    for (std::uint32_t k = 0; k < p.n; ++k)
        out[k] = index(p.stream, p.first + k);
}

void BrickWalker::triangles(std::uint32_t face,
                            std::vector<std::array<std::uint32_t, 3>>& out) const {
    const Polygon p = polygonOf(brick_->words.data(), face);
    out.clear();
    auto v = [&](std::uint32_t k) { return index(p.stream, p.first + k); };
    const std::uint32_t shape = shapeOf(brick_->words[face]);
    if (shape == 3) {
        out.push_back({v(0), v(1), v(2)});
    } else if (shape == 4) { // paper §4.3.2: quads split on the fly
        out.push_back({v(0), v(1), v(2)});
        out.push_back({v(0), v(2), v(3)});
    } else if (shape == kShapeTriangulated) {
        const std::uint32_t t0 = p.first + p.n;
        for (std::uint32_t t = 0; t < p.nTriangles; ++t)
            out.push_back({index(p.stream, t0 + 3 * t), index(p.stream, t0 + 3 * t + 1),
                           index(p.stream, t0 + 3 * t + 2)});
    } else { // paper §4.3.2: the fan about the centroid
        const std::uint32_t c = index(p.stream, 0);
        for (std::uint32_t k = 0; k < p.n; ++k)
            out.push_back({c, v(k), v((k + 1) % p.n)});
    }
}

std::optional<std::uint32_t> BrickWalker::centroid(std::uint32_t face) const {
    const Polygon p = polygonOf(brick_->words.data(), face);
    if (!p.centroid) return std::nullopt;
    return index(p.stream, 0);
}

float BrickWalker::radius2(std::uint32_t face) const {
    const Polygon p = polygonOf(brick_->words.data(), face);
    if (!p.centroid) return -1.0f;
    return std::bit_cast<float>(brick_->words[p.stream - 1]); // r2 is the word before the stream
}

std::uint32_t BrickWalker::shape(std::uint32_t face) const {
    return shapeOf(brick_->words[face]);
}

} // namespace tsfsl::format
