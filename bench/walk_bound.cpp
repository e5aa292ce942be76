// tsfsl-bench-walk FILE.tsfsl [--width W] [--height H] [--runs N]
//
// How far the brick walk is from what its data alone costs (docs/benchmarks.md, "Render speed"):
// one thread, the default orthographic view and tile order of tsfsl-render, only the rays that
// meet the mesh. The cells each ray crosses are recorded once from the real walk; then, each
// timed on those cells in the same order (the real walk's cache behaviour), median of N runs:
//   walk    traceRay itself: the cycle of every cell crossed, and every face of it tested;
//   cycle   the cycle alone: each face's header and record decoded and the next face found (the
//           linked list of paper §3.2.1, Fig. 6 lines 13-22), no vertex read;
//   reads   the cycle, and the view-space vertices the walk's face tests read: a triangle's or a
//           quad's, a fan's centroid and (where the bounding sphere test passes: crossFace's own)
//           its polygon, combined by XOR: the walk's data, read, and no edge function computed.
// Prints one JSON line: steps, cells, and ns per step (walk) and per cell (cycle, reads).
#include "BoundaryIndex.hpp"
#include "RayFaceIntersection.hpp"
#include "tsfsl/formats/FaceCycle.hpp"
#include "tsfsl/formats/FaceRecord.hpp"
#include "tsfsl/formats/TsfslReader.hpp"
#include "tsfsl/render/BrickTraversal.hpp"
#include "tsfsl/render/Camera.hpp"
#include "tsfsl/render/Scene.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdint>
#include <fmt/core.h>
#include <limits>
#include <nlohmann/json.hpp>
#include <vector>

namespace {

using namespace tsfsl;

struct CellVisit {
    std::uint32_t brick;
    format::FaceSide cell;
    std::uint32_t ray; // index into the rays
    double tEntry;
};

// x and y of vertex i of a record's stream, folded into acc.
void readVertex(const render::detail::BrickArrays& b, const format::FaceRecord& rec,
                std::uint32_t i, std::uint64_t& acc) {
    const double* p = b.vertex(b.index(rec, i));
    acc ^= std::bit_cast<std::uint64_t>(p[0]) ^ std::bit_cast<std::uint64_t>(p[1]);
}

// The faces of `cell`'s cycle, and with Reads the vertices the walk's tests read.
template <bool Reads>
std::uint64_t visitCycle(const render::detail::BrickArrays& b, const render::detail::RayFrame& r,
                         format::FaceSide cell, double tEntry) {
    std::uint64_t acc = 0;
    std::uint32_t face = cell.face;
    bool inFront = cell.cellInFront;
    for (std::size_t left = b.nWords; left > 0; --left) {
        const format::FaceRecord rec = b.record(face);
        acc += rec.end;
        if constexpr (Reads) {
            if (!format::hasCentroid(rec.shape)) {
                for (std::uint32_t i = 0; i < rec.nIndices; ++i)
                    readVertex(b, rec, i, acc);
            } else if (render::detail::meetsBoundingSphere<true>(
                           b, r, rec, tEntry, std::numeric_limits<double>::infinity())) {
                const bool fan = rec.shape != format::kShapeTriangulated;
                for (std::uint32_t i = fan ? 1 : 1 + rec.nPolygon; i < rec.nIndices; ++i)
                    readVertex(b, rec, i, acc);
            }
        }
        format::stepOnCycle(b.words, face, inFront, b.bits16);
        if ((face == cell.face && inFront == cell.cellInFront) || face >= b.nWords) break;
    }
    return acc;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"tsfsl-bench-walk: the brick walk against the cost of reading its data"};
    std::string input;
    int width = 1024, height = 768, runs = 5;
    app.add_option("FILE", input, ".tsfsl file")->required();
    app.add_option("--width", width)->check(CLI::Range(1, 16384));
    app.add_option("--height", height)->check(CLI::Range(1, 16384));
    app.add_option("--runs", runs)->check(CLI::Range(1, 101));
    CLI11_PARSE(app, argc, argv);

    const format::TsfslFile file = format::readTsfsl(input);
    const render::Scene scene(file);
    render::ViewSpec spec;
    spec.width = width, spec.height = height;
    const render::Camera camera = render::makeCamera(spec, scene.lo(), scene.hi());
    const render::ViewSpace view = render::makeViewSpace(scene, camera.right, camera.direction);

    // The rays that meet the mesh, and the cells each crosses.
    std::vector<render::Ray> rays;
    std::vector<CellVisit> visits;
    std::uint64_t steps = 0;
    // (in tsfsl-render's order: 16 x 16 tiles, row by row, each row by row)
    constexpr int kTile = 16;
    for (int ty = 0; ty < height; ty += kTile)
        for (int tx = 0; tx < width; tx += kTile)
            for (int py = ty; py < std::min(height, ty + kTile); ++py)
                for (int px = tx; px < std::min(width, tx + kTile); ++px) {
                    const render::Ray ray = camera.primaryRay(px, py);
                    const auto index = static_cast<std::uint32_t>(rays.size());
                    const render::RayStats s = render::traceRay(
                        scene, ray,
                        [&](const render::Segment& seg) {
                            visits.push_back({seg.brick, seg.cell, index, seg.entry.t});
                            return true;
                        },
                        &view);
                    if (s.steps > 0) rays.push_back(ray), steps += s.steps;
                }
    // A visit's brick arrays over the view-space positions, and its ray in that frame.
    auto arrays = [&](const CellVisit& v) {
        render::detail::BrickArrays b = scene.brick(v.brick).boundary->arrays;
        b.pos = view.brickPositions(v.brick);
        return b;
    };
    auto frame = [&](const CellVisit& v) {
        const Vec3 local = scene.brick(v.brick).local(rays[v.ray].origin);
        return render::detail::RayFrame::alongZ(
            {dot(view.e0, local), dot(view.e1, local), dot(view.e2, local)});
    };

    auto seconds = [](auto&& f) {
        const auto t0 = std::chrono::steady_clock::now();
        f();
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    std::vector<double> walk, cycle, reads;
    std::uint64_t sink = 0;
    for (int r = 0; r < runs; ++r) {
        walk.push_back(seconds([&] {
            for (const render::Ray& ray : rays)
                sink += render::traceRay(scene, ray, render::SegmentVisitor{}, &view).steps;
        }));
        cycle.push_back(seconds([&] {
            for (const CellVisit& v : visits)
                sink += visitCycle<false>(arrays(v), frame(v), v.cell, v.tEntry);
        }));
        reads.push_back(seconds([&] {
            for (const CellVisit& v : visits)
                sink += visitCycle<true>(arrays(v), frame(v), v.cell, v.tEntry);
        }));
    }
    const double perStep = 1e9 / double(steps), perCell = 1e9 / double(visits.size());
    const nlohmann::json out = {{"input", input},
                                {"size", fmt::format("{}x{}", width, height)},
                                {"runs", runs},
                                {"rays_meeting_mesh", rays.size()},
                                {"steps", steps},
                                {"cells", visits.size()},
                                {"walk_ns_per_step", median(walk) * perStep},
                                {"cycle_ns_per_cell", median(cycle) * perCell},
                                {"reads_ns_per_cell", median(reads) * perCell},
                                {"sink", sink & 1}};
    fmt::print("{}\n", out.dump());
}
