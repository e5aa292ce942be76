// One ray's walk through one brick's submesh: render/src/BrickTraversal.cpp's CellCycle and the
// world-frame BrickWalk (BrickWalk<false>: walkSubmesh, findExit, exitAtEntryPoint, keepMoving with
// ZeroLengthRun, leavesSubmesh, leadsIntoRun, emitSegment) and formats' BrickWalker::cellOf,
// copied line by line to GLSL in double precision: the mesh traversal of paper §4.3.1 (Fig. 6: the
// outer loop steps from cell to cell, the inner loop, lines 6-23, finds the face by which the ray
// leaves the cell), on the words and positions of FaceRecord.glsl and RayFaceIntersection.glsl,
// whose crossFace decides every crossing exactly as the C++ one does. The walk starts from the
// entry FaceHit that the ray setup (§4.2) found, as walkSubmesh does, and ends where the ray
// leaves the submesh or the brick's box, or where the visitor stops it (walkStep: one step at a
// time, for kernels that stop between steps).
// tests/test_glsl_brick_walk.cpp walks the same rays from the same entries here and in C++
// (traceRay) and compares steps, segments, lengths and exits to the last bit.
//
// `precise` on every computed double, for the reason given in RayFaceIntersection.glsl (a fused
// or reassociated tolerance or sum would round differently from the C++, which is compiled with
// -ffp-contract=off). std::max and std::clamp are written out as the C++ library defines them
// (walkMax, walkClamp): GLSL's max and clamp leave NaN and the order of ties unspecified.
//
// Compiled after FaceRecordConstants.glsl, RayFaceConstants.glsl, FaceRecord.glsl and
// RayFaceIntersection.glsl, and after a layout that defines kWalkGoingOn, kWalkedLeftSubmesh,
// kWalkedLeftBox and kWalkedStopped (WalkRaysLayout.glsl or RayCastLayout.glsl, generated from
// viewer/include/tsfsl/viewer/WalkRays.hpp, their one home). The kernel defines visitSegment.

double walkInfinity() {
    return packDouble2x32(uvec2(0u, 0x7FF00000u)); // +infinity (GLSL has no literal for it)
}
// std::max(a, b): b only if a < b.
double walkMax(double a, double b) {
    return (a < b) ? b : a;
}
// std::clamp(v, lo, hi).
double walkClamp(double v, double lo, double hi) {
    return v < lo ? lo : (hi < v ? hi : v);
}

// The work a walk has done in this invocation: the faces its cycles visited, each weighted by
// the triangles crossFace may test on it. llvmpipe cuts every invocation off after 65,535 loop
// iterations, all loops together (docs/viewer.md), so a kernel that walks many steps stops
// between steps when this passes its budget, keeps the walk's state and goes on in its next
// dispatch.
uint walkWork;
void countWork(BrickArrays b, uint face) {
    walkWork += 2u + decodeRecord(b.base, face, b.bits16).nPolygon;
}

// ---- CellCycle: the faces of one cell in the order of its cycle (Fig. 6, lines 13-22) ---------
// From `start` until the cycle comes back to it. A validated brick's cycles close; the bound on
// the faces, and on links that leave the array, keeps a damaged one from hanging the walk, and
// cycleClosed tells the two endings apart.
const uint kCycleGoing = 0u, kCycleClosed = 1u, kCycleBroken = 2u;
struct CellCycle {
    uint startFace;
    bool startInFront;
    uint face;
    bool inFront;
    uint left;
    uint state;
};
CellCycle cellCycle(FaceSide start, uint maxFaces) {
    return CellCycle(start.face, start.cellInFront, start.face, start.cellInFront, maxFaces,
                     kCycleGoing);
}
bool cycleDone(CellCycle c) {
    return c.state != kCycleGoing;
}
bool cycleClosed(CellCycle c) {
    return c.state == kCycleClosed;
}
FaceSide cycleSide(CellCycle c) {
    return FaceSide(c.face, c.inFront);
}
void cycleAdvance(BrickArrays b, uint nWords, inout CellCycle c) {
    countWork(b, c.face);
    uint face = c.face;
    bool inFront = c.inFront;
    stepOnCycle(b.base, face, inFront, b.bits16);
    c.face = face;
    c.inFront = inFront;
    if (face == c.startFace && inFront == c.startInFront)
        c.state = kCycleClosed;
    else if (face >= nWords || --c.left == 0u) // (an outside link is >= nWords)
        c.state = kCycleBroken;
}

