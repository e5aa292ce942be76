# tetra: tetrahedralisations of the mesh model, the baselines TSFSL is compared with (issue 14):
# the papers' centroid scheme on the build's face triangulation, and their exact check.
add_library(tsfsl_tetra
  src/CentroidTetrahedralization.cpp
  src/TetMeshCheck.cpp
)
add_library(tsfsl::tetra ALIAS tsfsl_tetra)
target_include_directories(tsfsl_tetra PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tsfsl_tetra PUBLIC tsfsl::builder tsfsl::mesh tsfsl::math
                      PRIVATE CGAL::CGAL tsfsl_warnings)
