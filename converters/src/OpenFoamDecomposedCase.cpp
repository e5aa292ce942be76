#include "tsfsl/converters/OpenFoamDecomposedCase.hpp"

#include "FileBuffer.hpp"
#include "FoamLists.hpp"
#include "tsfsl/converters/ImportError.hpp"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <map>
#include <string>

namespace tsfsl {

namespace fs = std::filesystem;
using namespace detail::foam;
using detail::str;

namespace {

// The N of a directory named processorN (digits only), or -1.
long processorNumber(const std::string& name) {
    static constexpr std::string_view kPrefix = "processor";
    if (name.size() <= kPrefix.size() || name.compare(0, kPrefix.size(), kPrefix) != 0) return -1;
    long n = -1;
    const char* b = name.data() + kPrefix.size();
    const char* e = name.data() + name.size();
    const auto [p, ec] = std::from_chars(b, e, n);
    return ec == std::errc() && p == e && (b[0] != '0' || e - b == 1) ? n : -1;
}

// A labelList of `count` labels, each in [lo, hi] and, unless `zeroAllowed`, not 0.
std::vector<Label> readAddressing(const fs::path& file, std::int64_t count, std::int64_t lo,
                                  std::int64_t hi, bool zeroAllowed, std::string_view noun) {
    Source s(detail::FileBuffer::require(file));
    expectClass(s, {"labelList"});
    const ListStart ls = readListStart(s, noun, 2, {.labels = 1});
    if (ls.count != count)
        s.tok.fail(ls.countPos, "has " + str(ls.count) + " labels, expected " + str(count) +
                                    " (one per " + std::string(noun) + " of the subdomain)");
    std::vector<Label> out(static_cast<std::size_t>(count));
    readLabels(
        s, ls, noun, noun, count, out.data(),
        [&](std::int64_t v) { return v >= lo && v <= hi && (zeroAllowed || v != 0); },
        [&](std::int64_t i, std::int64_t v) {
            return std::string(noun) + " " + str(i) + " is " + str(v) + ", expected " +
                   (zeroAllowed ? "a label in [0, " + str(hi) + "]"
                                : "+-(face + 1), not 0, of magnitude at most " + str(hi));
        });
    s.tok.expectEnd("the list");
    return out;
}

} // namespace

std::vector<fs::path> processorDirectories(const fs::path& caseDir) {
    std::map<long, fs::path> found;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(caseDir, ec)) {
        const long n = processorNumber(e.path().filename().string());
        if (n >= 0 && detail::isDir(e.path())) found[n] = e.path();
    }
    if (ec) throw ImportError::inFile(caseDir, "cannot list the directory: " + ec.message());
    if (found.empty())
        throw ImportError::inFile(caseDir, "no processor directories (processor0, processor1, "
                                           "...): decompose the case first (decomposePar)");
    std::vector<fs::path> out;
    for (const auto& [n, path] : found) {
        if (n != static_cast<long>(out.size()))
            throw ImportError::inFile(caseDir, "processor" + std::to_string(out.size()) +
                                                   " is missing (there is processor" +
                                                   std::to_string(n) +
                                                   "): the decomposition is incomplete");
        out.push_back(path);
    }
    return out;
}

bool isDecomposedCase(const fs::path& caseDir) {
    return detail::isDir(caseDir / "processor0" / "constant" / "polyMesh");
}

bool isProcessorPatch(const Patch& patch) {
    return patch.type == "processor" || patch.type == "processorCyclic";
}

ProcessorMesh readOpenFoamProcessor(const fs::path& processorDir,
                                    const OpenFoamReadOptions& options) {
    ProcessorMesh out;
    out.mesh = readOpenFoam(processorDir, options, &out.info);
    const fs::path dir = out.info.polyMeshDir;
    const auto need = [&](const char* name) {
        const fs::path p = dir / name;
        if (!detail::fileOrGz(p))
            throw ImportError::inFile(p, "missing: a subdomain of decomposePar has its "
                                         "addressing into the whole mesh there");
        return p;
    };
    const std::int64_t maxLabel = kMaxLabel - 1;
    detail::readWhole([&] {
        out.cellAddressing =
            readAddressing(need("cellProcAddressing"), out.mesh.nCells, 0, maxLabel, true, "cell");
        out.pointAddressing = readAddressing(need("pointProcAddressing"), out.mesh.nPoints(), 0,
                                             maxLabel, true, "point");
        out.faceAddressing = readAddressing(need("faceProcAddressing"), out.mesh.nFaces(),
                                            -maxLabel, maxLabel, false, "face");
        return 0;
    });
    return out;
}

} // namespace tsfsl
