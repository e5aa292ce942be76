// Cell -> point averaging. The distinct points of each cell (sort + unique of its faces' vertex
// lists) are found in parallel; the sums are then accumulated in one serial pass over the cells,
// so the result is the same on any number of threads. The pass runs from the last cell to the
// first because VTK 9.1's vtkCellDataToPointData sums in that order: the results are then VTK's
// bit for bit (checked on a polyDualMesh case: tsfsl-convert --cell-to-point to .vtu against
// the filter on the same file).
#include "tsfsl/mesh/FieldInterpolation.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

namespace tsfsl {

namespace {

void checkMesh(const PolyMesh& mesh) {
    if (mesh.faceOffsets.size() != mesh.owner.size() + 1 || mesh.faceOffsets.front() != 0 ||
        mesh.faceOffsets.back() != static_cast<Offset>(mesh.faceVertices.size()))
        throw std::invalid_argument("cell to point: the face offsets disagree with the face list");
    const Label nPoints = mesh.nPoints();
    for (Label v : mesh.faceVertices)
        if (v < 0 || v >= nPoints)
            throw std::invalid_argument("cell to point: face vertex " + std::to_string(v) +
                                        " is out of range (" + std::to_string(nPoints) +
                                        " points)");
}

void checkField(const PolyMesh& mesh, const Field& f) {
    if (f.centring != FieldCentring::Cell)
        throw std::invalid_argument("cell to point: field " + f.name + " is not cell-centred");
    if (f.components < 1)
        throw std::invalid_argument("cell to point: field " + f.name + " has " +
                                    std::to_string(f.components) + " components");
    const auto expected =
        static_cast<std::size_t>(mesh.nCells) * static_cast<std::size_t>(f.components);
    if (f.values.size() != expected)
        throw std::invalid_argument("cell to point: field " + f.name + " has " +
                                    std::to_string(f.values.size()) + " values, expected " +
                                    std::to_string(f.components) + " x " +
                                    std::to_string(mesh.nCells) + " cells");
}

// The distinct points of each cell, CSR, each cell's in increasing order.
struct CellPoints {
    std::vector<Offset> offsets;
    std::vector<Label> points;
};

CellPoints buildCellPoints(const PolyMesh& mesh) {
    const CellFaces cf = buildCellFaces(mesh);
    const Label nCells = mesh.nCells;
    tbb::enumerable_thread_specific<std::vector<Label>> scratch;
    auto distinct = [&](Label c, std::vector<Label>& v) {
        v.clear();
        for (Label f : cf.of(c))
            for (Label p : mesh.face(f))
                v.push_back(p);
        std::sort(v.begin(), v.end());
        v.erase(std::unique(v.begin(), v.end()), v.end());
    };
    // Two passes (count, then fill) rather than one into faces' worth of room: the second sort
    // is cheaper than three times the memory.
    CellPoints out;
    out.offsets.assign(static_cast<std::size_t>(nCells) + 1, 0);
    tbb::parallel_for(tbb::blocked_range<Label>(0, nCells), [&](const auto& r) {
        std::vector<Label>& v = scratch.local();
        for (Label c = r.begin(); c != r.end(); ++c) {
            distinct(c, v);
            out.offsets[static_cast<std::size_t>(c) + 1] = static_cast<Offset>(v.size());
        }
    });
    for (std::size_t c = 0; c < static_cast<std::size_t>(nCells); ++c)
        out.offsets[c + 1] += out.offsets[c];
    out.points.resize(static_cast<std::size_t>(out.offsets.back()));
    tbb::parallel_for(tbb::blocked_range<Label>(0, nCells), [&](const auto& r) {
        std::vector<Label>& v = scratch.local();
        for (Label c = r.begin(); c != r.end(); ++c) {
            distinct(c, v);
            std::copy(v.begin(), v.end(),
                      out.points.begin() + out.offsets[static_cast<std::size_t>(c)]);
        }
    });
    return out;
}

} // namespace

std::vector<Field> cellToPointAverage(const PolyMesh& mesh,
                                      std::span<const Field* const> cellFields) {
    for (const Field* f : cellFields)
        checkField(mesh, *f);
    if (cellFields.empty()) return {};
    checkMesh(mesh);
    const auto nPoints = static_cast<std::size_t>(mesh.nPoints());
    const CellPoints cp = buildCellPoints(mesh);

    std::vector<Field> out;
    for (const Field* f : cellFields) {
        Field p;
        p.name = f->name;
        p.units = f->units;
        p.centring = FieldCentring::Point;
        p.components = f->components;
        p.values.assign(nPoints * static_cast<std::size_t>(f->components), 0.0);
        out.push_back(std::move(p));
    }
    std::vector<std::uint32_t> count(nPoints, 0);
    for (auto c = static_cast<std::size_t>(mesh.nCells); c-- > 0;)
        for (auto i = cp.offsets[c]; i < cp.offsets[c + 1]; ++i) {
            const auto p = static_cast<std::size_t>(cp.points[static_cast<std::size_t>(i)]);
            ++count[p];
            for (std::size_t k = 0; k < out.size(); ++k) {
                const auto nc = static_cast<std::size_t>(out[k].components);
                const double* src = cellFields[k]->values.data() + c * nc;
                double* dst = out[k].values.data() + p * nc;
                for (std::size_t j = 0; j < nc; ++j)
                    dst[j] += src[j];
            }
        }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nPoints), [&](const auto& r) {
        for (std::size_t p = r.begin(); p != r.end(); ++p) {
            if (count[p] == 0) continue; // stays 0
            for (Field& f : out) {
                const auto nc = static_cast<std::size_t>(f.components);
                for (std::size_t j = 0; j < nc; ++j)
                    f.values[p * nc + j] /= static_cast<double>(count[p]);
            }
        }
    });
    return out;
}

Field cellToPointAverage(const PolyMesh& mesh, const Field& cellField) {
    const Field* one[] = {&cellField};
    return std::move(cellToPointAverage(mesh, one).front());
}

} // namespace tsfsl
