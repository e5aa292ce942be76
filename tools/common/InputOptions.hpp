// addInputOptions: the command-line options every tool takes for reading its input mesh
// (INPUT, --format, --time, --field, --skip-2d, --extrude), filled into MeshReadOptions; and
// kReadOptionFlags, the table withFlagNames puts these flags into the readers' messages with.
#pragma once

#include "FlagNames.hpp"
#include "tsfsl/converters/MeshReader.hpp"

#include <CLI/CLI.hpp>
#include <array>
#include <string>

namespace tsfsl::tools {

// The reader options that the readers' messages tell a user to set, and the flag that sets each
// (for withFlagNames).
inline constexpr OptionFlag kSkip2d{"VtkReadOptions::skip2d", "--skip-2d", ""};
inline constexpr OptionFlag kExtrude{"FluentReadOptions::extrudeDepth", "--extrude", "DEPTH"};
inline constexpr std::array<OptionFlag, 2> kReadOptionFlags = {kSkip2d, kExtrude};

inline void addInputOptions(CLI::App& app, std::string& input, MeshReadOptions& read) {
    app.add_option("INPUT", input,
                   "mesh to read: an OpenFOAM case directory or its constant/polyMesh, a VTK "
                   "file (.vtk, .vtu, .vtm), a Fluent mesh or case (.msh, .cas, .gz) or a .tsfsl "
                   "file (read back as far as it holds the mesh: one boundary patch, scalar "
                   "fields)")
        ->required();
    app.add_option_function<std::string>(
           "--format", [&read](const std::string& f) { read.format = parseFormatName(f); },
           "force the input format instead of detecting it")
        ->check(CLI::IsMember({"openfoam", "vtk", "fluent", "tsfsl"}));
    app.add_option("--time", read.time,
                   "OpenFOAM input: time directory to read fields from (default: latest; 'none')");
    app.add_option("--field", read.fields, "read only these fields (repeatable)");
    app.add_flag(std::string(kSkip2d.flag), read.skip2d,
                 "VTK: ignore 2D cells instead of refusing them");
    app.add_option(std::string(kExtrude.flag), read.extrudeDepth,
                   "Fluent: extrude a 2D mesh one cell of this depth thick (in z, centred)")
        ->check(CLI::PositiveNumber);
}

} // namespace tsfsl::tools
