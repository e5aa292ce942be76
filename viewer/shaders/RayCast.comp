// The GPU ray caster's compute passes over the pixels of a rectangle of the band (uPass; the host
// runs them as GpuRayCaster.cpp describes): a band's rays begin; each brick in front-to-back kD
// order (paper §4.1) gives each ray its box interval; the entry the raster passes chose
// (EntryRaster.frag, §4.2) starts a walk; walk passes step the rays through the submesh (§4.3.1,
// Fig. 6: BrickWalk.glsl's walkStep, as render's BrickWalk) and integrate each segment (§4.3.3,
// as render's Renderer.cpp integrateSegment, cell and linear sampling), until each ray has left
// the submesh (it seeks its next entry), left the brick's box, or become opaque (early ray
// termination); last the band's pixels are written.
//
// Compiled after FaceRecordConstants.glsl, RayFaceConstants.glsl, RayCastLayout.glsl,
// FaceRecord.glsl, RayFaceIntersection.glsl, BrickWalk.glsl and RayCastState.glsl.

layout(local_size_x = 8, local_size_y = 8) in;

uniform uint uPass;
uniform uvec2 uRectOrigin, uRectSize; // in image pixels, inside the band
uniform uint uMode, uSampling;
uniform double uTransferLo, uTransferScale, uTransferDensity; // TransferFunction's lo_, scale_
uniform vec3 uBackground;
uniform double uTerminationOpacity;

// The brick's values of the field (per cell or per vertex, as stored).
layout(std430, binding = kFieldBinding) readonly buffer CastField {
    float fieldValues[];
};
// TransferFunction's table: r, g, b, opacity per entry.
layout(std430, binding = kTransferBinding) readonly buffer CastTransfer {
    vec4 transferTable[];
};
layout(std430, binding = kPixelsBinding) writeonly buffer CastPixels {
    float pixels[]; // the image, rows from the top, channels per pixel
};
layout(std430, binding = kPixelStatsBinding) writeonly buffer CastPixelStats {
    uint pixelStats[]; // kPixelStatCount per pixel of the image
};

// ---- emission-absorption (render/include/tsfsl/render/EmissionAbsorption.hpp) ----------------
struct TransferSample {
    vec3 color;
    double sigma;
};
// TransferFunction::operator().
TransferSample transfer(double s) {
    uint size = uint(transferTable.length());
    precise double x = (s - uTransferLo) * uTransferScale;
    if (!(x > 0.0lf)) x = 0.0lf; // std::fmax(x, 0): NaN lands on the low end
    precise double t = x < double(size - 1u) ? x : double(size - 1u);
    int i = min(int(t), int(size) - 2);
    float w = float(t - double(i));
    vec4 a = transferTable[i], b = transferTable[i + 1];
    TransferSample out_;
    out_.color = a.rgb + w * (b.rgb - a.rgb);
    out_.sigma = uTransferDensity * double(a.w + w * (b.w - a.w));
    return out_;
}
// -expm1(-x) for x >= 0: GLSL has no exp in double, so a series where the float exp would lose
// the digits that matter (the error of both is below 1e-5 relative).
double absorbed(double x) {
    if (x < 0.01lf) {
        precise double y = x * (1.0lf - x * (0.5lf - x * (1.0lf / 6.0lf - x * (1.0lf / 24.0lf))));
        return y;
    }
    return 1.0lf - double(exp(-float(x)));
}

double accR, accG, accB, accA; // the ray's Radiance while it walks
uint segments;

void compositePiece(TransferSample sa, TransferSample sb, double len) {
    precise double sigma = 0.5lf * (sa.sigma + sb.sigma);
    precise double alpha = absorbed(sigma * len);
    precise double w = (1.0lf - accA) * alpha * 0.5lf;
    precise double r = accR + w * (double(sa.color.r) + double(sb.color.r));
    precise double g = accG + w * (double(sa.color.g) + double(sb.color.g));
    precise double b = accB + w * (double(sa.color.b) + double(sb.color.b));
    precise double a = accA + (1.0lf - accA) * alpha;
    accR = r, accG = g, accB = b, accA = a;
}
void compositeConstant(TransferSample s, double len) {
    precise double alpha = absorbed(s.sigma * len);
    precise double w = (1.0lf - accA) * alpha;
    precise double r = accR + w * double(s.color.r);
    precise double g = accG + w * double(s.color.g);
    precise double b = accB + w * double(s.color.b);
    precise double a = accA + (1.0lf - accA) * alpha;
    accR = r, accG = g, accB = b, accA = a;
}

// The value of a point field at a face crossing (barycentric on the hit triangle).
double faceValue(FaceHit h) {
    precise double v = h.weights[0] * double(fieldValues[h.vertices[0]]) +
                       h.weights[1] * double(fieldValues[h.vertices[1]]) +
                       h.weights[2] * double(fieldValues[h.vertices[2]]);
    return v;
}

