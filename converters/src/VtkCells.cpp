// VTK's cell types and raw cell arrays (see VtkCells.hpp).
#include "VtkCells.hpp"

#include <initializer_list>
#include <vtkCellType.h>

namespace tsfsl::detail::vtk {

namespace {

constexpr LinearCellFaces makeShape(int nPoints,
                                    std::initializer_list<std::initializer_list<int>> fs) {
    LinearCellFaces s;
    s.nPoints = nPoints;
    for (const auto& f : fs) {
        int k = 0;
        for (int v : f)
            s.faces[static_cast<std::size_t>(s.nFaces)][static_cast<std::size_t>(k++)] =
                static_cast<std::int8_t>(v);
        s.faceSize[static_cast<std::size_t>(s.nFaces)] = static_cast<std::int8_t>(k);
        s.loopVertices += k;
        ++s.nFaces;
    }
    return s;
}

// (0,1,2) has its normal towards 3.
constexpr LinearCellFaces kTetra = makeShape(4, {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}});
// Voxel points run x fastest, then y, then z (not around the faces as a hexahedron's do).
constexpr LinearCellFaces kVoxel = makeShape(
    8, {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {1, 3, 7, 5}, {3, 2, 6, 7}, {2, 0, 4, 6}});
// (0,1,2,3) has its normal towards (4,5,6,7).
constexpr LinearCellFaces kHexahedron = makeShape(
    8, {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}});
// (0,1,2) has its normal away from (3,4,5).
constexpr LinearCellFaces kWedge =
    makeShape(6, {{0, 1, 2}, {3, 5, 4}, {0, 3, 4, 1}, {1, 4, 5, 2}, {2, 5, 3, 0}});
// (0,1,2,3) has its normal towards the apex 4.
constexpr LinearCellFaces kPyramid =
    makeShape(5, {{0, 3, 2, 1}, {0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}});
// Prisms as the hexahedron: bottom polygon with its normal towards the top one.
constexpr LinearCellFaces kPentagonalPrism = makeShape(10, {{0, 4, 3, 2, 1},
                                                            {5, 6, 7, 8, 9},
                                                            {0, 1, 6, 5},
                                                            {1, 2, 7, 6},
                                                            {2, 3, 8, 7},
                                                            {3, 4, 9, 8},
                                                            {4, 0, 5, 9}});
constexpr LinearCellFaces kHexagonalPrism = makeShape(12, {{0, 5, 4, 3, 2, 1},
                                                           {6, 7, 8, 9, 10, 11},
                                                           {0, 1, 7, 6},
                                                           {1, 2, 8, 7},
                                                           {2, 3, 9, 8},
                                                           {3, 4, 10, 9},
                                                           {4, 5, 11, 10},
                                                           {5, 0, 6, 11}});

} // namespace

