// tsfsl_glsl_constants FACE_RECORD_GLSL DECODE_LAYOUT_GLSL RAY_FACE_GLSL CROSS_LAYOUT_GLSL
// WALK_LAYOUT_GLSL RAY_CAST_LAYOUT_GLSL: writes
// the constants the shaders use as GLSL, from the C++ headers that are their one home, so that no
// value is retyped (run by viewer/CMakeLists.txt at build time; the outputs are embedded as
// Shaders.hpp's kFaceRecordConstants, kDecodeFaceRecordsLayout, kRayFaceConstants,
// kCrossFacesLayout, kWalkRaysLayout and kRayCastLayout):
//   FACE_RECORD_GLSL: formats' FaceRecord.hpp word layout (spec "The TSFSL array", "Geometry
//     records") and the words' SSBO binding, for shaders/FaceRecord.glsl;
//   DECODE_LAYOUT_GLSL: DecodeFaceRecords.hpp's bindings, job words and fields, for the decode
//     kernel;
//   RAY_FACE_GLSL: the positions' SSBO binding, for shaders/RayFaceIntersection.glsl;
//   CROSS_LAYOUT_GLSL: CrossFaces.hpp's bindings, job words and doubles, and hit fields, for the
//     ray-face kernel;
//   WALK_LAYOUT_GLSL: WalkRays.hpp's bindings, job words and doubles, results and Walked values,
//     for the brick-walk kernel;
//   RAY_CAST_LAYOUT_GLSL: RayCastLayout.hpp's bindings, passes, phases, counters and modes, and
//     WalkRays.hpp's Walked values, for the ray caster's shaders.
// A constant the GLSL uses and this program does not write fails the shader's compile.
#include "tsfsl/formats/FaceRecord.hpp"
#include "tsfsl/viewer/CrossFaces.hpp"
#include "tsfsl/viewer/DecodeFaceRecords.hpp"
#include "tsfsl/viewer/RayCastLayout.hpp"
#include "tsfsl/viewer/Shaders.hpp"
#include "tsfsl/viewer/WalkRays.hpp"

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <iostream>
#include <string>

namespace {

struct Constant {
    const char* name;
    std::uint32_t value;
};

// #define, for what GLSL 4.30 wants as a literal (a layout binding), else `const uint`
std::string glslDefine(const char* name, std::uint32_t value) {
    return "#define " + std::string(name) + " " + std::to_string(value) + "\n";
}
std::string glslConstant(const Constant& c) {
    return "const uint " + std::string(c.name) + " = " + std::to_string(c.value) + "u;\n";
}

bool writeFile(const char* path, const std::string& text) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) std::cerr << "tsfsl_glsl_constants: cannot write " << path << "\n";
    return static_cast<bool>(out);
}

const char* const kBanner = "// Generated at build time by tsfsl_glsl_constants "
                            "(viewer/src/GenerateGlslConstants.cpp) from ";

} // namespace

#define TSFSL_FORMAT_CONSTANT(name)                                                                \
    Constant {                                                                                     \
#name, tsfsl::format::name                                                                 \
    }
#define TSFSL_DECODE_CONSTANT(name) Constant{#name, tsfsl::viewer::decode::name},
#define TSFSL_CROSS_CONSTANT(name) Constant{#name, tsfsl::viewer::cross::name},
#define TSFSL_WALK_CONSTANT(name) Constant{#name, tsfsl::viewer::walk::name},

