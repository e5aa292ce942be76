add_executable(tsfsl-convert main.cpp OutputTarget.cpp)
target_link_libraries(tsfsl-convert PRIVATE tsfsl::converters tsfsl::builder tsfsl_tools_common CLI11::CLI11 fmt::fmt tsfsl_warnings)
install(TARGETS tsfsl-convert)
