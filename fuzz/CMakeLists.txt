# fuzz: coverage-guided fuzz targets of the parsers (issue 18; fuzz/README.md). Each fuzz_NAME.cpp
# defines LLVMFuzzerTestOneInput. With TSFSL_FUZZ (the fuzz preset: clang-15 and libFuzzer, with
# ASan and UBSan) each becomes the libFuzzer program tsfsl_fuzz_NAME (scripts/fuzz.sh runs them);
# in every build with the tests each is also linked with ReplayMain.cpp into tsfsl_replay_NAME,
# which ctest runs on the seeds (tsfsl_fuzz_seeds, made at test time) and on the regression corpus
# fuzz/corpus/NAME (the findings, minimised).
set(tsfsl_fuzz_targets tsfsl openfoam vtk fluent json image)
set(tsfsl_fuzz_libs_tsfsl tsfsl::formats)
set(tsfsl_fuzz_libs_openfoam tsfsl::converters tsfsl_fuzz_meshes)
set(tsfsl_fuzz_libs_vtk tsfsl::converters)
set(tsfsl_fuzz_libs_fluent tsfsl::converters)
set(tsfsl_fuzz_libs_json tsfsl_render_common)
set(tsfsl_fuzz_libs_image tsfsl::render)

# the generated meshes of the tests (the seeds' and the OpenFOAM target's base case)
add_library(tsfsl_fuzz_meshes STATIC ${PROJECT_SOURCE_DIR}/tests/support/MeshGenerators.cpp)
target_include_directories(tsfsl_fuzz_meshes PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(tsfsl_fuzz_meshes PUBLIC tsfsl::mesh PRIVATE tsfsl_warnings)

add_executable(tsfsl_fuzz_seeds make_seeds.cpp)
target_link_libraries(tsfsl_fuzz_seeds PRIVATE tsfsl_fuzz_meshes tsfsl::builder tsfsl::converters
                                               tsfsl::render tsfsl_warnings)

foreach(name IN LISTS tsfsl_fuzz_targets)
  if(TSFSL_FUZZ)
    add_executable(tsfsl_fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(tsfsl_fuzz_${name} PRIVATE ${tsfsl_fuzz_libs_${name}} tsfsl_warnings)
    target_link_options(tsfsl_fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_include_directories(tsfsl_fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  endif()
  if(TSFSL_BUILD_TESTS)
    add_executable(tsfsl_replay_${name} fuzz_${name}.cpp ReplayMain.cpp)
    target_link_libraries(tsfsl_replay_${name} PRIVATE ${tsfsl_fuzz_libs_${name}} tsfsl_warnings)
    target_include_directories(tsfsl_replay_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    set(corpora ${CMAKE_CURRENT_BINARY_DIR}/seeds/${name})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
      list(APPEND corpora ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    endif()
    add_test(NAME fuzz.replay.${name} COMMAND tsfsl_replay_${name} ${corpora})
    set_tests_properties(fuzz.replay.${name} PROPERTIES FIXTURES_REQUIRED fuzz_seeds TIMEOUT 300)
  endif()
endforeach()
if(TSFSL_BUILD_TESTS)
  add_test(NAME fuzz.seeds COMMAND tsfsl_fuzz_seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds)
  set_tests_properties(fuzz.seeds PROPERTIES FIXTURES_SETUP fuzz_seeds)
endif()
