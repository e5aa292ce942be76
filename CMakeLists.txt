cmake_minimum_required(VERSION 3.25)
project(tsfsl VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(TSFSL_BUILD_TESTS "Build the tests" ON)
option(TSFSL_BUILD_BENCH "Build the benchmarks (VTK's readers are the peers)" OFF)
option(TSFSL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TSFSL_FUZZ "Build the libFuzzer targets (clang; the fuzz preset, fuzz/README.md)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Warnings for our own targets only (third-party headers are included as system headers).
add_library(tsfsl_warnings INTERFACE)
target_compile_options(tsfsl_warnings INTERFACE -Wall -Wextra -Wpedantic)

if(TSFSL_FUZZ)
  # every library instrumented for libFuzzer's coverage; its main() only in the fuzz targets
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(TSFSL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(TBB REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(FastFloat REQUIRED)
# CGAL: the constrained triangulation of faces that are not star-shaped about their centroid.
find_package(CGAL REQUIRED)
# Embree: the BVH over each brick's submesh boundary that the renderer's ray setup queries.
find_package(embree 3 REQUIRED)
find_package(PNG REQUIRED)
# assets: surfaces and their files (CONFIG: CGAL puts a FindOpenMesh module on the module path)
find_package(OpenMesh REQUIRED CONFIG)
find_package(TinyGLTF REQUIRED)
find_package(draco REQUIRED)
# GLFW and libepoxy: the viewer's OpenGL 4.3 core context (a window, hidden when headless) and GL
# loader; its tests run under xvfb-run on Mesa's llvmpipe.
find_package(glfw3 3.3 REQUIRED)
# OpenMPI: the distributed build (parallel/, mpirun -np N tsfsl-convert --parallel)
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
# VTK 9: the VTK importer and the VTU writer go through VTK's own readers and writers; only the
# modules they need are linked. The benchmarks add VTK's OpenFOAM and Fluent readers (IOGeometry)
# as peers. (One find_package for all: VTK's config cannot be loaded twice with other modules.)
set(tsfsl_vtk_modules CommonCore CommonDataModel IOCore IOLegacy IOXML IOXMLParser)
if(TSFSL_BUILD_TESTS)
  # vtkMeshQuality: the VTU writer test's cell volumes; the OBJ, STL and PLY readers: the
  # surface export test's peers
  list(APPEND tsfsl_vtk_modules FiltersVerdict IOGeometry IOPLY)
endif()
if(TSFSL_BUILD_BENCH)
  list(APPEND tsfsl_vtk_modules IOGeometry FiltersCore FiltersGeneral IOImage RenderingCore RenderingVolume RenderingOpenGL2 RenderingVolumeOpenGL2)
endif()
find_package(VTK 9 REQUIRED COMPONENTS ${tsfsl_vtk_modules})

# The layers (docs/architecture.md), the one table of them: each library of ours as
# NAME:FOLDER:USES, where target tsfsl::NAME lives in FOLDER, its headers are included as
# <tsfsl/NAME/...>, and USES lists the libraries of ours it may link and include ("-": none).
# Dependencies point one way; tools may use all of them. Checked below against what each target
# links, and by the test architecture.layering against what each folder includes.
set(tsfsl_layers
  "formats:formats:-"
  "math:libmesh/math:-"
  "mesh:libmesh/mesh:math"
  "builder:libmesh/builder:mesh,math,formats"
  "tetra:libmesh/tetra:builder,mesh,math,formats"
  "converters:converters:mesh,math,formats"
  "render:render:formats,math"
  "viewer:viewer:formats,math"
  "assets:assets:tetra,builder,mesh,math,formats"
  "parallel:parallel:converters,builder,mesh,math,formats,render")
add_subdirectory(formats)
add_subdirectory(libmesh)
add_subdirectory(converters)
add_subdirectory(render)
add_subdirectory(viewer)
add_subdirectory(assets)
add_subdirectory(parallel)
add_subdirectory(tools)

foreach(layer IN LISTS tsfsl_layers)
  string(REPLACE ":" ";" layer "${layer}")
  list(GET layer 0 name)
  list(GET layer 2 uses)
  string(REPLACE "," ";" uses "${uses}")
  foreach(property LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
    get_target_property(linked tsfsl_${name} ${property})
    foreach(lib IN LISTS linked)
      if(lib MATCHES "^tsfsl::(.+)$" AND NOT CMAKE_MATCH_1 IN_LIST uses)
        message(FATAL_ERROR "tsfsl::${name} links ${lib}, which its layer may not use (${uses})")
      endif()
    endforeach()
  endforeach()
endforeach()

if(TSFSL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# (after the tests: its replay tests run under them; the fuzz preset builds its targets alone)
add_subdirectory(fuzz)
if(TSFSL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
