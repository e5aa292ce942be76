// The fields of an OpenFOAM case: which time directory they come from, which files in it are
// fields, and the reading of one volScalarField or volVectorField.
//
// A time directory is a directory of the case named by a number ("0", "0.5", "1e-05"); a field
// file is a FoamFile of its class (OpenFOAM User Guide, "Basic input/output file format": "Data
// file format", "Dimensional units"): `dimensions`, `internalField uniform VALUE;` or
// `internalField nonuniform List<T> N(...);`, and `boundaryField`, which is kept verbatim.
#pragma once

#include "tsfsl/converters/OpenFoamReader.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace tsfsl::detail::foam {

struct FieldFile {
    std::string name;
    std::filesystem::path path; // without .gz
};

// The time directory of `caseDir` to read fields from, or empty (no case, time "none", or no time
// directory holds fields). A named time must exist; named fields must all be in the chosen one.
std::filesystem::path chooseTimeDir(const std::filesystem::path& caseDir,
                                    const OpenFoamReadOptions& options);

// The fields to read from `timeDir`: those in `names` (each must exist), or with none named every
// vol field there, by name.
std::vector<FieldFile> fieldFiles(const std::filesystem::path& caseDir,
                                  const std::filesystem::path& timeDir,
                                  const std::vector<std::string>& names);

// Reads one vol field of a mesh with `nCells` cells.
Field readField(const FieldFile& ff, Label nCells);

} // namespace tsfsl::detail::foam
