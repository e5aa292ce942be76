// The ray-face intersection of render/src/RayFaceIntersection.hpp (paper §4.3.2), copied line by
// line to GLSL in double precision: the GPU ray caster crosses the same faces at the same t as
// render/ does on the CPU. tests/test_glsl_ray_face.cpp runs crossFace (and RayFrame) here and
// in C++ on the same words, positions and rays and compares every result to the last bit. (The
// C++ takes a fan of up to 64 vertices in two passes, its radial signs first as bit masks, which
// spares the CPU's branch predictor; the numbers and the order of the wedges are this loop's.)
//
// Triangles are tested with the watertight algorithm of Woop, Benthin and Wald, "Watertight
// ray/triangle intersection" (JCGT 2013): the vertices are sheared into a frame where the ray is
// the z axis, and the three 2D edge functions decide inside/outside. An edge shared by two
// triangles gets edge functions that are exact negatives of each other in the two (same
// products, subtraction swapped), so a ray through an edge or a vertex of a closed surface is
// never let through between the triangles of a face, the faces of a cell or the cells of a brick.
//
// Why `precise` everywhere below: the C++ is compiled with -ffp-contract=off, because a fused
// multiply-add (c.x * b.y - c.y * b.x as fma(c.x, b.y, -(c.y * b.x))) rounds one product and not
// the other, so the edge function of (b, c) is no longer the exact negative of that of (c, b) and
// a ray through the shared edge can pass between the two triangles. GLSL compilers may fuse and
// reassociate (Mesa's NIR fuses ffma64 on llvmpipe) unless the result is `precise` (GLSL 4.00,
// §4.7): every double computed here is declared precise, in every function (a callee's
// arithmetic is not reliably covered by the caller's precise), so the GPU does the very double
// operations of the C++, in its order, each rounded once.
//
// Positions: the SSBO at TSFSL_POSITIONS_BINDING holds each brick's brick-local float32 positions
// widened to double (3 per vertex, all bricks back to back), the values render/'s PreparedBrick
// computes with; a brick's vertex v is vertex vertexBase + v of the buffer. Rays are in the same
// brick-local frame. Trusted, as the C++: the brick must be valid (validateBrick).
//
// Compiled after FaceRecordConstants.glsl, RayFaceConstants.glsl and FaceRecord.glsl.

layout(std430, binding = TSFSL_POSITIONS_BINDING) readonly buffer TsfslPositions {
    double tsfslPositions[];
};

// ---- the ray frame (Woop et al. §3: the axis of largest |d| becomes z; shear to make d = +z) --
struct RayFrame {
    dvec3 o;
    dvec3 d;
    int kx, ky, kz;
    double sx, sy, sz;
};

RayFrame rayFrame(dvec3 origin, dvec3 direction) {
    RayFrame r;
    r.o = origin;
    r.d = direction;
    precise double ax = abs(r.d[0]), ay = abs(r.d[1]), az = abs(r.d[2]);
    r.kz = ax > ay ? (ax > az ? 0 : 2) : (ay > az ? 1 : 2);
    r.kx = (r.kz + 1) % 3;
    r.ky = (r.kx + 1) % 3;
    if (r.d[r.kz] < 0.0lf) { // keep the winding
        int swap = r.kx;
        r.kx = r.ky;
        r.ky = swap;
    }
    precise double sx = r.d[r.kx] / r.d[r.kz];
    precise double sy = r.d[r.ky] / r.d[r.kz];
    precise double sz = 1.0lf / r.d[r.kz];
    r.sx = sx;
    r.sy = sy;
    r.sz = sz;
    return r;
}

// Vertex p sheared into the ray frame (x, y, z as the C++ Sheared).
dvec3 shear(RayFrame r, dvec3 p) {
    precise double a = p[r.kx] - r.o[r.kx], b = p[r.ky] - r.o[r.ky], c = p[r.kz] - r.o[r.kz];
    precise double x = a - r.sx * c, y = b - r.sy * c, z = r.sz * c;
    return dvec3(x, y, z);
}

