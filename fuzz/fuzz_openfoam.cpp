// Fuzz target: the OpenFOAM reader (converters/), through a case on disk: a small valid case (a
// 2x2x2 box of hexahedra with its cell field cellId, written once by our OpenFOAM writer), of which
// the input's first byte picks one file (points, faces, owner, neighbour, boundary or 0/cellId) and
// the rest of the input replaces it. Every other file stays valid, so the fuzzer reaches deep into
// the parse of the one it changes.
#include "FuzzCase.hpp"
#include "FuzzInput.hpp"
#include "tsfsl/converters/OpenFoamReader.hpp"
#include "tsfsl/converters/OpenFoamWriter.hpp"

#include <array>
#include <cstdint>
#include <exception>
#include <fstream>
#include <iterator>
#include <string>

namespace {

const std::filesystem::path& baseCase() {
    static const std::filesystem::path dir = [] {
        const std::filesystem::path d = tsfsl::fuzz::scratchDir() / "case";
        std::filesystem::remove_all(d);
        tsfsl::writeOpenFoam(tsfsl::fuzz::baseCaseMesh(), d);
        return d;
    }();
    return dir;
}

using tsfsl::fuzz::kOpenFoamFiles;

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto [which, rest] = tsfsl::fuzz::choose(data, size);
    const std::filesystem::path& dir = baseCase();
    const std::filesystem::path file = dir / kOpenFoamFiles[which % kOpenFoamFiles.size()];
    // (the original back afterwards, so that one input changes one file only)
    static std::array<std::string, kOpenFoamFiles.size()> originals = [&] {
        std::array<std::string, kOpenFoamFiles.size()> o;
        for (std::size_t i = 0; i < kOpenFoamFiles.size(); ++i) {
            std::ifstream in(dir / kOpenFoamFiles[i], std::ios::binary);
            o[i].assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        }
        return o;
    }();
    tsfsl::fuzz::writeFile(file, rest);
    try {
        (void)tsfsl::readOpenFoam(dir);
    } catch (const std::exception&) {
    }
    std::ofstream(file, std::ios::binary | std::ios::trunc)
        << originals[which % kOpenFoamFiles.size()];
    return 0;
}
