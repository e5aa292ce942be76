// The buffers of the ray-face kernel (shaders/CrossFaces.comp): which job words, job doubles and
// output fields it reads and writes, and their bindings. One home for both sides, as
// DecodeFaceRecords.hpp is for the decode kernel: the kernel gets these values from
// CrossFacesLayout.glsl, which GenerateGlslConstants.cpp writes from this header, so the host that
// fills the jobs and reads the hits (tests/test_glsl_ray_face.cpp) and the kernel cannot disagree
// on an offset.
#pragma once

#include <cstdint>

namespace tsfsl::viewer::cross {

// The SSBO bindings of the kernel's buffers (the words are at kWordsBinding, the positions at
// kPositionsBinding, Shaders.hpp).
inline constexpr std::uint32_t kCrossJobsBinding = 2;
inline constexpr std::uint32_t kCrossRaysBinding = 3;
inline constexpr std::uint32_t kCrossHitsBinding = 4;
inline constexpr std::uint32_t kCrossHitValuesBinding = 5;

// One job, kJobWords words and kRayDoubles doubles: cross the face whose header is word kJobFace
// of the brick whose array starts at word kJobBase of the words buffer and whose vertex 0 is
// vertex kJobVertexBase of the positions buffer, with 16-bit indices if kJobBits16 is not 0, for
// the cell in front of the face if kJobFrontCell is not 0; the ray (origin, direction, brick-local)
// and tMin, the incoming hit.t (the best hit so far) and the brick's sphereSlack are the doubles.
// (X-macros, so that GenerateGlslConstants.cpp and the test's messages name each entry with the
// enumerator's one spelling.)
#define TSFSL_CROSS_JOB_WORDS(X)                                                                   \
    X(kJobBase)                                                                                    \
    X(kJobVertexBase)                                                                              \
    X(kJobBits16)                                                                                  \
    X(kJobFace)                                                                                    \
    X(kJobFrontCell)
enum Job : std::uint32_t {
#define TSFSL_ENUMERATOR(name) name,
    TSFSL_CROSS_JOB_WORDS(TSFSL_ENUMERATOR)
#undef TSFSL_ENUMERATOR
        kJobWords
};
#define TSFSL_CROSS_RAY_DOUBLES(X)                                                                 \
    X(kRayOriginX)                                                                                 \
    X(kRayOriginY)                                                                                 \
    X(kRayOriginZ)                                                                                 \
    X(kRayDirectionX)                                                                              \
    X(kRayDirectionY)                                                                              \
    X(kRayDirectionZ)                                                                              \
    X(kRayTMin)                                                                                    \
    X(kRayHitT)                                                                                    \
    X(kRaySphereSlack)
enum Ray : std::uint32_t {
#define TSFSL_ENUMERATOR(name) name,
    TSFSL_CROSS_RAY_DOUBLES(TSFSL_ENUMERATOR)
#undef TSFSL_ENUMERATOR
        kRayDoubles
};

// What the kernel writes per job: kHitCount words (crossFace's result as 0 or 1, the FaceHit's
// face and vertices after the call, the RayFrame's axes) and kHitValueCount doubles (the
// FaceHit's t and weights after the call, the RayFrame's shear). The FaceHit starts as
// kUntouched* and the incoming hit.t, so a miss that wrote to it shows too.
#define TSFSL_CROSS_HITS(X)                                                                        \
    X(kHitFound)                                                                                   \
    X(kHitFace)                                                                                    \
    X(kHitVertex0)                                                                                 \
    X(kHitVertex1)                                                                                 \
    X(kHitVertex2)                                                                                 \
    X(kHitKx)                                                                                      \
    X(kHitKy)                                                                                      \
    X(kHitKz)
enum Hit : std::uint32_t {
#define TSFSL_ENUMERATOR(name) name,
    TSFSL_CROSS_HITS(TSFSL_ENUMERATOR)
#undef TSFSL_ENUMERATOR
        kHitCount
};
#define TSFSL_CROSS_HIT_VALUES(X)                                                                  \
    X(kValueT)                                                                                     \
    X(kValueWeight0)                                                                               \
    X(kValueWeight1)                                                                               \
    X(kValueWeight2)                                                                               \
    X(kValueSx)                                                                                    \
    X(kValueSy)                                                                                    \
    X(kValueSz)
enum HitValue : std::uint32_t {
#define TSFSL_ENUMERATOR(name) name,
    TSFSL_CROSS_HIT_VALUES(TSFSL_ENUMERATOR)
#undef TSFSL_ENUMERATOR
        kHitValueCount
};

// The FaceHit's face and vertices before the call (no face or vertex has this id); its weights
// start at 0.
inline constexpr std::uint32_t kUntouched = 0xFFFFFFFFu;

} // namespace tsfsl::viewer::cross
