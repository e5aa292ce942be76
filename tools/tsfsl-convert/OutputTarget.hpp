// OutputTarget: what tsfsl-convert writes (the kind, from --to or the output's name) and whether
// it may write there. A user's data is never replaced without --overwrite: an existing file, or
// a directory with anything in it, is refused; with --overwrite an OpenFOAM case keeps its
// system/ files and every file the conversion does not write.
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

namespace tsfsl::tools {

enum class OutputKind { Tsfsl, Vtu, Vtm, OpenFoam, Surface };

// Thrown for an output that is refused; `code` is the exit code to return (ExitCodes.hpp).
struct OutputRefused : std::runtime_error {
    OutputRefused(int code, const std::string& what) : std::runtime_error(what), code(code) {}
    int code;
};

// The output kind: `to` ("tsfsl", "vtu", "vtm", "openfoam") if given, else from the name: .tsfsl,
// .vtu, .vtm, a surface file (.obj, .ply, .stl, .off, .glb, .gltf: the boundary's triangles,
// assets/); an
// existing directory or a name without an extension is an OpenFOAM case. Any other
// extension is refused (an OpenFOAM case named "out.txt" is rarely what was meant; --to
// openfoam writes one all the same).
OutputKind outputKind(const std::filesystem::path& output, const std::string& to);

// "tsfsl", "vtu", "vtm" or "openfoam": the --to value for `kind`; "surface" for a surface, which
// --to does not name (its format is its extension's).
const char* outputKindName(OutputKind kind);

// Checks that `output` can be written as `kind`: its parent directory exists (as for every
// output: nothing is created above it), it is not the wrong kind of thing (a directory for a
// file, a file for a case), and it is new or empty unless `overwrite` (a .vtm: the file and
// its data directory NAME/). Throws OutputRefused.
void checkOutputTarget(const std::filesystem::path& output, OutputKind kind, bool overwrite);

} // namespace tsfsl::tools
