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
//   inconsistentOrientation  face  warning  faces whose edges run the same way as another face's of
//                                     the same cell, both oriented out of it
//   negativeVolumes   cell   warning  cells with volume <= 0
//   facePyramids      face   warning  pyramids from a face to its owner or neighbour centre with
//                                     the wrong sign beyond 1e-15 (checkMesh's "incorrectly
//                                     oriented faces", counted as checkMesh counts them: per
//                                     pyramid, so an internal face can count twice)
//   warpedFaces       face   warning  faces with flatness < 0.8 (checkMesh -allGeometry; only
//                                     with MeshCheckOptions::allChecks)
//   concaveCells      cell   warning  cells where the centre of one face lies on or in front of
//                                     the plane of another (checkMesh -allGeometry's "concave
//                                     cells (using face planes)"; allowed, later stages cope;
//                                     only with MeshCheckOptions::allChecks)
//
// Details:
//  * indexRange also flags an internal face at or after nInternalFaces, and faces whose CSR
//    range is unusable (missing from owner/neighbour/faceOffsets, offsets decreasing or past the
//    end). Faults of the mesh as a whole (list lengths that disagree, faceOffsets[0] != 0,
//    faceOffsets.back() != faceVertices.size(), nInternalFaces outside [0, nFaces], nCells < 0)
//    name no face: each adds 1 to the count, without an id, and is spelled out in `description`.
//  * After any fatal finding the six geometric checks (openCells onwards) are not run and are
//    marked `skipped`; the other checks always run, ignoring what they cannot read (except for
//    more points or faces than 32-bit labels address: then nothing after indexRange runs).
//  * Non-finite coordinates make openCells, negativeVolumes and facePyramids fire (a NaN
//    never passes as closed, positive or rightly signed).
//  * inconsistentOrientation counts every face that has a directed edge (face oriented out of
//    the cell) that another face of the same cell also has: a flipped quad in a hex mesh gives
//    itself plus its 4 edge neighbours in each of its two cells.
//  * facePyramids: the pyramid is wrong when dot(area, outward) < -1e-12 |area| |outward|, with
//    outward = face centre - owner centre (neighbour centre - face centre): a scale-free sign
//    test that, like checkMesh's -1e-15 volume threshold, lets flat pyramids pass.
//  * concaveCells follows isCellConvex, fan triangles included, so cells with warped faces
//    (say a jittered hex mesh) count as concave even where checkMesh's face-centre test passes.
#pragma once

#include "tsfsl/mesh/Geometry.hpp"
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
    std::int64_t count = 0;             // offending entities
    std::vector<std::int64_t> firstIds; // at most MeshCheckOptions::maxReportedIds, ascending
    bool skipped = false;               // not run because an earlier fatal finding forbids it
    double seconds = 0; // wall time (checks that share one pass: the pass, on the first)
};

struct MeshCheckOptions {
    double openCellTol = 1e-6; // |sum of outward area vectors| / sum of |area| (checkMesh: 1e-6)
    std::size_t maxReportedIds = 10;
    // Also run warpedFaces and concaveCells, the checks checkMesh runs only with -allGeometry
    // (costly on large meshes; reported as skipped otherwise).
    bool allChecks = false;
    // Only the fatal checks (labels in range, faces of 3 or more vertices, cells of 4 or more
    // faces), which need no geometry: what a converter asks before it writes, in one pass over
    // the faces. The others are reported as skipped.
    bool fatalOnly = false;
};

struct MeshCheckReport {
    std::vector<CheckFinding> findings; // every check, in a fixed order, also those with count 0
    double geometrySeconds = 0;         // computing face and cell geometry for the checks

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
// the index checks found labels out of range. When the geometric checks ran and `geometry` is
// given, the geometry they computed is moved there, so that callers need not compute it again.
MeshCheckReport checkMesh(const PolyMesh& mesh, const MeshCheckOptions& options = {},
                          MeshGeometry* geometry = nullptr);

} // namespace tsfsl
