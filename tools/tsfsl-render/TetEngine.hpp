// tsfsl-render --engine tets: the classic tetrahedral ray caster (render's TetScene and
// renderTetFrame) on the tets of the file's mesh, the baseline the TSFSL walk is compared with.
// The .tsfsl (as tsfsl-render read it) is taken back as a mesh (TsfslImporter.hpp), tetrahedralised
// by the scheme asked for (tetra's Tetrahedralize.hpp), and its fields carried to the tets
// (TetFields.hpp) in the file's order, so that --field, the transfer function and OUT.json are the
// TSFSL engine's.
#pragma once

#include "tsfsl/formats/TsfslFormat.hpp"
#include "tsfsl/render/TetScene.hpp"
#include "tsfsl/tetra/Tetrahedralize.hpp"

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

namespace tsfsl::tools {

struct TetEngine {
    std::unique_ptr<render::TetScene> scene;
    nlohmann::json report; // scheme, tets, times, inexact cells, bytes
    std::string warning;   // cells whose tets are not exact, "" if none
};

// Throws what the importer, the tetrahedralisation or TetScene throw (bad input).
[[nodiscard]] TetEngine prepareTetEngine(const std::filesystem::path& input,
                                         const format::TsfslFile& file, TetScheme scheme);

} // namespace tsfsl::tools
