#include "tsfsl/render/BrickTraversal.hpp"

#include "BoundaryIndex.hpp"
#include "RayFaceIntersection.hpp"
#include "tsfsl/format/KdOrder.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <tbb/parallel_for.h>

namespace tsfsl::render {

namespace {

using format::FaceSide;

// The ray's parameter interval inside a box (slab test); empty when t0 > t1. A ray lying in a
// split plane (direction component exactly 0, origin on the plane) would be inside both boxes
// beside the plane and counted twice: boxes are half-open, [lo, hi), except at the top of the
// whole tree (`top`).
std::pair<double, double> boxInterval(const Ray& ray, const Vec3& lo, const Vec3& hi,
                                      const Vec3& top) {
    double t0 = ray.tMin, t1 = ray.tMax;
    for (int a = 0; a < 3; ++a) {
        const double o = ray.origin[a], d = ray.direction[a];
        const double l = lo[a], h = hi[a];
        if (d == 0) {
            if (o < l || o > h || (o == h && h < top[a])) return {1, 0};
            continue;
        }
        double ta = (l - o) / d, tb = (h - o) / d;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    return {t0, t1};
}

// The faces a walk has already entered the submesh by at the current ray position: the setup
// must not start there again (a ray that only touches the mesh would otherwise re-enter forever),
// though it may enter by them again further on.
struct RecentEntries {
    static constexpr std::size_t kMax = 16;
    std::array<std::uint32_t, kMax> faces{};
    std::size_t n = 0;
    double t = -std::numeric_limits<double>::infinity();
    void note(std::uint32_t face, double at, double tol) {
        if (at > t + tol) n = 0, t = at;
        if (n < kMax) faces[n++] = face;
    }
    [[nodiscard]] std::span<const std::uint32_t> list(double at, double tol) const {
        if (at > t + tol) return {};
        return {faces.data(), n};
    }
};

// Walks one brick along the ray (paper Fig. 6, with the ray setup of §4.2 folded in): find the
// face the ray enters the submesh by, walk cell to cell until it leaves the submesh or passes
// the brick's box, and repeat from the next entry (the depth-peeling equivalent) while the ray is
// still in the box. Returns false when the visitor asked to stop.
// ViewAligned: the walk runs on `b` and `frame` in view space (ray along +z), the setup on the
// world-frame BVH with `setupFrame`.
template <bool ViewAligned>
bool walkBrick(const PreparedBrick& pb, std::uint32_t brickIndex, const Ray& ray, double tb0,
               double tb1, const SegmentVisitor* onSegment, RayStats& stats,
               const detail::BrickArrays& b, const detail::RayFrame& frame,
               const detail::RayFrame& setupFrame) {
    const BoundaryIndex& index = *pb.boundary;
    if (!index.scene) return true;
    const std::uint32_t* w = b.words;
    // Crossings computed from different triangles of one point differ by rounding; this is far
    // below any length that matters and far above that rounding.
    const double tol = 1e-9 * pb.scale + 1e-12 * std::fabs(tb1);
    const std::uint64_t maxSteps = 4 * std::uint64_t(pb.brick->nCells) + 64;
    const std::size_t maxCellFaces = pb.walker.faceCount() + 2;
    const std::size_t nWords = pb.brick->words.size();

    // The next face of the cell's cycle (Fig. 6 lines 13-22): along the sequence while the cell
    // is in front (through the terminator's front link after the last face), else through the
    // face's back link.
    auto advance = [&](std::uint32_t& face, bool& inFront) {
        if (inFront) {
            const std::uint32_t end = b.recordEnd(face);
            if (!format::isLast(w[face])) {
                face = end;
                return;
            }
            inFront = format::flagOf(w[end]);
            face = format::linkOf(w[end]);
        } else {
            inFront = format::flagOf(w[face]);
            face = format::linkOf(w[face]);
        }
    };

    // The cells crossed at one ray position by zero-length steps (see below).
    struct ZeroLengthRun {
        std::array<std::uint32_t, 64> cells{};
        std::size_t n = 0;
        double t = -std::numeric_limits<double>::infinity();
        void add(std::uint32_t c) {
            if (!has(c) && n < cells.size()) cells[n++] = c;
        }
        [[nodiscard]] bool has(std::uint32_t c) const {
            return std::find(cells.begin(), cells.begin() + std::ptrdiff_t(n), c) !=
                   cells.begin() + std::ptrdiff_t(n);
        }
    } run;
    // Among the cell's exits at t >= tEntry - tol, the nearest one into a cell outside the run
    // (or out of the submesh); `exit` is left as it is if there is none. The rare path: it walks
    // the cycle again.
    auto chooseOutOfRun = [&](FaceSide c, double tEntry, FaceHit& exit, bool& exitInFront) {
        FaceHit best;
        best.t = std::numeric_limits<double>::infinity();
        bool bestInFront = false, found = false;
        std::uint32_t f = c.face;
        bool inFront = c.cellInFront;
        std::size_t left = maxCellFaces;
        do {
            FaceHit h;
            h.t = best.t;
            if (detail::crossFace<ViewAligned>(b, frame, f, inFront, tEntry - tol, h)) {
                const std::uint32_t back = format::linkOf(w[f]);
                const bool leaves = inFront && (back == format::kLinkOutsideMesh ||
                                                back == format::kLinkOutsideBrick);
                if (leaves || !run.has(pb.walker.cellOf({f, !inFront})))
                    best = h, bestInFront = inFront, found = true;
            }
            advance(f, inFront);
        } while ((f != c.face || inFront != c.cellInFront) && --left > 0 && f < nWords);
        if (found) exit = best, exitInFront = bestInFront;
    };

    RecentEntries recent;
    double tFrom = ray.tMin;
    for (;;) {
        FaceHit entry;
        if (!firstEntry(index, setupFrame, tFrom - tol, tb1, recent.list(tFrom, tol),
                        recent.t + tol, entry))
            return true;
        recent.note(entry.face, entry.t, tol);
        entry.t = std::max(entry.t, tFrom);
        FaceSide cell{entry.face, true}; // a boundary face's own cell is the one in front
        std::uint64_t steps = 0;
        for (;;) {
            if (++steps > maxSteps) { // a cycle of zero-length steps: give the ray up here
                ++stats.lostEvents;
                stats.steps += steps;
                tFrom = entry.t + tol;
                break;
            }
            // Inner loop of Fig. 6: every face of the cell, in its cycle.
            FaceHit exit;
            exit.t = std::numeric_limits<double>::infinity();
            bool exitInFront = false, found = false;
            std::uint32_t cellWord = 0;
            std::uint32_t face = cell.face;
            bool inFront = cell.cellInFront;
            // A validated brick's cycles close; the bound keeps a damaged one from hanging us.
            std::size_t facesLeft = maxCellFaces;
            do {
                if (--facesLeft == 0) {
                    found = false;
                    break;
                }
                if (detail::crossFace<ViewAligned>(b, frame, face, inFront, entry.t, exit)) {
                    found = true;
                    exitInFront = inFront;
                }
                if (inFront && format::isLast(w[face])) cellWord = w[b.recordEnd(face) + 1];
                advance(face, inFront);
                if (face >= nWords) { // only a damaged brick links outside the array
                    found = false;
                    break;
                }
            } while (face != cell.face || inFront != cell.cellInFront);

            if (!found && face == cell.face) {
                // No exit at or beyond the entry. Either the exit is at the entry point and its
                // crossing was computed (from another triangle) a rounding error before it — a
                // ray through an edge or a vertex — or the cell's triangulated boundary folds over
                // itself there (a non-planar face's fan poking through a neighbouring face, as
                // checkMesh's "failed face pyramids" cells do). Either way, step out through the
                // exit crossed last before the entry, at the entry point: a zero-length step.
                // (Preferring exits at or after the entry over those a rounding error before it
                // is what keeps the walk moving forward around vertices.)
                constexpr double inf = std::numeric_limits<double>::infinity();
                double best = -inf;
                bool inFront2 = cell.cellInFront;
                std::uint32_t f2 = cell.face;
                std::size_t left = maxCellFaces;
                do {
                    FaceHit h;
                    h.t = entry.t;
                    if (detail::crossFace<ViewAligned>(b, frame, f2, inFront2, -inf, h) &&
                        h.t > best) {
                        best = h.t;
                        exit = h;
                        exitInFront = inFront2;
                        found = true;
                    }
                    advance(f2, inFront2);
                } while ((f2 != cell.face || inFront2 != cell.cellInFront) && --left > 0 &&
                         f2 < nWords);
                if (found && exit.t < entry.t - tol) ++stats.foldedCells;
            }
            if (!found) { // no way out of the cell at all: a lost ray
                ++stats.lostEvents;
                stats.steps += steps;
                tFrom = entry.t + tol;
                break;
            }
            // Zero-length steps: a ray through a vertex (or along an edge) crosses the cells around
            // it at one point, and with non-planar faces the nearest-exit rule can lead back to a
            // cell already passed at that point, round and round. The cells of such a run are
            // remembered; a step back into one of them is replaced by the nearest exit into a
            // cell not in the run, or else by the nearest exit beyond the point.
            if (exit.t <= entry.t + tol) {
                if (entry.t > run.t + tol) run.n = 0, run.t = entry.t;
                run.add(cellWord);
                const std::uint32_t back = format::linkOf(w[exit.face]);
                const bool leaves = exitInFront && (back == format::kLinkOutsideMesh ||
                                                    back == format::kLinkOutsideBrick);
                if (!leaves && run.has(pb.walker.cellOf({exit.face, !exitInFront})))
                    chooseOutOfRun(cell, entry.t, exit, exitInFront);
            } else {
                run.n = 0;
            }
            exit.t = std::max(exit.t, entry.t);
            Segment s;
            s.brick = brickIndex;
            s.cell = cell;
            s.cellIndex = cellWord;
            s.entry = entry;
            s.exit = exit;
            s.t0 = std::clamp(entry.t, tb0, tb1);
            s.t1 = std::clamp(exit.t, tb0, tb1);
            if (s.t1 > s.t0) {
                stats.length += s.t1 - s.t0;
                ++stats.cells;
                if (onSegment && !(*onSegment)(s)) {
                    stats.steps += steps;
                    return false;
                }
            }
            if (exit.t >= tb1) { // the ray has left the brick's box
                stats.steps += steps;
                return true;
            }
            // Step to the neighbour: the exit face seen from its other side (Fig. 6 line 26).
            const std::uint32_t back = format::linkOf(w[exit.face]);
            if (exitInFront &&
                (back == format::kLinkOutsideMesh || back == format::kLinkOutsideBrick)) {
                stats.steps += steps;
                tFrom = exit.t; // left the submesh: look for the next entry
                break;
            }
            cell = {exit.face, !exitInFront};
            entry = exit;
        }
    }
}

} // namespace

ViewSpace makeViewSpace(const Scene& scene, const Vec3& right, const Vec3& direction) {
    ViewSpace v;
    v.e0 = right;
    v.e1 = cross(direction, right);
    v.e2 = direction;
    v.positions.resize(scene.brickCount());
    tbb::parallel_for(std::size_t(0), scene.brickCount(), [&](std::size_t i) {
        const std::vector<double>& p = scene.brick(i).positions;
        std::vector<double>& q = v.positions[i];
        q.resize(p.size());
        for (std::size_t k = 0; k + 2 < p.size(); k += 3) {
            const Vec3 x{p[k], p[k + 1], p[k + 2]};
            q[k] = dot(v.e0, x), q[k + 1] = dot(v.e1, x), q[k + 2] = dot(v.e2, x);
        }
    });
    return v;
}

RayStats traceRay(const Scene& scene, const Ray& ray, std::span<const std::uint32_t> order,
                  const SegmentVisitor& onSegment, const ViewSpace* view) {
    RayStats stats;
    const SegmentVisitor* visitor = onSegment ? &onSegment : nullptr;
    for (const std::uint32_t i : order) {
        const PreparedBrick& pb = scene.brick(i);
        const auto [tb0, tb1] = boxInterval(ray, pb.lo, pb.hi, scene.boxTop());
        if (!(tb0 < tb1) || !pb.boundary->scene) continue;
        const Vec3 local = pb.local(ray.origin);
        const detail::RayFrame setup(local, ray.direction);
        bool go;
        if (view) {
            detail::BrickArrays b = pb.boundary->arrays;
            b.pos = view->positions[i].data();
            const Vec3 o{dot(view->e0, local), dot(view->e1, local), dot(view->e2, local)};
            go = walkBrick<true>(pb, i, ray, tb0, tb1, visitor, stats, b,
                                 detail::RayFrame::alongZ(o), setup);
        } else {
            go = walkBrick<false>(pb, i, ray, tb0, tb1, visitor, stats, pb.boundary->arrays, setup,
                                  setup);
        }
        if (!go) break;
    }
    stats.lost = stats.lostEvents > 0;
    return stats;
}

RayStats traceRay(const Scene& scene, const Ray& ray) {
    const std::vector<std::uint32_t> order = format::bricksFrontToBack(
        scene.file().nodes, {ray.direction.x, ray.direction.y, ray.direction.z});
    return traceRay(scene, ray, order, SegmentVisitor{});
}

} // namespace tsfsl::render
