// The decode kernel: every face-record decoder of FaceRecord.glsl, and the cycle step, run on the
// faces of a job list, their results written out for the host to compare with formats'
// FaceRecord.hpp and FaceCycle.hpp on the same words (tests/test_glsl_face_record.cpp). A test
// and debugging aid; the ray caster does not use it. The buffers' layout (jobs, fields, bindings)
// is include/tsfsl/viewer/DecodeFaceRecords.hpp, generated into DecodeFaceRecordsLayout.glsl.
//
// Compiled after FaceRecordConstants.glsl, DecodeFaceRecordsLayout.glsl and FaceRecord.glsl.

layout(local_size_x = 64) in;

layout(std430, binding = kDecodeJobsBinding) readonly buffer DecodeJobs {
    uint jobs[]; // kJobWords per job
};
layout(std430, binding = kDecodeFieldsBinding) writeonly buffer DecodeFields {
    uint fields[]; // kFieldCount per job
};
layout(std430, binding = kDecodeIndicesBinding) writeonly buffer DecodeIndices {
    uint indices[]; // per job from its kJobIndexOut: (recordIndex, recordIndexWord) per index
};

void main() {
    uint job = gl_GlobalInvocationID.x;
    if (job >= uint(jobs.length()) / kJobWords) return;
    uint base = jobs[job * kJobWords + kJobBase];
    uint face = jobs[job * kJobWords + kJobFace];
    bool bits16 = jobs[job * kJobWords + kJobBits16] != 0u;
    uint indexOut = jobs[job * kJobWords + kJobIndexOut];
    uint capacity = jobs[job * kJobWords + kJobIndexCapacity];
    uint header = tsfslWords[base + face];
    uint out0 = job * kFieldCount;

    FaceRecord r = decodeRecord(base, face, bits16);
    fields[out0 + kFieldShape] = r.shape;
    fields[out0 + kFieldNPolygon] = r.nPolygon;
    fields[out0 + kFieldNTriangles] = r.nTriangles;
    fields[out0 + kFieldR2Word] = r.r2Word;
    fields[out0 + kFieldStream] = r.stream;
    fields[out0 + kFieldNIndices] = r.nIndices;
    fields[out0 + kFieldEnd] = r.end;
    fields[out0 + kFieldRecordEnd] = recordEnd(base, face, bits16);
    fields[out0 + kFieldHeaderShape] = shapeOf(header);
    fields[out0 + kFieldLink] = linkOf(header);
    fields[out0 + kFieldFlag] = flagOf(header) ? 1u : 0u;
    fields[out0 + kFieldLast] = isLast(header) ? 1u : 0u;
    fields[out0 + kFieldOutside] = isOutside(linkOf(header)) ? 1u : 0u;
    fields[out0 + kFieldHasCentroid] = hasCentroid(r.shape) ? 1u : 0u;
    fields[out0 + kFieldHasCountWord] = hasCountWord(r.shape) ? 1u : 0u;
    fields[out0 + kFieldWordsBeforeStream] = wordsBeforeStream(r.shape);
    fields[out0 + kFieldIndexCount] = indexCount(r.shape, r.nPolygon, r.nTriangles);
    fields[out0 + kFieldStreamWords] = streamWords(r.nIndices, bits16);
    fields[out0 + kFieldNextHeader] = nextHeader(base, face, bits16);
    fields[out0 + kFieldSequenceCell] = isLast(header) ? sequenceCell(base, face, bits16) : kNotLast;

    // the cycle step from both sides of the face: stepOnCycle in front, nextOnCycle behind
    uint stepFace = face;
    bool stepInFront = true;
    stepOnCycle(base, stepFace, stepInFront, bits16);
    fields[out0 + kFieldFrontStepFace] = stepFace;
    fields[out0 + kFieldFrontStepInFront] = stepInFront ? 1u : 0u;
    FaceSide behind = nextOnCycle(base, FaceSide(face, false), bits16);
    fields[out0 + kFieldBackStepFace] = behind.face;
    fields[out0 + kFieldBackStepInFront] = behind.cellInFront ? 1u : 0u;

    // the stream, index by index (no more than the host made room for: a wrong nIndices shows in
    // its field, and must not overwrite the next job's indices)
    for (uint i = 0u; i < min(r.nIndices, capacity); ++i) {
        indices[indexOut + 2u * i] = recordIndex(base, r.stream, i, bits16);
        indices[indexOut + 2u * i + 1u] = recordIndexWord(r.stream, i, bits16);
    }
}
