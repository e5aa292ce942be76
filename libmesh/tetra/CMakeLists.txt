# tetra: tetrahedralisations of the mesh model, the baselines TSFSL is compared with (issue 14):
# the papers' centroid scheme on the build's face triangulation, TetGen for the cells it cannot
# take, and their exact check.
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
find_library(TETGEN_LIBRARY tet REQUIRED) # Debian's libtet1.5-dev
add_library(tsfsl_tetra
  src/CentroidTetrahedralization.cpp
  src/TetgenCells.cpp
  src/TetMeshCheck.cpp
  src/TetFields.cpp
  src/MinimalTetrahedralization.cpp
  src/Tetrahedralize.cpp
  src/TetPolyMesh.cpp
)
add_library(tsfsl::tetra ALIAS tsfsl_tetra)
target_include_directories(tsfsl_tetra PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                       PRIVATE ${TETGEN_INCLUDE_DIR})
# (TETLIBRARY: tetgen.h as the library was built, which throws instead of exiting)
target_compile_definitions(tsfsl_tetra PRIVATE TETLIBRARY)
target_link_libraries(tsfsl_tetra PUBLIC tsfsl::builder tsfsl::mesh tsfsl::math
                      PRIVATE CGAL::CGAL TBB::tbb ${TETGEN_LIBRARY} tsfsl_warnings)
