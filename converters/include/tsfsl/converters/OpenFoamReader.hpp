// OpenFOAM polyMesh importer.
//
// Reads `constant/polyMesh/{points,faces,owner,neighbour,boundary}` (each optionally `.gz`), in
// ASCII or binary (`arch "LSB;label=32|64;scalar=32|64"`), `faceList` or `faceCompactList`, and
// volScalarField / volVectorField files from a time directory (`internalField uniform` or
// `nonuniform`). Numbers are parsed with fast_float / std::from_chars on a bulk-read buffer.
//
// Every error in the input is an ImportError naming file, line or byte offset and what was
// expected; no allocation is made from a count before checking that the remaining bytes of the
// file can hold that many items.
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace tsfsl {

struct OpenFoamReadOptions {
    // Time directory to read fields from: "" = the latest time directory (numerically largest
    // name, "0" included) that holds field files; "none" = read no fields.
    std::string time;
    // Names of fields to read; empty = every volScalarField and volVectorField in that directory.
    std::vector<std::string> fields;
};

struct OpenFoamCaseInfo {
    std::filesystem::path polyMeshDir; // the polyMesh directory that was read
    std::filesystem::path caseDir;     // the case it belongs to (empty if not inside one)
    std::filesystem::path timeDir;     // the time directory fields came from (empty if none)
    bool binary = false;               // format of the `faces` file
    int labelBits = 32, scalarBits = 64;
};

// `path` is a case directory (containing constant/polyMesh) or a polyMesh directory.
PolyMesh readOpenFoam(const std::filesystem::path& path, const OpenFoamReadOptions& options = {},
                      OpenFoamCaseInfo* info = nullptr);

// True if `path` looks like an OpenFOAM case or polyMesh directory (for format detection).
bool isOpenFoamPath(const std::filesystem::path& path);

} // namespace tsfsl
