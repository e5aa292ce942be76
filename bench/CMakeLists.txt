# Benchmarks: our importers side by side with VTK's readers on the same files.
# VTK (with IOGeometry: the OpenFOAM and Fluent peer readers) is found by the top-level CMakeLists.txt.
set(peer_modules VTK::IOGeometry VTK::IOLegacy VTK::IOXML VTK::CommonDataModel VTK::CommonCore)

add_executable(tsfsl-bench-import import_bench.cpp)
target_link_libraries(tsfsl-bench-import PRIVATE tsfsl::converters ${peer_modules} CLI11::CLI11
                                                 fmt::fmt tsfsl_warnings)
vtk_module_autoinit(TARGETS tsfsl-bench-import MODULES ${peer_modules})

# Rendering: VTK's CPU ray caster for unstructured grids as tsfsl-render's peer (run it under
# xvfb-run: this VTK renders through X/GLX only), and the image comparison of the accuracy table.
set(render_peer_modules
    VTK::RenderingVolumeOpenGL2 VTK::RenderingOpenGL2 VTK::RenderingVolume VTK::RenderingCore
    VTK::IOImage VTK::FiltersGeneral VTK::FiltersCore VTK::IOGeometry VTK::IOLegacy VTK::IOXML
    VTK::CommonDataModel VTK::CommonCore)
add_executable(vtk-volume-render vtk-volume-render.cpp)
target_link_libraries(vtk-volume-render PRIVATE ${render_peer_modules} CLI11::CLI11 fmt::fmt
                                                nlohmann_json::nlohmann_json tsfsl_warnings)
vtk_module_autoinit(TARGETS vtk-volume-render MODULES ${render_peer_modules})

# The brick walk against the cost of reading its data (the bound of docs/benchmarks.md).
add_executable(tsfsl-bench-walk walk_bound.cpp)
target_link_libraries(tsfsl-bench-walk PRIVATE tsfsl::render CLI11::CLI11 fmt::fmt
                                               nlohmann_json::nlohmann_json tsfsl_warnings)
# (crossFace's own sphere test and the walk's arrays: render's private headers)
target_include_directories(tsfsl-bench-walk PRIVATE ${PROJECT_SOURCE_DIR}/render/src)
target_compile_options(tsfsl-bench-walk PRIVATE -ffp-contract=off)

add_executable(image-diff image-diff.cpp)
target_link_libraries(image-diff PRIVATE tsfsl::render CLI11::CLI11 fmt::fmt
                                         nlohmann_json::nlohmann_json tsfsl_warnings)

# Tetrahedralisation: the volume VTK measures in a .vtu, after its own triangle filter or not
# (the volume-error column of the tetrahedralisation table).
set(tet_peer_modules VTK::FiltersGeneral VTK::FiltersVerdict VTK::IOXML VTK::CommonDataModel
                     VTK::CommonCore)
add_executable(vtk-tet-volume vtk-tet-volume.cpp)
target_link_libraries(vtk-tet-volume PRIVATE ${tet_peer_modules} CLI11::CLI11 fmt::fmt
                                             nlohmann_json::nlohmann_json tsfsl_warnings)
vtk_module_autoinit(TARGETS vtk-tet-volume MODULES ${tet_peer_modules})

# A tetrahedralisation and its check without writing the tets (the meshes too large for a .vtu).
add_executable(tsfsl-bench-tetra tetra_bench.cpp)
target_link_libraries(tsfsl-bench-tetra PRIVATE tsfsl::tetra tsfsl::converters CLI11::CLI11
                                                fmt::fmt nlohmann_json::nlohmann_json tsfsl_warnings)
