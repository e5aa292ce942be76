#include "tsfsl/render/BrickTraversal.hpp"

#include "BoundaryIndex.hpp"
#include "BoxInterval.hpp"
#include "RayFaceIntersection.hpp"
#include "tsfsl/math/HugePages.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <tbb/parallel_for.h>

namespace tsfsl::render {

namespace {

using format::FaceSide;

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

// The cells crossed at one ray position by zero-length steps (see BrickWalk::keepMoving).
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
};

// The faces of one cell in the order of its cycle (paper §4.3.1, Fig. 6: the inner loop, lines
// 6-23, which advances by lines 13-22),
// from `start` until the cycle comes back to it. A validated brick's cycles close; the bound on
// the faces, and on links that leave the array, keeps a damaged one from hanging the walk, and
// closed() tells the two endings apart.
class CellCycle {
public:
    // Hot (every face of every cell a ray crosses), so shaped for GCC: the side is two scalars,
    // not a FaceSide (which it keeps packed in one register), and the brick's words, size and
    // index width are copies, not read through `b` (the walk's uint32_t stores and crossFace
    // calls would make each step reload them).
    CellCycle(const detail::BrickArrays& b, FaceSide start, std::size_t maxFaces)
        : w_(b.words), nWords_(b.nWords), bits16_(b.bits16), startFace_(start.face),
          startInFront_(start.cellInFront), face_(start.face), inFront_(start.cellInFront),
          left_(maxFaces) {}
    [[nodiscard]] bool done() const { return state_ != State::Going; }
    [[nodiscard]] bool closed() const { return state_ == State::Closed; }
    [[nodiscard]] FaceSide side() const { return {face_, inFront_}; }
    [[nodiscard]] std::uint32_t face() const { return face_; }
    [[nodiscard]] bool cellInFront() const { return inFront_; }
    void advance() {
        std::uint32_t face = face_;
        bool inFront = inFront_;
        format::stepOnCycle(w_, face, inFront, bits16_);
        face_ = face, inFront_ = inFront;
        // Compared through the locals: GCC folds a compare of two adjacent member pairs into one
        // 40-bit compare of memory.
        if (face == startFace_ && inFront == startInFront_)
            state_ = State::Closed;
        else if (face >= nWords_ || --left_ == 0) // (an outside link is >= nWords)
            state_ = State::Broken;
    }

private:
    enum class State { Going, Closed, Broken };
    const std::uint32_t* w_;
    std::uint32_t nWords_;
    bool bits16_;
    std::uint32_t startFace_;
    bool startInFront_;
    std::uint32_t face_;
    bool inFront_;
    std::size_t left_;
    State state_ = State::Going;
};

// How a cell is left: the face and side the ray crosses last, and the cell's local index.
struct CellExit {
    FaceHit hit;
    bool cellInFront = false; // the cell is in front of hit.face (its exit side)
    std::uint32_t cellIndex = 0;
    [[nodiscard]] FaceSide side() const { return {hit.face, cellInFront}; }
};

// One ray's walk through one brick: the mesh traversal of paper §4.3.1 (Fig. 6: the outer loop
// steps from cell to cell, the inner loop finds the face by which the ray leaves the cell), with
// the ray setup of §4.2 folded in: find the face the ray enters the submesh by, walk until the
// ray leaves the submesh or passes the brick's box, and look for the next entry (the depth-peeling
// equivalent) while the ray is still in the box.
// ViewAligned: the walk runs on `b` and `frame` in view space (ray along +z), the setup on the
// world-frame BVH with `setupFrame`.
template <bool ViewAligned> class BrickWalk {
public:
    BrickWalk(const PreparedBrick& pb, std::uint32_t brickIndex, const Ray& ray, double tb0,
              double tb1, const SegmentVisitor* onSegment, const BoundaryVisitor* onBoundary,
              RayStats& stats, const detail::BrickArrays& b, const detail::RayFrame& frame,
              const detail::RayFrame& setupFrame)
        : pb_(pb), brickIndex_(brickIndex), ray_(ray), tb0_(tb0), tb1_(tb1), onSegment_(onSegment),
          onBoundary_(onBoundary), stats_(stats), b_(b), frame_(frame), setupFrame_(setupFrame),
          // Crossings computed from different triangles of one point differ by rounding; this is
          // far below any length that matters and far above that rounding.
          tol_(1e-9 * pb.scale + 1e-12 * std::fabs(tb1)),
          maxSteps_(4 * std::uint64_t(pb.brick->nCells) + 64),
          maxCellFaces_(pb.walker.faceCount() + 2) {}

    // False when the visitor asked to stop the ray.
    bool run() {
        if (!pb_.boundary->scene) return true;
        RecentEntries recent;
        double tFrom = ray_.tMin; // where the next submesh entry is looked for
        for (;;) {
            FaceHit entry;
            if (!firstEntry(*pb_.boundary, setupFrame_, tFrom - tol_, tb1_,
                            recent.list(tFrom, tol_), recent.t + tol_, entry))
                return true;
            recent.note(entry.face, entry.t, tol_);
            entry.t = std::max(entry.t, tFrom);
            switch (walkSubmesh(entry, tFrom)) {
            case Walked::Stopped:
                return false;
            case Walked::LeftBox:
                return true;
            case Walked::LeftSubmesh:
                break;
            }
        }
    }

private:
    enum class Walked { LeftSubmesh, LeftBox, Stopped };

    // Fig. 6's outer loop from the boundary face `entry`, cell to cell. On LeftSubmesh, tFrom is
    // where to look for the next entry (also after a lost walk: just beyond where it was lost).
    Walked walkSubmesh(FaceHit entry, double& tFrom) {
        FaceSide cell{entry.face, true}; // a boundary face's own cell is the one in front
        if (!reportBoundary(entry, true)) return Walked::Stopped;
        bool enteredHere = false; // `entry` is a crossing this walk computed, in its own frame
        for (std::uint64_t steps = 1;; ++steps) {
            ++stats_.steps;
            CellExit exit;
            bool exitHere = false;
            // (steps: a cycle of zero-length steps gives the ray up here)
            if (steps > maxSteps_ || !((exitHere = findExit(cell, entry.t, enteredHere, exit)) ||
                                       findExitInSetupFrame(cell, entry.t, exit))) {
                ++stats_.lostEvents;
                tFrom = entry.t + tol_;
                return Walked::LeftSubmesh;
            }
            enteredHere = exitHere;
            keepMoving(cell, entry.t, exit);
            exit.hit.t = std::max(exit.hit.t, entry.t);
            if (!emitSegment(cell, exit.cellIndex, entry, exit.hit)) return Walked::Stopped;
            const bool leaves = leavesSubmesh(exit.side());
            if (leaves && !reportBoundary(exit.hit, false)) return Walked::Stopped;
            if (exit.hit.t >= tb1_) return Walked::LeftBox;
            if (leaves) {
                tFrom = exit.hit.t;
                return Walked::LeftSubmesh;
            }
            // Step to the neighbour: the exit face seen from its other side (Fig. 6 line 26).
            cell = {exit.hit.face, !exit.cellInFront};
            entry = exit.hit;
        }
    }

    // Fig. 6's inner loop: the nearest crossing at or beyond the entry among all the cell's faces.
    // False for a lost ray: no way out of the cell at all, or a cycle that does not close.
    // The cycle starts at the entry face. When that is a triangle whose crossing this walk
    // computed (enteredHere), it is not tested again: from this side the same numbers have the
    // other signs, and crossTriangle rejects them (three edge functions >= 0 with a non-zero sum
    // are not all <= 0), so the test could only say no.
    bool findExit(FaceSide cell, double tEntry, bool enteredHere, CellExit& exit) const {
        exit.hit.t = std::numeric_limits<double>::infinity();
        bool found = false;
        CellCycle cycle(b_, cell, maxCellFaces_);
        if (enteredHere && format::shapeOf(b_.words[cell.face]) == 3) {
            if (cycle.cellInFront() && format::isLast(b_.words[cell.face]))
                exit.cellIndex = format::sequenceCell(b_.words, cell.face, b_.bits16);
            cycle.advance();
        }
        for (; !cycle.done(); cycle.advance()) {
            const std::uint32_t face = cycle.face();
            const bool inFront = cycle.cellInFront();
            if (detail::crossFace<ViewAligned>(b_, frame_, face, inFront, tEntry, exit.hit)) {
                found = true;
                exit.cellInFront = inFront;
            }
            if (inFront && format::isLast(b_.words[face]))
                exit.cellIndex = format::sequenceCell(b_.words, face, b_.bits16);
        }
        if (!cycle.closed()) return false;
        return found || exitAtEntryPoint(cell, tEntry, exit);
    }

    // The rare path of a view-space walk: no exit from a cell the ray only touches (at an edge
    // or a vertex: entered and left at one point, in a run of zero-length steps). The world frame,
    // in which the setup found the entry, has the exit at that point; the rotated view-space
    // vertices round differently and may miss the touch altogether. Step out as the world frame
    // does: an exit is a face and barycentric weights, the same in either frame. (Stepping over
    // the cell instead would drop the rest of the ray's way through the submesh.) The world-frame
    // walk has no other frame to ask: findExit's answer stands.
    bool findExitInSetupFrame(FaceSide cell, double tEntry, CellExit& exit) const {
        if constexpr (!ViewAligned) return false;
        const detail::BrickArrays& world = pb_.boundary->arrays;
        exit.hit.t = std::numeric_limits<double>::infinity();
        bool found = false;
        CellCycle cycle(world, cell, maxCellFaces_);
        for (; !cycle.done(); cycle.advance()) {
            const std::uint32_t face = cycle.face();
            const bool inFront = cycle.cellInFront();
            if (detail::crossFace<false>(world, setupFrame_, face, inFront, tEntry - tol_,
                                         exit.hit)) {
                found = true;
                exit.cellInFront = inFront;
            }
            if (inFront && format::isLast(world.words[face]))
                exit.cellIndex = format::sequenceCell(world.words, face, world.bits16);
        }
        return found && cycle.closed();
    }

    // No exit at or beyond the entry. Either the exit is at the entry point and its crossing was
    // computed (from another triangle) a rounding error before it — a ray through an edge or a
    // vertex — or the cell's triangulated boundary folds over itself there (a non-planar face's
    // fan poking through a neighbouring face, as checkMesh's "failed face pyramids" cells do).
    // Either way, step out through the exit crossed last before the entry, at the entry point: a
    // zero-length step. (Preferring exits at or after the entry over those a rounding error before
    // it is what keeps the walk moving forward around vertices.)
    bool exitAtEntryPoint(FaceSide cell, double tEntry, CellExit& exit) const {
        constexpr double inf = std::numeric_limits<double>::infinity();
        double best = -inf;
        bool found = false;
        for (CellCycle cycle(b_, cell, maxCellFaces_); !cycle.done(); cycle.advance()) {
            const FaceSide s = cycle.side();
            FaceHit h;
            h.t = tEntry;
            if (detail::crossFace<ViewAligned>(b_, frame_, s.face, s.cellInFront, -inf, h) &&
                h.t > best) {
                best = h.t;
                exit.hit = h;
                exit.cellInFront = s.cellInFront;
                found = true;
            }
        }
        if (found && exit.hit.t < tEntry - tol_) ++stats_.foldedCells;
        return found;
    }

    // Zero-length steps: a ray through a vertex (or along an edge) crosses the cells around it at
    // one point, and with non-planar faces the nearest-exit rule can lead back to a cell already
    // passed at that point, round and round. The cells of such a run are remembered; a step back
    // into one of them is replaced by the nearest exit into a cell not in the run, or else by the
    // nearest exit beyond the point.
    void keepMoving(FaceSide cell, double tEntry, CellExit& exit) {
        if (exit.hit.t > tEntry + tol_) {
            run_.n = 0;
            return;
        }
        if (tEntry > run_.t + tol_) run_.n = 0, run_.t = tEntry;
        run_.add(exit.cellIndex);
        if (!leadsIntoRun(exit.side())) return;
        // The rare path: the cycle again, for the nearest exit at t >= tEntry - tol that does not
        // lead into the run; `exit` stays as it is if there is none.
        FaceHit best;
        best.t = std::numeric_limits<double>::infinity();
        bool bestInFront = false, found = false;
        for (CellCycle cycle(b_, cell, maxCellFaces_); !cycle.done(); cycle.advance()) {
            const FaceSide s = cycle.side();
            FaceHit h;
            h.t = best.t;
            if (detail::crossFace<ViewAligned>(b_, frame_, s.face, s.cellInFront, tEntry - tol_,
                                               h) &&
                !leadsIntoRun(s))
                best = h, bestInFront = s.cellInFront, found = true;
        }
        if (found) exit.hit = best, exit.cellInFront = bestInFront;
    }

    // Crossing `s` (a cell's side of a face) leaves the submesh: the cell is in front of a face
    // whose back link is outside (the mesh or the brick).
    [[nodiscard]] bool leavesSubmesh(FaceSide s) const {
        return s.cellInFront && format::isOutside(format::linkOf(b_.words[s.face]));
    }
    // Hands a crossing of the submesh boundary to the boundary visitor where it is one of the mesh
    // boundary inside the box (a face to another brick's cell lies outside the box, or on its
    // plane), within rounding: a mesh boundary on the box's face (the root box's) is crossed
    // where the box is, give or take the rounding of either. False when the visitor asked to stop.
    bool reportBoundary(const FaceHit& h, bool entering) const {
        if (!onBoundary_ || h.t < tb0_ - tol_ || h.t > tb1_ + tol_ ||
            format::linkOf(b_.words[h.face]) != format::kLinkOutsideMesh)
            return true;
        return (*onBoundary_)(BoundaryCrossing{brickIndex_, h, entering});
    }

    // Crossing `s` leads into a cell of the current zero-length run.
    [[nodiscard]] bool leadsIntoRun(FaceSide s) const {
        return !leavesSubmesh(s) && run_.has(pb_.walker.cellOf({s.face, !s.cellInFront}));
    }

    // Hands the part of the cell's segment inside the brick's box to the visitor; false when it
    // asked to stop.
    bool emitSegment(FaceSide cell, std::uint32_t cellIndex, const FaceHit& entry,
                     const FaceHit& exit) {
        Segment s;
        s.brick = brickIndex_;
        s.cell = cell;
        s.cellIndex = cellIndex;
        s.entry = entry;
        s.exit = exit;
        s.t0 = std::clamp(entry.t, tb0_, tb1_);
        s.t1 = std::clamp(exit.t, tb0_, tb1_);
        if (!(s.t1 > s.t0)) return true;
        stats_.length += s.t1 - s.t0;
        ++stats_.cells;
        return !onSegment_ || (*onSegment_)(s);
    }

    const PreparedBrick& pb_;
    std::uint32_t brickIndex_;
    const Ray& ray_;
    double tb0_, tb1_; // the ray's interval inside the brick's box
    const SegmentVisitor* onSegment_;
    const BoundaryVisitor* onBoundary_;
    RayStats& stats_;
    const detail::BrickArrays& b_;
    detail::RayFrame frame_, setupFrame_;
    double tol_;
    std::uint64_t maxSteps_;
    std::size_t maxCellFaces_;
    ZeroLengthRun run_;
};

} // namespace

