# Benchmarks: our importers side by side with VTK's readers on the same files.
find_package(VTK 9 REQUIRED COMPONENTS IOGeometry CommonCore CommonDataModel)

add_executable(tsfsl-bench-import import_bench.cpp)
target_link_libraries(tsfsl-bench-import PRIVATE tsfsl::converters ${VTK_LIBRARIES} CLI11::CLI11
                                                 fmt::fmt tsfsl_warnings)
vtk_module_autoinit(TARGETS tsfsl-bench-import MODULES ${VTK_LIBRARIES})
