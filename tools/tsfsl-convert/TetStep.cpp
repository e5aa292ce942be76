#include "TetStep.hpp"

#include "PeakMemory.hpp"
#include "Stopwatch.hpp"
#include "tsfsl/tetra/TetPolyMesh.hpp"

#include <algorithm>
#include <chrono>
#include <fmt/core.h>

namespace tsfsl::tools {

namespace {

std::string firstCells(const std::vector<Label>& cells, std::size_t n = 10) {
    std::string s;
    for (std::size_t i = 0; i < cells.size() && i < n; ++i) {
        if (i > 0) s += ' ';
        s += std::to_string(cells[i]);
    }
    if (cells.size() > n) s += " ...";
    return s;
}

} // namespace

TetStepResult tetrahedralizeStep(const PolyMesh& mesh, TetScheme scheme, bool allowInexactCells) {
    const Tetrahedralization t = tetrahedralize(mesh, scheme);
    const TetMeshCheck& c = t.check;
    const std::string refused =
        t.refusedCells.empty()
            ? ""
            : fmt::format("{} cells have no tetrahedralisation with their faces split as they are "
                          "(TetGen refused them; {} of them have a triangulated boundary that "
                          "intersects itself, as in the cells checkMesh fails for \"face "
                          "pyramids\"): cell {}",
                          t.refusedCells.size(), t.selfIntersectingCells.size(),
                          firstCells(t.refusedCells));
    if (!refused.empty() && !allowInexactCells)
        throw std::invalid_argument(
            refused + "; --allow-inexact-cells writes them with their centroid tets, which "
                      "overlap (the report says by how much)");
    // Only the refused cells may have bad tets; nothing may fail to conform.
    const bool badOutsideRefused = !std::includes(t.refusedCells.begin(), t.refusedCells.end(),
                                                  c.badCells.begin(), c.badCells.end());
    if (badOutsideRefused || c.nonConformingTriangles > 0 || c.missingBoundaryTriangles > 0 ||
        c.extraBoundaryTriangles > 0 || !(c.volumeError() <= 1e-12))
        throw std::invalid_argument(fmt::format(
            "the {} tetrahedralisation failed its exact check: {} negative and {} flat tets "
            "(cells {}), {} non-conforming triangles, {} missing and {} extra boundary "
            "triangles, volume error {:.3g}",
            tetSchemeName(scheme), c.negativeTets, c.flatTets, firstCells(c.badCells),
            c.nonConformingTriangles, c.missingBoundaryTriangles, c.extraBoundaryTriangles,
            c.volumeError()));
    const auto t0 = std::chrono::steady_clock::now();
    TetStepResult r;
    r.tets = tetPolyMesh(mesh, t);
    const double meshSeconds = secondsSince(t0);
    const double peak = peakRssBytes();
    const std::size_t added = t.tets.points.size() - std::size_t(t.tets.nSourcePoints);
    r.report = {{"scheme", tetSchemeName(scheme)},
                {"cells", mesh.nCells},
                {"tets", t.tets.size()},
                {"points", t.tets.points.size()},
                {"added_points", added},
                {"tets_per_cell", mesh.nCells > 0 ? double(t.tets.size()) / mesh.nCells : 0.0},
                {"centred_cells", t.centredCells.size()},
                {"tetgen_cells", t.tetgenCells.size()},
                {"inexact_cells", t.refusedCells},
                {"self_intersecting_cells", t.selfIntersectingCells.size()},
                {"seconds", t.seconds},
                {"check_seconds", t.checkSeconds},
                {"mesh_seconds", meshSeconds},
                {"peak_rss_bytes", peak},
                {"check",
                 {{"negative_tets", c.negativeTets},
                  {"flat_tets", c.flatTets},
                  {"non_conforming_triangles", c.nonConformingTriangles},
                  {"missing_boundary_triangles", c.missingBoundaryTriangles},
                  {"extra_boundary_triangles", c.extraBoundaryTriangles},
                  {"tet_volume", c.tetVolume},
                  {"enclosed_volume", c.enclosedVolume},
                  {"volume_error", c.volumeError()},
                  {"absolute_tet_volume", c.absoluteTetVolume},
                  {"overlap_error", c.overlapError()},
                  {"exact", c.exact()}}}};
    r.summary = fmt::format(
        "  tetrahedralize       {:>10.3f} s   {} scheme: {} tets ({:.2f} per cell), {} points "
        "added; {} cells from their centre, {} by TetGen\n"
        "  exact check          {:>10.3f} s   {} negative, {} flat tets, 0 non-conforming "
        "triangles, volume error {:.2g}, overlap {:.2g}\n"
        "  peak memory          {:>10.1f} MB\n",
        t.seconds, tetSchemeName(scheme), t.tets.size(),
        mesh.nCells > 0 ? double(t.tets.size()) / mesh.nCells : 0.0, added, t.centredCells.size(),
        t.tetgenCells.size(), t.checkSeconds, c.negativeTets, c.flatTets, c.volumeError(),
        c.overlapError(), peak * 1e-6);
    if (!refused.empty()) r.summary += "  warning: inexact: " + refused + "\n";
    return r;
}

} // namespace tsfsl::tools
