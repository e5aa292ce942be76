add_executable(tsfsl-render main.cpp TetEngine.cpp)
target_link_libraries(tsfsl-render PRIVATE tsfsl_render_common tsfsl::render tsfsl::tetra tsfsl::converters tsfsl::parallel tsfsl_tools_common CLI11::CLI11 fmt::fmt
                                           nlohmann_json::nlohmann_json TBB::tbb tsfsl_warnings)
install(TARGETS tsfsl-render)
