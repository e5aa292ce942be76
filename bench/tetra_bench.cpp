// tsfsl-bench-tetra MESH --scheme centroid|minimal|tetgen [--no-check]
//
// A tetrahedralisation alone, without writing it (docs/benchmarks.md, "Tetrahedralisation
// baselines"): for meshes whose tets are too many for a .vtu on this machine (flange-poly-1500k:
// tsfsl-convert's tets as a mesh model would need the faces of ~10^8 tets). Reads MESH (any input
// tsfsl-convert reads), runs tetrahedralize() and its exact check, and prints one JSON line:
// cells, tets, points, times, peak RSS, the check's findings.
#include "tsfsl/converters/MeshReader.hpp"
#include "tsfsl/tetra/Tetrahedralize.hpp"

#include <CLI/CLI.hpp>
#include <chrono>
#include <fmt/core.h>
#include <nlohmann/json.hpp>
#include <sys/resource.h>

int main(int argc, char** argv) {
    CLI::App app{"tsfsl-bench-tetra: time a tetrahedralisation and its exact check"};
    std::string input, scheme = "centroid", time;
    bool noCheck = false;
    app.add_option("MESH", input, "mesh (OpenFOAM case, .vtu, .msh, .tsfsl)")->required();
    app.add_option("--scheme", scheme)->check(CLI::IsMember({"centroid", "minimal", "tetgen"}));
    app.add_option("--time", time, "OpenFOAM time to read");
    app.add_flag("--no-check", noCheck, "skip the exact check");
    CLI11_PARSE(app, argc, argv);
    const auto t0 = std::chrono::steady_clock::now();
    tsfsl::MeshReadOptions read;
    read.time = time.empty() ? "none" : time;
    const tsfsl::PolyMesh mesh = tsfsl::readMesh(input, read);
    const double readSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const tsfsl::Tetrahedralization t =
        tsfsl::tetrahedralize(mesh, *tsfsl::parseTetScheme(scheme), !noCheck);
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    const tsfsl::TetMeshCheck& c = t.check;
    const nlohmann::json out = {
        {"input", input},
        {"scheme", scheme},
        {"cells", mesh.nCells},
        {"tets", t.tets.size()},
        {"points", t.tets.points.size()},
        {"read_s", readSeconds},
        {"tetrahedralize_s", t.seconds},
        {"check_s", t.checkSeconds},
        {"peak_rss_kib", u.ru_maxrss},
        {"centred_cells", t.centredCells.size()},
        {"tetgen_cells", t.tetgenCells.size()},
        {"inexact_cells", t.refusedCells.size()},
        {"self_intersecting_cells", t.selfIntersectingCells.size()},
        {"check",
         {{"done", !noCheck},
          {"negative_tets", c.negativeTets},
          {"flat_tets", c.flatTets},
          {"non_conforming_triangles", c.nonConformingTriangles},
          {"missing_boundary_triangles", c.missingBoundaryTriangles},
          {"extra_boundary_triangles", c.extraBoundaryTriangles},
          {"volume_error", c.volumeError()},
          {"overlap_error", c.overlapError()}}}};
    fmt::print("{}\n", out.dump());
    return 0;
}
