# libmesh: the mesh model and the algorithms on it. Depends on no converter or tool.
add_library(tsfsl_mesh
  src/PolyMesh.cpp
  src/Geometry.cpp
  src/CellShape.cpp
  src/MeshCheck.cpp
  src/MeshQuality.cpp
  src/MeshStats.cpp
  src/MeshGenerators.cpp
  src/FaceOrdering.cpp
  src/CellFaceMatching.cpp
  src/FaceTriangulation.cpp
  src/FaceSequences.cpp
  src/KdBricking.cpp
  src/MeshLocality.cpp
  src/TsfslBuilder.cpp
  src/FieldInterpolation.cpp
)
add_library(tsfsl::mesh ALIAS tsfsl_mesh)
target_include_directories(tsfsl_mesh PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tsfsl_mesh PUBLIC TBB::tbb tsfsl::format PRIVATE CGAL::CGAL tsfsl_warnings)
