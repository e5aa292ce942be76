# builder: the TSFSL build (paper §3) as a pipeline of stages: face triangulation, face record and
# cell sizes, kD bricking, the brick builder (submesh, face sequences, TSFSL array), and the
# exporter that streams its bricks through the format's writer into a file.
add_library(tsfsl_builder
  src/FaceTriangulation.cpp
  src/FaceSequences.cpp
  src/CellSizes.cpp
  src/KdBricking.cpp
  src/KdSplitPlane.cpp
  src/BrickSubmesh.cpp
  src/BrickBuilder.cpp
  src/TsfslBuilder.cpp
  src/TsfslExporter.cpp
)
add_library(tsfsl::builder ALIAS tsfsl_builder)
target_compile_definitions(tsfsl_builder PRIVATE TSFSL_VERSION="${PROJECT_VERSION}")
target_include_directories(tsfsl_builder PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tsfsl_builder PUBLIC tsfsl::mesh tsfsl::formats
                      PRIVATE CGAL::CGAL TBB::tbb nlohmann_json::nlohmann_json tsfsl_warnings)
