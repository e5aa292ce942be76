# Thin command-line programs; tools/common holds the little they share.

# The commit each build is made from, for --version (regenerated on every build, rewritten only
# when it changed).
set(tsfsl_build_info_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_target(tsfsl_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT_DIR=${tsfsl_build_info_dir}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/common/BuildInfo.cmake
  BYPRODUCTS ${tsfsl_build_info_dir}/BuildInfo.hpp
  COMMENT "" VERBATIM)

add_library(tsfsl_tools_common STATIC common/Version.cpp)
add_dependencies(tsfsl_tools_common tsfsl_build_info)
target_include_directories(tsfsl_tools_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common
                                              PRIVATE ${tsfsl_build_info_dir})
target_compile_definitions(tsfsl_tools_common PRIVATE TSFSL_VERSION="${PROJECT_VERSION}")
# (the libraries only for their version headers; the tools link them anyway)
target_link_libraries(tsfsl_tools_common PUBLIC CLI11::CLI11 fmt::fmt
                      PRIVATE VTK::CommonCore CGAL::CGAL embree TBB::tbb tsfsl_warnings)

# What the renderers' tools share (tsfsl-render, tsfsl-view): their command line, its checks, the
# render setup it asks for, and what a render writes (the image, OUT.json).
add_library(tsfsl_render_common STATIC render-common/RenderCommandLine.cpp
                                       render-common/RenderOutputs.cpp
                                       render-common/SceneFile.cpp
                                       render-common/SceneSetup.cpp)
target_include_directories(tsfsl_render_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/render-common)
target_link_libraries(tsfsl_render_common PUBLIC tsfsl::render tsfsl_tools_common CLI11::CLI11
                                                 nlohmann_json::nlohmann_json
                                          PRIVATE fmt::fmt tsfsl_warnings)

# The GL viewer's inputs from render's camera and options, and its VSBUFFER engine (render's cells
# and integration over viewer's polygon passes), for tsfsl-view and the GPU tests.
add_library(tsfsl_view_inputs STATIC tsfsl-view/GpuFrameInputs.cpp tsfsl-view/VsBufferEngine.cpp)
target_include_directories(tsfsl_view_inputs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tsfsl-view)
target_link_libraries(tsfsl_view_inputs PUBLIC tsfsl::render tsfsl::viewer
                                        PRIVATE TBB::tbb tsfsl_warnings)

add_subdirectory(tsfsl-stats)
add_subdirectory(tsfsl-convert)
add_subdirectory(tsfsl-render)
add_subdirectory(tsfsl-view)
