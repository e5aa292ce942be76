find_package(GTest REQUIRED)
include(GoogleTest)

# tsfsl_add_test(NAME SOURCES... [LIBS libs...])
function(tsfsl_add_test name)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main tsfsl_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# libmesh
tsfsl_add_test(test_geometry test_geometry.cpp LIBS tsfsl::mesh)
tsfsl_add_test(test_cell_shape test_cell_shape.cpp LIBS tsfsl::mesh)
tsfsl_add_test(test_mesh_check test_mesh_check.cpp LIBS tsfsl::mesh)
tsfsl_add_test(test_mesh_generators test_mesh_generators.cpp LIBS tsfsl::mesh)

# converters
tsfsl_add_test(test_openfoam_reader test_openfoam_reader.cpp LIBS tsfsl::converters)
tsfsl_add_test(test_openfoam_bad_input test_openfoam_bad_input.cpp LIBS tsfsl::converters)

# Conformance with OpenFOAM: each case is generated at test time by OpenFOAM's own tools
# (a fixture), then imported and compared with what checkMesh printed for it.
option(TSFSL_OPENFOAM_TESTS "Run the conformance tests against OpenFOAM (needs openfoam, tetgen)" ON)
if(TSFSL_OPENFOAM_TESTS)
  find_program(BLOCKMESH blockMesh)
  find_program(POLYDUALMESH polyDualMesh)
  find_program(TETGEN tetgen)
  if(NOT BLOCKMESH OR NOT POLYDUALMESH OR NOT TETGEN)
    message(FATAL_ERROR "OpenFOAM (blockMesh, polyDualMesh) and tetgen are needed for the "
                        "conformance tests: run scripts/setup.sh, or configure with "
                        "-DTSFSL_OPENFOAM_TESTS=OFF to leave them out")
  endif()
  add_executable(test_openfoam_conformance test_openfoam_conformance.cpp)
  target_link_libraries(test_openfoam_conformance PRIVATE tsfsl::converters GTest::gtest tsfsl_warnings)

  set(case_root ${CMAKE_CURRENT_BINARY_DIR}/openfoam-cases)
  # name|make-sample-case.sh arguments, separated by |
  set(conformance_cases
    "hex-ascii|hex|--size|10"
    "hex-binary|hex|--size|10|--binary"
    "hex-gz|hex|--size|6|--gz"
    "tet-ascii|tet|--size|10"
    "poly-ascii|poly|--size|12"
    "poly-binary|poly|--size|12|--binary"
    "poly-gz|poly|--size|8|--gz")
  foreach(entry IN LISTS conformance_cases)
    string(REPLACE "|" ";" parts "${entry}")
    list(POP_FRONT parts name)
    list(POP_FRONT parts kind)
    add_test(NAME openfoam.generate.${name}
             COMMAND ${PROJECT_SOURCE_DIR}/scripts/make-sample-case.sh ${kind} ${case_root}/${name} ${parts})
    set_tests_properties(openfoam.generate.${name} PROPERTIES FIXTURES_SETUP foam_${name} TIMEOUT 300)
    add_test(NAME openfoam.conformance.${name}
             COMMAND test_openfoam_conformance ${case_root}/${name})
    set_tests_properties(openfoam.conformance.${name} PROPERTIES FIXTURES_REQUIRED foam_${name} TIMEOUT 300)
  endforeach()

  # the command line, end to end, on the generated polyhedral case
  add_executable(test_stats_cli test_stats_cli.cpp)
  target_link_libraries(test_stats_cli PRIVATE tsfsl::converters GTest::gtest
                                               nlohmann_json::nlohmann_json tsfsl_warnings)
  add_test(NAME tsfsl-stats.cli COMMAND test_stats_cli $<TARGET_FILE:tsfsl-stats> ${case_root}/poly-ascii)
  set_tests_properties(tsfsl-stats.cli PROPERTIES FIXTURES_REQUIRED foam_poly-ascii TIMEOUT 300)
endif()
