find_package(GTest REQUIRED)
include(GoogleTest)

# Test support lives in tests/support/ (included as "support/..."): generated meshes, the hard
# cases, the independent .tsfsl encoder (the format tests' oracle), scratch directories, tool runs.
add_library(tsfsl_test_support STATIC support/MeshGenerators.cpp)
target_include_directories(tsfsl_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tsfsl_test_support PUBLIC tsfsl::mesh PRIVATE tsfsl_warnings)

# tsfsl_add_test(NAME SOURCES... [LIBS libs...] [ENV VAR=VALUE...])
function(tsfsl_add_test name)
  cmake_parse_arguments(T "" "" "LIBS;ENV" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main tsfsl_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set(env)
  if(T_ENV)
    set(env ENVIRONMENT "${T_ENV}")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ${env})
endfunction()

# the layers of docs/architecture.md, on the sources (the table: tsfsl_layers, root CMakeLists.txt)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME architecture.layering
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py
                 ${PROJECT_SOURCE_DIR} ${tsfsl_layers})

# the mesh model
tsfsl_add_test(test_geometry test_geometry.cpp LIBS tsfsl_test_support)
tsfsl_add_test(test_cell_shape test_cell_shape.cpp LIBS tsfsl_test_support)
tsfsl_add_test(test_mesh_check test_mesh_check.cpp LIBS tsfsl_test_support)
tsfsl_add_test(test_mesh_quality test_mesh_quality.cpp LIBS tsfsl_test_support)
tsfsl_add_test(test_mesh_generators test_mesh_generators.cpp LIBS tsfsl_test_support)
tsfsl_add_test(test_face_ordering test_face_ordering.cpp LIBS tsfsl_test_support)
tsfsl_add_test(test_cell_face_matching test_cell_face_matching.cpp LIBS tsfsl_test_support)
tsfsl_add_test(test_field_interpolation test_field_interpolation.cpp LIBS tsfsl_test_support)

# formats (xxhash: the reference the hand-written, dependency-free XXH64 is checked against)
find_library(TSFSL_XXHASH_LIB xxhash REQUIRED)
tsfsl_add_test(test_format test_format.cpp LIBS tsfsl::formats ${TSFSL_XXHASH_LIB})
tsfsl_add_test(test_format_corruption test_format_corruption.cpp LIBS tsfsl::formats
               ENV "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:max_allocation_size_mb=1024")
tsfsl_add_test(test_face_record test_face_record.cpp LIBS tsfsl::formats)

# the TSFSL build
tsfsl_add_test(test_face_triangulation test_face_triangulation.cpp LIBS tsfsl::builder tsfsl_test_support)
tsfsl_add_test(test_face_sequences test_face_sequences.cpp LIBS tsfsl::builder tsfsl_test_support)
tsfsl_add_test(test_kd_bricking test_kd_bricking.cpp LIBS tsfsl::builder tsfsl_test_support)
tsfsl_add_test(test_region_tree test_region_tree.cpp LIBS tsfsl::parallel)
tsfsl_add_test(test_tsfsl_builder test_tsfsl_builder.cpp LIBS tsfsl::builder tsfsl_test_support)