int main(int argc, char** argv) {
    if (argc != 7) {
        std::cerr << "usage: tsfsl_glsl_constants FACE_RECORD_GLSL DECODE_LAYOUT_GLSL "
                     "RAY_FACE_GLSL CROSS_LAYOUT_GLSL WALK_LAYOUT_GLSL RAY_CAST_LAYOUT_GLSL\n";
        return 2;
    }
    namespace decode = tsfsl::viewer::decode;
    namespace cross = tsfsl::viewer::cross;
    namespace walk = tsfsl::viewer::walk;

    std::string faceRecord = kBanner;
    faceRecord += "formats/include/tsfsl/formats/FaceRecord.hpp and viewer's Shaders.hpp: do not "
                  "edit.\n";
    faceRecord += glslDefine("TSFSL_WORDS_BINDING", tsfsl::viewer::kWordsBinding);
    for (const Constant& c : {
             TSFSL_FORMAT_CONSTANT(kLinkMask),
             TSFSL_FORMAT_CONSTANT(kLinkOutsideMesh),
             TSFSL_FORMAT_CONSTANT(kLinkOutsideBrick),
             TSFSL_FORMAT_CONSTANT(kFlagBit),
             TSFSL_FORMAT_CONSTANT(kLastBit),
             TSFSL_FORMAT_CONSTANT(kShapeShift),
             TSFSL_FORMAT_CONSTANT(kShapeTriangulated),
             TSFSL_FORMAT_CONSTANT(kShapeLongFan),
             TSFSL_FORMAT_CONSTANT(kCountMask),
             TSFSL_FORMAT_CONSTANT(kTriangleCountShift),
         })
        faceRecord += glslConstant(c);

    std::string layout = kBanner;
    layout += "viewer/include/tsfsl/viewer/DecodeFaceRecords.hpp: do not edit.\n";
    layout += glslDefine("kDecodeJobsBinding", decode::kDecodeJobsBinding);
    layout += glslDefine("kDecodeFieldsBinding", decode::kDecodeFieldsBinding);
    layout += glslDefine("kDecodeIndicesBinding", decode::kDecodeIndicesBinding);
    for (const Constant& c :
         {TSFSL_DECODE_JOB_WORDS(TSFSL_DECODE_CONSTANT) TSFSL_DECODE_CONSTANT(kJobWords)
              TSFSL_DECODE_FIELDS(TSFSL_DECODE_CONSTANT) TSFSL_DECODE_CONSTANT(kFieldCount)
                  TSFSL_DECODE_CONSTANT(kNotLast)})
        layout += glslConstant(c);

    std::string rayFace = kBanner;
    rayFace += "viewer's Shaders.hpp: do not edit.\n";
    rayFace += glslDefine("TSFSL_POSITIONS_BINDING", tsfsl::viewer::kPositionsBinding);

    std::string crossLayout = kBanner;
    crossLayout += "viewer/include/tsfsl/viewer/CrossFaces.hpp: do not edit.\n";
    crossLayout += glslDefine("kCrossJobsBinding", cross::kCrossJobsBinding);
    crossLayout += glslDefine("kCrossRaysBinding", cross::kCrossRaysBinding);
    crossLayout += glslDefine("kCrossHitsBinding", cross::kCrossHitsBinding);
    crossLayout += glslDefine("kCrossHitValuesBinding", cross::kCrossHitValuesBinding);
    for (const Constant& c :
         {TSFSL_CROSS_JOB_WORDS(TSFSL_CROSS_CONSTANT) TSFSL_CROSS_CONSTANT(kJobWords)
              TSFSL_CROSS_RAY_DOUBLES(TSFSL_CROSS_CONSTANT) TSFSL_CROSS_CONSTANT(kRayDoubles)
                  TSFSL_CROSS_HITS(TSFSL_CROSS_CONSTANT) TSFSL_CROSS_CONSTANT(kHitCount)
                      TSFSL_CROSS_HIT_VALUES(TSFSL_CROSS_CONSTANT)
                          TSFSL_CROSS_CONSTANT(kHitValueCount) TSFSL_CROSS_CONSTANT(kUntouched)})
        crossLayout += glslConstant(c);

    std::string walkLayout = kBanner;
    walkLayout += "viewer/include/tsfsl/viewer/WalkRays.hpp: do not edit.\n";
    walkLayout += glslDefine("kWalkJobsBinding", walk::kWalkJobsBinding);
    walkLayout += glslDefine("kWalkRaysBinding", walk::kWalkRaysBinding);
    walkLayout += glslDefine("kWalkResultsBinding", walk::kWalkResultsBinding);
    walkLayout += glslDefine("kWalkResultValuesBinding", walk::kWalkResultValuesBinding);
    for (const Constant& c :
         {TSFSL_WALK_JOB_WORDS(TSFSL_WALK_CONSTANT) TSFSL_WALK_CONSTANT(kJobWords)
              TSFSL_WALK_RAY_DOUBLES(TSFSL_WALK_CONSTANT) TSFSL_WALK_CONSTANT(kRayDoubles)
                  TSFSL_WALK_RESULTS(TSFSL_WALK_CONSTANT) TSFSL_WALK_CONSTANT(kResultCount)
                      TSFSL_WALK_RESULT_VALUES(TSFSL_WALK_CONSTANT) TSFSL_WALK_CONSTANT(
                          kResultValueCount) TSFSL_WALK_CONSTANT(kWalkedLeftSubmesh)
                          TSFSL_WALK_CONSTANT(kWalkedLeftBox) TSFSL_WALK_CONSTANT(kWalkedStopped)
                              TSFSL_WALK_CONSTANT(kWalkGoingOn) TSFSL_WALK_CONSTANT(kNone)})
        walkLayout += glslConstant(c);

    namespace rc = tsfsl::viewer::raycast;
    std::string castLayout = kBanner;
    castLayout += "viewer/include/tsfsl/viewer/RayCastLayout.hpp and WalkRays.hpp: do not edit.\n";
    for (const Constant& c : {
             Constant{"kRaysBinding", rc::kRaysBinding},
             Constant{"kStatesBinding", rc::kStatesBinding},
             Constant{"kSelectBinding", rc::kSelectBinding},
             Constant{"kCountersBinding", rc::kCountersBinding},
             Constant{"kBoundaryBinding", rc::kBoundaryBinding},
             Constant{"kFieldBinding", rc::kFieldBinding},
             Constant{"kTransferBinding", rc::kTransferBinding},
             Constant{"kPixelsBinding", rc::kPixelsBinding},
             Constant{"kPixelStatsBinding", rc::kPixelStatsBinding},
             Constant{"kRecentEntries", rc::kRecentEntries},
         })
        castLayout += glslDefine(c.name, c.value);
    for (const Constant& c :
         {Constant{"kPassBeginBand", rc::kPassBeginBand},
          Constant{"kPassBeginBrick", rc::kPassBeginBrick},
          Constant{"kPassEnter", rc::kPassEnter},
          Constant{"kPassWalk", rc::kPassWalk},
          Constant{"kPassEndBand", rc::kPassEndBand},
          Constant{"kRasterHighWord", rc::kRasterHighWord},
          Constant{"kRasterLowWord", rc::kRasterLowWord},
          Constant{"kRasterFace", rc::kRasterFace},
          Constant{"kPhaseIdle", rc::kPhaseIdle},
          Constant{"kPhaseSeeking", rc::kPhaseSeeking},
          Constant{"kPhaseWalking", rc::kPhaseWalking},
          Constant{"kPhaseDone", rc::kPhaseDone},
          Constant{"kCounterSeeking", rc::kCounterSeeking},
          Constant{"kCounterWalking", rc::kCounterWalking},
          Constant{"kStatEntered", rc::kStatEntered},
          Constant{"kStatLost", rc::kStatLost},
          Constant{"kStatSteps", rc::kStatSteps},
          Constant{"kStatSegments", rc::kStatSegments},
          Constant{"kPixelStatCount", rc::kPixelStatCount},
          Constant{"kModeColor", rc::kModeColor},
          Constant{"kModeThickness", rc::kModeThickness},
          Constant{"kModeCells", rc::kModeCells},
          Constant{"kSamplingCell", rc::kSamplingCell},
          Constant{"kSamplingLinear", rc::kSamplingLinear},
          Constant{"kWalkWorkPerPass", rc::kWalkWorkPerPass},
          TSFSL_WALK_CONSTANT(kWalkedLeftSubmesh) TSFSL_WALK_CONSTANT(kWalkedLeftBox)
              TSFSL_WALK_CONSTANT(kWalkedStopped) TSFSL_WALK_CONSTANT(kWalkGoingOn)})
        castLayout += glslConstant(c);

    return writeFile(argv[1], faceRecord) && writeFile(argv[2], layout) &&
                   writeFile(argv[3], rayFace) && writeFile(argv[4], crossLayout) &&
                   writeFile(argv[5], walkLayout) && writeFile(argv[6], castLayout)
               ? 0
               : 3;
}
