// The ray setup's raster passes (paper §4.2: "the boundary faces of the brick's submesh are
// rasterised"): each boundary face of the brick is drawn as the screen rectangle that holds its
// projected vertices, padded by a pixel, so that every pixel whose ray may cross the face gets a
// fragment; EntryRaster.frag then decides the crossing exactly, in double precision, as the CPU's
// ray setup does. (Rasterising the face's own triangles in float would miss or add pixels along
// its edges; the rectangle is conservative, and the exact test makes the choice.) A face with a
// vertex at or behind the eye's plane (perspective) covers the whole image.
//
// A face none of whose triangles faces the eye cannot be entered from it (crossTriangle with
// frontCell false asks for n . d > 0) and is left out, which halves the fragments: the test is in
// double precision with a margin of 1e-6 of |n| |d|, far beyond the exact test's rounding, so no
// face that the exact test could accept is dropped.
//
// Six vertices per face (two triangles), no vertex buffer: gl_VertexID names the face and the
// corner. Pixel coordinates follow render's Camera: x to the right from the image's left edge, y
// down from its top edge, pixel (px, py) covering [px, px + 1) x [py, py + 1); window y is that y,
// so gl_FragCoord.xy - 0.5 is the pixel.
//
// Compiled after FaceRecordConstants.glsl, RayFaceConstants.glsl, RayCastLayout.glsl,
// FaceRecord.glsl, RayFaceIntersection.glsl, BrickWalk.glsl and RayCastState.glsl.

uniform bool uPerspective;
uniform dvec3 uEye, uRight, uUp, uDirection;
// Orthographic: the world size of a pixel. Perspective: the world size of a pixel at distance 1.
uniform double uPixelWidth, uPixelHeight;

flat out uint vFace;

// BrickWalk.glsl's visitor, which no walk calls here.
bool visitSegment(uint cellIndex, FaceHit entry, FaceHit exit, double t0, double t1) {
    return true;
}

// Whether a ray from the eye (perspective) or along uDirection may enter the cell in front of
// triangle (i0, i1, i2) of the brick (brick-local eye `eye`).
bool mayEnter(BrickArrays b, dvec3 eye, uint i0, uint i1, uint i2) {
    dvec3 a = brickVertex(b, i0);
    dvec3 n = cross(brickVertex(b, i1) - a, brickVertex(b, i2) - a);
    dvec3 d = uPerspective ? a - eye : uDirection;
    return dot(n, d) >= -1e-6lf * length(n) * length(d);
}
bool faceMayBeEntered(BrickArrays b, FaceRecord rec) {
    dvec3 eye = uEye - uBrickOrigin;
    if (!hasCentroid(rec.shape)) { // triangle, quad
        uint v0 = brickIndex(b, rec, 0u), v2 = brickIndex(b, rec, 2u);
        return mayEnter(b, eye, v0, brickIndex(b, rec, 1u), v2) ||
               (rec.shape == 4u && mayEnter(b, eye, v0, v2, brickIndex(b, rec, 3u)));
    }
    uint n = rec.nPolygon;
    if (rec.shape == kShapeTriangulated) {
        for (uint k = 0u; k < rec.nTriangles; ++k) {
            uint t = 1u + n + 3u * k;
            if (mayEnter(b, eye, brickIndex(b, rec, t), brickIndex(b, rec, t + 1u),
                         brickIndex(b, rec, t + 2u)))
                return true;
        }
        return false;
    }
    uint c = brickIndex(b, rec, 0u);
    for (uint k = 0u; k < n; ++k)
        if (mayEnter(b, eye, c, brickIndex(b, rec, 1u + k), brickIndex(b, rec, 1u + (k + 1u) % n)))
            return true;
    return false;
}

void main() {
    uint k = uint(gl_VertexID) / 6u, corner = uint(gl_VertexID) % 6u;
    uint face = boundaryFaces[k];
    vFace = face;
    BrickArrays b = castBrick();
    FaceRecord rec = decodeRecord(0u, face, b.bits16);
    if (!faceMayBeEntered(b, rec)) {
        gl_Position = vec4(2.0, 2.0, 0.0, 1.0); // outside the image: no fragment
        return;
    }
    uint n = rec.nPolygon + (hasCentroid(rec.shape) ? 1u : 0u);
    double halfW = 0.5lf * double(uWidth), halfH = 0.5lf * double(uHeight);
    dvec2 lo = dvec2(1e300lf), hi = dvec2(-1e300lf);
    bool everywhere = false;
    for (uint i = 0u; i < n; ++i) {
        dvec3 rel = uBrickOrigin + brickVertex(b, brickIndex(b, rec, i)) - uEye;
        double x = dot(rel, uRight), y = dot(rel, uUp);
        if (uPerspective) {
            double depth = dot(rel, uDirection);
            if (!(depth > 0.0lf)) everywhere = true;
            x /= depth;
            y /= depth;
        }
        dvec2 q = dvec2(halfW + x / uPixelWidth, halfH - y / uPixelHeight);
        lo = min(lo, q);
        hi = max(hi, q);
    }
    // (a rectangle far outside the image is clamped to just beyond it: float holds it then)
    dvec2 edge = dvec2(double(uWidth), double(uHeight));
    lo = everywhere ? dvec2(-1.0lf) : clamp(lo - 1.0lf, dvec2(-1.0lf), edge + 1.0lf);
    hi = everywhere ? edge + 1.0lf : clamp(hi + 1.0lf, dvec2(-1.0lf), edge + 1.0lf);
    // corners 0-5: (lo.x, lo.y), (hi.x, lo.y), (hi.x, hi.y), (lo.x, lo.y), (hi.x, hi.y), (lo.x, hi.y)
    bool right = corner == 1u || corner == 2u || corner == 4u;
    bool top = corner == 2u || corner == 4u || corner == 5u;
    vec2 q = vec2(right ? hi.x : lo.x, top ? hi.y : lo.y);
    gl_Position = vec4(2.0 * q.x / float(uWidth) - 1.0, 2.0 * q.y / float(uHeight) - 1.0, 0.0, 1.0);
}
