# math: what the mesh model, the tetrahedralisations, the renderer and the assets share: the small
# vector type (header-only), the named colour maps (ColorMaps.hpp: tsfsl-render's transfer
# functions and the assets' vertex colours), mean value coordinates (Ju, Schaefer, Warren 2005),
# which the renderer samples with (§4.3.3) and the tetrahedralisations give their added points'
# values with, and the huge-page advice and parallel first touch for big arrays (HugePages.hpp)
# that the mesh model and the renderer both take.
add_library(tsfsl_math STATIC src/ColorMaps.cpp src/HugePages.cpp src/MeanValueCoordinates.cpp)
add_library(tsfsl::math ALIAS tsfsl_math)
target_include_directories(tsfsl_math PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(tsfsl_math PUBLIC cxx_std_20)
# (as render: the same numbers whichever library evaluates them)
target_compile_options(tsfsl_math PRIVATE -ffp-contract=off)
find_package(Threads REQUIRED) # (HugePages.cpp: the first touch of big arrays, std::thread)
target_link_libraries(tsfsl_math PRIVATE tsfsl_warnings Threads::Threads)
