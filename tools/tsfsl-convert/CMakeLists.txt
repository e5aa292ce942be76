add_executable(tsfsl-convert main.cpp OutputTarget.cpp ParallelConvert.cpp TetStep.cpp)
target_link_libraries(tsfsl-convert PRIVATE tsfsl::converters tsfsl::builder tsfsl::tetra tsfsl::assets tsfsl::parallel tsfsl_tools_common nlohmann_json::nlohmann_json CLI11::CLI11 fmt::fmt tsfsl_warnings)
install(TARGETS tsfsl-convert)
