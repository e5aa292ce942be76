// The walker follows the paper's Fig. 6 to the letter: in front of a face, continue along the
// sequence (the next record) or, after the last face, through the terminator; behind a face,
// through its back link. The only precomputation is the first face of each cell (one scan).
#include "tsfsl/formats/TsfslTraversal.hpp"

#include <algorithm>
#include <bit>
#include <stdexcept>
#include <string>

namespace tsfsl::format {

BrickWalker::BrickWalker(const Brick& brick) : brick_(&brick), bits16_(brick.indexBits == 16) {
    const auto& w = brick.words;
    const auto n = static_cast<std::uint32_t>(w.size());
    if (w.size() > kMaxBrickWords) throw std::invalid_argument("BrickWalker: too many words");
    first_.reserve(std::min<std::size_t>(brick.nCells, w.size()));
    bool startOfSequence = true;
    for (std::uint32_t pos = 0; pos < n;) {
        FaceRecord r;
        if (decodeRecordChecked(w.data(), n, pos, bits16_, r) != RecordStatus::Ok)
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
    return record(face).end;
}

FaceSide BrickWalker::firstFace(std::uint32_t cell) const {
    return {first_.at(cell), true};
}

FaceSide BrickWalker::next(FaceSide s) const {
    if (!s.cellInFront && isOutside(linkOf(brick_->words[s.face])))
        throw std::invalid_argument("BrickWalker::next: no cell behind the face at word " +
                                    std::to_string(s.face));
    return nextOnCycle(brick_->words.data(), s, bits16_);
}

std::optional<FaceSide> BrickWalker::across(FaceSide s) const {
    if (!s.cellInFront) return FaceSide{s.face, true}; // the cell in front is always here
    const std::uint32_t link = backLinkRaw(s.face);
    if (isOutside(link)) return std::nullopt;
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
    return sequenceCell(w, pos, bits16_);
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

void BrickWalker::faceVertices(std::uint32_t face, std::vector<std::uint32_t>& out) const {
    const FaceRecord r = record(face);
    const std::uint32_t first = hasCentroid(r.shape) ? 1 : 0; // the polygon follows the centroid
    out.resize(r.nPolygon);
    for (std::uint32_t k = 0; k < r.nPolygon; ++k)
        out[k] = index(r, first + k);
}

void BrickWalker::triangles(std::uint32_t face,
                            std::vector<std::array<std::uint32_t, 3>>& out) const {
    const FaceRecord r = record(face);
    out.clear();
    if (r.shape == 3) {
        out.push_back({index(r, 0), index(r, 1), index(r, 2)});
    } else if (r.shape == 4) { // paper §4.3.2: quads split on the fly
        out.push_back({index(r, 0), index(r, 1), index(r, 2)});
        out.push_back({index(r, 0), index(r, 2), index(r, 3)});
    } else if (r.shape == kShapeTriangulated) {
        const std::uint32_t t0 = 1 + r.nPolygon;
        for (std::uint32_t t = 0; t < r.nTriangles; ++t)
            out.push_back(
                {index(r, t0 + 3 * t), index(r, t0 + 3 * t + 1), index(r, t0 + 3 * t + 2)});
    } else { // paper §4.3.2: the fan about the centroid
        const std::uint32_t c = index(r, 0);
        for (std::uint32_t k = 0; k < r.nPolygon; ++k)
            out.push_back({c, index(r, 1 + k), index(r, 1 + (k + 1) % r.nPolygon)});
    }
}

std::optional<std::uint32_t> BrickWalker::centroid(std::uint32_t face) const {
    const FaceRecord r = record(face);
    if (!hasCentroid(r.shape)) return std::nullopt;
    return index(r, 0);
}

float BrickWalker::radius2(std::uint32_t face) const {
    const FaceRecord r = record(face);
    if (!hasCentroid(r.shape)) return -1.0f;
    return std::bit_cast<float>(brick_->words[r.r2Word]);
}

std::uint32_t BrickWalker::shape(std::uint32_t face) const {
    return shapeOf(brick_->words[face]);
}

} // namespace tsfsl::format
