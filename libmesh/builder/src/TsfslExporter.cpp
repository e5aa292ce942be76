#include "tsfsl/builder/TsfslExporter.hpp"

#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/formats/TsfslWriter.hpp"

#include <chrono>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

namespace tsfsl {
namespace {

using Json = nlohmann::ordered_json;

Json creationJson(const TsfslExportResult& r) {
    const TsfslBuildReport& b = r.build;
    Json shapes = Json::object();
    for (int s = 0; s < kCellShapeCount; ++s)
        shapes[std::string(cellShapeName(static_cast<CellShape>(s)))] =
            b.cellShapes[static_cast<std::size_t>(s)];
    Json splits = Json::object();
    for (std::size_t i = 0; i < kFaceSplitCount; ++i)
        splits[std::string(faceSplitName(static_cast<FaceSplit>(i)))] = b.faceSplits[i];
    return Json{
        {"cells", b.cells},
        {"faces", b.faces},
        {"internalFaces", b.internalFaces},
        {"boundaryFaces", b.boundaryFaces},
        {"points", b.points},
        {"cellShapes", shapes},
        {"equivalentTetrahedra", b.equivalentTetrahedra},
        {"faceSplits", splits},
        {"bricks", b.bricks},
        {"bricksByKind",
         {{"triangles", b.bricksByKind[1]},
          {"trianglesQuads", b.bricksByKind[2]},
          {"general", b.bricksByKind[3]}}},
        {"brickCells", b.brickCells},
        {"cellOverhead", b.cellOverhead},
        {"kdDepth", b.kdDepth},
        {"brickFaces", b.brickFaces},
        {"brickVertices", b.brickVertices},
        {"brickWords", b.brickWords},
        {"links", b.links},
        {"repairedCells", b.repairedCells},
        {"longestRepairChain", b.longestChain},
        {"standardRepresentationBytes", b.standardBytes},
        {"seconds",
         {{"renumber", b.renumberSeconds},
          {"triangulate", b.triangulateSeconds},
          {"bricking", b.brickingSeconds},
          {"bricks", b.bricksSeconds},
          {"creation", r.creationSeconds}}},
    };
}

} // namespace

std::string_view tsfslToolVersion() {
    return "tsfsl " TSFSL_VERSION;
}

namespace {

// exportTsfsl; with `consumed` (the same mesh), the build consumes it (buildTsfsl).
TsfslExportResult exportFrom(const PolyMesh& mesh, PolyMesh* consumed,
                             const TsfslSourceInfo& source, const std::filesystem::path& path,
                             const TsfslBuildOptions& options) {
    const auto t0 = std::chrono::steady_clock::now();
    TsfslExportResult result;
    const std::vector<TsfslFieldSource> fields = selectTsfslFields(mesh, options);

    // the builder validates each brick in parallel; the writer need not do it again
    format::TsfslWriter writer(path.string(), !options.validate);
    {
        std::vector<format::FieldInfo> infos;
        for (const TsfslFieldSource& f : fields) {
            infos.push_back(f.info);
            result.fieldNames.push_back(f.info.name);
        }
        writer.writeFields(infos);
    }
    std::mutex lock; // the builder's sink runs on one thread at a time; the lock documents that
    const TsfslBrickSink sink = [&](std::uint32_t index, format::Brick&& brick) {
        const std::lock_guard<std::mutex> guard(lock);
        writer.writeBrick(index, brick);
    };
    TsfslBuild build = consumed ? buildTsfsl(std::move(*consumed), options, sink)
                                : buildTsfsl(mesh, options, sink);
    result.build = build.report;
    result.creationSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    // (a consumed mesh keeps its fields' names and units: what the metadata needs)
    result.metadata = tsfslMetadata(result, source, fields, mesh.fields, options);
    writer.finish(build.nodes, result.metadata);
    result.fileBytes = writer.bytesWritten();
    result.creationSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

} // namespace

TsfslExportResult exportTsfsl(const PolyMesh& mesh, const TsfslSourceInfo& source,
                              const std::filesystem::path& path, const TsfslBuildOptions& options) {
    return exportFrom(mesh, nullptr, source, path, options);
}

TsfslExportResult exportTsfsl(PolyMesh&& mesh, const TsfslSourceInfo& source,
                              const std::filesystem::path& path, const TsfslBuildOptions& options) {
    return exportFrom(mesh, &mesh, source, path, options);
}

std::string tsfslMetadata(const TsfslExportResult& result, const TsfslSourceInfo& source,
                          std::span<const TsfslFieldSource> fields,
                          std::span<const Field> meshFields, const TsfslBuildOptions& options) {
    Json meta{
        {"format", "tsfsl"},
        {"formatVersion",
         std::to_string(format::kVersionMajor) + "." + std::to_string(format::kVersionMinor)},
        {"toolVersion", tsfslToolVersion()},
        {"source", {{"path", source.path}, {"format", source.format}, {"detail", source.detail}}},
        {"units", {{"length", "m"}}},
        {"fields", Json::array()},
        {"indexBits", options.indexBits},
        {"maxBrickCells", options.maxBrickCells}};
    for (const TsfslFieldSource& f : fields) {
        const Field& mf = meshFields[f.meshField];
        Json entry{{"name", f.info.name},
                   {"centring", f.info.centring == format::Centring::Cell ? "cell" : "point"},
                   {"from", mf.name},
                   {"op", f.magnitude ? "magnitude" : "value"}};
        // (|v| has the units of v)
        if (!mf.units.empty()) entry["units"] = mf.units;
        meta["fields"].push_back(std::move(entry));
    }
    meta["creation"] = creationJson(result);
    return meta.dump(2);
}

std::string tsfslReportJson(const TsfslExportResult& result) {
    Json j = creationJson(result);
    j["fileBytes"] = result.fileBytes;
    j["bytesPerEquivalentTetrahedron"] =
        result.build.equivalentTetrahedra > 0
            ? static_cast<double>(result.fileBytes) /
                  static_cast<double>(result.build.equivalentTetrahedra)
            : 0.0;
    j["standardBytesPerEquivalentTetrahedron"] =
        result.build.equivalentTetrahedra > 0
            ? static_cast<double>(result.build.standardBytes) /
                  static_cast<double>(result.build.equivalentTetrahedra)
            : 0.0;
    return j.dump(2) + "\n";
}

} // namespace tsfsl
