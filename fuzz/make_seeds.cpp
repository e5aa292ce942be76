// tsfsl_fuzz_seeds OUT_DIR: the seed corpora of the fuzz targets (fuzz/README.md), made from small
// generated meshes, into OUT_DIR/<target>/: valid inputs of every kind each target reads, so that
// the fuzzer starts deep in the parsers and the replay test (ctest) runs each target on them.
#include "FuzzCase.hpp"
#include "support/FluentSample.hpp"
#include "support/HardCaseMeshes.hpp"
#include "support/MeshGenerators.hpp"
#include "tsfsl/builder/TsfslExporter.hpp"
#include "tsfsl/converters/OpenFoamWriter.hpp"
#include "tsfsl/converters/VtuWriter.hpp"
#include "tsfsl/render/ImageIO.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace tsfsl;

namespace {

std::string slurp(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void put(const fs::path& file, const std::string& bytes) {
    fs::create_directories(file.parent_path());
    std::ofstream(file, std::ios::binary) << bytes;
}

// A seed of a target that takes the first byte as its choice.
void putChoice(const fs::path& file, char which, const std::string& bytes) {
    put(file, std::string(1, which) + bytes);
}

PolyMesh box() {
    HexBoxOptions o;
    o.nx = o.ny = o.nz = 2;
    return makeHexBox(o);
}

constexpr const char* kLegacyHex = R"(# vtk DataFile Version 3.0
fuzz seed: a hexahedron and a tetrahedron
ASCII
DATASET UNSTRUCTURED_GRID
POINTS 9 double
0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1 0.5 0.5 2
CELLS 2 14
8 0 1 2 3 4 5 6 7
4 4 5 6 8
CELL_TYPES 2
12
10
CELL_DATA 2
SCALARS T double 1
LOOKUP_TABLE default
1.5 2.5
POINT_DATA 9
VECTORS U float
0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1 0 0 1
)";

constexpr const char* kScene = R"({
  "width": 64, "height": 48, "field": "T",
  "transfer_function": {"colormap": "inferno", "window": [290, 410], "density": 8},
  "optical_model": "dvr", "boundary": "shaded-backface", "boundary_color": [0.8, 0.8, 0.8],
  "shading": true,
  "doi": {"and": [{"field": "U", "range": [0, 0.1], "smooth": 0.02},
                  {"field": "T", "range": [300, 400], "smooth": 5}]},
  "focus_context": {"context_luminance": 0.6, "focus_alpha": 1},
  "clip": [{"origin": [0, 0, 0], "normal": [0, 0, 1]}],
  "quality": "static", "bricks": {"skip_empty": true},
  "camera": {"projection": "orthographic", "eye": [1.4, 0.9, 1.6], "target": [0.5, 0.25, 0],
             "parallel_scale": 0.6}
})";

} // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: tsfsl_fuzz_seeds OUT_DIR\n");
        return 2;
    }
    const fs::path out = argv[1];
    const fs::path work = out / "work";
    fs::remove_all(out);
    fs::create_directories(work);

    // .tsfsl: a box of hexahedra and one of polygon-faced cells, 16- and 32-bit indices, behind
    // the byte that picks whether the target reseals them
    const std::vector<std::pair<std::string, PolyMesh>> meshes{
        {"hex", box()},
        {"poly", test::hard::subdivideEdges(test::hard::hexBox(2, 2, 1), 0.5, 0.2, 3)}};
    for (const auto& [name, mesh] : meshes)
        for (const int bits : {16, 32}) {
            TsfslBuildOptions o;
            o.indexBits = bits;
            o.maxBrickCells = name == "hex" ? 4 : 65536; // (two bricks of the box)
            const fs::path f = work / (name + std::to_string(bits) + ".tsfsl");
            exportTsfsl(mesh, {"seed", "generated", ""}, f, o);
            for (const char which : {0, 1}) // as it is, resealed
                putChoice(out / "tsfsl" / (std::to_string(which) + f.filename().string()), which,
                          slurp(f));
        }

    // OpenFOAM: each file of an ASCII and a binary case, behind the byte that picks it
    for (const bool binary : {false, true}) {
        OpenFoamWriteOptions o;
        o.binary = binary;
        const fs::path c = work / (binary ? "binary" : "ascii");
        writeOpenFoam(fuzz::baseCaseMesh(), c, o);
        for (std::size_t i = 0; i < fuzz::kOpenFoamFiles.size(); ++i)
            putChoice(out / "openfoam" / ((binary ? "binary-" : "ascii-") + std::to_string(i)),
                      static_cast<char>(i), slurp(c / fuzz::kOpenFoamFiles[i]));
    }

    // VTK: a legacy file (even first byte), .vtu ASCII and binary (odd)
    putChoice(out / "vtk" / "legacy.vtk", 0, kLegacyHex);
    for (const bool ascii : {true, false}) {
        VtuWriteOptions o;
        o.ascii = ascii;
        const fs::path f = work / (ascii ? "ascii.vtu" : "binary.vtu");
        writeVtu(meshes[1].second, f, o);
        putChoice(out / "vtk" / f.filename(), 1, slurp(f));
    }

    // Fluent: one tetrahedron, ASCII
    put(out / "fluent" / "tet.msh", test::kFluentTetrahedron);

    // JSON: a transfer function (even first byte), a scene (odd)
    putChoice(out / "json" / "transfer.json", 0,
              R"({"colormap": [[0, 0, 0, 1], [0.5, 0, 1, 0], [1, 1, 0, 0]],)"
              R"( "opacity": [[0, 0], [0.3, 0.2], [1, 1]], "window": [0, 2], "density": 3})");
    putChoice(out / "json" / "named.json", 0, R"({"colormap": "cool-warm", "density": 0.5})");
    putChoice(out / "json" / "scene.json", 1, kScene);

    // Images: PFM of 3 channels and of 1, PNG (even first byte PFM, odd PNG)
    std::vector<float> rgb(4 * 3 * 3);
    for (std::size_t i = 0; i < rgb.size(); ++i)
        rgb[i] = static_cast<float>(i) / static_cast<float>(rgb.size());
    render::FloatImage image{4, 3, 3, rgb};
    render::writePfm(work / "rgb.pfm", image);
    render::writePfm(work / "grey.pfm",
                     {4, 3, 1, std::vector<float>(rgb.begin(), rgb.begin() + 12)});
    render::writePng(work / "rgb.png", 4, 3, 3, rgb);
    for (const char* f : {"rgb.pfm", "grey.pfm"})
        putChoice(out / "image" / f, 0, slurp(work / f));
    putChoice(out / "image" / "rgb.png", 1, slurp(work / "rgb.png"));

    fs::remove_all(work);
    std::printf("seeds in %s\n", out.c_str());
    return 0;
}
