#include "tsfsl/tetra/TetFields.hpp"

#include "tsfsl/math/MeanValueCoordinates.hpp"

#include <algorithm>
#include <stdexcept>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <vector>

namespace tsfsl {

namespace {

// A cell's triangulated boundary as mean value coordinates take it: its distinct points and, per
// point, the position relative to the first (precision far from the origin), and its triangles
// (out of the cell) into them.
struct CellSurface {
    std::vector<Label> ids;
    std::vector<Vec3> positions;
    std::vector<std::array<std::uint32_t, 3>> triangles;
    std::vector<std::array<Label, 3>> faceTriangles;
    std::vector<double> weights;
};

void gatherSurface(const PolyMesh& mesh, const FaceTriangulation& triangulation,
                   std::span<const Label> fanCentroid, const TetMesh& tets,
                   const CellFaces& cellFaces, Label cell, CellSurface& s) {
    s.ids.clear(), s.positions.clear(), s.triangles.clear();
    const auto local = [&](Label v) {
        const auto at = std::find(s.ids.begin(), s.ids.end(), v);
        if (at != s.ids.end()) return std::uint32_t(at - s.ids.begin());
        s.ids.push_back(v);
        return std::uint32_t(s.ids.size() - 1);
    };
    for (const Label f : cellFaces.of(cell)) {
        s.faceTriangles.clear();
        appendFaceTriangles(mesh, triangulation, f, fanCentroid[std::size_t(f)], s.faceTriangles);
        const bool owned = mesh.owner[std::size_t(f)] == cell;
        for (const auto& t : s.faceTriangles)
            s.triangles.push_back(owned ? std::array{local(t[0]), local(t[1]), local(t[2])}
                                        : std::array{local(t[0]), local(t[2]), local(t[1])});
    }
    const Vec3 base = s.ids.empty() ? Vec3{} : tets.points[std::size_t(s.ids[0])];
    for (const Label v : s.ids)
        s.positions.push_back(tets.points[std::size_t(v)] - base);
    s.weights.resize(s.ids.size());
}

} // namespace

Field tetField(const PolyMesh& mesh, const FaceTriangulation& triangulation,
               std::span<const Label> fanCentroid, const TetMesh& tets, const Field& field) {
    const std::size_t nc = std::size_t(std::max(field.components, 0));
    const bool cellField = field.centring == FieldCentring::Cell;
    const std::size_t expected = nc * std::size_t(cellField ? mesh.nCells : mesh.nPoints());
    if (nc == 0 || field.values.size() != expected)
        throw std::invalid_argument("field " + field.name + " has " +
                                    std::to_string(field.values.size()) + " values, not " +
                                    std::to_string(expected));
    Field out;
    out.name = field.name;
    out.centring = field.centring;
    out.components = field.components;
    out.units = field.units;
    if (cellField) {
        out.values.resize(nc * tets.size());
        tbb::parallel_for(std::size_t(0), tets.size(), [&](std::size_t t) {
            const std::size_t c = std::size_t(tets.tetCell[t]);
            std::copy_n(field.values.begin() + std::ptrdiff_t(nc * c), nc,
                        out.values.begin() + std::ptrdiff_t(nc * t));
        });
        return out;
    }
    const std::size_t nSource = std::size_t(tets.nSourcePoints);
    out.values.resize(nc * tets.points.size());
    std::copy(field.values.begin(), field.values.end(), out.values.begin());
    // the face centroids first: the cells' boundaries hold them
    for (std::size_t i = 0; i < tets.added.size(); ++i) {
        const AddedPoint& a = tets.added[i];
        if (a.kind != AddedPointKind::FaceCentroid) continue;
        const auto face = mesh.face(a.of);
        for (std::size_t k = 0; k < nc; ++k) {
            double sum = 0;
            for (const Label p : face)
                sum += field.values[nc * std::size_t(p) + k];
            out.values[nc * (nSource + i) + k] =
                sum / double(std::max<std::size_t>(1, face.size()));
        }
    }
    const CellFaces cellFaces = buildCellFaces(mesh);
    tbb::enumerable_thread_specific<CellSurface> surfaces;
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, tets.added.size(), 256),
        [&](const tbb::blocked_range<std::size_t>& r) {
            CellSurface& s = surfaces.local();
            Label surfaceOf = -1;
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                const AddedPoint& a = tets.added[i];
                if (a.kind == AddedPointKind::FaceCentroid) continue;
                if (a.of != surfaceOf) {
                    gatherSurface(mesh, triangulation, fanCentroid, tets, cellFaces, a.of, s);
                    surfaceOf = a.of;
                }
                const Vec3 x = tets.points[nSource + i] - tets.points[std::size_t(s.ids[0])];
                if (!meanValueWeights(x, s.positions, s.triangles, s.weights))
                    std::fill(s.weights.begin(), s.weights.end(), 1.0 / double(s.ids.size()));
                for (std::size_t k = 0; k < nc; ++k) {
                    double v = 0;
                    for (std::size_t j = 0; j < s.ids.size(); ++j)
                        v += s.weights[j] * out.values[nc * std::size_t(s.ids[j]) + k];
                    out.values[nc * (nSource + i) + k] = v;
                }
            }
        });
    return out;
}

} // namespace tsfsl
