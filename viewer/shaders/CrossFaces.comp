// The ray-face kernel: RayFaceIntersection.glsl's rayFrame and crossFace run on a job list of
// (brick, face, frontCell, ray, tMin, incoming hit.t), their results written out for the host to
// compare with render/src/RayFaceIntersection.hpp on the same words, positions and rays
// (tests/test_glsl_ray_face.cpp). A test and debugging aid; the ray caster does not use it. The
// buffers' layout (jobs, rays, hits, bindings) is include/tsfsl/viewer/CrossFaces.hpp, generated
// into CrossFacesLayout.glsl.
//
// Compiled after FaceRecordConstants.glsl, RayFaceConstants.glsl, CrossFacesLayout.glsl,
// FaceRecord.glsl and RayFaceIntersection.glsl.

layout(local_size_x = 64) in;

layout(std430, binding = kCrossJobsBinding) readonly buffer CrossJobs {
    uint jobs[]; // kJobWords per job
};
layout(std430, binding = kCrossRaysBinding) readonly buffer CrossRays {
    double rays[]; // kRayDoubles per job
};
layout(std430, binding = kCrossHitsBinding) writeonly buffer CrossHits {
    uint hits[]; // kHitCount per job
};
layout(std430, binding = kCrossHitValuesBinding) writeonly buffer CrossHitValues {
    double hitValues[]; // kHitValueCount per job
};

void main() {
    uint job = gl_GlobalInvocationID.x;
    if (job >= uint(jobs.length()) / kJobWords) return;
    uint j = job * kJobWords, q = job * kRayDoubles;
    BrickArrays b;
    b.base = jobs[j + kJobBase];
    b.vertexBase = jobs[j + kJobVertexBase];
    b.bits16 = jobs[j + kJobBits16] != 0u;
    b.sphereSlack = rays[q + kRaySphereSlack];
    uint face = jobs[j + kJobFace];
    bool frontCell = jobs[j + kJobFrontCell] != 0u;
    RayFrame r = rayFrame(dvec3(rays[q + kRayOriginX], rays[q + kRayOriginY], rays[q + kRayOriginZ]),
                          dvec3(rays[q + kRayDirectionX], rays[q + kRayDirectionY],
                                rays[q + kRayDirectionZ]));
    FaceHit hit;
    hit.t = rays[q + kRayHitT];
    hit.face = kUntouched;
    hit.vertices = uvec3(kUntouched);
    hit.weights = dvec3(0.0lf);

    bool found = crossFace(b, r, face, frontCell, rays[q + kRayTMin], hit);

    uint h = job * kHitCount, hv = job * kHitValueCount;
    hits[h + kHitFound] = found ? 1u : 0u;
    hits[h + kHitFace] = hit.face;
    hits[h + kHitVertex0] = hit.vertices[0];
    hits[h + kHitVertex1] = hit.vertices[1];
    hits[h + kHitVertex2] = hit.vertices[2];
    hits[h + kHitKx] = uint(r.kx);
    hits[h + kHitKy] = uint(r.ky);
    hits[h + kHitKz] = uint(r.kz);
    hitValues[hv + kValueT] = hit.t;
    hitValues[hv + kValueWeight0] = hit.weights[0];
    hitValues[hv + kValueWeight1] = hit.weights[1];
    hitValues[hv + kValueWeight2] = hit.weights[2];
    hitValues[hv + kValueSx] = r.sx;
    hitValues[hv + kValueSy] = r.sy;
    hitValues[hv + kValueSz] = r.sz;
}
