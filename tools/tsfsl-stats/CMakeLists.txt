add_executable(tsfsl-stats main.cpp StatsReport.cpp TsfslFileReport.cpp)
target_link_libraries(tsfsl-stats PRIVATE tsfsl::converters tsfsl::formats tsfsl_tools_common CLI11::CLI11 fmt::fmt
                                          nlohmann_json::nlohmann_json tsfsl_warnings)
install(TARGETS tsfsl-stats)
