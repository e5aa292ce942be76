// OpenFOAM polyMesh writer: writes `constant/polyMesh` of a case directory (and fields into a time
// directory), ASCII or binary with 32- or 64-bit labels and 32- or 64-bit scalars, optionally
// gzip-compressed, as OpenFOAM's own writers lay the files out. Faces are written in OpenFOAM's
// upper-triangular order (FaceOrdering.hpp): a mesh not yet in it is renumbered on the way out
// (boundary faces stay grouped by patch; points and cells keep their numbers). Each file is
// written atomically.
//
// Fields: each cell-centred scalar or vector field goes into the time directory it was read at
// (PolyMesh::time; "0" for a mesh without one) as a volScalarField / volVectorField (point
// fields are skipped). A field read from OpenFOAM keeps its entries (dimensions, boundary
// conditions, anything else) and its file format (binary boundary values are kept as bytes);
// other fields are dimensionless with `calculated` boundaries. A field with one value
// everywhere is written `uniform`, as OpenFOAM writes it (and `value $internalField;` needs).
//
// Patches: one read from OpenFOAM is written with every entry it had (cyclicAMI's
// neighbourPatch and transform, inGroups, ...). Others: types other than patch, wall, empty,
// symmetry, symmetryPlane and wedge are written as `type patch; physicalType <type>;`, since
// OpenFOAM refuses types it does not know.
//
// The case's own settings are never replaced: system/{controlDict,fvSchemes,fvSolution} are
// written (just enough for OpenFOAM utilities to run on the case) only where missing, after
// copying what the output lacks from `settingsFrom`.
// Throws std::invalid_argument for a mesh or options it cannot write (inconsistent sizes, names
// that are not OpenFOAM words) and std::system_error for I/O failures.
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <filesystem>
#include <string>

namespace tsfsl {

struct OpenFoamWriteOptions {
    bool binary = false;
    int labelBits = 32;       // 32 or 64
    int scalarBits = 64;      // 32 or 64
    bool compress = false;    // write NAME.gz files
    bool compactFaces = true; // binary faces as faceCompactList (as OpenFOAM does); else faceList
    bool compactAsciiFaces = false; // ASCII faces as faceCompactList too (OpenFOAM: faceList)
    // Time directory for the fields: "" = the time they were read at (PolyMesh::time, "0" for
    // a mesh without one); "none" = write no fields.
    std::string time{};
    bool renumber = true; // faces into upper-triangular order if they are not (else as given)
    int precision = 17;   // ASCII significant digits (17 round-trips doubles; <= 0: shortest
                          // round-trip form; 32-bit scalars use at most 9)
    // An OpenFOAM case whose settings a new case takes: the files of its system/ and constant/
    // (constant/polyMesh apart) that the output lacks are copied, so that a solver runs on it;
    // so is the rest of the fields' time directory (surface fields such as phi, uniform/, but
    // not its polyMesh) when the faces were not renumbered and the time is the one read.
    std::filesystem::path settingsFrom{};
};

void writeOpenFoam(const PolyMesh& mesh, const std::filesystem::path& caseDir,
                   const OpenFoamWriteOptions& options = {});

} // namespace tsfsl
