#include "tsfsl/tetra/TetgenCells.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <algorithm>
#include <string>
#include <tetgen.h>
#include <unordered_map>
#include <vector>

namespace tsfsl {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

// One cell's boundary triangles (oriented out of the cell) as TetGen's input, the local point ids
// mapped back to the TetMesh's.
void tetrahedralizeCell(const std::vector<std::array<Label, 3>>& triangles, Label cell,
                        TetMesh& tets) {
    std::unordered_map<Label, int> local;
    std::vector<Label> global;
    for (const auto& t : triangles)
        for (const Label v : t)
            if (local.emplace(v, int(global.size())).second) global.push_back(v);
    tetgenio in, out;
    in.firstnumber = 0;
    in.numberofpoints = int(global.size());
    in.pointlist = new REAL[3 * global.size()];
    for (std::size_t i = 0; i < global.size(); ++i) {
        const Vec3& p = tets.points[std::size_t(global[i])];
        in.pointlist[3 * i] = p.x, in.pointlist[3 * i + 1] = p.y, in.pointlist[3 * i + 2] = p.z;
    }
    in.numberoffacets = int(triangles.size());
    in.facetlist = new tetgenio::facet[triangles.size()];
    for (std::size_t i = 0; i < triangles.size(); ++i) {
        tetgenio::facet& f = in.facetlist[i];
        tetgenio::init(&f);
        f.numberofpolygons = 1;
        f.polygonlist = new tetgenio::polygon[1];
        tetgenio::init(&f.polygonlist[0]);
        f.polygonlist[0].numberofvertices = 3;
        f.polygonlist[0].vertexlist = new int[3];
        for (int k = 0; k < 3; ++k)
            f.polygonlist[0].vertexlist[k] = local.at(triangles[i][std::size_t(k)]);
    }
    char switches[] = "pYQ";
    try {
        tetrahedralize(switches, &in, &out);
    } catch (...) { // (TetGen's library build throws its exit code)
        throw TetrahedralizationError(
            cell, "TetGen could not tetrahedralise cell " + std::to_string(cell) + " (" +
                      std::to_string(triangles.size()) + " boundary triangles)");
    }
    if (out.numberofpoints < in.numberofpoints || out.numberofcorners != 4)
        throw TetrahedralizationError(cell, "TetGen changed the boundary of cell " +
                                                std::to_string(cell));
    // TetGen keeps the input points first ("Y": none added on the boundary); the rest are inside.
    for (int i = in.numberofpoints; i < out.numberofpoints; ++i) {
        global.push_back(Label(tets.points.size()));
        tets.points.push_back(
            {out.pointlist[3 * i], out.pointlist[3 * i + 1], out.pointlist[3 * i + 2]});
    }
    for (int t = 0; t < out.numberoftetrahedra; ++t) {
        std::array<Label, 4> tet{};
        for (int k = 0; k < 4; ++k)
            tet[std::size_t(k)] = global[std::size_t(out.tetrahedronlist[4 * t + k])];
        const auto at = [&](Label v) {
            const Vec3& p = tets.points[std::size_t(v)];
            return Kernel::Point_3(p.x, p.y, p.z);
        };
        // orient it positively (exactly), whatever TetGen's convention
        if (CGAL::orientation(at(tet[0]), at(tet[1]), at(tet[2]), at(tet[3])) == CGAL::NEGATIVE)
            std::swap(tet[1], tet[2]);
        tets.tets.push_back(tet);
        tets.tetCell.push_back(cell);
    }
}

} // namespace

void retetrahedralizeCells(const PolyMesh& mesh, const FaceTriangulation& triangulation,
                           std::span<const Label> fanCentroid, std::span<const Label> cells,
                           TetMesh& tets) {
    if (cells.empty()) return;
    const auto listed = [&](Label c) { return std::binary_search(cells.begin(), cells.end(), c); };
    std::size_t kept = 0;
    for (std::size_t i = 0; i < tets.tets.size(); ++i)
        if (!listed(tets.tetCell[i]))
            tets.tets[kept] = tets.tets[i], tets.tetCell[kept] = tets.tetCell[i], ++kept;
    tets.tets.resize(kept);
    tets.tetCell.resize(kept);

    const CellFaces cellFaces = buildCellFaces(mesh);
    std::vector<std::array<Label, 3>> triangles, faceTriangles;
    for (const Label c : cells) {
        triangles.clear();
        for (const Label f : cellFaces.of(c)) {
            faceTriangles.clear();
            appendFaceTriangles(mesh, triangulation, f, fanCentroid[std::size_t(f)], faceTriangles);
            const bool owned = mesh.owner[std::size_t(f)] == c;
            for (std::array<Label, 3> t : faceTriangles) {
                if (!owned) std::swap(t[1], t[2]); // out of this cell
                triangles.push_back(t);
            }
        }
        tetrahedralizeCell(triangles, c, tets);
    }
}

} // namespace tsfsl