ViewSpace makeViewSpace(const Scene& scene, const Vec3& right, const Vec3& direction) {
    ViewSpace v;
    makeViewSpace(scene, right, direction, v);
    return v;
}

void makeViewSpace(const Scene& scene, const Vec3& right, const Vec3& direction, ViewSpace& v) {
    v.e0 = right;
    v.e1 = cross(direction, right);
    v.e2 = direction;
    v.starts.resize(scene.brickCount());
    std::size_t total = 0;
    for (std::size_t i = 0; i < scene.brickCount(); ++i)
        v.starts[i] = total, total += scene.brick(i).positions.size();
    if (v.capacity < total) { // (a copy made again keeps its memory)
        v.positions.reset();
        v.positions = std::make_unique_for_overwrite<double[]>(total);
        v.capacity = total;
        adviseHugePages(v.positions.get(), total * sizeof(double));
    }
    tbb::parallel_for(std::size_t(0), scene.brickCount(), [&](std::size_t i) {
        const std::vector<double>& p = scene.brick(i).positions;
        double* q = v.positions.get() + v.starts[i];
        for (std::size_t k = 0; k + 2 < p.size(); k += 3) {
            const Vec3 x{p[k], p[k + 1], p[k + 2]};
            q[k] = dot(v.e0, x), q[k + 1] = dot(v.e1, x), q[k + 2] = dot(v.e2, x);
        }
    });
}

