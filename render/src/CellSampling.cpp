// Cell boundaries from the TSFSL links, and mean value interpolation over them (§4.3.3).
#include "tsfsl/render/CellSampling.hpp"

#include "tsfsl/math/MeanValueCoordinates.hpp"

#include <algorithm>
#include <cstddef>
#include <utility>

namespace tsfsl::render {

void gatherCellBoundary(const format::BrickWalker& walker, std::span<const double> positions,
                        format::FaceSide cell, CellBoundary& out) {
    walker.facesOfCell(cell, out.faces);
    out.triangles.clear();
    for (const format::FaceSide& side : out.faces) {
        walker.triangles(side.face, out.faceTriangles);
        for (std::array<std::uint32_t, 3> t : out.faceTriangles) {
            // a face's triangles point into the cell in front of it (tsfsl-format.md)
            if (side.cellInFront) std::swap(t[1], t[2]);
            out.triangles.push_back(t);
        }
    }

    // Distinct vertices, sorted: a cell has tens of them, each in several faces.
    out.vertices.clear();
    for (const auto& t : out.triangles)
        out.vertices.insert(out.vertices.end(), t.begin(), t.end());
    std::sort(out.vertices.begin(), out.vertices.end());
    out.vertices.erase(std::unique(out.vertices.begin(), out.vertices.end()), out.vertices.end());
    for (auto& t : out.triangles)
        for (std::uint32_t& v : t)
            v = static_cast<std::uint32_t>(
                std::lower_bound(out.vertices.begin(), out.vertices.end(), v) -
                out.vertices.begin());

    out.positions.resize(out.vertices.size());
    for (std::size_t i = 0; i < out.vertices.size(); ++i) {
        const std::size_t v = 3 * static_cast<std::size_t>(out.vertices[i]);
        out.positions[i] = {positions[v], positions[v + 1], positions[v + 2]};
    }
    out.weights.resize(out.vertices.size());
    out.surfaceReady = false;
}

CellBoundary& CellBoundaryCache::get(std::uint32_t brick, std::uint32_t cellIndex,
                                     const format::BrickWalker& walker,
                                     std::span<const double> positions) {
    if (slots_.empty()) slots_.resize(std::size_t(1) << kSlotBits);
    const std::uint32_t hash = (cellIndex * 0x9E3779B1u) ^ (brick * 0x85EBCA77u); // (Fibonacci)
    Slot& s = slots_[hash >> (32 - kSlotBits)];
    if (s.brick != brick || s.cell != cellIndex) {
        gatherCellBoundary(walker, positions, walker.firstFace(cellIndex), s.boundary);
        s.brick = brick, s.cell = cellIndex;
    }
    return s.boundary;
}

bool sampleMeanValue(CellBoundary& cell, std::span<const float> pointField, const Vec3& x,
                     double& value) {
    if (!cell.surfaceReady) {
        cell.surface.assign(cell.positions, cell.triangles);
        cell.surfaceReady = true;
    }
    cell.weights.resize(cell.vertices.size());
    if (!cell.surface.weights(x, cell.weights)) return false;
    double sum = 0;
    for (std::size_t i = 0; i < cell.vertices.size(); ++i)
        sum += cell.weights[i] * static_cast<double>(pointField[cell.vertices[i]]);
    value = sum;
    return true;
}

Vec3 cellGradient(const CellBoundary& cell, std::span<const float> pointField) {
    Vec3 sum;
    double sixVolume = 0;
    if (cell.positions.empty()) return {};
    const Vec3 o = cell.positions[0]; // (volumes relative to a corner: no cancellation)
    for (const auto& t : cell.triangles) {
        const Vec3 a = cell.positions[t[0]] - o, b = cell.positions[t[1]] - o,
                   c = cell.positions[t[2]] - o;
        const Vec3 areaTwice = cross(b - a, c - a); // outward
        const double mean = (double(pointField[cell.vertices[t[0]]]) +
                             pointField[cell.vertices[t[1]]] + pointField[cell.vertices[t[2]]]) /
                            3;
        sum += areaTwice * (0.5 * mean);
        sixVolume += dot(a, cross(b, c));
    }
    if (!(sixVolume > 0)) return {};
    return sum * (6 / sixVolume);
}

} // namespace tsfsl::render