// ---- BrickWalker::cellOf (formats/src/TsfslTraversal.cpp) -------------------------------------
// The local index of the cell on side `s`: behind a face, the back links lead (Fig. 6 lines
// 19-21) to the cell's first face; then along its sequence to the last face and the cell word.
// The C++ throws where the bounds are passed (a damaged brick); a validated brick never gets
// there, and this returns kCellOfNoCycle instead (no cell has that index).
const uint kCellOfNoCycle = 0xFFFFFFFFu;
// (The loops end on a flag, not on returns inside them as in the C++: the same results. With the
// returns, llvmpipe (Mesa 22.3.6) gave 115 of 22,000 test walks other results, cellOf reading a
// word outside the sequence as if its loop had been cut short; see the loop budget in
// tests/test_glsl_brick_walk.cpp.)
uint cellOf(BrickArrays b, uint faceCount, FaceSide s) {
    uint face = s.face;
    bool inFront = s.cellInFront;
    bool broken = false;
    for (uint steps = 0u; !inFront && !broken; ++steps) {
        if (steps > faceCount)
            broken = true;
        else
            stepOnCycle(b.base, face, inFront, b.bits16);
    }
    uint pos = face;
    for (uint steps = 0u; !broken && !isLast(tsfslWords[b.base + pos]); ++steps) {
        if (steps > faceCount)
            broken = true;
        else
            pos = recordEnd(b.base, pos, b.bits16);
    }
    return broken ? kCellOfNoCycle : sequenceCell(b.base, pos, b.bits16);
}

// ---- the walk's state ---------------------------------------------------------------------------
// BrickWalk's constant members for one ray and brick (the world frame: frame_ == setupFrame_).
struct BrickWalk {
    BrickArrays b;
    uint nWords;
    uint faceCount; // the BrickWalker's (cellOf's bound)
    RayFrame frame;
    double tb0, tb1; // the ray's interval inside the brick's box
    double tol;
    uint maxSteps; // (std::uint64_t in the C++; 4 * nCells + 64 fits a uint for any brick here)
    uint maxCellFaces;
};

// The C++ constructor's initialisers, the same formulas.
BrickWalk brickWalk(BrickArrays b, uint nWords, uint nCells, uint faceCount, RayFrame frame,
                    double tb0, double tb1, double scale) {
    BrickWalk w;
    w.b = b;
    w.nWords = nWords;
    w.faceCount = faceCount;
    w.frame = frame;
    w.tb0 = tb0;
    w.tb1 = tb1;
    // Crossings computed from different triangles of one point differ by rounding; this is far
    // below any length that matters and far above that rounding.
    precise double tol = 1e-9lf * scale + 1e-12lf * abs(tb1);
    w.tol = tol;
    w.maxSteps = 4u * nCells + 64u;
    w.maxCellFaces = faceCount + 2u;
    return w;
}

// ZeroLengthRun: the cells crossed at one ray position by zero-length steps (see keepMoving).
// Its 64 mirrors std::array<std::uint32_t, 64> in render/src/BrickTraversal.cpp, which has no
// named constant to generate it from.
const uint kZeroLengthRunCells = 64u;
struct ZeroLengthRun {
    uint cells[kZeroLengthRunCells];
    uint n;
    double t;
};
ZeroLengthRun walkRun; // BrickWalk's run_: one per invocation, as one per ray in the C++

bool runHas(uint c) {
    for (uint i = 0u; i < walkRun.n; ++i)
        if (walkRun.cells[i] == c) return true;
    return false;
}
void runAdd(uint c) {
    if (!runHas(c) && walkRun.n < kZeroLengthRunCells) walkRun.cells[walkRun.n++] = c;
}

// RayStats' counters of one walk.
struct WalkStats {
    uint steps;
    uint lostEvents;
    uint foldedCells;
    uint cells;
    double length;
};
WalkStats walkStats;

// The SegmentVisitor: each kernel that walks defines it. It is handed each segment with t1 > t0
// (the part inside the brick's box, t0 <= t1) and returns false to stop the ray.
bool visitSegment(uint cellIndex, FaceHit entry, FaceHit exit, double t0, double t1);

// A fresh walk's run_ and stats (the C++ BrickWalk and RayStats as constructed).
void walkBegin() {
    for (uint i = 0u; i < kZeroLengthRunCells; ++i)
        walkRun.cells[i] = 0u; // (cells{})
    walkRun.n = 0u;
    walkRun.t = -walkInfinity();
    walkStats.steps = 0u;
    walkStats.lostEvents = 0u;
    walkStats.foldedCells = 0u;
    walkStats.cells = 0u;
    walkStats.length = 0.0lf;
}

