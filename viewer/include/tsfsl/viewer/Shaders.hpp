// The viewer's GLSL sources, embedded into the library at build time (viewer/CMakeLists.txt,
// cmake/EmbedShaders.cmake), so that no shader file is looked for at run time. A program that
// decodes face records compiles, after its #version line (ShaderProgram adds it):
//   kFaceRecordConstants, kFaceRecord, then its own source;
// one that crosses rays with faces, after those two:
//   kRayFaceConstants, kRayFaceIntersection, then its own source.
#pragma once

#include "tsfsl/viewer/ShaderProgram.hpp"

#include <cstdint>

namespace tsfsl::viewer {

// The SSBO binding that FaceRecord.glsl reads the words from (all bricks back to back; each
// decoder takes the brick's first word as `base`).
inline constexpr std::uint32_t kWordsBinding = 0;
// The SSBO binding that RayFaceIntersection.glsl reads the vertex positions from: every brick's
// brick-local float32 positions widened to double, 3 per vertex, all bricks back to back (each
// brick's first vertex given as `vertexBase`), as render/'s PreparedBrick holds them.
inline constexpr std::uint32_t kPositionsBinding = 1;

namespace shaders {
// FaceRecord.hpp's constants as GLSL (`const uint kLinkMask = 16777215u;` ...) and
// TSFSL_WORDS_BINDING, generated from the C++ by GenerateGlslConstants.cpp.
extern const ShaderSource kFaceRecordConstants;
// shaders/FaceRecord.glsl: the trusted decoders of FaceRecord.hpp and FaceCycle.hpp's step.
extern const ShaderSource kFaceRecord;
// DecodeFaceRecords.hpp's buffer layout as GLSL, generated like kFaceRecordConstants.
extern const ShaderSource kDecodeFaceRecordsLayout;
// shaders/DecodeFaceRecords.comp: the decode kernel (a test and debugging aid), compiled after
// kFaceRecordConstants, kDecodeFaceRecordsLayout, kFaceRecord.
extern const ShaderSource kDecodeFaceRecords;
// TSFSL_POSITIONS_BINDING as GLSL, generated like kFaceRecordConstants.
extern const ShaderSource kRayFaceConstants;
// shaders/RayFaceIntersection.glsl: render/src/RayFaceIntersection.hpp's watertight ray-face
// intersection, in double precision.
extern const ShaderSource kRayFaceIntersection;
// CrossFaces.hpp's buffer layout as GLSL, generated like kFaceRecordConstants.
extern const ShaderSource kCrossFacesLayout;
// shaders/CrossFaces.comp: the ray-face kernel (a test and debugging aid), compiled after
// kFaceRecordConstants, kRayFaceConstants, kCrossFacesLayout, kFaceRecord, kRayFaceIntersection.
extern const ShaderSource kCrossFaces;
// shaders/BrickWalk.glsl: render/src/BrickTraversal.cpp's walk through one brick's submesh (the
// world-frame BrickWalk, paper §4.3.1, Fig. 6), in double precision, from a given entry face.
extern const ShaderSource kBrickWalk;
// WalkRays.hpp's buffer layout as GLSL, generated like kFaceRecordConstants.
extern const ShaderSource kWalkRaysLayout;
// shaders/WalkRays.comp: the brick-walk kernel (a test and debugging aid), compiled after
// kFaceRecordConstants, kRayFaceConstants, kWalkRaysLayout, kFaceRecord, kRayFaceIntersection,
// kBrickWalk.
extern const ShaderSource kWalkRays;
// RayCastLayout.hpp's bindings, passes, phases and counters as GLSL, generated like
// kFaceRecordConstants.
extern const ShaderSource kRayCastLayout;
// The GPU ray caster (GpuRayCaster.hpp): shaders/RayCastState.glsl, the per-ray state and the
// entry test; shaders/RayCast.comp, its compute passes; shaders/EntryRaster.vert and .frag, the
// ray setup's raster passes. Each stage compiles kFaceRecordConstants, kRayFaceConstants,
// kRayCastLayout, kFaceRecord, kRayFaceIntersection, kBrickWalk, kRayCastState, then its own.
extern const ShaderSource kRayCastState;
extern const ShaderSource kRayCast;
extern const ShaderSource kEntryRasterVert;
extern const ShaderSource kEntryRasterFrag;
// shaders/Display.glsl: tsfsl-view's window (FrameDisplay), each stage after its #define.
extern const ShaderSource kDisplay;
// The VSBUFFER engine (VsBufferRaster.hpp): shaders/VsBufferPass.vert and .frag, its polygon
// passes; shaders/VsBufferCompare.comp, the comparison of their buffers into the cell lists.
extern const ShaderSource kVsBufferPassVert;
extern const ShaderSource kVsBufferPassFrag;
extern const ShaderSource kVsBufferCompare;
} // namespace shaders

} // namespace tsfsl::viewer
