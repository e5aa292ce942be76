// Test support: the smallest Fluent mesh, one tetrahedron in ASCII (a fluid zone, a wall of four
// faces), with every section the reader needs: the node, face and cell declarations, then the
// nodes, the cell zone and the faces. The Fluent fuzz target's seed and the huge-count tests'
// base file. Header-only.
#pragma once

namespace tsfsl::test {

inline constexpr const char* kFluentTetrahedron = R"((0 "one tetrahedron")
(2 3)
(10 (0 1 4 0 3))
(12 (0 1 1 0))
(13 (0 1 4 0))
(10 (1 1 4 1 3)
(
0 0 0
1 0 0
0 1 0
0 0 1
))
(12 (2 1 1 1 2))
(13 (3 1 4 3 0)
(
3 1 3 2 1 0
3 1 2 4 1 0
3 1 4 3 1 0
3 2 3 4 1 0
))
(45 (2 fluid fluid)())
(45 (3 wall wall)())
)";

} // namespace tsfsl::test
