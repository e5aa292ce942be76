# mesh: the mesh model (PolyMesh) and the algorithms on it: geometry, cell shapes, checks and
# checkMesh's quality report, face ordering and matching, locality, interpolation. Knows no file
# format and no TSFSL.
add_library(tsfsl_mesh
  src/PolyMesh.cpp
  src/Geometry.cpp
  src/CellShape.cpp
  src/MeshCheck.cpp
  src/MeshQuality.cpp
  src/MeshStats.cpp
  src/FaceOrdering.cpp
  src/CellFaceMatching.cpp
  src/MeshLocality.cpp
  src/FieldInterpolation.cpp
)
add_library(tsfsl::mesh ALIAS tsfsl_mesh)
target_include_directories(tsfsl_mesh PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tsfsl_mesh PUBLIC tsfsl::math TBB::tbb PRIVATE tsfsl_warnings)
