// tsfsl-convert --tetrahedralize SCHEME: the mesh replaced by its tetrahedralisation (tetra's
// Tetrahedralize.hpp), proved by exact predicates before anything is written, with the summary
// lines and the report's "tetrahedralization" object.
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"
#include "tsfsl/tetra/Tetrahedralize.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace tsfsl::tools {

struct TetStepResult {
    PolyMesh tets;         // the tets as a mesh, with the source's patches and fields
    nlohmann::json report; // scheme, counts, times, peak memory, the check's findings
    std::string summary;   // lines for the terminal
};

// Throws std::invalid_argument naming the cells where the result is not exact (TetGen refused
// them, most because their triangulated boundary intersects itself) unless `allowInexactCells`
// (their centroid tets are kept, and the report says how much they overlap), and where the check
// fails otherwise; nothing is written then.
[[nodiscard]] TetStepResult tetrahedralizeStep(const PolyMesh& mesh, TetScheme scheme,
                                               bool allowInexactCells);

} // namespace tsfsl::tools
