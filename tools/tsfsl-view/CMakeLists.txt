add_executable(tsfsl-view main.cpp ViewerWindow.cpp)
target_link_libraries(tsfsl-view PRIVATE tsfsl_view_inputs tsfsl_render_common tsfsl_tools_common
                                         tsfsl::converters tsfsl::builder
                                         CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json glfw
                                         tsfsl_warnings)
install(TARGETS tsfsl-view)
