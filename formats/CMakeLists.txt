# formats: the .tsfsl reader/writer. The C++ standard library is its only dependency (no libmesh,
# no third-party library), so a renderer can copy this directory alone.
add_library(tsfsl_formats
  src/Xxh64.cpp
  src/Utf8.cpp
  src/OutputTemporary.cpp
  src/KdCheck.cpp
  src/BrickValidator.cpp
  src/TsfslWriter.cpp
  src/TsfslReader.cpp
  src/TsfslTraversal.cpp
  src/KdOrder.cpp
)
add_library(tsfsl::formats ALIAS tsfsl_formats)
target_include_directories(tsfsl_formats PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(tsfsl_formats PUBLIC cxx_std_20)
# (std::thread checks the bricks of a file in parallel)
find_package(Threads REQUIRED)
target_link_libraries(tsfsl_formats PRIVATE Threads::Threads)
if(TARGET tsfsl_warnings)
  target_link_libraries(tsfsl_formats PRIVATE tsfsl_warnings)
endif()
