# Thin command-line programs; tools/common holds the little they share.
add_library(tsfsl_tools_common INTERFACE)
target_include_directories(tsfsl_tools_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common)

add_subdirectory(tsfsl-stats)
add_subdirectory(tsfsl-convert)
add_subdirectory(tsfsl-render)
