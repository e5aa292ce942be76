#include "tsfsl/tetra/Tetrahedralize.hpp"

#include "tsfsl/tetra/CentroidTetrahedralization.hpp"
#include "tsfsl/tetra/MinimalTetrahedralization.hpp"
#include "tsfsl/tetra/TetgenCells.hpp"

#include <algorithm>
#include <chrono>
#include <numeric>

namespace tsfsl {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Removes the added points no tet uses, keeping the order of the others.
void removeUnusedPoints(TetMesh& tm, std::vector<Label>& fanCentroid) {
    const std::size_t nSource = std::size_t(tm.nSourcePoints);
    std::vector<char> used(tm.points.size(), 0);
    std::fill(used.begin(), used.begin() + std::ptrdiff_t(nSource), 1);
    for (const auto& t : tm.tets)
        for (const Label v : t)
            used[std::size_t(v)] = 1;
    std::vector<Label> newId(tm.points.size(), -1);
    Label next = 0;
    for (std::size_t i = 0; i < tm.points.size(); ++i)
        if (used[i]) {
            newId[i] = next;
            tm.points[std::size_t(next)] = tm.points[i];
            if (i >= nSource) tm.added[std::size_t(next) - nSource] = tm.added[i - nSource];
            ++next;
        }
    if (std::size_t(next) == tm.points.size()) return;
    tm.points.resize(std::size_t(next));
    tm.added.resize(std::size_t(next) - nSource);
    for (auto& t : tm.tets)
        for (Label& v : t)
            v = newId[std::size_t(v)];
    for (Label& v : fanCentroid)
        if (v >= 0) v = newId[std::size_t(v)];
}

} // namespace

std::string_view tetSchemeName(TetScheme s) {
    switch (s) {
    case TetScheme::Centroid:
        return "centroid";
    case TetScheme::Minimal:
        return "minimal";
    case TetScheme::Tetgen:
        return "tetgen";
    }
    return "?";
}

std::optional<TetScheme> parseTetScheme(std::string_view name) {
    for (const TetScheme s : {TetScheme::Centroid, TetScheme::Minimal, TetScheme::Tetgen})
        if (tetSchemeName(s) == name) return s;
    return std::nullopt;
}

Tetrahedralization tetrahedralize(const PolyMesh& mesh, TetScheme scheme, bool check) {
    const auto t0 = std::chrono::steady_clock::now();
    Tetrahedralization out;
    const FaceTriangulation tsfsl = triangulateFaces(mesh);
    if (scheme == TetScheme::Minimal) {
        // The lowest-id split can make a cell's boundary intersect itself where the .tsfsl's
        // does not; such a cell's faces go back to the .tsfsl's split, and the scheme runs again
        // (its neighbours see those faces too), until no refused cell has a face left to change.
        const CellFaces cellFaces = buildCellFaces(mesh);
        std::vector<Label> keep;
        for (;;) {
            out = {};
            out.triangulation = minimalFaceTriangulation(mesh, tsfsl, keep);
            MinimalTets m = minimalTetrahedralization(mesh, out.triangulation);
            out.tets = std::move(m.tets);
            out.centredCells = std::move(m.centredCells);
            out.fanCentroid = fanCentroidIds(mesh, out.triangulation);
            out.refusedCells = retetrahedralizeCells(mesh, out.triangulation, out.fanCentroid,
                                                     m.badCells, out.tets);
            std::set_difference(m.badCells.begin(), m.badCells.end(), out.refusedCells.begin(),
                                out.refusedCells.end(), std::back_inserter(out.tetgenCells));
            const std::size_t before = keep.size();
            for (const Label c : out.refusedCells)
                for (const Label f : cellFaces.of(c))
                    keep.push_back(f);
            std::sort(keep.begin(), keep.end());
            keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
            if (keep.size() == before) break;
        }
    } else {
        out.triangulation = tsfsl;
        out.tets = centroidTetrahedralization(mesh, out.triangulation);
        out.fanCentroid = fanCentroidIds(mesh, out.triangulation);
        std::vector<Label> retry; // the cells for TetGen
        if (scheme == TetScheme::Centroid) {
            retry = cellsWithBadTets(out.tets);
        } else {
            retry.resize(std::size_t(mesh.nCells));
            std::iota(retry.begin(), retry.end(), Label(0));
        }
        out.refusedCells =
            retetrahedralizeCells(mesh, out.triangulation, out.fanCentroid, retry, out.tets);
        std::set_difference(retry.begin(), retry.end(), out.refusedCells.begin(),
                            out.refusedCells.end(), std::back_inserter(out.tetgenCells));
    }
    if (scheme == TetScheme::Tetgen && !out.refusedCells.empty()) {
        // a cell TetGen refused keeps its centroid tets, exact where they are all positive
        const std::vector<Label> bad = cellsWithBadTets(out.tets);
        std::vector<Label> still;
        std::set_intersection(out.refusedCells.begin(), out.refusedCells.end(), bad.begin(),
                              bad.end(), std::back_inserter(still));
        out.refusedCells = std::move(still);
    }
    removeUnusedPoints(out.tets, out.fanCentroid);
    if (!out.refusedCells.empty()) {
        const CellFaces cellFaces = buildCellFaces(mesh);
        for (const Label c : out.refusedCells)
            if (cellBoundaryIntersectsItself(mesh, out.triangulation, out.fanCentroid, out.tets,
                                             cellFaces, c))
                out.selfIntersectingCells.push_back(c);
    }
    out.seconds = secondsSince(t0);
    if (check) {
        const auto t1 = std::chrono::steady_clock::now();
        out.check = checkTetMesh(mesh, out.triangulation, out.tets, out.fanCentroid);
        out.checkSeconds = secondsSince(t1);
    }
    return out;
}

} // namespace tsfsl