// How a cell is left: the face and side the ray crosses last, and the cell's local index.
struct CellExit {
    FaceHit hit;
    bool cellInFront; // the cell is in front of hit.face (its exit side)
    uint cellIndex;
};
FaceSide exitSide(CellExit e) {
    return FaceSide(e.hit.face, e.cellInFront);
}

// ---- the walk (BrickWalk<false>'s members) ----------------------------------------------------
// Crossing `s` (a cell's side of a face) leaves the submesh: the cell is in front of a face whose
// back link is outside (the mesh or the brick).
bool leavesSubmesh(BrickWalk w, FaceSide s) {
    return s.cellInFront && isOutside(linkOf(tsfslWords[w.b.base + s.face]));
}
// Crossing `s` leads into a cell of the current zero-length run.
bool leadsIntoRun(BrickWalk w, FaceSide s) {
    return !leavesSubmesh(w, s) &&
           runHas(cellOf(w.b, w.faceCount, FaceSide(s.face, !s.cellInFront)));
}

// No exit at or beyond the entry. Either the exit is at the entry point and its crossing was
// computed (from another triangle) a rounding error before it — a ray through an edge or a
// vertex — or the cell's triangulated boundary folds over itself there. Either way, step out
// through the exit crossed last before the entry, at the entry point: a zero-length step.
bool exitAtEntryPoint(BrickWalk w, FaceSide cell, double tEntry, inout CellExit exit) {
    precise double inf = walkInfinity();
    precise double best = -inf;
    bool found = false;
    for (CellCycle cycle = cellCycle(cell, w.maxCellFaces); !cycleDone(cycle);
         cycleAdvance(w.b, w.nWords, cycle)) {
        FaceSide s = cycleSide(cycle);
        FaceHit h;
        h.t = tEntry;
        if (crossFace(w.b, w.frame, s.face, s.cellInFront, -inf, h) && h.t > best) {
            best = h.t;
            exit.hit = h;
            exit.cellInFront = s.cellInFront;
            found = true;
        }
    }
    precise double before = tEntry - w.tol;
    if (found && exit.hit.t < before) ++walkStats.foldedCells;
    return found;
}

// Fig. 6's inner loop: the nearest crossing at or beyond the entry among all the cell's faces.
// False for a lost ray: no way out of the cell at all, or a cycle that does not close. (The
// world-frame walk has no other frame to ask: findExitInSetupFrame is false there, and left out;
// so every entry after the first step is a crossing this walk computed, enteredHere.) An entry
// face that is a triangle crossed here is not tested again: it could only say no.
bool findExit(BrickWalk w, FaceSide cell, double tEntry, bool enteredHere, inout CellExit exit) {
    exit.hit.t = walkInfinity();
    bool found = false;
    CellCycle cycle = cellCycle(cell, w.maxCellFaces);
    if (enteredHere && shapeOf(tsfslWords[w.b.base + cell.face]) == 3u) {
        if (cycle.inFront && isLast(tsfslWords[w.b.base + cell.face]))
            exit.cellIndex = sequenceCell(w.b.base, cell.face, w.b.bits16);
        cycleAdvance(w.b, w.nWords, cycle);
    }
    for (; !cycleDone(cycle); cycleAdvance(w.b, w.nWords, cycle)) {
        uint face = cycle.face;
        bool inFront = cycle.inFront;
        if (crossFace(w.b, w.frame, face, inFront, tEntry, exit.hit)) {
            found = true;
            exit.cellInFront = inFront;
        }
        if (inFront && isLast(tsfslWords[w.b.base + face]))
            exit.cellIndex = sequenceCell(w.b.base, face, w.b.bits16);
    }
    if (!cycleClosed(cycle)) return false;
    return found || exitAtEntryPoint(w, cell, tEntry, exit);
}

