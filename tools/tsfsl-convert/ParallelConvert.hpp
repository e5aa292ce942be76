// tsfsl-convert --parallel: a decomposed OpenFOAM case to one .tsfsl on every rank of mpirun
// (parallel/DistributedConvert.hpp). Rank 0 prints and writes; every rank returns the same code.
#pragma once

#include "tsfsl/builder/TsfslBuilder.hpp"
#include "tsfsl/converters/MeshReader.hpp"

#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace tsfsl::tools {

int convertInParallel(const std::string& input, const std::string& output,
                      const TsfslBuildOptions& options, const MeshReadOptions& read,
                      const std::function<int(const nlohmann::json&)>& writeReport, bool quiet,
                      int rank);

} // namespace tsfsl::tools
