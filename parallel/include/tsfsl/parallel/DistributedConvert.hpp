// The distributed TSFSL build (issue 19): a case decomposed by decomposePar (CASE/processor*/)
// to one .tsfsl file, on the ranks of MPI_COMM_WORLD (mpirun -np N tsfsl-convert --parallel).
//
// The stages, each a collective of all ranks:
//  1. read: rank r reads a contiguous share of the subdomains (OpenFoamDecomposedCase.hpp);
//  2. regions: the top of the kD tree splits the mesh's box into one region per rank, on a
//     sample of cell boxes gathered on rank 0 (RegionTree.hpp);
//  3. exchange: the cells of each region, and their halo, go to its rank in the whole mesh's
//     numbering; processor faces become internal faces again (src/CellExchange.hpp);
//  4. build: each rank bricks its region (TsfslBuilder.hpp with a TsfslPart);
//  5. write: rank 0 writes the file (TsfslWriter, atomically) with the bricks of every rank,
//     rank by rank, under one kD tree: the region tree with each rank's tree below its leaf.
// The file holds the whole mesh's cells (their ids are the whole mesh's) and faces; its bricks
// may differ from a serial build's, since the top planes are chosen on a sample.
#pragma once

#include "tsfsl/builder/TsfslExporter.hpp"
#include "tsfsl/converters/OpenFoamReader.hpp"

#include <cstdint>
#include <filesystem>
#include <vector>

namespace tsfsl::parallel {

// What one rank did, and what it cost.
struct RankReport {
    std::int32_t subdomains = 0;
    std::int64_t cellsRead = 0, regionCells = 0, haloCells = 0, bricks = 0;
    double readSeconds = 0, regionSeconds = 0, exchangeSeconds = 0, buildSeconds = 0,
           writeSeconds = 0;
    std::int64_t peakRssBytes = 0; // the process's high-water mark at the end (getrusage)
};

struct DistributedConvertResult {
    TsfslExportResult file;        // on rank 0: the whole file's figures; elsewhere: empty
    std::vector<RankReport> ranks; // on rank 0: every rank's, by rank; elsewhere: its own only
    double seconds = 0;            // end to end, read included
};

// Called by every rank with the same arguments. Throws (on every rank, with the message of the
// first rank that failed) ImportError-worded std::runtime_error for a case that cannot be read
// or does not fit together, std::runtime_error when the file cannot be built or written (nothing
// is left behind).
DistributedConvertResult convertDecomposedCase(const std::filesystem::path& caseDir,
                                               const std::filesystem::path& output,
                                               const OpenFoamReadOptions& read,
                                               const TsfslBuildOptions& build);

} // namespace tsfsl::parallel