// Triangle (a, b, c), right-hand normal n. frontCell == true asks for rays with n . d < 0 (the
// ray leaves the cell in front of the face, which the normal points into), false for n . d > 0.
// On a hit with tMin <= t < tBest, stores t and the barycentric weights of a, b, c and returns
// true.
bool crossTriangle(RayFrame r, dvec3 pa, dvec3 pb, dvec3 pc, bool frontCell, double tMin,
                   double tBest, out double t, out dvec3 w) {
    precise dvec3 a = shear(r, pa), b = shear(r, pb), c = shear(r, pc);
    precise double u = c.x * b.y - c.y * b.x;
    precise double v = a.x * c.y - a.y * c.x;
    precise double x = b.x * a.y - b.y * a.x;
    if (frontCell) {
        if (u < 0.0lf || v < 0.0lf || x < 0.0lf) return false;
    } else {
        if (u > 0.0lf || v > 0.0lf || x > 0.0lf) return false;
    }
    precise double det = u + v + x;
    if (det == 0.0lf) return false; // edge-on: the ray lies in the triangle's plane
    precise double tt = (u * a.z + v * b.z + x * c.z) / det;
    if (!(tt >= tMin && tt < tBest)) return false; // also rejects NaN
    t = tt;
    precise double inv = 1.0lf / det;
    precise double w0 = u * inv, w1 = v * inv, w2 = x * inv;
    w = dvec3(w0, w1, w2);
    return true;
}

// ---- a brick's array and positions ------------------------------------------------------------
struct BrickArrays {
    uint base;       // the brick's first word in the words buffer
    uint vertexBase; // the brick's vertex 0 in the positions buffer
    bool bits16;
    // Added to each bounding-sphere radius: r2 may have been computed from positions before
    // their rounding to float32 (render/'s Scene.cpp sets it from the brick's extent).
    double sphereSlack;
};

dvec3 brickVertex(BrickArrays b, uint v) {
    uint at = 3u * (b.vertexBase + v);
    return dvec3(tsfslPositions[at], tsfslPositions[at + 1u], tsfslPositions[at + 2u]);
}
uint brickIndex(BrickArrays b, FaceRecord rec, uint i) {
    return recordIndex(b.base, rec.stream, i, b.bits16);
}

// render/'s FaceHit: the ray parameter and the point as barycentric weights of one of the face's
// triangles (brick vertex ids; a fan's centroid is a brick vertex too).
struct FaceHit {
    double t;
    uint face; // header address
    uvec3 vertices;
    dvec3 weights; // non-negative, sum 1
};

// The C++ crossFace's `test` lambda: triangle (i0, i1, i2) against the best hit so far.
void crossFaceTriangle(BrickArrays b, RayFrame r, uint face, uint i0, uint i1, uint i2,
                       bool frontCell, double tMin, inout FaceHit hit, inout bool found) {
    double t;
    dvec3 bw;
    if (crossTriangle(r, brickVertex(b, i0), brickVertex(b, i1), brickVertex(b, i2), frontCell,
                      tMin, hit.t, t, bw)) {
        hit.t = t;
        hit.face = face;
        hit.vertices = uvec3(i0, i1, i2);
        hit.weights = bw;
        found = true;
    }
}

