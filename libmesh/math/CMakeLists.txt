# math: the small vector type the mesh model and the renderer share (header-only).
add_library(tsfsl_math INTERFACE)
add_library(tsfsl::math ALIAS tsfsl_math)
target_include_directories(tsfsl_math INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(tsfsl_math INTERFACE cxx_std_20)