std::string cellTypeName(int type) {
    switch (type) {
#define TSFSL_VTK_TYPE(t)                                                                          \
    case t:                                                                                        \
        return #t;
        TSFSL_VTK_TYPE(VTK_EMPTY_CELL)
        TSFSL_VTK_TYPE(VTK_VERTEX)
        TSFSL_VTK_TYPE(VTK_POLY_VERTEX)
        TSFSL_VTK_TYPE(VTK_LINE)
        TSFSL_VTK_TYPE(VTK_POLY_LINE)
        TSFSL_VTK_TYPE(VTK_TRIANGLE)
        TSFSL_VTK_TYPE(VTK_TRIANGLE_STRIP)
        TSFSL_VTK_TYPE(VTK_POLYGON)
        TSFSL_VTK_TYPE(VTK_PIXEL)
        TSFSL_VTK_TYPE(VTK_QUAD)
        TSFSL_VTK_TYPE(VTK_TETRA)
        TSFSL_VTK_TYPE(VTK_VOXEL)
        TSFSL_VTK_TYPE(VTK_HEXAHEDRON)
        TSFSL_VTK_TYPE(VTK_WEDGE)
        TSFSL_VTK_TYPE(VTK_PYRAMID)
        TSFSL_VTK_TYPE(VTK_PENTAGONAL_PRISM)
        TSFSL_VTK_TYPE(VTK_HEXAGONAL_PRISM)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_EDGE)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_TRIANGLE)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_QUAD)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_POLYGON)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_TETRA)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_HEXAHEDRON)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_WEDGE)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_PYRAMID)
        TSFSL_VTK_TYPE(VTK_BIQUADRATIC_QUAD)
        TSFSL_VTK_TYPE(VTK_TRIQUADRATIC_HEXAHEDRON)
        TSFSL_VTK_TYPE(VTK_TRIQUADRATIC_PYRAMID)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_LINEAR_QUAD)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_LINEAR_WEDGE)
        TSFSL_VTK_TYPE(VTK_BIQUADRATIC_QUADRATIC_WEDGE)
        TSFSL_VTK_TYPE(VTK_BIQUADRATIC_QUADRATIC_HEXAHEDRON)
        TSFSL_VTK_TYPE(VTK_BIQUADRATIC_TRIANGLE)
        TSFSL_VTK_TYPE(VTK_CUBIC_LINE)
        TSFSL_VTK_TYPE(VTK_CONVEX_POINT_SET)
        TSFSL_VTK_TYPE(VTK_POLYHEDRON)
        TSFSL_VTK_TYPE(VTK_PARAMETRIC_CURVE)
        TSFSL_VTK_TYPE(VTK_PARAMETRIC_SURFACE)
        TSFSL_VTK_TYPE(VTK_PARAMETRIC_TRI_SURFACE)
        TSFSL_VTK_TYPE(VTK_PARAMETRIC_QUAD_SURFACE)
        TSFSL_VTK_TYPE(VTK_PARAMETRIC_TETRA_REGION)
        TSFSL_VTK_TYPE(VTK_PARAMETRIC_HEX_REGION)
        TSFSL_VTK_TYPE(VTK_HIGHER_ORDER_EDGE)
        TSFSL_VTK_TYPE(VTK_HIGHER_ORDER_TRIANGLE)
        TSFSL_VTK_TYPE(VTK_HIGHER_ORDER_QUAD)
        TSFSL_VTK_TYPE(VTK_HIGHER_ORDER_POLYGON)
        TSFSL_VTK_TYPE(VTK_HIGHER_ORDER_TETRAHEDRON)
        TSFSL_VTK_TYPE(VTK_HIGHER_ORDER_WEDGE)
        TSFSL_VTK_TYPE(VTK_HIGHER_ORDER_PYRAMID)
        TSFSL_VTK_TYPE(VTK_HIGHER_ORDER_HEXAHEDRON)
        TSFSL_VTK_TYPE(VTK_LAGRANGE_CURVE)
        TSFSL_VTK_TYPE(VTK_LAGRANGE_TRIANGLE)
        TSFSL_VTK_TYPE(VTK_LAGRANGE_QUADRILATERAL)
        TSFSL_VTK_TYPE(VTK_LAGRANGE_TETRAHEDRON)
        TSFSL_VTK_TYPE(VTK_LAGRANGE_HEXAHEDRON)
        TSFSL_VTK_TYPE(VTK_LAGRANGE_WEDGE)
        TSFSL_VTK_TYPE(VTK_LAGRANGE_PYRAMID)
        TSFSL_VTK_TYPE(VTK_BEZIER_CURVE)
        TSFSL_VTK_TYPE(VTK_BEZIER_TRIANGLE)
        TSFSL_VTK_TYPE(VTK_BEZIER_QUADRILATERAL)
        TSFSL_VTK_TYPE(VTK_BEZIER_TETRAHEDRON)
        TSFSL_VTK_TYPE(VTK_BEZIER_HEXAHEDRON)
        TSFSL_VTK_TYPE(VTK_BEZIER_WEDGE)
        TSFSL_VTK_TYPE(VTK_BEZIER_PYRAMID)
#undef TSFSL_VTK_TYPE
    default:
        return "unknown cell type";
    }
}

std::string cellTypeLabel(int type) {
    return cellTypeName(type) + " (" + str(type) + ")";
}

const LinearCellFaces* shapeOf(int type) {
    switch (type) {
    case VTK_TETRA:
        return &kTetra;
    case VTK_VOXEL:
        return &kVoxel;
    case VTK_HEXAHEDRON:
        return &kHexahedron;
    case VTK_WEDGE:
        return &kWedge;
    case VTK_PYRAMID:
        return &kPyramid;
    case VTK_PENTAGONAL_PRISM:
        return &kPentagonalPrism;
    case VTK_HEXAGONAL_PRISM:
        return &kHexagonalPrism;
    default:
        return nullptr;
    }
}

bool is2dType(int type) {
    return type == VTK_TRIANGLE || type == VTK_QUAD || type == VTK_POLYGON || type == VTK_PIXEL;
}
bool isLowerDimType(int type) {
    return is2dType(type) || type == VTK_VERTEX || type == VTK_POLY_VERTEX || type == VTK_LINE ||
           type == VTK_POLY_LINE || type == VTK_TRIANGLE_STRIP;
}

} // namespace tsfsl::detail::vtk
