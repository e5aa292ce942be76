// Mesh checks in the spirit of OpenFOAM's checkMesh. Each check reports how many entities fail
// and the first few offending ids, so a user can find them in ParaView. Only the checks after
// which later stages cannot work (out-of-range indices, faces with fewer than 3 vertices, cells
// with fewer than 4 faces) are fatal; the rest are warnings.
//
// The checks, by `CheckFinding::name`, in report order (documented in docs/stats-json.md):
//   indexRange        face   fatal    a vertex, owner or neighbour label out of range, owner ==
//                                     neighbour, or a boundary face inside [0, nInternalFaces)
//   smallFaces        face   fatal    faces with fewer than 3 vertices
//   repeatedVertices  face   warning  faces naming one vertex twice
//   duplicateFaces    face   warning  faces with the same vertex set as an earlier face
//   unusedPoints      point  warning  points no face uses
//   fewFaceCells      cell   fatal    cells with fewer than 4 faces
//   openCells         cell   warning  |sum of outward area vectors| > openCellTol * sum |area|
//   inconsistentOrientation  face  warning  faces whose edges run the same way as a neighbouring
//                                     face's of the same cell (oriented out of the cell)
//   negativeVolumes   cell   warning  cells with volume <= 0
//   facePyramids      face   warning  faces whose pyramid to the owner (or neighbour) centre has
//                                     the wrong sign (checkMesh's "incorrectly oriented faces")
//   warpedFaces       face   warning  faces with flatness < 0.8 (checkMesh -allGeometry)
//   concaveCells      cell   warning  cells failing isCellConvex (allowed; later stages cope)
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace tsfsl {

enum class CheckSeverity : std::uint8_t { Warning, Fatal };

struct CheckFinding {
    std::string name;        // stable key, e.g. "openCells" (documented in docs/stats-json.md)
    std::string description; // for people, e.g. "open cells (sum of outward area vectors != 0)"
    std::string entity;      // "face", "cell" or "point": what the ids refer to
    CheckSeverity severity = CheckSeverity::Warning;
    std::int64_t count = 0;              // offending entities
    std::vector<std::int64_t> firstIds;  // at most MeshCheckOptions::maxReportedIds, ascending
    bool skipped = false;                // not run because an earlier fatal finding forbids it
};

struct MeshCheckOptions {
    double openCellTol = 1e-6;  // |sum of outward area vectors| / sum of |area| (checkMesh: 1e-6)
    std::size_t maxReportedIds = 10;
};

struct MeshCheckReport {
    std::vector<CheckFinding> findings; // every check, in a fixed order, also those with count 0

    [[nodiscard]] bool fatal() const {
        for (const CheckFinding& f : findings)
            if (f.severity == CheckSeverity::Fatal && f.count > 0) return true;
        return false;
    }
    [[nodiscard]] const CheckFinding* find(std::string_view name) const {
        for (const CheckFinding& f : findings)
            if (f.name == name) return &f;
        return nullptr;
    }
};

// Runs all checks. Never reads out of bounds: geometric checks are skipped (and marked so) when
// the index checks found labels out of range.
MeshCheckReport checkMesh(const PolyMesh& mesh, const MeshCheckOptions& options = {});

} // namespace tsfsl
