// What the GPU ray caster keeps per ray between its passes (GpuRayCaster.cpp, paper §4): the
// state of render/'s BrickWalk for the ray and the brick being walked, so that a walk may stop
// between any two steps and go on in the next dispatch (llvmpipe cuts an invocation off after
// 65,535 loop iterations), and the ray setup's search for the next entry may run as raster passes
// in between (§4.2). Also the brick's uniforms and the entry crossing that both the raster passes
// and RayCast.comp's kPassEnter compute.
//
// The band: the state buffers hold the pixels of rows [uBandY0, uBandY0 + uBandRows) of the image
// only (a buffer binding may hold at most GL_MAX_SHADER_STORAGE_BLOCK_SIZE bytes, 128 MiB on
// llvmpipe); pixel (x, y) of the image is state (y - uBandY0) * uWidth + x. The words and the
// positions are bound to the brick's own ranges, so every brick's base and vertexBase are 0.
//
// Compiled after FaceRecordConstants.glsl, RayFaceConstants.glsl, RayCastLayout.glsl,
// FaceRecord.glsl, RayFaceIntersection.glsl and BrickWalk.glsl.

// The ray of each pixel of the band (world frame): origin, then unit direction. tMin is 0 and
// tMax infinite, as render's primary rays.
layout(std430, binding = kRaysBinding) readonly buffer CastRays {
    double castRays[];
};

// BrickWalk::run's locals and members for one ray (RecentEntries, ZeroLengthRun, tFrom, the cell
// and the entry of walkSubmesh's loop), its RayStats and its colour so far.
struct RayState {
    double tb0, tb1; // the ray's interval inside the brick's box
    double tFrom;    // where the next entry into the submesh is looked for
    double recentT;  // RecentEntries::t
    double runT;     // ZeroLengthRun::t
    double length;   // RayStats::length
    double entryT, entryW0, entryW1, entryW2; // the FaceHit the current cell was entered by
    double r, g, b, a;                         // Radiance
    uint phase;
    uint cellFace, cellInFront; // the cell, as its side of the entry face
    uint entryFace, entryV0, entryV1, entryV2;
    uint walkSteps; // walkSubmesh's steps
    uint steps, cells, lostEvents, foldedCells, segments;
    uint recentN, runN;
    uint recent[kRecentEntries];
    uint run[kZeroLengthRunCells];
};
layout(std430, binding = kStatesBinding) buffer CastStates {
    RayState states[];
};
// The raster passes' atomic minima per pixel: the high and low words of the nearest entry's key
// and its face (0xFFFFFFFF: none).
layout(std430, binding = kSelectBinding) buffer CastSelect {
    uint select[];
};
layout(std430, binding = kCountersBinding) buffer CastCounters {
    uint counters[];
};
// The brick's boundary faces (format::Brick::boundaryFaces), for the raster passes.
layout(std430, binding = kBoundaryBinding) readonly buffer CastBoundary {
    uint boundaryFaces[];
};

uniform uint uWidth, uHeight; // the image
uniform uint uBandY0, uBandRows;
// The brick: its array's size, its cell count and BrickWalker face count (the walk's bounds), its
// index width, its origin and box, the top of the whole tree's box (boxInterval), its length
// scale and the sphere slack that follows from it (format/BrickScale.hpp).
uniform uint uWordCount, uCellCount, uFaceCount;
uniform bool uBits16;
uniform dvec3 uBrickOrigin, uBrickLo, uBrickHi, uBoxTop;
uniform double uBrickScale, uSphereSlack;

BrickArrays castBrick() {
    BrickArrays b;
    b.base = 0u;
    b.vertexBase = 0u;
    b.bits16 = uBits16;
    b.sphereSlack = uSphereSlack;
    return b;
}
dvec3 rayOrigin(uint p) {
    return dvec3(castRays[6u * p], castRays[6u * p + 1u], castRays[6u * p + 2u]);
}
dvec3 rayDirection(uint p) {
    return dvec3(castRays[6u * p + 3u], castRays[6u * p + 4u], castRays[6u * p + 5u]);
}
// The BrickWalk of pixel p's ray through the brick: the ray brick-local, as traceRay's `setup`.
BrickWalk castWalk(uint p) {
    precise dvec3 local = rayOrigin(p) - uBrickOrigin;
    return brickWalk(castBrick(), uWordCount, uCellCount, uFaceCount,
                     rayFrame(local, rayDirection(p)), states[p].tb0, states[p].tb1, uBrickScale);
}

// std::nextafter(x, +infinity) for a finite x.
double nextUp(double x) {
    uvec2 u = unpackDouble2x32(x);
    if (x == 0.0lf) return packDouble2x32(uvec2(1u, 0u));
    bool up = x > 0.0lf;
    if (up) {
        u.x += 1u;
        if (u.x == 0u) u.y += 1u;
    } else {
        if (u.x == 0u) u.y -= 1u;
        u.x -= 1u;
    }
    return packDouble2x32(u);
}

// The ray setup's test of one boundary face (render/src/Scene.cpp: firstEntry and its Embree
// callback intersectEntry, as BrickWalk::run calls them): the ray enters the cell in front of
// `face` at t in [tFrom - tol, tb1], where a face the walk has already entered by at this ray
// position (RecentEntries) counts only beyond it. The nearest such crossing over all boundary
// faces is the entry.
bool entryCrossing(uint p, uint face, out FaceHit hit) {
    BrickWalk w = castWalk(p);
    precise double tMin = states[p].tFrom - w.tol;
    precise double excludeBefore = states[p].recentT + w.tol;
    bool excluded = false;
    if (!(states[p].tFrom > excludeBefore)) // RecentEntries::list
        for (uint i = 0u; i < states[p].recentN; ++i)
            if (states[p].recent[i] == face) excluded = true;
    hit.t = nextUp(w.tb1); // (firstEntry: t < hit.t kept)
    hit.face = 0u;
    hit.vertices = uvec3(0u);
    hit.weights = dvec3(0.0lf);
    return crossFace(w.b, w.frame, face, false, excluded ? walkMax(tMin, excludeBefore) : tMin,
                     hit);
}

// A key whose unsigned order is the order of the doubles (high word, low word).
uvec2 orderedKey(double t) {
    uvec2 u = unpackDouble2x32(t);
    if ((u.y & 0x80000000u) != 0u)
        u = ~u;
    else
        u.y |= 0x80000000u;
    return uvec2(u.y, u.x);
}
