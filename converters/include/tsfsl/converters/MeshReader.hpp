// MeshReader: one entry point for every importer, with format detection by content and name.
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tsfsl {

// Tsfsl: a .tsfsl file read back as a mesh, as far as it holds one (TsfslImporter.hpp).
enum class MeshFormat : std::uint8_t { OpenFoam, Vtk, Fluent, Tsfsl };

std::string_view formatName(MeshFormat format); // "openfoam", "vtk", "fluent", "tsfsl"
std::optional<MeshFormat> parseFormatName(std::string_view name);

struct MeshReadOptions {
    std::optional<MeshFormat> format;   // forced format; detected from the path when empty
    std::string time;                   // OpenFOAM: time directory for fields ("" latest, "none")
    std::vector<std::string> fields;    // fields to read (empty = all)
    bool skip2d = false;                // VTK: ignore 2D cells instead of refusing them
    std::optional<double> extrudeDepth; // Fluent: extrude a 2D mesh one cell this thick
};

struct MeshSource {
    std::filesystem::path path;
    MeshFormat format = MeshFormat::OpenFoam;
    std::string detail;              // e.g. "ascii, label=32, scalar=64, fields from 0.5"
    std::filesystem::path caseDir{}; // OpenFOAM: the case directory (empty for a bare polyMesh)
};

// Detects the format of `path` by name and content; throws ImportError naming the path when
// nothing matches.
MeshFormat detectFormat(const std::filesystem::path& path);

// Reads any supported mesh. Throws ImportError on bad input.
PolyMesh readMesh(const std::filesystem::path& path, const MeshReadOptions& options = {},
                  MeshSource* source = nullptr);

} // namespace tsfsl
