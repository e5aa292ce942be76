// TsfslExporter: a PolyMesh to a .tsfsl file (TsfslBuilder's bricks streamed through the format's
// writer, so the file is never held in memory), with the metadata and the creation report.
#pragma once

#include "tsfsl/io/MeshReader.hpp"
#include "tsfsl/tsfsl/TsfslBuilder.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace tsfsl {

struct TsfslExportResult {
    TsfslBuildReport build;
    std::uint64_t fileBytes = 0;
    double creationSeconds = 0; // sequences, triangulation, bricking and writing, end to end
    std::string metadata;       // the JSON text stored in the file
    std::vector<std::string> fieldNames; // the fields stored, in file order
};

// Writes `mesh` to `path` atomically (temporary file, then rename). Throws std::runtime_error
// when the mesh cannot be bricked or the file cannot be written (nothing is left behind).
TsfslExportResult exportTsfsl(const PolyMesh& mesh, const MeshSource& source,
                              const std::filesystem::path& path, const TsfslBuildOptions& options);

// The creation report as JSON (tsfsl-convert --report; the keys are in docs/tsfsl-report.md).
std::string tsfslReportJson(const TsfslExportResult& result);

// The tool version written into every file's metadata.
std::string_view tsfslToolVersion();

} // namespace tsfsl
