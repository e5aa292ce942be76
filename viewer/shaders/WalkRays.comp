// The brick-walk kernel: BrickWalk.glsl's walkSubmesh run for a job list of (brick, entry face,
// ray, entry t, box interval), one invocation per ray, its RayStats counters, how and where the
// walk ended and its last segment written out for the host to compare with render/'s walk
// (render/src/BrickTraversal.cpp, through traceRay) on the same rays from the same entries
// (tests/test_glsl_brick_walk.cpp). A test and debugging aid; the ray caster does not use it. The
// buffers' layout (jobs, rays, results, bindings) is include/tsfsl/viewer/WalkRays.hpp, generated
// into WalkRaysLayout.glsl.
//
// Compiled after FaceRecordConstants.glsl, RayFaceConstants.glsl, WalkRaysLayout.glsl,
// FaceRecord.glsl, RayFaceIntersection.glsl and BrickWalk.glsl.

layout(local_size_x = 64) in;

layout(std430, binding = kWalkJobsBinding) readonly buffer WalkJobs {
    uint jobs[]; // kJobWords per job
};
layout(std430, binding = kWalkRaysBinding) readonly buffer WalkRays {
    double rays[]; // kRayDoubles per job
};
layout(std430, binding = kWalkResultsBinding) writeonly buffer WalkResults {
    uint results[]; // kResultCount per job
};
layout(std430, binding = kWalkResultValuesBinding) writeonly buffer WalkResultValues {
    double resultValues[]; // kResultValueCount per job
};

// The visitor: keeps the last segment it was handed (its cell index, exit face, exit t and t1;
// kNone before the first), for the host to compare, and never stops the ray.
uint lastCell, lastExitFace;
double lastExitT, lastT1;
bool visitSegment(uint cellIndex, FaceHit entry, FaceHit exit, double t0, double t1) {
    lastCell = cellIndex;
    lastExitFace = exit.face;
    lastExitT = exit.t;
    lastT1 = t1;
    return true;
}

void main() {
    uint job = gl_GlobalInvocationID.x;
    if (job >= uint(jobs.length()) / kJobWords) return;
    uint j = job * kJobWords, q = job * kRayDoubles;
    BrickArrays b;
    b.base = jobs[j + kJobBase];
    b.vertexBase = jobs[j + kJobVertexBase];
    b.bits16 = jobs[j + kJobBits16] != 0u;
    b.sphereSlack = rays[q + kRaySphereSlack];
    RayFrame r = rayFrame(dvec3(rays[q + kRayOriginX], rays[q + kRayOriginY], rays[q + kRayOriginZ]),
                          dvec3(rays[q + kRayDirectionX], rays[q + kRayDirectionY],
                                rays[q + kRayDirectionZ]));
    BrickWalk w = brickWalk(b, jobs[j + kJobWordCount], jobs[j + kJobCellCount],
                            jobs[j + kJobFaceCount], r, rays[q + kRayTb0], rays[q + kRayTb1],
                            rays[q + kRayScale]);
    FaceHit entry;
    entry.t = rays[q + kRayEntryT];
    entry.face = jobs[j + kJobEntryFace];
    entry.vertices = uvec3(0u);
    entry.weights = dvec3(0.0lf);

    walkBegin();
    walkWork = 0u;
    lastCell = kNone;
    lastExitFace = kNone;
    lastExitT = 0.0lf;
    lastT1 = 0.0lf;
    double tFrom = entry.t;
    uint walked = walkSubmesh(w, entry, tFrom);

    uint h = job * kResultCount, hv = job * kResultValueCount;
    results[h + kResultSteps] = walkStats.steps;
    results[h + kResultCells] = walkStats.cells;
    results[h + kResultLostEvents] = walkStats.lostEvents;
    results[h + kResultFoldedCells] = walkStats.foldedCells;
    results[h + kResultWalked] = walked;
    results[h + kResultLastCell] = lastCell;
    results[h + kResultLastExitFace] = lastExitFace;
    resultValues[hv + kValueLength] = walkStats.length;
    resultValues[hv + kValueTFrom] = tFrom;
    resultValues[hv + kValueLastExitT] = lastExitT;
    resultValues[hv + kValueLastT1] = lastT1;
}