// Zero-length steps: a ray through a vertex (or along an edge) crosses the cells around it at one
// point, and with non-planar faces the nearest-exit rule can lead back to a cell already passed
// at that point, round and round. The cells of such a run are remembered; a step back into one of
// them is replaced by the nearest exit into a cell not in the run, or else by the nearest exit
// beyond the point.
void keepMoving(BrickWalk w, FaceSide cell, double tEntry, inout CellExit exit) {
    precise double beyond = tEntry + w.tol;
    if (exit.hit.t > beyond) {
        walkRun.n = 0u;
        return;
    }
    precise double runEnd = walkRun.t + w.tol;
    if (tEntry > runEnd) {
        walkRun.n = 0u;
        walkRun.t = tEntry;
    }
    runAdd(exit.cellIndex);
    if (!leadsIntoRun(w, exitSide(exit))) return;
    // The rare path: the cycle again, for the nearest exit at t >= tEntry - tol that does not
    // lead into the run; `exit` stays as it is if there is none.
    FaceHit best;
    best.t = walkInfinity();
    bool bestInFront = false, found = false;
    precise double from = tEntry - w.tol;
    for (CellCycle cycle = cellCycle(cell, w.maxCellFaces); !cycleDone(cycle);
         cycleAdvance(w.b, w.nWords, cycle)) {
        FaceSide s = cycleSide(cycle);
        FaceHit h;
        h.t = best.t;
        if (crossFace(w.b, w.frame, s.face, s.cellInFront, from, h) && !leadsIntoRun(w, s)) {
            best = h;
            bestInFront = s.cellInFront;
            found = true;
        }
    }
    if (found) {
        exit.hit = best;
        exit.cellInFront = bestInFront;
    }
}

// Hands the part of the cell's segment inside the brick's box to the visitor, counted as
// RayStats counts it; false when the visitor asked to stop.
bool emitSegment(BrickWalk w, uint cellIndex, FaceHit entry, FaceHit exit) {
    precise double t0 = walkClamp(entry.t, w.tb0, w.tb1);
    precise double t1 = walkClamp(exit.t, w.tb0, w.tb1);
    if (!(t1 > t0)) return true;
    precise double length = walkStats.length + (t1 - t0);
    walkStats.length = length;
    ++walkStats.cells;
    return visitSegment(cellIndex, entry, exit, t0, t1);
}

// One step of Fig. 6's outer loop from `cell`, entered at `entry`: walkSubmesh's loop body, so
// that a kernel can stop between steps and go on later. `steps` counts the steps of this walk
// through the submesh (the C++ loop variable). Returns kWalkGoingOn with `cell` and `entry` the
// next cell's, or how the walk ended (kWalkedLeftSubmesh, kWalkedLeftBox, kWalkedStopped); on
// kWalkedLeftSubmesh, tFrom is where to look for the next entry (also after a lost walk: just
// beyond where it was lost).
uint walkStep(BrickWalk w, inout FaceSide cell, inout FaceHit entry, inout uint steps,
              inout double tFrom) {
    ++steps;
    ++walkStats.steps;
    CellExit exit;
    exit.hit.t = 0.0lf;
    exit.hit.face = 0u;
    exit.hit.vertices = uvec3(0u);
    exit.hit.weights = dvec3(0.0lf);
    exit.cellInFront = false;
    exit.cellIndex = 0u;
    // (steps: a cycle of zero-length steps gives the ray up here)
    if (steps > w.maxSteps || !findExit(w, cell, entry.t, steps > 1u, exit)) {
        ++walkStats.lostEvents;
        precise double beyond = entry.t + w.tol;
        tFrom = beyond;
        return kWalkedLeftSubmesh;
    }
    keepMoving(w, cell, entry.t, exit);
    exit.hit.t = walkMax(exit.hit.t, entry.t);
    if (!emitSegment(w, exit.cellIndex, entry, exit.hit)) return kWalkedStopped;
    if (exit.hit.t >= w.tb1) return kWalkedLeftBox;
    if (leavesSubmesh(w, exitSide(exit))) {
        tFrom = exit.hit.t;
        return kWalkedLeftSubmesh;
    }
    // Step to the neighbour: the exit face seen from its other side (Fig. 6 line 26).
    cell = FaceSide(exit.hit.face, !exit.cellInFront);
    entry = exit.hit;
    return kWalkGoingOn;
}

// Fig. 6's outer loop from the boundary face `entry`, cell to cell (BrickWalk::walkSubmesh), all
// in one invocation.
uint walkSubmesh(BrickWalk w, FaceHit entry, inout double tFrom) {
    FaceSide cell = FaceSide(entry.face, true); // a boundary face's own cell is the one in front
    uint steps = 0u;
    uint walked = kWalkGoingOn;
    while (walked == kWalkGoingOn)
        walked = walkStep(w, cell, entry, steps, tFrom);
    return walked;
}
