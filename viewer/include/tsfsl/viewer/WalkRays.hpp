// The buffers of the brick-walk kernel (shaders/WalkRays.comp): which job words, job doubles and
// output fields it reads and writes, and their bindings. One home for both sides, as
// CrossFaces.hpp is for the ray-face kernel: the kernel gets these values from
// WalkRaysLayout.glsl, which GenerateGlslConstants.cpp writes from this header, so the host that
// fills the jobs and reads the results (tests/test_glsl_brick_walk.cpp) and the kernel cannot
// disagree on an offset.
#pragma once

#include <cstdint>

namespace tsfsl::viewer::walk {

// The SSBO bindings of the kernel's buffers (the words are at kWordsBinding, the positions at
// kPositionsBinding, Shaders.hpp).
inline constexpr std::uint32_t kWalkJobsBinding = 2;
inline constexpr std::uint32_t kWalkRaysBinding = 3;
inline constexpr std::uint32_t kWalkResultsBinding = 4;
inline constexpr std::uint32_t kWalkResultValuesBinding = 5;

// One job, kJobWords words and kRayDoubles doubles: walk one ray through the submesh of the brick
// whose array starts at word kJobBase of the words buffer (kJobWordCount words long) and whose
// vertex 0 is vertex kJobVertexBase of the positions buffer, with 16-bit indices if kJobBits16 is
// not 0, from the boundary face kJobEntryFace that render/'s ray setup (firstEntry) found. The
// brick's cell count and its BrickWalker's face count give the C++ walk's step and cycle bounds.
// The doubles: the ray (origin brick-local, unit direction), the entry's t (already raised to the
// ray's tMin, as BrickWalk::run does), the ray's interval [tb0, tb1] inside the brick's box, the
// brick's tolerance scale (PreparedBrick::scale) and sphereSlack.
// (X-macros, so that GenerateGlslConstants.cpp and the test's messages name each entry with the
// enumerator's one spelling.)
#define TSFSL_WALK_JOB_WORDS(X)                                                                    \
    X(kJobBase)                                                                                    \
    X(kJobWordCount)                                                                               \
    X(kJobVertexBase)                                                                              \
    X(kJobBits16)                                                                                  \
    X(kJobCellCount)                                                                               \
    X(kJobFaceCount)                                                                               \
    X(kJobEntryFace)
enum Job : std::uint32_t {
#define TSFSL_ENUMERATOR(name) name,
    TSFSL_WALK_JOB_WORDS(TSFSL_ENUMERATOR)
#undef TSFSL_ENUMERATOR
        kJobWords
};
#define TSFSL_WALK_RAY_DOUBLES(X)                                                                  \
    X(kRayOriginX)                                                                                 \
    X(kRayOriginY)                                                                                 \
    X(kRayOriginZ)                                                                                 \
    X(kRayDirectionX)                                                                              \
    X(kRayDirectionY)                                                                              \
    X(kRayDirectionZ)                                                                              \
    X(kRayEntryT)                                                                                  \
    X(kRayTb0)                                                                                     \
    X(kRayTb1)                                                                                     \
    X(kRayScale)                                                                                   \
    X(kRaySphereSlack)
enum Ray : std::uint32_t {
#define TSFSL_ENUMERATOR(name) name,
    TSFSL_WALK_RAY_DOUBLES(TSFSL_ENUMERATOR)
#undef TSFSL_ENUMERATOR
        kRayDoubles
};

// What the kernel writes per job: kResultCount words (RayStats' steps, cells, lostEvents and
// foldedCells of the walk; how it ended, a Walked value; the cell index and exit face of the last
// segment with t1 > t0, kNone without one) and kResultValueCount doubles (RayStats' length; tFrom,
// where the walk left the submesh: the exit t, or just beyond where it was lost, and the entry t
// when it left the box (walkSubmesh leaves tFrom as it was then); the last segment's exit t and
// t1).
#define TSFSL_WALK_RESULTS(X)                                                                      \
    X(kResultSteps)                                                                                \
    X(kResultCells)                                                                                \
    X(kResultLostEvents)                                                                           \
    X(kResultFoldedCells)                                                                          \
    X(kResultWalked)                                                                               \
    X(kResultLastCell)                                                                             \
    X(kResultLastExitFace)
enum Result : std::uint32_t {
#define TSFSL_ENUMERATOR(name) name,
    TSFSL_WALK_RESULTS(TSFSL_ENUMERATOR)
#undef TSFSL_ENUMERATOR
        kResultCount
};
#define TSFSL_WALK_RESULT_VALUES(X)                                                                \
    X(kValueLength)                                                                                \
    X(kValueTFrom)                                                                                 \
    X(kValueLastExitT)                                                                             \
    X(kValueLastT1)
enum ResultValue : std::uint32_t {
#define TSFSL_ENUMERATOR(name) name,
    TSFSL_WALK_RESULT_VALUES(TSFSL_ENUMERATOR)
#undef TSFSL_ENUMERATOR
        kResultValueCount
};

// BrickWalk's Walked (render/src/BrickTraversal.cpp), and kWalkGoingOn for BrickWalk.glsl's
// walkStep between steps. (This kernel's visitor never stops a ray: kWalkedStopped is the ray
// caster's.)
inline constexpr std::uint32_t kWalkedLeftSubmesh = 0;
inline constexpr std::uint32_t kWalkedLeftBox = 1;
inline constexpr std::uint32_t kWalkedStopped = 2;
inline constexpr std::uint32_t kWalkGoingOn = 3;
// No segment with t1 > t0 (no cell or face has this id).
inline constexpr std::uint32_t kNone = 0xFFFFFFFFu;

} // namespace tsfsl::viewer::walk
