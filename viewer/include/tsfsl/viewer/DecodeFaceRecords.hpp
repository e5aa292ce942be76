// The buffers of the decode kernel (shaders/DecodeFaceRecords.comp): which job words and output
// fields it reads and writes, and their bindings. One home for both sides: the kernel gets these
// values from DecodeFaceRecordsLayout.glsl, which GenerateGlslConstants.cpp writes from this
// header, so the host that fills the jobs and reads the fields (tests/test_glsl_face_record.cpp)
// and the kernel cannot disagree on an offset.
#pragma once

#include <cstdint>

namespace tsfsl::viewer::decode {

// The SSBO bindings of the kernel's buffers (the words are at kWordsBinding, Shaders.hpp).
inline constexpr std::uint32_t kDecodeJobsBinding = 1;
inline constexpr std::uint32_t kDecodeFieldsBinding = 2;
inline constexpr std::uint32_t kDecodeIndicesBinding = 3;

// One job, kJobWords words: decode the face whose header is word kJobFace of the brick that starts
// at word kJobBase of the words buffer, with 16-bit indices if kJobBits16 is not 0; write the
// stream's (recordIndex, recordIndexWord) pairs from word kJobIndexOut of the indices buffer, at
// most kJobIndexCapacity pairs. (The lists are X-macros, so that GenerateGlslConstants.cpp and
// the test's messages name each entry with the enumerator's one spelling.)
#define TSFSL_DECODE_JOB_WORDS(X)                                                                  \
    X(kJobBase)                                                                                    \
    X(kJobFace)                                                                                    \
    X(kJobBits16)                                                                                  \
    X(kJobIndexOut)                                                                                \
    X(kJobIndexCapacity)
enum Job : std::uint32_t {
#define TSFSL_ENUMERATOR(name) name,
    TSFSL_DECODE_JOB_WORDS(TSFSL_ENUMERATOR)
#undef TSFSL_ENUMERATOR
        kJobWords
};

// The fields the kernel writes per job, kFieldCount words: the decoded record (decodeRecord), the
// header's parts, the size functions on the decoded shape and counts, and the cycle step from the
// front side (stepOnCycle) and the back side (nextOnCycle). Booleans as 0 or 1.
#define TSFSL_DECODE_FIELDS(X)                                                                     \
    X(kFieldShape)                                                                                 \
    X(kFieldNPolygon)                                                                              \
    X(kFieldNTriangles)                                                                            \
    X(kFieldR2Word)                                                                                \
    X(kFieldStream)                                                                                \
    X(kFieldNIndices)                                                                              \
    X(kFieldEnd)                                                                                   \
    X(kFieldRecordEnd)                                                                             \
    X(kFieldHeaderShape)                                                                           \
    X(kFieldLink)                                                                                  \
    X(kFieldFlag)                                                                                  \
    X(kFieldLast)                                                                                  \
    X(kFieldOutside)                                                                               \
    X(kFieldHasCentroid)                                                                           \
    X(kFieldHasCountWord)                                                                          \
    X(kFieldWordsBeforeStream)                                                                     \
    X(kFieldIndexCount)                                                                            \
    X(kFieldStreamWords)                                                                           \
    X(kFieldNextHeader)                                                                            \
    X(kFieldSequenceCell) /* kNotLast unless the face is last */                                   \
    X(kFieldFrontStepFace)                                                                         \
    X(kFieldFrontStepInFront)                                                                      \
    X(kFieldBackStepFace)                                                                          \
    X(kFieldBackStepInFront)
enum Field : std::uint32_t {
#define TSFSL_ENUMERATOR(name) name,
    TSFSL_DECODE_FIELDS(TSFSL_ENUMERATOR)
#undef TSFSL_ENUMERATOR
        kFieldCount
};

// kFieldSequenceCell of a face that does not end its sequence (no cell word to read).
inline constexpr std::uint32_t kNotLast = 0xFFFFFFFFu;

} // namespace tsfsl::viewer::decode
