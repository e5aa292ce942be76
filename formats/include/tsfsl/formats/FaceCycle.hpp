// One step along a cell's face cycle (formats/tsfsl-format.md, "Faces, sides and cycles"; paper
// §3.2.1 and Fig. 6 lines 13-22): the one rule that BrickWalker::next and the renderer's walk
// follow. Trusted: the brick must have passed validateBrick. Plain 32-bit word operations, like
// FaceRecord.hpp, for a GLSL copy.
#pragma once

#include "tsfsl/formats/FaceRecord.hpp"

#include <cstdint>

namespace tsfsl::format {

// One side of a face: the face's header address, and whether the cell meant is the one in front
// of the face (whose sequence holds it) or the one behind.
struct FaceSide {
    std::uint32_t face = 0;
    bool cellInFront = true;
    friend bool operator==(const FaceSide&, const FaceSide&) = default;
};

// The next face of the same cell: in front of a face, the next face of its sequence (stored right
// after its record) or, after the last face, the terminator's link and flag; behind a face, its
// back link and flag. Behind a face whose back link is outside (no cell there), the result's face
// is that outside value, which is no face (callers that may get there check isOutside first).
// This form steps a side held as two scalars, in place: the renderer's walk uses it because GCC
// keeps a FaceSide value in one 64-bit register and packs and unpacks its flag on every step.
constexpr void stepOnCycle(const std::uint32_t* w, std::uint32_t& face, bool& cellInFront,
                           bool bits16) {
    std::uint32_t link = face; // behind a face: its header holds the back link and flag
    if (cellInFront) {
        const std::uint32_t end = recordEnd(w, face, bits16);
        if (!isLast(w[face])) {
            face = end;
            return;
        }
        link = end; // the terminator
    }
    face = linkOf(w[link]);
    cellInFront = flagOf(w[link]);
}
// The same step on a FaceSide.
[[nodiscard]] constexpr FaceSide nextOnCycle(const std::uint32_t* w, FaceSide s, bool bits16) {
    stepOnCycle(w, s.face, s.cellInFront, bits16);
    return s;
}

} // namespace tsfsl::format
