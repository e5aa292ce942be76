#include "TsfslFileReport.hpp"

#include "tsfsl/formats/TsfslFormat.hpp"
#include "tsfsl/formats/TsfslReader.hpp"

#include <algorithm>
#include <chrono>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <vector>

namespace tsfsl {

bool isTsfslFile(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::array<unsigned char, 8> magic{};
    in.read(reinterpret_cast<char*>(magic.data()), magic.size());
    return in && magic == format::kMagic;
}

std::string tsfslFileReport(const std::filesystem::path& path, bool json) {
    const auto t0 = std::chrono::steady_clock::now();
    const format::TsfslFile file = format::readTsfsl(path.string());
    const double readSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto fileBytes = static_cast<std::int64_t>(std::filesystem::file_size(path));

    // what the file itself holds
    std::int64_t brickCells = 0, vertices = 0, words = 0, boundary = 0;
    std::vector<std::uint32_t> ids;
    std::array<std::int64_t, 4> kinds{};
    for (const format::Brick& b : file.bricks) {
        brickCells += b.nCells;
        vertices += b.nVertices;
        words += static_cast<std::int64_t>(b.words.size());
        boundary += static_cast<std::int64_t>(b.boundaryFaces.size());
        ids.insert(ids.end(), b.cellIds.begin(), b.cellIds.end());
        ++kinds[static_cast<std::size_t>(b.kind)];
    }
    std::sort(ids.begin(), ids.end());
    const auto cells = static_cast<std::int64_t>(std::unique(ids.begin(), ids.end()) - ids.begin());

    // what the converter recorded about the mesh (metadata "creation")
    const nlohmann::json meta = nlohmann::json::parse(file.metadata, nullptr, false);
    const nlohmann::json creation = meta.is_object()
                                        ? meta.value("creation", nlohmann::json::object())
                                        : nlohmann::json::object();
    auto num = [&](const char* key) -> std::int64_t {
        const auto it = creation.find(key);
        return it != creation.end() && it->is_number() ? it->get<std::int64_t>() : -1;
    };
    const std::int64_t tets = num("equivalentTetrahedra"),
                       standard = num("standardRepresentationBytes");
    const double overhead =
        cells > 0 ? static_cast<double>(brickCells - cells) / static_cast<double>(cells) : 0;
    const double perTet = tets > 0 ? static_cast<double>(fileBytes) / static_cast<double>(tets) : 0;
    const double standardPerTet =
        tets > 0 && standard > 0 ? static_cast<double>(standard) / static_cast<double>(tets) : 0;
    double creationSeconds = -1;
    if (creation.contains("seconds") && creation["seconds"].is_object())
        creationSeconds = creation["seconds"].value("creation", -1.0);

    if (json) {
        nlohmann::ordered_json j{
            {"path", path.string()},
            {"format", "tsfsl"},
            {"fileBytes", fileBytes},
            {"readSeconds", readSeconds},
            {"cells", cells},
            {"meshFaces", num("faces")},
            {"meshPoints", num("points")},
            {"cellShapes", creation.value("cellShapes", nlohmann::json::object())},
            {"equivalentTetrahedra", tets},
            {"bricks", file.bricks.size()},
            {"bricksByKind",
             {{"triangles", kinds[1]}, {"trianglesQuads", kinds[2]}, {"general", kinds[3]}}},
            {"brickCells", brickCells},
            {"cellOverhead", overhead},
            {"brickVertices", vertices},
            {"brickWords", words},
            {"brickBoundaryFaces", boundary},
            {"fields", nlohmann::json::array()},
            {"creationSeconds", creationSeconds},
            {"bytesPerEquivalentTetrahedron", perTet},
            {"standardRepresentationBytes", standard},
            {"standardBytesPerEquivalentTetrahedron", standardPerTet},
            {"metadata", meta.is_discarded() ? nlohmann::json(file.metadata) : meta},
        };
        for (const format::FieldInfo& f : file.fields)
            j["fields"].push_back(
                {{"name", f.name},
                 {"centring", f.centring == format::Centring::Cell ? "cell" : "point"}});
        return j.dump(2) + "\n";
    }

    std::string out;
    auto line = [&](std::string_view label, const std::string& value) {
        out += fmt::format("  {:<30} {}\n", label, value);
    };
    auto count = [&](std::string_view label, std::int64_t n) {
        line(label, n >= 0 ? fmt::format("{:>14}", n) : "             ?");
    };
    std::string source = "?";
    if (meta.is_object() && meta.contains("source") && meta["source"].is_object())
        source =
            meta["source"].value("path", "?") + " (" + meta["source"].value("format", "?") + ")";
    out += fmt::format("{} (tsfsl {}, from {})\n\n", path.string(),
                       meta.is_object() ? meta.value("formatVersion", "?") : "?", source);
    out += "Mesh (paper Fig. 7)\n";
    out += fmt::format("  {:<30} {:>14}\n", "cells / points / faces",
                       fmt::format("{} / {} / {}", cells, num("points"), num("faces")));
    if (creation.contains("cellShapes") && creation["cellShapes"].is_object()) {
        std::string types;
        for (const auto& [name, n] : creation["cellShapes"].items())
            if (n.is_number() && n.get<std::int64_t>() > 0)
                types +=
                    fmt::format("{}{} {}", types.empty() ? "" : ", ", n.get<std::int64_t>(), name);
        line("cell types", types);
    }
    count("equivalent tetrahedra", tets);
    line("bricks / cell overhead",
         fmt::format("{:>14}", fmt::format("{} / {:.1f} %", file.bricks.size(), 100 * overhead)));
    line("  by geometry kind",
         fmt::format("triangles {}, triangles+quads {}, general {}", kinds[1], kinds[2], kinds[3]));
    count("  cells stored", brickCells);
    count("  vertices stored", vertices);
    line("TSFSL creation time",
         creationSeconds >= 0 ? fmt::format("{:>12.3f} s", creationSeconds) : "             ?");
    out += "\nMemory (paper Table 1)\n";
    line("file", fmt::format("{:>12.1f} MB", static_cast<double>(fileBytes) * 1e-6));
    line("bytes per equivalent tet", fmt::format("{:>14.2f}", perTet));
    line("standard representation",
         standard > 0 ? fmt::format("{:>12.1f} MB ({:.2f} bytes/tet, Fig. 2a)",
                                    static_cast<double>(standard) * 1e-6, standardPerTet)
                      : "?");
    std::string fields;
    for (const format::FieldInfo& f : file.fields)
        fields += fmt::format("{}{} ({})", fields.empty() ? "" : ", ", f.name,
                              f.centring == format::Centring::Cell ? "cell" : "point");
    line("fields", fields.empty() ? "none" : fields);
    out += fmt::format("\nRead and validated in {:.3f} s\n", readSeconds);
    return out;
}

} // namespace tsfsl
