// An OpenFOAM case decomposed by decomposePar: `CASE/processorN/` for N = 0, 1, ..., each an
// OpenFOAM case of its own (constant/polyMesh, time directories) whose mesh is one subdomain, with
// the addressing decomposePar writes beside its mesh files into the whole mesh:
// cellProcAddressing, pointProcAddressing and faceProcAddressing (OpenFOAM User Guide, "Running
// applications in parallel"). The faces between subdomains are the faces of `processor` patches.
#pragma once

#include "tsfsl/converters/OpenFoamReader.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <filesystem>
#include <vector>

namespace tsfsl {

// The processor directories of `caseDir`, processor0 first. Throws ImportError when there are
// none, or when the numbers have a gap (processor0, processor2: a decomposition is incomplete).
std::vector<std::filesystem::path> processorDirectories(const std::filesystem::path& caseDir);

// True if `caseDir` holds processor0/constant/polyMesh.
bool isDecomposedCase(const std::filesystem::path& caseDir);

// A patch between two subdomains (OpenFOAM types `processor` and `processorCyclic`).
bool isProcessorPatch(const Patch& patch);

struct ProcessorMesh {
    PolyMesh mesh; // the subdomain, processor patches included, with its fields
    OpenFoamCaseInfo info;
    std::vector<Label> cellAddressing;  // per cell: its cell in the whole mesh
    std::vector<Label> pointAddressing; // per point: its point in the whole mesh
    // Per face: +(g + 1) when the face is face g of the whole mesh in the same orientation,
    // -(g + 1) when reversed (a processor face on its neighbour's side): decomposePar's rule.
    std::vector<Label> faceAddressing;
};

// Reads one processor directory: its mesh and fields (readOpenFoam) and its three addressing
// files (labelList, ASCII or binary, optionally .gz). Throws ImportError naming the file and line
// or byte for an addressing list of the wrong length or with a value out of range.
ProcessorMesh readOpenFoamProcessor(const std::filesystem::path& processorDir,
                                    const OpenFoamReadOptions& options = {});

} // namespace tsfsl
