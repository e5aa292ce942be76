# render: the reference ray caster over .tsfsl files (paper §4): camera, ray setup and traversal,
# sampling, transfer functions, compositing, images; and the classic tetrahedral ray caster it is
# compared with (TetScene, TetTraversal, TetRenderer: tets as plain data); the VSBUFFER engine's
# cells and integration (CellPolyhedra, VsBufferIntegration; its GL passes are viewer's). Depends on formats (the
# file), math (Vec3), Embree (the BVH of the ray setup) and oneTBB (tiles).
add_library(tsfsl_render
  src/Camera.cpp
  src/EmbreeDevice.cpp
  src/Scene.cpp
  src/BrickTraversal.cpp
  src/CellSampling.cpp
  src/TransferFunction.cpp
  src/AtomicFileSet.cpp
  src/ImageCompare.cpp
  src/ImageIO.cpp
  src/BitmapFont.cpp
  src/ColorLegend.cpp
  src/Renderer.cpp
  src/BrickClassification.cpp
  src/BrickPlan.cpp
  src/EffectKernels.cpp
  src/Effects.cpp
  src/ReadableDefaults.cpp
  src/TetScene.cpp
  src/TetTraversal.cpp
  src/TetRenderer.cpp
  src/CellPolyhedra.cpp
  src/VsBufferIntegration.cpp
)
add_library(tsfsl::render ALIAS tsfsl_render)
target_include_directories(tsfsl_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# The watertight ray-triangle test relies on the edge functions of a shared edge being exact
# negatives of each other in both triangles: no contraction into fused multiply-adds.
target_compile_options(tsfsl_render PRIVATE -ffp-contract=off)
target_link_libraries(tsfsl_render
  PUBLIC tsfsl::formats tsfsl::math
  PRIVATE embree TBB::tbb PNG::PNG nlohmann_json::nlohmann_json fmt::fmt tsfsl_warnings)
