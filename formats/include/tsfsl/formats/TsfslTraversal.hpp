// The operations the mesh traversal of the paper's Fig. 6 needs (§3.2, §4.3.1), on one brick's
// TSFSL array: enumerate the faces of a cell, step across a face to the neighbour, and read a
// face's geometry record. A cell is never named directly: it is one side of one of its faces.
//
// The brick must have passed validateBrick (readTsfsl does that for every brick): the walker
// trusts its links. The constructor, which scans the whole array, does check that the records
// fit and throws std::invalid_argument otherwise.
#pragma once

#include "tsfsl/formats/FaceCycle.hpp"
#include "tsfsl/formats/TsfslFormat.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace tsfsl::format {

class BrickWalker {
public:
    explicit BrickWalker(const Brick& brick); // keeps a reference: the brick must outlive it

    // The first face of the cell's sequence; cellInFront = true.
    [[nodiscard]] FaceSide firstFace(std::uint32_t cell) const;
    // The next face of the same cell on its cycle (Fig. 6 lines 13-22): along the sequence, from
    // the last face through the terminator, behind a face through its back link.
    [[nodiscard]] FaceSide next(FaceSide s) const;
    // The neighbour's side of the same face (Fig. 6 line 26), or nullopt when the back link is
    // outside the mesh or the brick.
    [[nodiscard]] std::optional<FaceSide> across(FaceSide s) const;
    // The back link field itself: a face header address, kLinkOutsideMesh or kLinkOutsideBrick.
    [[nodiscard]] std::uint32_t backLinkRaw(std::uint32_t face) const;
    // The local index of the cell on that side (walks to its sequence's cell word). Throws
    // std::invalid_argument for the back side of a face with an outside back link.
    [[nodiscard]] std::uint32_t cellOf(FaceSide s) const;
    // The cell's whole cycle, starting at `start` (out is cleared first).
    void facesOfCell(FaceSide start, std::vector<FaceSide>& out) const;

    // The polygon's vertices (brick-local indices), ordered so that the right-hand normal points
    // toward the cell in front; a fan's centroid is not among them.
    void faceVertices(std::uint32_t face, std::vector<std::uint32_t>& out) const;
    // The triangles the record stands for, oriented as the polygon: quad (v0,v1,v2),(v0,v2,v3);
    // fan (c,v_i,v_i+1); triangulated face: its explicit triangles.
    void triangles(std::uint32_t face, std::vector<std::array<std::uint32_t, 3>>& out) const;
    // The centroid vertex of a fan or triangulated face; nullopt for triangles and quads.
    [[nodiscard]] std::optional<std::uint32_t> centroid(std::uint32_t face) const;
    // The squared bounding-sphere radius about the centroid; -1 for triangles and quads (which
    // store none).
    [[nodiscard]] float radius2(std::uint32_t face) const;
    // The header's shape field: kShapeTriangulated, 3, 4, 5..kMaxShortFan, kShapeLongFan.
    [[nodiscard]] std::uint32_t shape(std::uint32_t face) const;
    // The word after the face's geometry record: the next face header, or the terminator.
    [[nodiscard]] std::uint32_t recordEnd(std::uint32_t face) const;

    // f(header address) for every face, in array order.
    template <class F> void forEachFace(F&& f) const {
        const std::uint32_t n = static_cast<std::uint32_t>(brick_->words.size());
        for (std::uint32_t pos = 0; pos < n; pos = nextHeader(brick_->words.data(), pos, bits16_))
            f(pos);
    }
    [[nodiscard]] std::size_t faceCount() const { return faceCount_; }
    [[nodiscard]] std::size_t cellCount() const { return first_.size(); }

private:
    [[nodiscard]] FaceRecord record(std::uint32_t face) const {
        return decodeRecord(brick_->words.data(), face, bits16_);
    }
    [[nodiscard]] std::uint32_t index(const FaceRecord& r, std::uint32_t i) const {
        return recordIndex(brick_->words.data(), r.stream, i, bits16_);
    }

    const Brick* brick_;
    bool bits16_;
    std::vector<std::uint32_t> first_; // per local cell: its first face's header address
    std::size_t faceCount_ = 0;
};

} // namespace tsfsl::format