# render (the reference ray caster)
tsfsl_add_test(test_ray_traversal test_ray_traversal.cpp LIBS tsfsl::render tsfsl::builder tsfsl_test_support)
tsfsl_add_test(test_mean_value test_mean_value.cpp LIBS tsfsl::render tsfsl::builder tsfsl_test_support)
tsfsl_add_test(test_transfer_function test_transfer_function.cpp LIBS tsfsl::render)
tsfsl_add_test(test_image_io test_image_io.cpp LIBS tsfsl::render)
tsfsl_add_test(test_color_legend test_color_legend.cpp LIBS tsfsl::render)
tsfsl_add_test(test_huge_pages test_huge_pages.cpp LIBS tsfsl::math)
tsfsl_add_test(test_render_sampling test_render_sampling.cpp LIBS tsfsl::render tsfsl::builder tsfsl_test_support)
tsfsl_add_test(test_render_effects test_render_effects.cpp LIBS tsfsl::render tsfsl::builder tsfsl_test_support)
# the classic tetrahedral ray caster (the baseline): exact chords on Kuhn boxes, closed-form frames,
# its images against renderFrame's on the same tet mesh
tsfsl_add_test(test_tet_traversal test_tet_traversal.cpp LIBS tsfsl::render tsfsl::builder tsfsl_test_support)
# the numerical stability suite: >= 1e5 rays per hard case against exact chord lengths (CGAL), on
# the .tsfsl variants and on the tets of the case (the tet ray caster)
tsfsl_add_test(test_render_hard_cases test_render_hard_cases.cpp support/ExactChord.cpp
               LIBS tsfsl::render tsfsl::builder tsfsl::tetra tsfsl_test_support CGAL::CGAL)

# tsfsl-render's command line: exit codes, legend, scale, warnings (inputs written by the test)
add_executable(test_render_cli test_render_cli.cpp)
target_link_libraries(test_render_cli PRIVATE tsfsl::converters tsfsl::render tsfsl::builder tsfsl_test_support GTest::gtest
                                              nlohmann_json::nlohmann_json tsfsl_warnings)