bool detail::boundaryCrossings(const PreparedBrick& pb, std::uint32_t brickIndex,
                               const detail::RayFrame& ray, double tb0, double tb1,
                               const BoundaryVisitor& onBoundary) {
    const double tol = 1e-9 * pb.scale + 1e-12 * std::fabs(tb1);
    RecentEntries reported; // the faces crossed at the current t (an edge: two faces, one crossing)
    double t = tb0 - tol;   // (a boundary on the box's face: see reportBoundary)
    for (;;) {
        BoundaryCrossing c;
        c.brick = brickIndex;
        if (!nextMeshBoundaryCrossing(*pb.boundary, ray, t, tb1 + tol, reported.list(t, tol), c.hit,
                                      c.entering))
            return true;
        const bool repeat = !reported.list(c.hit.t, tol).empty();
        if (repeat && reported.n == RecentEntries::kMax) return true; // (a vertex of 16 faces)
        reported.note(c.hit.face, c.hit.t, tol);
        t = c.hit.t;
        if (!repeat && !onBoundary(c)) return false;
    }
}

namespace {

// One brick of a ray's trace: the walk (or what the brick's class asks for instead) over the
// ray's interval in its box. False when a visitor asked to stop the ray.
bool traceBrick(const Scene& scene, const Ray& ray, std::uint32_t i, const SegmentVisitor* visitor,
                const ViewSpace* view, const TraceExtras& extras, RayStats& stats) {
    const PreparedBrick& pb = scene.brick(i);
    const BoundaryVisitor* onBoundary = extras.onBoundary;
    const std::uint8_t kind = extras.skipVolume.empty() ? 0 : extras.skipVolume[i];
    if (kind == kBrickElsewhere) return true;
    const bool structured = kind == 2 && extras.onStructured;
    const bool skip = kind != 0 && !structured;
    if (skip && !onBoundary) return true;
    const auto [tb0, tb1] = detail::boxInterval(ray, pb.lo, pb.hi, scene.boxTop());
    if (!(tb0 < tb1) || !pb.boundary->scene) return true;
    const Vec3 local = pb.local(ray.origin);
    const detail::RayFrame setup(local, ray.direction);
    if (structured) return (*extras.onStructured)(i, tb0, tb1);
    if (skip) return detail::boundaryCrossings(pb, i, setup, tb0, tb1, *onBoundary);
    if (view) {
        detail::BrickArrays b = pb.boundary->arrays;
        b.pos = view->brickPositions(i);
        const Vec3 o{dot(view->e0, local), dot(view->e1, local), dot(view->e2, local)};
        return BrickWalk<true>(pb, i, ray, tb0, tb1, visitor, onBoundary, stats, b,
                               detail::RayFrame::alongZ(o), setup)
            .run();
    }
    return BrickWalk<false>(pb, i, ray, tb0, tb1, visitor, onBoundary, stats, pb.boundary->arrays,
                            setup, setup)
        .run();
}

// The kD tree's nodes still to visit, deepest last: a fixed array for every sensible tree, a
// vector beyond (a tree deeper than 64 levels is valid, only unusual).
class NodeStack {
public:
    void push(std::uint32_t n) {
        if (size_ < inline_.size())
            inline_[size_] = n;
        else
            more_.push_back(n);
        ++size_;
    }
    [[nodiscard]] bool empty() const { return size_ == 0; }
    std::uint32_t pop() {
        --size_;
        if (size_ < inline_.size()) return inline_[size_];
        const std::uint32_t n = more_.back();
        more_.pop_back();
        return n;
    }

private:
    std::array<std::uint32_t, 64> inline_;
    std::vector<std::uint32_t> more_;
    std::size_t size_ = 0;
};

} // namespace