// The ray's first crossing of `face` at t in [tMin, hit.t), oriented as for crossTriangle; on a
// hit overwrites `hit` and returns true. Fans and triangulated faces are first rejected by their
// bounding sphere (§4.3.2), padded for the float32 storage of r2.
bool crossFace(BrickArrays b, RayFrame r, uint face, bool frontCell, double tMin,
               inout FaceHit hit) {
    FaceRecord rec = decodeRecord(b.base, face, b.bits16);
    bool found = false;
    if (!hasCentroid(rec.shape)) { // triangle, quad
        uint v0 = brickIndex(b, rec, 0u), v1 = brickIndex(b, rec, 1u), v2 = brickIndex(b, rec, 2u);
        crossFaceTriangle(b, r, face, v0, v1, v2, frontCell, tMin, hit, found);
        if (rec.shape == 4u)
            crossFaceTriangle(b, r, face, v0, v2, brickIndex(b, rec, 3u), frontCell, tMin, hit,
                              found);
        return found;
    }
    uint n = rec.nPolygon;
    // Bounding sphere about the centroid: squared distance of the centre from the ray's line.
    uint c = brickIndex(b, rec, 0u);
    {
        float r2f = uintBitsToFloat(tsfslWords[b.base + rec.r2Word]);
        precise dvec3 pc = brickVertex(b, c);
        precise double q0 = pc[0] - r.o[0], q1 = pc[1] - r.o[1], q2 = pc[2] - r.o[2];
        precise double x = q1 * r.d[2] - q2 * r.d[1], y = q2 * r.d[0] - q0 * r.d[2],
                       z = q0 * r.d[1] - q1 * r.d[0];
        precise double dist2 = x * x + y * y + z * z;
        precise double along = q0 * r.d[0] + q1 * r.d[1] + q2 * r.d[2];
        // (1 + 1e-6): the C++ literal (no named constant there to generate this from)
        precise double radius =
            sqrt(max(0.0lf, double(r2f))) * (1.0lf + 1e-6lf) + b.sphereSlack;
        precise double radius2 = radius * radius;
        if (dist2 > radius2) return false;
        precise double nearEnd = along + radius, farEnd = along - radius;
        if (nearEnd < tMin || farEnd > hit.t) return false;
    }
    if (rec.shape == kShapeTriangulated) {
        uint t0 = 1u + n;
        for (uint k = 0u; k < rec.nTriangles; ++k)
            crossFaceTriangle(b, r, face, brickIndex(b, rec, t0 + 3u * k),
                              brickIndex(b, rec, t0 + 3u * k + 1u),
                              brickIndex(b, rec, t0 + 3u * k + 2u), frontCell, tMin, hit, found);
        return found;
    }
    // A fan (c, v_k, v_k+1): each vertex is sheared once and each radial edge function (c, v_k)
    // computed once for the two triangles beside it. These are the very numbers crossTriangle
    // would compute for each triangle (W of one triangle is -V of the next, an exact negation),
    // so the fan stays watertight with itself, with the other cell's view of the same face and
    // with the neighbouring faces.
    precise dvec3 sc = shear(r, brickVertex(b, c));
    uint v0 = brickIndex(b, rec, 1u);
    precise dvec3 s0 = shear(r, brickVertex(b, v0)), sa = s0;
    precise double radial0 = sa.x * sc.y - sa.y * sc.x; // edge function of (c, v0)
    precise double ra = radial0;
    uint ia = v0;
    for (uint k = 1u; k <= n; ++k) {
        bool wrap = k == n;
        uint ib = wrap ? v0 : brickIndex(b, rec, 1u + k);
        precise dvec3 sb = wrap ? s0 : shear(r, brickVertex(b, ib));
        precise double rb = wrap ? radial0 : sb.x * sc.y - sb.y * sc.x;
        // triangle (c, a, b): U = edge (a, b), V = edge (b, c) = -rb, W = edge (c, a) = ra.
        // The two radial signs first: only the wedge holding the ray needs the ring edge.
        precise double v = -rb, x = ra;
        if (frontCell ? (v >= 0.0lf && x >= 0.0lf) : (v <= 0.0lf && x <= 0.0lf)) {
            precise double u = sb.x * sa.y - sb.y * sa.x;
            if (frontCell ? u >= 0.0lf : u <= 0.0lf) {
                precise double det = u + v + x;
                if (det != 0.0lf) {
                    precise double tt = (u * sc.z + v * sa.z + x * sb.z) / det;
                    if (tt >= tMin && tt < hit.t) {
                        precise double inv = 1.0lf / det;
                        precise double w0 = u * inv, w1 = v * inv, w2 = x * inv;
                        hit.t = tt;
                        hit.face = face;
                        hit.vertices = uvec3(c, ia, ib);
                        hit.weights = dvec3(w0, w1, w2);
                        found = true;
                    }
                }
            }
        }
        sa = sb;
        ra = rb;
        ia = ib;
    }
    return found;
}
