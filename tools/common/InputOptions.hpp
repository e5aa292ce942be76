// addInputOptions: the command-line options every tool takes for reading its input mesh
// (INPUT, --format, --time, --field, --skip-2d, --extrude), filled into MeshReadOptions.
#pragma once

#include "tsfsl/io/MeshReader.hpp"

#include <CLI/CLI.hpp>
#include <string>

namespace tsfsl::tools {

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
    app.add_flag("--skip-2d", read.skip2d, "VTK: ignore 2D cells instead of refusing them");
    app.add_option("--extrude", read.extrudeDepth,
                   "Fluent: extrude a 2D mesh one cell of this depth thick (in z, centred)")
        ->check(CLI::PositiveNumber);
}

} // namespace tsfsl::tools