// BrickWalk.glsl's visitor: integrateSegment for cell and linear sampling, then early ray
// termination. Thickness and cells need no visitor (render passes none): the walk goes on.
bool visitSegment(uint cellIndex, FaceHit entry, FaceHit exit, double t0, double t1) {
    if (uMode != kModeColor) return true;
    ++segments;
    precise double len = t1 - t0;
    if (uSampling == kSamplingCell) {
        compositeConstant(transfer(double(fieldValues[cellIndex])), len);
    } else {
        // Face values, then the values at the clipped ends by linear interpolation between them.
        double fe = faceValue(entry), fx = faceValue(exit);
        precise double span = exit.t - entry.t;
        precise double v0 = span > 0.0lf ? fe + (fx - fe) * ((t0 - entry.t) / span) : fe;
        precise double v1 = span > 0.0lf ? fe + (fx - fe) * ((t1 - entry.t) / span) : fe;
        compositePiece(transfer(v0), transfer(v1), len);
    }
    return accA < uTerminationOpacity;
}

// ---- the passes -------------------------------------------------------------------------------
void beginBand(uint p) {
    states[p].phase = kPhaseIdle;
    states[p].length = 0.0lf;
    states[p].r = 0.0lf;
    states[p].g = 0.0lf;
    states[p].b = 0.0lf;
    states[p].a = 0.0lf;
    states[p].steps = 0u;
    states[p].cells = 0u;
    states[p].lostEvents = 0u;
    states[p].foldedCells = 0u;
    states[p].segments = 0u;
    select[3u * p] = 0xFFFFFFFFu;
    select[3u * p + 1u] = 0xFFFFFFFFu;
    select[3u * p + 2u] = 0xFFFFFFFFu;
}

// traceRay's box test (render/src/BoxInterval.hpp, boxInterval) and BrickWalk's construction.
void beginBrick(uint p) {
    if (states[p].phase == kPhaseDone) return;
    dvec3 o = rayOrigin(p), d = rayDirection(p);
    precise double t0 = 0.0lf, t1 = walkInfinity(); // (Ray's tMin, tMax)
    bool empty = false;
    for (int a = 0; a < 3 && !empty; ++a) {
        double l = uBrickLo[a], h = uBrickHi[a];
        if (d[a] == 0.0lf) {
            if (o[a] < l || o[a] > h || (o[a] == h && h < uBoxTop[a])) empty = true;
            continue;
        }
        precise double ta = (l - o[a]) / d[a], tb = (h - o[a]) / d[a];
        if (ta > tb) {
            precise double s = ta;
            ta = tb;
            tb = s;
        }
        t0 = walkMax(t0, ta);
        t1 = tb < t1 ? tb : t1; // std::min(t1, tb)
    }
    if (empty || !(t0 < t1)) {
        states[p].phase = kPhaseIdle;
        return;
    }
    states[p].tb0 = t0;
    states[p].tb1 = t1;
    states[p].tFrom = 0.0lf; // the ray's tMin
    states[p].recentN = 0u;
    states[p].recentT = -walkInfinity();
    states[p].runN = 0u;
    states[p].runT = -walkInfinity();
    states[p].phase = kPhaseSeeking;
    atomicAdd(counters[kCounterSeeking], 1u);
}

// BrickWalk::run after firstEntry: the entry the raster passes chose, or none (the ray is done
// with this brick).
void enter(uint p) {
    if (states[p].phase != kPhaseSeeking) return;
    uint face = select[3u * p + 2u];
    select[3u * p] = 0xFFFFFFFFu;
    select[3u * p + 1u] = 0xFFFFFFFFu;
    select[3u * p + 2u] = 0xFFFFFFFFu;
    FaceHit entry;
    if (face == 0xFFFFFFFFu || !entryCrossing(p, face, entry)) {
        states[p].phase = kPhaseIdle;
        return;
    }
    // recent.note(entry.face, entry.t, tol)
    double tol = castWalk(p).tol;
    precise double recentEnd = states[p].recentT + tol;
    if (entry.t > recentEnd) {
        states[p].recentN = 0u;
        states[p].recentT = entry.t;
    }
    if (states[p].recentN < kRecentEntries) states[p].recent[states[p].recentN++] = entry.face;
    entry.t = walkMax(entry.t, states[p].tFrom);
    states[p].cellFace = entry.face;
    states[p].cellInFront = 1u; // a boundary face's own cell is the one in front
    states[p].entryT = entry.t;
    states[p].entryFace = entry.face;
    states[p].entryV0 = entry.vertices[0];
    states[p].entryV1 = entry.vertices[1];
    states[p].entryV2 = entry.vertices[2];
    states[p].entryW0 = entry.weights[0];
    states[p].entryW1 = entry.weights[1];
    states[p].entryW2 = entry.weights[2];
    states[p].walkSteps = 0u;
    states[p].phase = kPhaseWalking;
    atomicAdd(counters[kCounterWalking], 1u);
}

