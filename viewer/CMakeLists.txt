# viewer: the GL side of tsfsl-view, which ray casts a .tsfsl on the GPU (paper §4): a headless or
# windowed OpenGL 4.3 core context (GLFW), shader programs, and the GLSL copy of the face-record
# decoder (shaders/FaceRecord.glsl), tested against formats' FaceRecord.hpp on the same words
# (tests/test_glsl_face_record.cpp), and the GLSL copy of render's watertight ray-face
# intersection (shaders/RayFaceIntersection.glsl), tested against render/src/RayFaceIntersection.hpp
# on the same rays and words (tests/test_glsl_ray_face.cpp), and the GLSL copy of render's walk
# through one brick's submesh (shaders/BrickWalk.glsl, paper §4.3.1, Fig. 6), tested against
# render/src/BrickTraversal.cpp on the same rays and entries (tests/test_glsl_brick_walk.cpp),
# and the GPU ray caster built on them (GpuRayCaster: raster passes for the ray setup, compute
# passes for the walk and the compositing), tested against tsfsl-render's images
# (tests/test_gpu_ray_caster.cpp); and the VSBUFFER engine's polygon passes (VsBufferRaster, the
# sweep-plane baseline of the vsbuffer paper), tested through tsfsl-view's engine
# (tests/test_vsbuffer.cpp).
# Depends on formats (the codec) and math; GLFW and libepoxy
# (the GL loader) are private.

# The GLSL constants are generated from FaceRecord.hpp and Shaders.hpp (and the kernels' layouts
# from DecodeFaceRecords.hpp, CrossFaces.hpp, WalkRays.hpp and RayCastLayout.hpp) by a host
# program, never retyped: a change of the word layout changes the shaders with it.
add_executable(tsfsl_glsl_constants src/GenerateGlslConstants.cpp)
target_include_directories(tsfsl_glsl_constants PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tsfsl_glsl_constants PRIVATE tsfsl::formats tsfsl_warnings)
set(generated ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${generated}/FaceRecordConstants.glsl ${generated}/DecodeFaceRecordsLayout.glsl
         ${generated}/RayFaceConstants.glsl ${generated}/CrossFacesLayout.glsl
         ${generated}/WalkRaysLayout.glsl ${generated}/RayCastLayout.glsl
  COMMAND ${CMAKE_COMMAND} -E make_directory ${generated}
  COMMAND tsfsl_glsl_constants ${generated}/FaceRecordConstants.glsl
                               ${generated}/DecodeFaceRecordsLayout.glsl
                               ${generated}/RayFaceConstants.glsl
                               ${generated}/CrossFacesLayout.glsl
                               ${generated}/WalkRaysLayout.glsl
                               ${generated}/RayCastLayout.glsl
  DEPENDS tsfsl_glsl_constants
  COMMENT "Generating the GLSL constants from FaceRecord.hpp, Shaders.hpp and the kernels' layouts"
  VERBATIM)

# Every shader, as NAME=FILE: embedded into the library as a C++ raw string literal named
# tsfsl::viewer::shaders::NAME (declared in Shaders.hpp), so the viewer needs no files at run time.
set(shaders
  kFaceRecordConstants=${generated}/FaceRecordConstants.glsl
  kFaceRecord=${CMAKE_CURRENT_SOURCE_DIR}/shaders/FaceRecord.glsl
  kDecodeFaceRecordsLayout=${generated}/DecodeFaceRecordsLayout.glsl
  kDecodeFaceRecords=${CMAKE_CURRENT_SOURCE_DIR}/shaders/DecodeFaceRecords.comp
  kRayFaceConstants=${generated}/RayFaceConstants.glsl
  kRayFaceIntersection=${CMAKE_CURRENT_SOURCE_DIR}/shaders/RayFaceIntersection.glsl
  kCrossFacesLayout=${generated}/CrossFacesLayout.glsl
  kCrossFaces=${CMAKE_CURRENT_SOURCE_DIR}/shaders/CrossFaces.comp
  kBrickWalk=${CMAKE_CURRENT_SOURCE_DIR}/shaders/BrickWalk.glsl
  kWalkRaysLayout=${generated}/WalkRaysLayout.glsl
  kWalkRays=${CMAKE_CURRENT_SOURCE_DIR}/shaders/WalkRays.comp
  kRayCastLayout=${generated}/RayCastLayout.glsl
  kRayCastState=${CMAKE_CURRENT_SOURCE_DIR}/shaders/RayCastState.glsl
  kRayCast=${CMAKE_CURRENT_SOURCE_DIR}/shaders/RayCast.comp
  kEntryRasterVert=${CMAKE_CURRENT_SOURCE_DIR}/shaders/EntryRaster.vert
  kEntryRasterFrag=${CMAKE_CURRENT_SOURCE_DIR}/shaders/EntryRaster.frag
  kDisplay=${CMAKE_CURRENT_SOURCE_DIR}/shaders/Display.glsl
  kVsBufferPassVert=${CMAKE_CURRENT_SOURCE_DIR}/shaders/VsBufferPass.vert
  kVsBufferPassFrag=${CMAKE_CURRENT_SOURCE_DIR}/shaders/VsBufferPass.frag
  kVsBufferCompare=${CMAKE_CURRENT_SOURCE_DIR}/shaders/VsBufferCompare.comp)
set(shader_files "")
foreach(shader IN LISTS shaders)
  string(REGEX REPLACE "^[^=]*=" "" file "${shader}")
  list(APPEND shader_files ${file})
endforeach()
list(JOIN shaders "|" shaders_arg) # (a ; would split the argument)
add_custom_command(
  OUTPUT ${generated}/Shaders.cpp
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${generated}/Shaders.cpp "-DSHADERS=${shaders_arg}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedShaders.cmake
  DEPENDS ${shader_files} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedShaders.cmake
  COMMENT "Embedding the viewer's GLSL sources"
  VERBATIM)

add_library(tsfsl_viewer
  src/GlContext.cpp
  src/FrameDisplay.cpp
  src/GpuRayCaster.cpp
  src/ShaderProgram.cpp
  src/StorageBuffer.cpp
  src/CellCullingTree.cpp
  src/VsBufferRaster.cpp
  ${generated}/Shaders.cpp
)
add_library(tsfsl::viewer ALIAS tsfsl_viewer)
target_include_directories(tsfsl_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tsfsl_viewer
  PUBLIC tsfsl::formats tsfsl::math
  PRIVATE glfw PkgConfig::EPOXY tsfsl_warnings)
