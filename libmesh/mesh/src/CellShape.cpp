#include "tsfsl/mesh/CellShape.hpp"

#include <cstddef>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_reduce.h>

namespace tsfsl {

namespace {

// The largest model (hex, wedge) has 6 faces of at most 4 vertices: 24 face-vertex references.
constexpr int kMaxModelFaces = 6;
constexpr int kMaxRefs = 24;

template <typename T> void insertionSort(T* a, int n) {
    for (int i = 1; i < n; ++i) {
        const T x = a[i];
        int j = i - 1;
        for (; j >= 0 && x < a[j]; --j)
            a[j + 1] = a[j];
        a[j + 1] = x;
    }
}

// The shape a (triangles, quads) count could be, with the number of distinct vertices it needs.
struct Model {
    CellShape shape = CellShape::Polyhedron;
    int vertices = 0;
};

constexpr Model modelFor(int nTri, int nQuad) {
    if (nTri == 0 && nQuad == 6) return {CellShape::Hexahedron, 8};
    if (nTri == 2 && nQuad == 4) return {CellShape::Wedge, 7};
    if (nTri == 2 && nQuad == 3) return {CellShape::Prism, 6};
    if (nTri == 4 && nQuad == 1) return {CellShape::Pyramid, 5};
    if (nTri == 2 && nQuad == 2) return {CellShape::TetWedge, 5};
    if (nTri == 4 && nQuad == 0) return {CellShape::Tetrahedron, 4};
    return {};
}

} // namespace

std::string_view cellShapeName(CellShape shape) {
    switch (shape) {
    case CellShape::Hexahedron:
        return "hexahedra";
    case CellShape::Prism:
        return "prisms";
    case CellShape::Wedge:
        return "wedges";
    case CellShape::Pyramid:
        return "pyramids";
    case CellShape::TetWedge:
        return "tet wedges";
    case CellShape::Tetrahedron:
        return "tetrahedra";
    case CellShape::Polyhedron:
        return "polyhedra";
    }
    return "polyhedra";
}

CellShape classifyCell(const PolyMesh& mesh, const CellFaces& cellFaces, Label cell) {
    const std::span<const Label> faces = cellFaces.of(cell);
    const int nFaces = static_cast<int>(faces.size());
    // Cheapest rejections first: most cells of a polyhedral mesh fail on the face count.
    if (nFaces < 4 || nFaces > kMaxModelFaces) return CellShape::Polyhedron;

    int nTri = 0, nQuad = 0;
    for (const Label f : faces) {
        const Label n = mesh.faceSize(f);
        if (n == 3)
            ++nTri;
        else if (n == 4)
            ++nQuad;
        else
            return CellShape::Polyhedron;
    }
    const Model model = modelFor(nTri, nQuad);
    if (model.shape == CellShape::Polyhedron) return CellShape::Polyhedron;

    // Distinct vertices and undirected edges, in fixed-size buffers (no allocation per cell).
    Label verts[kMaxRefs];
    std::uint64_t edges[kMaxRefs];
    int nRefs = 0;
    for (const Label f : faces) {
        const std::span<const Label> fv = mesh.face(f);
        const std::size_t n = fv.size();
        for (std::size_t i = 0; i < n; ++i) {
            const Label a = fv[i];
            const Label b = fv[i + 1 == n ? 0 : i + 1];
            const auto lo = static_cast<std::uint32_t>(a < b ? a : b);
            const auto hi = static_cast<std::uint32_t>(a < b ? b : a);
            verts[nRefs] = a;
            edges[nRefs] = (static_cast<std::uint64_t>(lo) << 32) | hi;
            ++nRefs;
        }
    }

    insertionSort(verts, nRefs);
    int nVerts = 0;
    for (int i = 0; i < nRefs; ++i)
        if (i == 0 || verts[i] != verts[i - 1]) ++nVerts;
    if (nVerts != model.vertices) return CellShape::Polyhedron;

    // Closed surface: every undirected edge is used by exactly two faces of the cell (a face
    // that names a vertex twice has a degenerate edge used once, so it fails here too).
    insertionSort(edges, nRefs);
    int nEdges = 0;
    for (int i = 0; i < nRefs;) {
        int j = i + 1;
        while (j < nRefs && edges[j] == edges[i])
            ++j;
        if (j - i != 2) return CellShape::Polyhedron;
        ++nEdges;
        i = j;
    }
    // Genus 0 (a closed surface with these counts is a sphere, not a torus or two pieces).
    if (nVerts - nEdges + nFaces != 2) return CellShape::Polyhedron;
    return model.shape;
}

std::array<std::int64_t, kCellShapeCount> countCellShapes(const PolyMesh& mesh,
                                                          const CellFaces& cellFaces) {
    using Counts = std::array<std::int64_t, kCellShapeCount>;
    return tbb::parallel_reduce(
        tbb::blocked_range<Label>(0, mesh.nCells, 4096), Counts{},
        [&](const tbb::blocked_range<Label>& r, Counts counts) {
            for (Label c = r.begin(); c != r.end(); ++c)
                ++counts[static_cast<std::size_t>(classifyCell(mesh, cellFaces, c))];
            return counts;
        },
        [](Counts a, const Counts& b) {
            for (std::size_t i = 0; i < a.size(); ++i)
                a[i] += b[i];
            return a;
        });
}

} // namespace tsfsl