// walkSubmesh's loop, from where the ray's last pass left it, until the walk ends or has done
// kWalkWorkPerPass work.
void walk(uint p) {
    if (states[p].phase != kPhaseWalking) return;
    BrickWalk w = castWalk(p);
    walkRun.n = states[p].runN;
    walkRun.t = states[p].runT;
    for (uint i = 0u; i < walkRun.n; ++i)
        walkRun.cells[i] = states[p].run[i];
    walkStats.steps = states[p].steps;
    walkStats.lostEvents = states[p].lostEvents;
    walkStats.foldedCells = states[p].foldedCells;
    walkStats.cells = states[p].cells;
    walkStats.length = states[p].length;
    accR = states[p].r, accG = states[p].g, accB = states[p].b, accA = states[p].a;
    segments = states[p].segments;
    FaceSide cell = FaceSide(states[p].cellFace, states[p].cellInFront != 0u);
    FaceHit entry;
    entry.t = states[p].entryT;
    entry.face = states[p].entryFace;
    entry.vertices = uvec3(states[p].entryV0, states[p].entryV1, states[p].entryV2);
    entry.weights = dvec3(states[p].entryW0, states[p].entryW1, states[p].entryW2);
    uint steps = states[p].walkSteps;
    double tFrom = states[p].tFrom;

    walkWork = 0u;
    uint walked = kWalkGoingOn;
    while (walked == kWalkGoingOn && walkWork < kWalkWorkPerPass)
        walked = walkStep(w, cell, entry, steps, tFrom);

    states[p].runN = walkRun.n;
    states[p].runT = walkRun.t;
    for (uint i = 0u; i < walkRun.n; ++i)
        states[p].run[i] = walkRun.cells[i];
    states[p].steps = walkStats.steps;
    states[p].lostEvents = walkStats.lostEvents;
    states[p].foldedCells = walkStats.foldedCells;
    states[p].cells = walkStats.cells;
    states[p].length = walkStats.length;
    states[p].r = accR, states[p].g = accG, states[p].b = accB, states[p].a = accA;
    states[p].segments = segments;
    states[p].cellFace = cell.face;
    states[p].cellInFront = cell.cellInFront ? 1u : 0u;
    states[p].entryT = entry.t;
    states[p].entryFace = entry.face;
    states[p].entryV0 = entry.vertices[0];
    states[p].entryV1 = entry.vertices[1];
    states[p].entryV2 = entry.vertices[2];
    states[p].entryW0 = entry.weights[0];
    states[p].entryW1 = entry.weights[1];
    states[p].entryW2 = entry.weights[2];
    states[p].walkSteps = steps;
    states[p].tFrom = tFrom;
    if (walked == kWalkGoingOn) {
        atomicAdd(counters[kCounterWalking], 1u);
    } else if (walked == kWalkedLeftSubmesh) {
        states[p].phase = kPhaseSeeking;
        atomicAdd(counters[kCounterSeeking], 1u);
    } else {
        states[p].phase = walked == kWalkedStopped ? kPhaseDone : kPhaseIdle;
    }
}

// The pixel as renderFrame writes it, and its counts.
void endBand(uint p, uint x, uint y) {
    uint at = y * uWidth + x;
    if (uMode == kModeColor) {
        precise double r = states[p].r + (1.0lf - states[p].a) * double(uBackground.r);
        precise double g = states[p].g + (1.0lf - states[p].a) * double(uBackground.g);
        precise double b = states[p].b + (1.0lf - states[p].a) * double(uBackground.b);
        pixels[3u * at] = float(r);
        pixels[3u * at + 1u] = float(g);
        pixels[3u * at + 2u] = float(b);
    } else {
        pixels[at] = uMode == kModeThickness ? float(states[p].length) : float(states[p].cells);
    }
    pixelStats[kPixelStatCount * at + kStatEntered] = states[p].cells > 0u ? 1u : 0u;
    pixelStats[kPixelStatCount * at + kStatLost] = states[p].lostEvents > 0u ? 1u : 0u;
    pixelStats[kPixelStatCount * at + kStatSteps] = states[p].steps;
    pixelStats[kPixelStatCount * at + kStatSegments] = states[p].segments;
}

void main() {
    if (gl_GlobalInvocationID.x >= uRectSize.x || gl_GlobalInvocationID.y >= uRectSize.y) return;
    uint x = uRectOrigin.x + gl_GlobalInvocationID.x, y = uRectOrigin.y + gl_GlobalInvocationID.y;
    uint p = (y - uBandY0) * uWidth + x;
    if (uPass == kPassBeginBand)
        beginBand(p);
    else if (uPass == kPassBeginBrick)
        beginBrick(p);
    else if (uPass == kPassEnter)
        enter(p);
    else if (uPass == kPassWalk)
        walk(p);
    else
        endBand(p, x, y);
}
