#include "tsfsl/render/VsBufferIntegration.hpp"

#include "tsfsl/render/EmissionAbsorption.hpp"
#include "tsfsl/render/FaceHit.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tbb/enumerable_thread_specific.h>

namespace tsfsl::render {

namespace {

struct ClippedCell {
    std::uint32_t cell = 0;
    FaceHit entry, exit; // t, the triangle's vertices (brick ids) and barycentric weights
};

// The signed areas of the sub-triangles p makes with the edges of triangle abc (normal n), along
// n: all positive for p inside the triangle, their sum |n|^2.
std::array<double, 3> subAreas(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& n,
                               const Vec3& p) {
    return {dot(cross(b - p, c - p), n), dot(cross(c - p, a - p), n), dot(cross(a - p, b - p), n)};
}

// The barycentric weights of p (on or near the triangle's plane) in triangle abc with normal n:
// a point outside the triangle (the clip's rounding, or a plane crossed outside its triangle) is
// moved onto it by clamping the negative weights (§3: "we slightly shift the point inside the
// triangle").
std::array<double, 3> barycentric(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& n,
                                  const Vec3& p) {
    std::array<double, 3> w = subAreas(a, b, c, n, p);
    for (double& x : w)
        x = std::max(x, 0.0);
    const double sum = w[0] + w[1] + w[2];
    if (!(sum > 0)) return {1.0 / 3, 1.0 / 3, 1.0 / 3};
    return {w[0] / sum, w[1] / sum, w[2] / sum};
}

bool firstNonZeroPositive(const Vec3& n) {
    if (n.x != 0) return n.x > 0;
    if (n.y != 0) return n.y > 0;
    return n.z > 0;
}

// Clips the ray (brick-local origin o, direction d) against the cell's triangle planes. False
// where the clip is empty or of zero length.
bool clipCell(const CellPolyhedra& cells, std::uint32_t index, const Ray& ray, ClippedCell& out) {
    const CellPolyhedron& c = cells[index];
    const PreparedBrick& pb = cells.scene().brick(c.brick);
    const Vec3 o = pb.local(ray.origin), &d = ray.direction;
    double tIn = -std::numeric_limits<double>::infinity(), tOut = -tIn;
    const std::array<std::uint32_t, 3>*in = nullptr, *out_ = nullptr;
    Vec3 nIn, nOut;
    double insideIn = -HUGE_VAL, insideOut = -HUGE_VAL;
    // Planes crossed at the same t (a planar face's triangles, or faces through one edge): the
    // triangle the crossing lies in, so that its face value is that triangle's.
    const double tie = 1e-9 * norm(c.hi - c.lo);
    // (how far inside the triangle the crossing lies: its smallest barycentric weight)
    auto inside = [&](const std::array<std::uint32_t, 3>& t, const Vec3& n, double tp) {
        const auto w =
            subAreas(pb.position(t[0]), pb.position(t[1]), pb.position(t[2]), n, o + d * tp);
        return std::min({w[0], w[1], w[2]}) / dot(n, n);
    };
    for (const auto& t : cells.triangles(c)) {
        const Vec3 a = pb.position(t[0]), b = pb.position(t[1]), e = pb.position(t[2]);
        const Vec3 n = cross(b - a, e - a); // outward
        const double facing = dot(n, d), offset = dot(n, a - o);
        if (facing == 0) {
            // parallel: the ray outside the plane misses the cell; a ray in the plane of a face
            // two cells share goes to one of them only, the one whose normal is positive in the
            // first axis where it is not zero (the other cell's is its negative)
            if (offset < 0 || (offset == 0 && !firstNonZeroPositive(n))) return false;
            continue;
        }
        const double tp = offset / facing;
        if (facing < 0) {
            if (tp > tIn + tie) {
                tIn = tp, in = &t, nIn = n, insideIn = -HUGE_VAL;
            } else if (tp >= tIn - tie) {
                if (insideIn == -HUGE_VAL) insideIn = inside(*in, nIn, tIn);
                if (const double w = inside(t, n, tp); w > insideIn)
                    tIn = std::max(tIn, tp), in = &t, nIn = n, insideIn = w;
            }
        } else if (tp < tOut - tie) {
            tOut = tp, out_ = &t, nOut = n, insideOut = -HUGE_VAL;
        } else if (tp <= tOut + tie) {
            if (insideOut == -HUGE_VAL) insideOut = inside(*out_, nOut, tOut);
            if (const double w = inside(t, n, tp); w > insideOut)
                tOut = std::min(tOut, tp), out_ = &t, nOut = n, insideOut = w;
        }
    }
    if (!in || !out_ || !(tOut > tIn)) return false;
    auto hit = [&](const std::array<std::uint32_t, 3>& t, const Vec3& n, double tp) {
        FaceHit h;
        h.t = tp;
        h.vertices = t;
        h.weights =
            barycentric(pb.position(t[0]), pb.position(t[1]), pb.position(t[2]), n, o + d * tp);
        return h;
    };
    out.cell = index;
    out.entry = hit(*in, nIn, tIn);
    out.exit = hit(*out_, nOut, tOut);
    return true;
}

// One segment [t0, t1] of the cell into acc: renderFrame's integrateSegment for cell and linear
// sampling (face values at the clipped entry and exit, linear between them).
void integrate(const CellPolyhedra& cells, const ClippedCell& s, double t0, double t1,
               const RenderOptions& o, Radiance& acc) {
    const CellPolyhedron& c = cells[s.cell];
    const std::vector<float>& field = cells.scene().brick(c.brick).brick->fields[o.field];
    const TransferFunction& tf = *o.transfer;
    if (o.sampling == Sampling::Cell) {
        compositeConstant(acc, tf(field[c.cell]), t1 - t0);
        return;
    }
    const double fe = faceValue(field, s.entry), fx = faceValue(field, s.exit);
    const double span = s.exit.t - s.entry.t;
    auto linearAt = [&](double t) {
        return span > 0 ? fe + (fx - fe) * ((t - s.entry.t) / span) : fe;
    };
    compositePiece(acc, tf(linearAt(t0)), tf(linearAt(t1)), t1 - t0);
}

} // namespace

RenderResult integrateRayCells(const CellPolyhedra& cells, const Camera& camera,
                               const RenderOptions& options, const RayCellLists& lists,
                               RayCellStats* stats) {
    detail::checkRenderOptions(cells.scene().file().fields, options);
    if (options.mode == RenderMode::Color &&
        (options.sampling == Sampling::MeanValue || options.sampling == Sampling::Adaptive))
        throw std::invalid_argument("the VSBUFFER engine samples cell or linear only (it "
                                    "interpolates on the faces it clips)");
    if (!options.effects.plain())
        throw std::invalid_argument("the VSBUFFER engine renders plain DVR only");
    if (lists.width != camera.width || lists.height != camera.height ||
        lists.offsets.size() != std::size_t(lists.width) * lists.height + 1)
        throw std::invalid_argument("the ray cell lists are not the camera's image size");
    const auto start = std::chrono::steady_clock::now();
    tbb::enumerable_thread_specific<RayCellStats> threadStats;
    tbb::enumerable_thread_specific<std::vector<ClippedCell>> scratch;
    RenderResult result = detail::renderTiles(
        camera, options,
        [&](const Ray& ray, Radiance& acc, RenderStats& renderStats) -> detail::TileTracer {
            RayCellStats& st = threadStats.local();
            std::vector<ClippedCell>& segments = scratch.local();
            return [&](int px, int py) {
                const std::size_t pixel = std::size_t(py) * lists.width + px;
                segments.clear();
                for (std::uint64_t k = lists.offsets[pixel]; k < lists.offsets[pixel + 1]; ++k) {
                    const std::uint32_t id = lists.cells[k];
                    ++st.candidates;
                    if (std::any_of(segments.begin(), segments.end(),
                                    [id](const ClippedCell& s) { return s.cell == id; })) {
                        ++st.repeated;
                        continue;
                    }
                    ClippedCell s;
                    if (!clipCell(cells, id, ray, s) || !(s.exit.t > ray.tMin)) {
                        ++st.notCrossed;
                        continue;
                    }
                    segments.push_back(s);
                }
                // along the ray (the lists come nearly in order: an insertion sort), ties by id
                auto before = [](const ClippedCell& a, const ClippedCell& b) {
                    return a.entry.t < b.entry.t || (a.entry.t == b.entry.t && a.cell < b.cell);
                };
                for (std::size_t i = 1; i < segments.size(); ++i)
                    for (std::size_t j = i; j > 0 && before(segments[j], segments[j - 1]); --j)
                        std::swap(segments[j], segments[j - 1]);
                detail::TracedRay traced;
                for (const ClippedCell& s : segments) {
                    const double t0 = std::max(s.entry.t, ray.tMin), t1 = s.exit.t;
                    ++traced.cells, ++traced.steps;
                    traced.length += t1 - t0;
                    st.nonConvexSegments += !cells[s.cell].convex;
                    if (options.mode != RenderMode::Color || acc.a >= options.terminationOpacity)
                        continue;
                    ++renderStats.segments;
                    integrate(cells, s, t0, t1, options, acc);
                }
                return traced;
            };
        },
        start);
    if (stats) {
        *stats = {};
        for (const RayCellStats& s : threadStats) {
            stats->candidates += s.candidates, stats->repeated += s.repeated;
            stats->notCrossed += s.notCrossed, stats->nonConvexSegments += s.nonConvexSegments;
        }
    }
    return result;
}

} // namespace tsfsl::render
