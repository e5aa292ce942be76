#include "TetEngine.hpp"

#include "Stopwatch.hpp"
#include "tsfsl/converters/TsfslImporter.hpp"
#include "tsfsl/tetra/TetFields.hpp"

#include <chrono>
#include <fmt/core.h>
#include <stdexcept>

namespace tsfsl::tools {

TetEngine prepareTetEngine(const std::filesystem::path& input, const format::TsfslFile& file,
                           TetScheme scheme) {
    auto t0 = std::chrono::steady_clock::now();
    const PolyMesh mesh = tsfslMesh(file, input);
    const double importSeconds = secondsSince(t0);
    const Tetrahedralization t = tetrahedralize(mesh, scheme, false);
    t0 = std::chrono::steady_clock::now();
    std::vector<render::TetField> fields;
    for (const format::FieldInfo& info : file.fields) {
        const Field* f = nullptr;
        for (const Field& g : mesh.fields)
            if (g.name == info.name) f = &g;
        if (!f)
            throw std::runtime_error("the mesh read back from the file lacks field " + info.name);
        const Field values = tetField(mesh, t.triangulation, t.fanCentroid, t.tets, *f);
        render::TetField tf{info.name, info.centring, {}};
        tf.values.assign(values.values.begin(), values.values.end());
        fields.push_back(std::move(tf));
    }
    std::vector<std::array<std::uint32_t, 4>> tets(t.tets.size());
    for (std::size_t i = 0; i < tets.size(); ++i)
        for (std::size_t k = 0; k < 4; ++k)
            tets[i][k] = std::uint32_t(t.tets.tets[i][k]);
    TetEngine e;
    e.scene = std::make_unique<render::TetScene>(t.tets.points, tets, std::move(fields));
    const double sceneSeconds = secondsSince(t0);
    e.report = {{"scheme", tetSchemeName(scheme)},
                {"cells", mesh.nCells},
                {"tets", t.tets.size()},
                {"points", t.tets.points.size()},
                {"import_seconds", importSeconds},
                {"tetrahedralize_seconds", t.seconds},
                {"scene_seconds", sceneSeconds},
                {"inexact_cells", t.refusedCells.size()},
                {"prepared_bytes", e.scene->preparedBytes()},
                {"standard_bytes", e.scene->standardBytes()}};
    if (!t.refusedCells.empty())
        e.warning = fmt::format(
            "{} cells have no exact tetrahedralisation (their triangulated boundary intersects "
            "itself): their centroid tets overlap, and rays through them may be lost",
            t.refusedCells.size());
    return e;
}

} // namespace tsfsl::tools
