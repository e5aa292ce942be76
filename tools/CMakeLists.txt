add_subdirectory(tsfsl-stats)
