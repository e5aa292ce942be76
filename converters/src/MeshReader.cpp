#include "tsfsl/converters/MeshReader.hpp"

#include "tsfsl/converters/FluentReader.hpp"
#include "tsfsl/converters/ImportError.hpp"
#include "tsfsl/converters/OpenFoamReader.hpp"
#include "tsfsl/converters/TsfslImporter.hpp"
#include "tsfsl/converters/VtkReader.hpp"

#include <cmath>
#include <fmt/core.h>
#include <fstream>
#include <system_error>

namespace tsfsl {

std::string_view formatName(MeshFormat format) {
    switch (format) {
    case MeshFormat::OpenFoam:
        return "openfoam";
    case MeshFormat::Vtk:
        return "vtk";
    case MeshFormat::Fluent:
        return "fluent";
    case MeshFormat::Tsfsl:
        return "tsfsl";
    }
    return "unknown";
}

std::optional<MeshFormat> parseFormatName(std::string_view name) {
    if (name == "openfoam" || name == "foam") return MeshFormat::OpenFoam;
    if (name == "vtk" || name == "vtu" || name == "vtm") return MeshFormat::Vtk;
    if (name == "fluent" || name == "msh" || name == "cas") return MeshFormat::Fluent;
    if (name == "tsfsl") return MeshFormat::Tsfsl;
    return std::nullopt;
}

namespace {

// Gmsh's .msh (ASCII and binary alike) opens with "$MeshFormat"; Fluent's .msh with '(' .
bool looksGmsh(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    char head[64] = {};
    in.read(head, sizeof head);
    const std::string_view text(head, static_cast<std::size_t>(in.gcount()));
    const std::size_t start = text.find_first_not_of(" \t\r\n");
    return start != std::string_view::npos && text.substr(start).starts_with("$MeshFormat");
}

// Coordinates must be finite: a NaN makes every volume, check and ray test NaN downstream.
void requireFinitePoints(const PolyMesh& mesh, const std::filesystem::path& file) {
    for (std::size_t i = 0; i < mesh.points.size(); ++i) {
        const Vec3& p = mesh.points[i];
        if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) continue;
        throw ImportError::inFile(file, fmt::format("point {} is ({} {} {}): coordinates must be "
                                                    "finite numbers",
                                                    i, p.x, p.y, p.z));
    }
}

} // namespace

MeshFormat detectFormat(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec))
        throw ImportError::inFile(path, "no such file or directory");
    if (isOpenFoamPath(path)) return MeshFormat::OpenFoam;
    if (std::filesystem::is_regular_file(path, ec)) {
        if (looksGmsh(path))
            throw ImportError::inFile(path, "a Gmsh mesh (it starts with $MeshFormat): Gmsh "
                                            "meshes are not supported; convert it with "
                                            "OpenFOAM's gmshToFoam and read the case");
        if (isVtkPath(path)) return MeshFormat::Vtk;
        if (isFluentPath(path)) return MeshFormat::Fluent;
        if (isTsfslPath(path)) return MeshFormat::Tsfsl;
    }
    throw ImportError::inFile(
        path, "not a mesh this tool can read: expected an OpenFOAM case directory (with "
              "constant/polyMesh) or polyMesh directory, a VTK file (.vtk, .vtu, .vtm) or a "
              "Fluent mesh or case (.msh, .cas, optionally .gz) or a .tsfsl file");
}

namespace {

PolyMesh readAnyFormat(const std::filesystem::path& path, const MeshReadOptions& options,
                       MeshSource* source, std::filesystem::path& pointsFile) {
    pointsFile = path;
    const MeshFormat format = options.format ? *options.format : detectFormat(path);
    if (source) source->path = path, source->format = format;
    switch (format) {
    case MeshFormat::OpenFoam: {
        OpenFoamReadOptions o;
        o.time = options.time;
        o.fields = options.fields;
        OpenFoamCaseInfo info;
        PolyMesh mesh = readOpenFoam(path, o, &info);
        pointsFile = info.polyMeshDir / "points";
        if (source) source->caseDir = info.caseDir;
        if (source) {
            source->detail =
                fmt::format("{}, label={}, scalar={}", info.binary ? "binary" : "ascii",
                            info.labelBits, info.scalarBits);
            if (!info.timeDir.empty())
                source->detail += ", fields from " + info.timeDir.filename().string();
        }
        return mesh;
    }
    case MeshFormat::Vtk: {
        VtkReadOptions o;
        o.skip2d = options.skip2d;
        o.fields = options.fields;
        VtkFileInfo info;
        PolyMesh mesh = readVtk(path, o, &info);
        if (source) {
            source->detail = info.kind;
            if (info.skipped2dCells > 0)
                source->detail += fmt::format(", {} 2D cells skipped", info.skipped2dCells);
            if (info.reorientedCells > 0)
                source->detail += fmt::format(", {} cells re-oriented", info.reorientedCells);
        }
        return mesh;
    }
    case MeshFormat::Fluent: {
        FluentReadOptions o;
        o.extrudeDepth = options.extrudeDepth;
        FluentFileInfo info;
        PolyMesh mesh = readFluent(path, o, &info);
        if (source) {
            source->detail =
                fmt::format("{}, {}D", info.binary ? "binary" : "ascii", info.dimension);
            if (info.extruded) source->detail += fmt::format(", extruded by {}", *o.extrudeDepth);
            if (!info.header.empty()) source->detail += ", \"" + info.header + "\"";
        }
        return mesh;
    }
    case MeshFormat::Tsfsl: {
        TsfslImportOptions o;
        o.fields = options.fields;
        TsfslImportInfo info;
        PolyMesh mesh = readTsfslMesh(path, o, &info);
        if (source) {
            source->detail = fmt::format("{} bricks", info.bricks);
            if (!info.sourceFormat.empty())
                source->detail +=
                    fmt::format(", from {} \"{}\"", info.sourceFormat, info.sourcePath);
            if (info.missingCells > 0)
                source->detail += fmt::format(", {} cell ids missing", info.missingCells);
        }
        return mesh;
    }
    }
    throw ImportError::inFile(path, "unsupported format");
}

} // namespace

PolyMesh readMesh(const std::filesystem::path& path, const MeshReadOptions& options,
                  MeshSource* source) {
    std::filesystem::path pointsFile;
    PolyMesh mesh = readAnyFormat(path, options, source, pointsFile);
    requireFinitePoints(mesh, pointsFile);
    return mesh;
}

} // namespace tsfsl
