// The ray setup's raster passes (paper §4.2), per fragment of a boundary face's rectangle
// (EntryRaster.vert): the exact entry test of the CPU's ray setup (RayCastState.glsl's
// entryCrossing, in double precision), and the nearest entry per pixel as three atomic minima
// over three passes (uRasterPass): the high word of the crossing's ordered t, then among the
// crossings with that high word the low word, then among those at exactly that t the smallest
// face address. Re-entry into a non-convex submesh is depth peeling on t: RayCast.comp sets each
// ray's tFrom to where its walk left the submesh, and a crossing before it does not count.
//
// Compiled after FaceRecordConstants.glsl, RayFaceConstants.glsl, RayCastLayout.glsl,
// FaceRecord.glsl, RayFaceIntersection.glsl, BrickWalk.glsl and RayCastState.glsl.

uniform uint uRasterPass;

flat in uint vFace;

// BrickWalk.glsl's visitor, which no walk calls here.
bool visitSegment(uint cellIndex, FaceHit entry, FaceHit exit, double t0, double t1) {
    return true;
}

void main() {
    uint x = uint(gl_FragCoord.x), y = uint(gl_FragCoord.y);
    if (x >= uWidth || y < uBandY0 || y >= uBandY0 + uBandRows) return;
    uint p = (y - uBandY0) * uWidth + x;
    if (states[p].phase != kPhaseSeeking) return;
    FaceHit hit;
    if (!entryCrossing(p, vFace, hit)) return;
    uvec2 key = orderedKey(hit.t);
    if (uRasterPass == kRasterHighWord) {
        atomicMin(select[3u * p], key.x);
    } else if (uRasterPass == kRasterLowWord) {
        if (select[3u * p] == key.x) atomicMin(select[3u * p + 1u], key.y);
    } else if (select[3u * p] == key.x && select[3u * p + 1u] == key.y) {
        atomicMin(select[3u * p + 2u], vFace);
    }
}
