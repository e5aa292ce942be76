// OpenFOAM polyMesh writer: writes `constant/polyMesh` of a case directory (and fields into a time
// directory), ASCII or binary with 32- or 64-bit labels and 32- or 64-bit scalars, optionally
// gzip-compressed, as OpenFOAM's own writers lay the files out. The mesh is written in the order
// it has (it must already follow PolyMesh's conventions). Each file is written atomically.
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <filesystem>
#include <string>

namespace tsfsl {

struct OpenFoamWriteOptions {
    bool binary = false;
    int labelBits = 32;  // 32 or 64
    int scalarBits = 64; // 32 or 64
    bool compress = false; // write NAME.gz files
    bool compactFaces = true; // binary faces as faceCompactList (as OpenFOAM does); else faceList
    std::string time = "0";   // time directory for the fields ("" = write no fields)
    int precision = 17;       // ASCII significant digits
};

void writeOpenFoam(const PolyMesh& mesh, const std::filesystem::path& caseDir,
                   const OpenFoamWriteOptions& options = {});

} // namespace tsfsl