target_include_directories(test_render_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME tools.render-cli COMMAND test_render_cli $<TARGET_FILE:tsfsl-render>)
set_tests_properties(tools.render-cli PROPERTIES TIMEOUT 300)
# the strict reader of --scene S.json, against docs/scene.schema.json and docs/scene.md's examples
tsfsl_add_test(test_scene_file test_scene_file.cpp LIBS tsfsl_render_common)
target_compile_definitions(test_scene_file PRIVATE TSFSL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# converters
tsfsl_add_test(test_openfoam_reader test_openfoam_reader.cpp LIBS tsfsl::converters tsfsl_test_support)
tsfsl_add_test(test_foam_dimensions test_foam_dimensions.cpp LIBS tsfsl::converters)
tsfsl_add_test(test_openfoam_bad_input test_openfoam_bad_input.cpp LIBS tsfsl::converters)
tsfsl_add_test(test_fluent_reader test_fluent_reader.cpp LIBS tsfsl::converters tsfsl_test_support)
# the importers' shared internals (converters/src): reading a file, lexing and byte order
tsfsl_add_test(test_file_buffer test_file_buffer.cpp LIBS tsfsl::converters)
target_include_directories(test_file_buffer PRIVATE ${PROJECT_SOURCE_DIR}/converters/src)
tsfsl_add_test(test_text_scanner test_text_scanner.cpp LIBS tsfsl::converters FastFloat::fast_float)
tsfsl_add_test(test_byte_order test_byte_order.cpp)
target_include_directories(test_text_scanner PRIVATE ${PROJECT_SOURCE_DIR}/converters/src)
target_include_directories(test_byte_order PRIVATE ${PROJECT_SOURCE_DIR}/converters/src)
# (writes its inputs with VTK itself, in every flavour VTK's writers have)
set(vtk_test_modules VTK::CommonCore VTK::CommonDataModel VTK::IOLegacy VTK::IOXML)
tsfsl_add_test(test_vtk_reader test_vtk_reader.cpp LIBS tsfsl::converters tsfsl_test_support ${vtk_test_modules})
vtk_module_autoinit(TARGETS test_vtk_reader MODULES ${vtk_test_modules})
# counts near 2^31 and 2^63 in every input format (issue 18): under ASan, any allocation over
# 1 GiB ends the test, so a count that reaches an allocation before its check fails it
tsfsl_add_test(test_huge_counts test_huge_counts.cpp
               LIBS tsfsl::converters tsfsl::render tsfsl_test_support ZLIB::ZLIB
               ENV "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:max_allocation_size_mb=1024")
# the VTU/VTM writer and the .tsfsl importer as VTK sees their meshes (own main: with "foam CASE"
# the comparison with foamToVTK, registered with the import cases below)
add_executable(test_vtu_writer test_vtu_writer.cpp)
target_link_libraries(test_vtu_writer PRIVATE tsfsl::converters tsfsl::builder tsfsl_test_support GTest::gtest tsfsl_warnings
                                              ${vtk_test_modules} VTK::FiltersVerdict)
target_include_directories(test_vtu_writer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
gtest_discover_tests(test_vtu_writer DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
vtk_module_autoinit(TARGETS test_vtu_writer MODULES ${vtk_test_modules} VTK::FiltersVerdict)

# assets: boundary surfaces and their files, read back by OpenMesh and by VTK's readers
# glTF through the Khronos glTF-Validator (npm; scripts/setup.sh installs it into .cache/npm)
find_program(TSFSL_NODE node REQUIRED)
set(TSFSL_GLTF_VALIDATOR_DIR ${PROJECT_SOURCE_DIR}/.cache/npm CACHE PATH
    "where npm installed gltf-validator (scripts/setup.sh)")
tsfsl_add_test(test_surface_export test_surface_export.cpp
               LIBS tsfsl::assets tsfsl_test_support OpenMeshCore TinyGLTF::TinyGLTF
                    draco::draco nlohmann_json::nlohmann_json ${vtk_test_modules}
                    VTK::IOGeometry VTK::IOPLY)
target_compile_definitions(test_surface_export PRIVATE
    TSFSL_NODE="${TSFSL_NODE}"
    TSFSL_VALIDATE_GLTF_JS="${CMAKE_CURRENT_SOURCE_DIR}/validate_gltf.js"
    TSFSL_GLTF_VALIDATOR_DIR="${TSFSL_GLTF_VALIDATOR_DIR}")
vtk_module_autoinit(TARGETS test_surface_export MODULES ${vtk_test_modules} VTK::IOGeometry
                    VTK::IOPLY)
# assets: iso-surfaces through the centroid tetrahedralisation
tsfsl_add_test(test_iso_surface test_iso_surface.cpp LIBS tsfsl::assets tsfsl_test_support)

# Conformance with OpenFOAM: each case is generated at test time by OpenFOAM's own tools
# (a fixture), then imported and compared with what checkMesh printed for it.
option(TSFSL_OPENFOAM_TESTS "Run the conformance tests against OpenFOAM (needs openfoam, tetgen)" ON)
# The GL tests run without leak detection: Mesa 22.3's llvmpipe leaves 112 bytes allocated from
# its JIT-compiled raster code at exit when a test draws, and on some machines (seen on an AMD EPYC
# with AVX-512, Mesa 22.3.6-1+deb12u2) 128 bytes even when it only runs compute shaders, with no
# frame of ours or of a library to suppress them by (the module is unloaded by then). ASan's
# other checks and UBSan stay on.
set(tsfsl_gl_env "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")

if(TSFSL_OPENFOAM_TESTS)
  set(foam_tools blockMesh postProcess polyDualMesh tetgenToFoam topoSet refineMesh checkMesh foamToVTK
                 foamMeshToFluent fluentMeshToFoam decomposePar tetgen mpirun)
  set(missing_tools "")
  foreach(tool IN LISTS foam_tools)
    find_program(TSFSL_TOOL_${tool} ${tool})
    if(NOT TSFSL_TOOL_${tool})
      list(APPEND missing_tools ${tool})
    endif()
  endforeach()
  if(missing_tools)
    list(JOIN missing_tools ", " missing_tools)
    message(FATAL_ERROR "OpenFOAM and tetgen are needed for the conformance tests, missing: "
                        "${missing_tools}; run scripts/setup.sh, or configure with "
                        "-DTSFSL_OPENFOAM_TESTS=OFF to leave them out")
  endif()
  # the tutorial's 2D Fluent mesh, for the extrusion test
  set(TSFSL_ELBOW_MSH /usr/share/doc/openfoam-examples/examples/incompressible/icoFoam/elbow/elbow.msh.gz
      CACHE FILEPATH "The OpenFOAM tutorial's Fluent mesh elbow.msh.gz (package openfoam-examples)")
  if(NOT EXISTS ${TSFSL_ELBOW_MSH})
    message(FATAL_ERROR "${TSFSL_ELBOW_MSH} is needed for the conformance tests (package "
                        "openfoam-examples): run scripts/setup.sh, set TSFSL_ELBOW_MSH, or "
                        "configure with -DTSFSL_OPENFOAM_TESTS=OFF to leave them out")
  endif()
  add_executable(test_openfoam_conformance test_openfoam_conformance.cpp)
  target_link_libraries(test_openfoam_conformance PRIVATE tsfsl::converters GTest::gtest tsfsl_warnings)

  set(case_root ${CMAKE_CURRENT_BINARY_DIR}/openfoam-cases)
  # name|make-sample-case.sh arguments, separated by |. The quality report is compared on each,
  # among them meshes checkMesh fails: poly (face pyramids; at size 8 also skewness), skewed
  # (skewness), thin (aspect ratio), and twoblocks (two regions, "Mesh OK."), elbow (2D: empty
  # patches, checkMesh's 2D aspect ratio, determinant and edge alignment)
  set(conformance_cases
    "hex-ascii|hex|--size|10"
    "hex-binary|hex|--size|10|--binary"
    "hex-gz|hex|--size|6|--gz"
    "tet-ascii|tet|--size|10"
    "poly-ascii|poly|--size|12"
    "poly-binary|poly|--size|12|--binary"
    "poly-gz|poly|--size|8|--gz"
    "polybox|polybox|--size|8"
    "refined|refined|--size|6"
    "skewed|skewed|--size|6"
    "twoblocks|twoblocks|--size|5"
    "thin|thin|--size|4"
    "elbow|elbow")
  foreach(entry IN LISTS conformance_cases)
    string(REPLACE "|" ";" parts "${entry}")
    list(POP_FRONT parts name)
    list(POP_FRONT parts kind)
    add_test(NAME openfoam.generate.${name}
             COMMAND ${PROJECT_SOURCE_DIR}/scripts/make-sample-case.sh ${kind} ${case_root}/${name} ${parts})
    set_tests_properties(openfoam.generate.${name} PROPERTIES FIXTURES_SETUP foam_${name} TIMEOUT 300
                         ENVIRONMENT TSFSL_ELBOW_MSH=${TSFSL_ELBOW_MSH})
    add_test(NAME openfoam.conformance.${name}
             COMMAND test_openfoam_conformance ${case_root}/${name})
    set_tests_properties(openfoam.conformance.${name} PROPERTIES FIXTURES_REQUIRED foam_${name} TIMEOUT 300)
  endforeach()

  # the command line, end to end, on the generated polyhedral case
  add_executable(test_cli test_cli.cpp)
  target_link_libraries(test_cli PRIVATE tsfsl::converters tsfsl::render GTest::gtest
                                         nlohmann_json::nlohmann_json tsfsl_warnings)
  target_include_directories(test_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME tools.cli COMMAND test_cli $<TARGET_FILE:tsfsl-stats> $<TARGET_FILE:tsfsl-convert>
                                           ${case_root}/poly-ascii $<TARGET_FILE:tsfsl-render>)
  set_tests_properties(tools.cli PROPERTIES TIMEOUT 300 # (exit codes also on hex, skewed, twoblocks)
                       FIXTURES_REQUIRED "foam_poly-ascii;foam_hex-ascii;foam_skewed;foam_twoblocks")

  # the tools' promises to a user (issue 11): outputs never overwritten without --overwrite,
  # clear errors for bad input, --version and the exit codes, on the generated hex case
  add_executable(test_convert_cli test_convert_cli.cpp)
  target_link_libraries(test_convert_cli PRIVATE tsfsl::converters GTest::gtest
                                                 nlohmann_json::nlohmann_json tsfsl_warnings)
  target_include_directories(test_convert_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME tools.convert-cli
           COMMAND test_convert_cli $<TARGET_FILE:tsfsl-stats> $<TARGET_FILE:tsfsl-convert>
                   $<TARGET_FILE:tsfsl-render> ${case_root}/hex-ascii)
  set_tests_properties(tools.convert-cli PROPERTIES FIXTURES_REQUIRED foam_hex-ascii TIMEOUT 300)

  # kill -9 during a write of each kind of output (issue 18): the previous output stays, the next
  # run leaves no temporary
  add_executable(test_kill_during_write test_kill_during_write.cpp)
  target_link_libraries(test_kill_during_write PRIVATE tsfsl::converters tsfsl_test_support
                                                       GTest::gtest tsfsl_warnings)
  target_include_directories(test_kill_during_write PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME tools.kill-during-write
           COMMAND test_kill_during_write $<TARGET_FILE:tsfsl-convert> $<TARGET_FILE:tsfsl-render>)
  set_tests_properties(tools.kill-during-write PROPERTIES TIMEOUT 300)

  # solve, convert, solve again: OpenFOAM's simpleFoam on pitzDaily and checkMesh on a cyclic
  # case judge the converted case (tests/openfoam-solver-roundtrip.sh)
  add_test(NAME tools.openfoam-solver-roundtrip
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/openfoam-solver-roundtrip.sh
                   $<TARGET_FILE:tsfsl-convert> $<TARGET_FILE:tsfsl-render>
                   ${CMAKE_CURRENT_BINARY_DIR}/solver-roundtrip)
  set_tests_properties(tools.openfoam-solver-roundtrip PROPERTIES TIMEOUT 300)

  # the distributed build and the sort-last render under mpirun -np 2, 3 and 4 against the
  # serial ones, on the generated polyhedral case decomposed by decomposePar
  # (tests/parallel-tools.sh)
  add_executable(test_parallel_convert test_parallel_convert.cpp)
  target_link_libraries(test_parallel_convert PRIVATE tsfsl::converters tsfsl::formats GTest::gtest
                        nlohmann_json::nlohmann_json tsfsl_warnings)
  target_include_directories(test_parallel_convert PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_executable(test_image_match test_image_match.cpp)
  target_link_libraries(test_image_match PRIVATE tsfsl::render GTest::gtest
                        nlohmann_json::nlohmann_json tsfsl_warnings)
  add_test(NAME tools.parallel
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/parallel-tools.sh $<TARGET_FILE:tsfsl-convert>
                   $<TARGET_FILE:tsfsl-render> $<TARGET_FILE:test_parallel_convert>
                   $<TARGET_FILE:test_image_match> ${case_root}/poly-ascii
                   ${CMAKE_CURRENT_BINARY_DIR}/parallel-tools)
  # (leak detection stays on: Open MPI's own leaks are suppressed by library, tests/lsan-openmpi.supp,
  # with full stacks and its plugins kept loaded so that each leak names its library)
  set_tests_properties(tools.parallel PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED foam_poly-ascii
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan-openmpi.supp:fast_unwind_on_malloc=0;OMPI_MCA_mca_base_component_disable_dlclose=1")

  # tetra on OpenFOAM's meshes: the three schemes proved exact, and tsfsl-convert
  # --tetrahedralize judged by VTK's reader and checkMesh's volume (OpenFOAM's writeCellCentres
  # gives the field)
  add_executable(test_tetra_openfoam test_tetra_openfoam.cpp)
  target_link_libraries(test_tetra_openfoam PRIVATE tsfsl::tetra tsfsl::converters GTest::gtest
                        nlohmann_json::nlohmann_json ${vtk_test_modules} tsfsl_warnings)
  target_include_directories(test_tetra_openfoam PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  vtk_module_autoinit(TARGETS test_tetra_openfoam MODULES ${vtk_test_modules})
  add_test(NAME tetra.openfoam
           COMMAND test_tetra_openfoam $<TARGET_FILE:tsfsl-convert> $<TARGET_FILE:tsfsl-stats>
                   ${case_root}/hex-ascii ${case_root}/tet-ascii
                   ${case_root}/poly-ascii ${case_root}/polybox ${case_root}/refined
                   ${case_root}/skewed ${case_root}/thin ${case_root}/twoblocks)
  set_tests_properties(tetra.openfoam PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED
    "foam_hex-ascii;foam_tet-ascii;foam_poly-ascii;foam_polybox;foam_refined;foam_skewed;foam_thin;foam_twoblocks")

  # tsfsl-view's window driven by real X mouse and key events (xdotool) under xvfb-run, on the
  # generated polyhedral case: orbit, zoom, pan, the mode and overlay keys, quit
  find_program(XVFB_RUN xvfb-run REQUIRED)
  find_program(XDOTOOL xdotool REQUIRED)
  add_test(NAME viewer.window
           COMMAND ${XVFB_RUN} -a python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_view_window.py
                   $<TARGET_FILE:tsfsl-view> $<TARGET_FILE:tsfsl-convert> ${case_root}/poly-ascii)
  set_tests_properties(viewer.window PROPERTIES TIMEOUT 600 RESOURCE_LOCK xvfb
                       FIXTURES_REQUIRED foam_poly-ascii ENVIRONMENT "${tsfsl_gl_env}")

  # Import conformance: each case generated by OpenFOAM and exported by OpenFOAM's own exporters
  # (foamToVTK XML and legacy, foamMeshToFluent); every export must import as the original mesh
  # (import.conformance.CASE.INPUT), and our OpenFOAM export of each import must satisfy
  # checkMesh as the original does (import.roundtrip.CASE.INPUT).
  add_executable(test_import_conformance test_import_conformance.cpp)
  target_link_libraries(test_import_conformance PRIVATE tsfsl::converters GTest::gtest tsfsl_warnings)
  set(import_root ${CMAKE_CURRENT_BINARY_DIR}/import-cases)
  # name|make-sample-case.sh arguments: hexahedra; tetrahedra; polyDualMesh polyhedra of a
  # non-convex domain (checkMesh: failed face pyramids) and of a convex box (Mesh OK);
  # refineMesh split-hex polyhedra; the tutorial's Fluent elbow (prisms, an empty patch)
  set(import_cases
    "hex|hex|--size|10"
    "tet|tet|--size|8"
    "poly|poly|--size|12"
    "polybox|polybox|--size|10"
    "refined|refined|--size|8"
    "elbow|elbow")
  set(import_inputs openfoam vtm vtu vtk fluent)
  foreach(entry IN LISTS import_cases)
    string(REPLACE "|" ";" parts "${entry}")
    list(POP_FRONT parts name)
    list(POP_FRONT parts kind)
    set(dir ${import_root}/${name})
    add_test(NAME import.generate.${name}
             COMMAND ${PROJECT_SOURCE_DIR}/scripts/make-sample-case.sh ${kind} ${dir} ${parts} --export)
    set_tests_properties(import.generate.${name} PROPERTIES FIXTURES_SETUP import_${name} TIMEOUT 300
                         ENVIRONMENT TSFSL_ELBOW_MSH=${TSFSL_ELBOW_MSH})
    foreach(input IN LISTS import_inputs)
      foreach(mode conformance roundtrip)
        add_test(NAME import.${mode}.${name}.${input} COMMAND test_import_conformance ${mode} ${dir} ${input})
        set_tests_properties(import.${mode}.${name}.${input} PROPERTIES FIXTURES_REQUIRED import_${name} TIMEOUT 300)
      endforeach()
    endforeach()
  endforeach()
  # our .vtm of each case against foamToVTK's: VTK types per cell, volumes, patch blocks
  foreach(entry IN LISTS import_cases)
    string(REPLACE "|" ";" parts "${entry}")
    list(GET parts 0 name)
    add_test(NAME vtu.foamToVTK.${name} COMMAND test_vtu_writer foam ${import_root}/${name})
    set_tests_properties(vtu.foamToVTK.${name} PROPERTIES FIXTURES_REQUIRED import_${name} TIMEOUT 300)
  endforeach()
  # the TSFSL core on each generated case (TsfslCheck.hpp: sequences, links, orientation,
  # triangles, closure, round trip), whole and bricked
  add_executable(test_tsfsl_openfoam test_tsfsl_openfoam.cpp)
  target_link_libraries(test_tsfsl_openfoam PRIVATE tsfsl::converters tsfsl::builder GTest::gtest tsfsl_warnings)
  foreach(entry IN LISTS import_cases)
    string(REPLACE "|" ";" parts "${entry}")
    list(GET parts 0 name)
    add_test(NAME tsfsl.openfoam.${name} COMMAND test_tsfsl_openfoam ${import_root}/${name})
    set_tests_properties(tsfsl.openfoam.${name} PROPERTIES FIXTURES_REQUIRED import_${name} TIMEOUT 600)
  endforeach()
  # the comparisons themselves: blind to renumbering, sensitive to planted faults
  foreach(name poly refined)
    add_test(NAME import.selftest.${name} COMMAND test_import_conformance selftest ${import_root}/${name})
    set_tests_properties(import.selftest.${name} PROPERTIES FIXTURES_REQUIRED import_${name} TIMEOUT 300)
  endforeach()
  # the tutorial's 2D Fluent mesh: refused without an extrusion depth; with fluentMeshToFoam's
  # depth equal to fluentMeshToFoam's mesh (the elbow case), unpacked and as packaged (.gz)
  add_test(NAME import.elbow.refused COMMAND test_import_conformance refused ${TSFSL_ELBOW_MSH})
  set_tests_properties(import.elbow.refused PROPERTIES TIMEOUT 300)
  set(elbow ${import_root}/elbow)
  add_test(NAME import.elbow.extruded
           COMMAND test_import_conformance conformance ${elbow} ${elbow}/elbow.msh --extrude)
  add_test(NAME import.elbow.extruded-gz
           COMMAND test_import_conformance conformance ${elbow} ${TSFSL_ELBOW_MSH} --extrude)
  add_test(NAME import.roundtrip.elbow.extruded
           COMMAND test_import_conformance roundtrip ${elbow} ${elbow}/elbow.msh --extrude)
  set_tests_properties(import.elbow.extruded import.elbow.extruded-gz import.roundtrip.elbow.extruded
                       PROPERTIES FIXTURES_REQUIRED import_elbow TIMEOUT 300)
endif()

# The GL tests: each binary is one ctest under xvfb-run -a (Mesa's llvmpipe here). Its own main
# creates the GL context: without one it fails (exit code 2), never skips; listing its tests
# would need a context at build time. RESOURCE_LOCK xvfb: xvfb-run -a picks a free display number
# racily between parallel runs.
# tsfsl_add_gl_test(CTEST_NAME SOURCE [LIBS ...] [ARGS ...] [TIMEOUT s] [RENDER_INTERNALS])
#   (leak detection is off: tsfsl_gl_env, above)
#   RENDER_INTERNALS: it compares with render's private headers (render/src), compiled with
#   -ffp-contract=off as render itself, so that its C++ side is the very arithmetic render runs.
find_program(XVFB_RUN xvfb-run REQUIRED)
function(tsfsl_add_gl_test ctest source)
  cmake_parse_arguments(T "RENDER_INTERNALS" "TIMEOUT" "LIBS;ARGS" ${ARGN})
  get_filename_component(target ${source} NAME_WE)
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE ${T_LIBS} GTest::gtest tsfsl_warnings)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                               ${PROJECT_SOURCE_DIR}/tools/common)
  if(T_RENDER_INTERNALS)
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/render/src)
    target_compile_options(${target} PRIVATE -ffp-contract=off)
  endif()
  add_test(NAME ${ctest} COMMAND ${XVFB_RUN} -a $<TARGET_FILE:${target}> ${T_ARGS})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${ctest} PROPERTIES TIMEOUT ${T_TIMEOUT} RESOURCE_LOCK xvfb
                                            ENVIRONMENT "${tsfsl_gl_env}")
endfunction()

# viewer: the GLSL face-record decoder against FaceRecord.hpp on the GPU
tsfsl_add_gl_test(viewer.glsl-face-record test_glsl_face_record.cpp LIBS tsfsl::viewer)
# no display: the one line and exit code 2 (tools/common/ExitCodes.hpp, kExitBadInput), no crash
add_test(NAME viewer.no-display
         COMMAND sh -c "env -u DISPLAY -u WAYLAND_DISPLAY \"$0\"; echo \"exit code $?\""
                 $<TARGET_FILE:test_glsl_face_record>)
set_tests_properties(viewer.no-display PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION
  "^test_glsl_face_record: no display: set DISPLAY or run under xvfb-run -a\nexit code 2\n$")

# viewer: the GLSL ray-face intersection against render's RayFaceIntersection.hpp on the same
# rays, words and positions, bit for bit
tsfsl_add_gl_test(viewer.glsl-ray-face test_glsl_ray_face.cpp RENDER_INTERNALS
                  LIBS tsfsl::viewer tsfsl::render tsfsl::builder tsfsl_test_support)
# viewer: the GLSL walk through one brick's submesh against render's BrickTraversal.cpp (through
# traceRay; the ray setup's firstEntry) on the same rays from the same entry faces
tsfsl_add_gl_test(viewer.glsl-brick-walk test_glsl_brick_walk.cpp RENDER_INTERNALS
                  LIBS tsfsl::viewer tsfsl::render tsfsl::builder tsfsl_test_support)
# viewer: the GPU ray caster's frames against tsfsl-render's (renderFrame) on the same rays:
# thickness to 1e-4, colour at PSNR >= 40 dB, on the hard-case meshes, one brick and many
tsfsl_add_gl_test(viewer.gpu-ray-caster test_gpu_ray_caster.cpp TIMEOUT 600
                  LIBS tsfsl_view_inputs tsfsl::builder tsfsl_test_support)
# viewer: the VSBUFFER engine (tsfsl-view --engine vsbuffer) against tsfsl-render's frames:
# thickness to 1e-3 and colour at PSNR >= 40 dB on convex cells, its parts, tree and rows, and
# the non-convex cells counted
tsfsl_add_gl_test(viewer.vsbuffer test_vsbuffer.cpp TIMEOUT 600
                  LIBS tsfsl_view_inputs tsfsl::builder tsfsl_test_support)
# tsfsl-view's command line beside tsfsl-render's: screenshots equal to its images, OUT.json's
# keys, exit codes and messages (inputs written by the test)
tsfsl_add_gl_test(viewer.view-cli test_view_cli.cpp TIMEOUT 600
                  LIBS tsfsl::render tsfsl::builder tsfsl::converters tsfsl_test_support
                       nlohmann_json::nlohmann_json
                  ARGS $<TARGET_FILE:tsfsl-view> $<TARGET_FILE:tsfsl-render>)

# tetra: the three tetrahedralisations proved by exact predicates on the hard-case meshes, their
# fields and their mesh model
tsfsl_add_test(test_tetrahedralize test_tetrahedralize.cpp LIBS tsfsl::tetra tsfsl_test_support)