RayStats traceRay(const Scene& scene, const Ray& ray, std::span<const std::uint32_t> order,
                  const SegmentVisitor& onSegment, const ViewSpace* view,
                  const TraceExtras& extras) {
    RayStats stats;
    const SegmentVisitor* visitor = onSegment ? &onSegment : nullptr;
    for (const std::uint32_t i : order)
        if (!traceBrick(scene, ray, i, visitor, view, extras, stats)) break;
    stats.lost = stats.lostEvents > 0;
    return stats;
}

RayStats traceRay(const Scene& scene, const Ray& ray, const SegmentVisitor& onSegment,
                  const ViewSpace* view, const TraceExtras& extras) {
    RayStats stats;
    const SegmentVisitor* visitor = onSegment ? &onSegment : nullptr;
    const std::vector<format::KdNode>& nodes = scene.file().nodes;
    if (nodes.empty()) return stats;
    // Front to back along the ray: the near child of a split is the low one when the ray runs
    // up the split's axis (format::bricksFrontToBack's rule; any order that is front to back
    // for the ray gives its bricks in the same sequence, the boxes being disjoint). A subtree
    // whose box the ray misses is skipped whole: its bricks' boxes lie inside it, so the ray
    // misses each of them too (boxInterval's interval of a box holds that of any box inside it,
    // rounding included).
    NodeStack stack;
    stack.push(0);
    while (!stack.empty()) {
        const std::uint32_t n = stack.pop();
        const format::KdNode& node = nodes[n];
        if (node.axis == format::KdNode::kLeaf) {
            if (!traceBrick(scene, ray, node.low, visitor, view, extras, stats)) break;
            continue;
        }
        const auto [t0, t1] =
            detail::boxInterval(ray, scene.nodeLo(n), scene.nodeHi(n), scene.boxTop());
        if (!(t0 < t1)) continue;
        const bool lowFirst = ray.direction[node.axis] > 0;
        stack.push(lowFirst ? node.high : node.low);
        stack.push(lowFirst ? node.low : node.high);
    }
    stats.lost = stats.lostEvents > 0;
    return stats;
}

RayStats traceRay(const Scene& scene, const Ray& ray) {
    return traceRay(scene, ray, SegmentVisitor{});
}

} // namespace tsfsl::render
