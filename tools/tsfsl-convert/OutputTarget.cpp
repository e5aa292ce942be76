#include "OutputTarget.hpp"

#include "ExitCodes.hpp"
#include "tsfsl/assets/SurfaceFile.hpp"

namespace tsfsl::tools {

namespace fs = std::filesystem;

OutputKind outputKind(const fs::path& output, const std::string& to) {
    if (to == "tsfsl") return OutputKind::Tsfsl;
    if (to == "vtu") return OutputKind::Vtu;
    if (to == "vtm") return OutputKind::Vtm;
    if (to == "openfoam") return OutputKind::OpenFoam;
    const fs::path ext = output.extension();
    if (ext == ".tsfsl") return OutputKind::Tsfsl;
    if (ext == ".vtu") return OutputKind::Vtu;
    if (ext == ".vtm") return OutputKind::Vtm;
    if (isSurfaceFile(output)) return OutputKind::Surface;
    std::error_code ec;
    if (ext.empty() || fs::is_directory(output, ec)) return OutputKind::OpenFoam;
    throw OutputRefused(kExitBadInput,
                        output.string() + ": unknown output type '" + ext.string() +
                            "': expected NAME.tsfsl, NAME.vtu, NAME.vtm, a surface NAME.obj, .ply, "
                            ".stl, .off, .glb or .gltf, "
                            "or an OpenFOAM case directory (a "
                            "name without extension; --to openfoam for any other name)");
}

const char* outputKindName(OutputKind kind) {
    switch (kind) {
    case OutputKind::Tsfsl:
        return "tsfsl";
    case OutputKind::Vtu:
        return "vtu";
    case OutputKind::Vtm:
        return "vtm";
    case OutputKind::OpenFoam:
        return "openfoam";
    case OutputKind::Surface:
        return "surface";
    }
    return "?";
}

void checkOutputTarget(const fs::path& output, OutputKind kind, bool overwrite) {
    std::error_code ec;
    fs::path parent = output.parent_path();
    if (parent.empty()) parent = ".";
    if (!fs::is_directory(parent, ec))
        throw OutputRefused(kExitWriteFailed, output.string() +
                                                  ": cannot write it: the directory " +
                                                  parent.string() + " does not exist");
    if (kind == OutputKind::Vtm) {
        // the multiblock's blocks go to NAME/ beside NAME.vtm (VtuWriter.hpp)
        fs::path data = output;
        data.replace_extension();
        if (fs::exists(data, ec) && !(fs::is_directory(data, ec) && fs::is_empty(data, ec)) &&
            !overwrite)
            throw OutputRefused(kExitBadInput, data.string() + " exists: the blocks of " +
                                                   output.string() +
                                                   " go there; give --overwrite to replace them");
    }
    const fs::file_status st = fs::status(output, ec);
    if (!fs::exists(st)) return;
    const bool dir = fs::is_directory(st);
    if (kind == OutputKind::OpenFoam) {
        if (!dir)
            throw OutputRefused(kExitBadInput, output.string() +
                                                   " exists and is not a directory: an OpenFOAM "
                                                   "case is a directory");
        if (fs::is_empty(output, ec) || overwrite) return;
        throw OutputRefused(kExitBadInput,
                            output.string() +
                                " exists and is not empty: give --overwrite to write the mesh "
                                "and fields into it (its system/ files and any file not written "
                                "are kept), or choose a new directory");
    }
    if (dir) throw OutputRefused(kExitBadInput, output.string() + " is a directory, not a file");
    if (!overwrite)
        throw OutputRefused(kExitBadInput,
                            output.string() + " exists: give --overwrite to replace it");
}

} // namespace tsfsl::tools
