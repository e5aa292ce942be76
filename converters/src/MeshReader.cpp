#include "tsfsl/io/MeshReader.hpp"

#include "tsfsl/io/ImportError.hpp"

#include <system_error>

namespace tsfsl {

std::string_view formatName(MeshFormat format) {
    switch (format) {
    case MeshFormat::OpenFoam:
        return "openfoam";
    }
    return "unknown";
}

std::optional<MeshFormat> parseFormatName(std::string_view name) {
    if (name == "openfoam" || name == "foam") return MeshFormat::OpenFoam;
    return std::nullopt;
}

MeshFormat detectFormat(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec))
        throw ImportError::inFile(path, "no such file or directory");
    if (isOpenFoamPath(path)) return MeshFormat::OpenFoam;
    throw ImportError::inFile(path, "not a mesh this tool can read: expected an OpenFOAM case "
                                    "directory (with constant/polyMesh) or a polyMesh directory");
}

PolyMesh readMesh(const std::filesystem::path& path, const MeshReadOptions& options,
                  MeshSource* source) {
    const MeshFormat format = options.format ? *options.format : detectFormat(path);
    if (source) source->path = path, source->format = format;
    switch (format) {
    case MeshFormat::OpenFoam: {
        OpenFoamReadOptions o;
        o.time = options.time;
        o.fields = options.fields;
        OpenFoamCaseInfo info;
        PolyMesh mesh = readOpenFoam(path, o, &info);
        if (source) {
            source->detail = std::string(info.binary ? "binary" : "ascii") +
                             ", label=" + std::to_string(info.labelBits) +
                             ", scalar=" + std::to_string(info.scalarBits);
            if (!info.timeDir.empty())
                source->detail += ", fields from " + info.timeDir.filename().string();
        }
        return mesh;
    }
    }
    throw ImportError::inFile(path, "unsupported format");
}

} // namespace tsfsl
