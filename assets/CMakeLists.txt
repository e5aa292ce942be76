# assets: the mesh as assets for other renderers (issue 17, docs/assets.md): boundary patches as
# triangle surfaces, split as the .tsfsl splits faces, iso-surfaces marched through the centroid
# tetrahedralisation (tetra), the fields on them, decimation by OpenMesh's Decimater, and their
# files through OpenMesh (OBJ, PLY, STL, OFF) and tinygltf (glTF 2.0, compressed by Draco).
add_library(tsfsl_assets STATIC src/BoundarySurface.cpp src/GltfFile.cpp src/IsoSurface.cpp
                               src/SurfaceDecimation.cpp src/SurfaceFields.cpp src/SurfaceFile.cpp)
add_library(tsfsl::assets ALIAS tsfsl_assets)
target_include_directories(tsfsl_assets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(tsfsl_assets PUBLIC cxx_std_20)
target_link_libraries(tsfsl_assets PUBLIC tsfsl::builder tsfsl::mesh tsfsl::math
                                   PRIVATE tsfsl::tetra tsfsl::formats OpenMeshCore OpenMeshTools
                                           TinyGLTF::TinyGLTF draco::draco tsfsl_warnings)
