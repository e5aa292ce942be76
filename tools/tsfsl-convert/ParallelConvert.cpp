#include "ParallelConvert.hpp"

#include "ExitCodes.hpp"
#include "tsfsl/converters/OpenFoamDecomposedCase.hpp"
#include "tsfsl/parallel/DistributedConvert.hpp"

#include <fmt/core.h>
#include <system_error>

namespace tsfsl::tools {

int convertInParallel(const std::string& input, const std::string& output,
                      const TsfslBuildOptions& options, const MeshReadOptions& read,
                      const std::function<int(const nlohmann::json&)>& writeReport, bool quiet,
                      int rank) {
    parallel::DistributedConvertResult r;
    OpenFoamReadOptions foam;
    foam.time = read.time;
    foam.fields = read.fields;
    // (every rank decides alike: the same arguments, and errors agreed on by all ranks)
    try {
        if (!isDecomposedCase(input))
            throw std::runtime_error("--parallel reads a case decomposed by decomposePar "
                                     "(CASE/processor0/constant/polyMesh); there is none here");
        r = parallel::convertDecomposedCase(input, output, foam, options);
    } catch (const std::system_error& e) {
        if (rank == 0)
            fmt::print(stderr, "tsfsl-convert: error writing {}: {}\n", output, e.what());
        return kExitWriteFailed;
    } catch (const std::exception& e) {
        if (rank == 0) fmt::print(stderr, "tsfsl-convert: error: {}: {}\n", input, e.what());
        return kExitBadInput;
    }
    if (rank != 0) return kExitOk;

    nlohmann::json ranks = nlohmann::json::array();
    for (const parallel::RankReport& k : r.ranks)
        ranks.push_back({{"subdomains", k.subdomains},
                         {"cellsRead", k.cellsRead},
                         {"regionCells", k.regionCells},
                         {"haloCells", k.haloCells},
                         {"bricks", k.bricks},
                         {"seconds",
                          {{"read", k.readSeconds},
                           {"regions", k.regionSeconds},
                           {"exchange", k.exchangeSeconds},
                           {"build", k.buildSeconds},
                           {"write", k.writeSeconds}}},
                         {"peakRssBytes", k.peakRssBytes}});
    nlohmann::json report = nlohmann::json::parse(tsfslReportJson(r.file));
    report["ranks"] = ranks;
    report["seconds"]["total"] = r.seconds;
    if (const int w = writeReport(report); w != kExitOk) return w;
    if (quiet) return kExitOk;

    const TsfslBuildReport& b = r.file.build;
    fmt::print("{} (OpenFOAM, decomposed, {} ranks): {} cells, {} faces, {} points\n", input,
               r.ranks.size(), b.cells, b.faces, b.points);
    fmt::print("  total                {:>10.3f} s\n", r.seconds);
    fmt::print("  bricks               {:>10}     cell overhead {:.1f} %, kD depth {}\n", b.bricks,
               100.0 * b.cellOverhead, b.kdDepth);
    fmt::print("  {:>4} {:>10} {:>12} {:>10} {:>7} {:>8} {:>8} {:>8} {:>8} {:>8} {:>9}\n", "rank",
               "subdomains", "region cells", "halo cells", "bricks", "read s", "region s",
               "exch. s", "build s", "write s", "peak RSS");
    for (std::size_t i = 0; i < r.ranks.size(); ++i) {
        const parallel::RankReport& k = r.ranks[i];
        fmt::print(
            "  {:>4} {:>10} {:>12} {:>10} {:>7} {:>8.3f} {:>8.3f} {:>8.3f} {:>8.3f} {:>8.3f} "
            "{:>6.2f} GB\n",
            i, k.subdomains, k.regionCells, k.haloCells, k.bricks, k.readSeconds, k.regionSeconds,
            k.exchangeSeconds, k.buildSeconds, k.writeSeconds,
            static_cast<double>(k.peakRssBytes) * 1e-9);
    }
    fmt::print("  wrote {} ({:.1f} MB)\n", output, static_cast<double>(r.file.fileBytes) * 1e-6);
    return kExitOk;
}

} // namespace tsfsl::tools
