# libmesh: four libraries, each in the folder that names its target and its include path.
#   math/    tsfsl::math     <tsfsl/math/...>     Vec3; header-only, depends on nothing
#   mesh/    tsfsl::mesh     <tsfsl/mesh/...>     the mesh model and the algorithms on it
#   builder/ tsfsl::builder  <tsfsl/builder/...>  the TSFSL build (paper §3) and the .tsfsl exporter
#   tetra/   tsfsl::tetra    <tsfsl/tetra/...>    tetrahedralisations, the baselines (issue 14)
add_subdirectory(math)
add_subdirectory(mesh)
add_subdirectory(builder)
add_subdirectory(tetra)
