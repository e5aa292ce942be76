// What a face's record looks like, from its vertex count and triangulation (paper §3.3; the
// record layout is tsfsl/formats/FaceRecord.hpp). Shared by the size stage (CellSizes.cpp),
// which must count exactly the words and vertices the brick builder (BrickBuilder.cpp) writes.
#pragma once

#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/formats/FaceRecord.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <cstdint>

namespace tsfsl::detail {

// Faces stored as a fan about their centroid, which becomes one extra local vertex.
inline bool hasCentroid(FaceSplit s) {
    return s == FaceSplit::Fan || s == FaceSplit::Unresolved || s == FaceSplit::Triangulated;
}

// The record shape of a face of n vertices.
inline std::uint32_t recordShape(Label n, FaceSplit split) {
    switch (split) {
    case FaceSplit::Triangle:
        return 3;
    case FaceSplit::Quad:
    case FaceSplit::QuadRotated:
    case FaceSplit::BadQuad:
        return 4;
    case FaceSplit::Fan:
    case FaceSplit::Unresolved:
        return format::fanShape(static_cast<std::uint32_t>(n));
    case FaceSplit::Triangulated:
        return format::kShapeTriangulated;
    }
    return 0;
}

// The words of a face's header and record.
inline std::uint32_t recordWords(Label n, FaceSplit split, std::int64_t nTriangles, int indexBits) {
    return format::recordWords(recordShape(n, split), static_cast<std::uint32_t>(n),
                               static_cast<std::uint32_t>(nTriangles), indexBits == 16);
}

// Triangles of a face as the renderer splits it (for the equivalent tetrahedra count, §5.2).
inline std::int64_t subTriangles(Label n, FaceSplit split, std::int64_t nTriangles) {
    switch (split) {
    case FaceSplit::Triangle:
        return 1;
    case FaceSplit::Quad:
    case FaceSplit::QuadRotated:
    case FaceSplit::BadQuad:
        return 2;
    case FaceSplit::Triangulated:
        return nTriangles;
    default:
        return n;
    }
}

} // namespace tsfsl::detail
