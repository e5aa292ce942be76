// Fuzz target: the OpenFOAM reader (converters/), through a case on disk: a small valid case (a
// 2x2x2 box of hexahedra with its cell field cellId, written once by our OpenFOAM writer), of which
// the input's first byte picks one file (points, faces, owner, neighbour, boundary or 0/cellId) and
// the rest of the input replaces it. Every other file stays valid, so the fuzzer reaches deep into
// the parse of the one it changes.
#include "FuzzInput.hpp"
#include "support/MeshGenerators.hpp"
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
        tsfsl::HexBoxOptions o;
        o.nx = o.ny = o.nz = 2;
        tsfsl::PolyMesh mesh = tsfsl::makeHexBox(o);
        std::erase_if(mesh.fields, [](const tsfsl::Field& f) { // (a case holds cell fields)
            return f.centring != tsfsl::FieldCentring::Cell;
        });
        mesh.time.assign(1, '0'); // (not = "0": GCC 12 warns falsely on it, -Wrestrict)
        const std::filesystem::path d = tsfsl::fuzz::scratchDir() / "case";
        std::filesystem::remove_all(d);
        tsfsl::writeOpenFoam(mesh, d);
        return d;
    }();
    return dir;
}

constexpr std::array<const char*, 6> kFiles{
    "constant/polyMesh/points",    "constant/polyMesh/faces",    "constant/polyMesh/owner",
    "constant/polyMesh/neighbour", "constant/polyMesh/boundary", "0/cellId"};

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto [which, rest] = tsfsl::fuzz::choose(data, size);
    const std::filesystem::path& dir = baseCase();
    const std::filesystem::path file = dir / kFiles[which % kFiles.size()];
    // (the original back afterwards, so that one input changes one file only)
    static std::array<std::string, kFiles.size()> originals = [&] {
        std::array<std::string, kFiles.size()> o;
        for (std::size_t i = 0; i < kFiles.size(); ++i) {
            std::ifstream in(dir / kFiles[i], std::ios::binary);
            o[i].assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        }
        return o;
    }();
    tsfsl::fuzz::writeFile(file, rest);
    try {
        (void)tsfsl::readOpenFoam(dir);
    } catch (const std::exception&) {
    }
    std::ofstream(file, std::ios::binary | std::ios::trunc) << originals[which % kFiles.size()];
    return 0;
}
