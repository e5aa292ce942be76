// TsfslExporter: a PolyMesh to a .tsfsl file (TsfslBuilder's bricks streamed through the format's
// writer, so the file is never held in memory), with the metadata and the creation report.
#pragma once

#include "tsfsl/builder/TsfslBuilder.hpp"

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace tsfsl {

// Where the mesh came from, as the file's metadata records it ("source": path, format, detail).
// Plain text so that the build knows no importer: the caller fills it from what it read.
struct TsfslSourceInfo {
    std::string path;
    std::string format; // e.g. "OpenFOAM", as the importer names its format
    std::string detail; // e.g. "ascii, label=32, scalar=64, fields from 0.5"
};

struct TsfslExportResult {
    TsfslBuildReport build;
    std::uint64_t fileBytes = 0;
    double creationSeconds = 0; // sequences, triangulation, bricking and writing, end to end
    std::string metadata;       // the JSON text stored in the file
    std::vector<std::string> fieldNames; // the fields stored, in file order
};

// Writes `mesh` to `path` atomically (temporary file, then rename). Throws std::runtime_error
// when the mesh cannot be bricked or the file cannot be written (nothing is left behind).
TsfslExportResult exportTsfsl(const PolyMesh& mesh, const TsfslSourceInfo& source,
                              const std::filesystem::path& path, const TsfslBuildOptions& options);
// The same, consuming `mesh` (buildTsfsl's consuming overload): at the peak about one mesh less
// in memory. What is left of `mesh`: its sizes, patches and field names.
TsfslExportResult exportTsfsl(PolyMesh&& mesh, const TsfslSourceInfo& source,
                              const std::filesystem::path& path, const TsfslBuildOptions& options);

// The metadata text of a file made by `options` (formats/tsfsl-format.md, "Metadata"), with
// `result`'s creation report in it: `fields` as selectTsfslFields chose them from the mesh's
// `meshFields` (whose names and units are taken).
std::string tsfslMetadata(const TsfslExportResult& result, const TsfslSourceInfo& source,
                          std::span<const TsfslFieldSource> fields,
                          std::span<const Field> meshFields, const TsfslBuildOptions& options);

// The creation report as JSON (tsfsl-convert --report; the keys are in docs/tsfsl-report.md).
std::string tsfslReportJson(const TsfslExportResult& result);

// The tool version written into every file's metadata.
std::string_view tsfslToolVersion();

} // namespace tsfsl
