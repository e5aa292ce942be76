# parallel: the distributed TSFSL build over MPI (issue 19, docs/parallel.md): a case decomposed by
# decomposePar read on many ranks, each rank's region of the kD tree bricked there, one file.
add_library(tsfsl_parallel STATIC src/MpiSession.cpp src/MpiExchange.cpp src/RegionTree.cpp
                                  src/CellExchange.cpp src/DistributedConvert.cpp
                                  src/SortLastCompositing.cpp)
add_library(tsfsl::parallel ALIAS tsfsl_parallel)
target_include_directories(tsfsl_parallel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(tsfsl_parallel PUBLIC cxx_std_20)
target_link_libraries(tsfsl_parallel PUBLIC tsfsl::builder tsfsl::converters tsfsl::mesh
                                            tsfsl::math tsfsl::formats tsfsl::render
                                     PRIVATE MPI::MPI_CXX TBB::tbb tsfsl_warnings)
