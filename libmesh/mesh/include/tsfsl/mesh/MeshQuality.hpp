// checkMesh's quality report: the figures OpenFOAM v1912's checkMesh prints (non-orthogonality,
// skewness, aspect ratio, face areas, cell volumes, face flatness, cell determinant, regions, ...),
// computed with its formulas and thresholds (primitiveMeshCheck, primitiveMeshTools, polyMeshCheck,
// polyMeshTools, polyMeshTetDecomposition, and the checkMesh application's checkTopology and
// checkGeometry), and its verdict: which checks fail, counted as checkMesh counts them ("Mesh
// OK." or "Failed N mesh checks.").
//
// The checks, by `QualityCheck::name`, in checkMesh's order (documented in docs/stats-json.md):
//   cellFaceAddressing  topology  cells with fewer than 4 faces (MeshCheck's fewFaceCells)
//   pointUsage          topology  points no face uses (MeshCheck's unusedPoints)
//   faceOrder           topology  faces out of upper-triangular order: owner >= neighbour, or a
//                                 cell's faces to higher-numbered cells not in increasing order of
//                                 those cells (checkUpperTriangular); counted only with
//                                 MeshQualityOptions::countFaceOrder (OpenFOAM input), otherwise
//                                 a warning (OpenFOAM's writer renumbers faces)
//   faceVertices        topology  faces with a vertex label out of range or repeated (MeshCheck's
//                                 indexRange and repeatedVertices)
//   regions             topology  more than one region (cells connected through internal faces):
//                                 a warning, as checkMesh's "*Number of regions"
//   edgeAlignment       geometry  2D meshes (empty patches) only: edges neither in nor normal to
//   the
//                                 non-empty directions (checkEdgeAlignment)
//   boundaryOpenness    geometry  |component| of sum(boundary area vectors) / sum|area| > 1e-6
//   cellClosedness      geometry  per-component cell openness > 1e-6, or aspect ratio > 1000
//   faceAreas           geometry  faces with |area| < 1e-300 (VSMALL)
//   cellVolumes         geometry  cells with volume < 1e-300 (VSMALL)
//   nonOrthogonality    geometry  fails for faces at 90 degrees or more (d.S/(|d||S|) <= 1e-15);
//                                 faces above 70 degrees are a warning ("severely non-orthogonal")
//   facePyramids        geometry  MeshCheck's facePyramids (checkMesh's face pyramids, -1e-15)
//   skewness            geometry  faces with skewness > 4 (boundary faces: the boundary formula)
//   faceTets            all       faces with a decomposition tet of quality on the wrong side of
//                                 1e-30, or without a good base point (checkFaceTets)
//   faceFlatness        all       faces (> 3 vertices) with flatness < 0.8: a warning only
//   cellDeterminant     all       cells with determinant < 0.001
//   concaveCells        all       MeshCheck's concaveCells (checkMesh's concave cells)
//   faceWeights         all       internal faces with interpolation weight < 0.05
//   volumeRatio         all       internal faces with neighbour volume ratio < 0.01
// "all": checkMesh runs these only with -allGeometry; here with MeshQualityOptions::allGeometry
// (tsfsl-stats --all-checks), otherwise `skipped` and not counted. faceFlatness and
// cellDeterminant are computed always (their figures are in MeshQualityFigures); without
// allGeometry a determinant below 0.001 is a warning.
//
// Differences from checkMesh, by design: coupled patches (cyclic, processor) are treated as plain
// boundary patches (nothing pairs their faces); checkMesh's wedge checks (axisymmetric meshes)
// and its zone and coupled-point checks are not run; when MeshCheck found fatal faults the
// geometric checks are skipped (checkMesh cannot read such meshes at all), and the fatal
// findings count as the checkMesh checks they break (indexRange: faceVertices, smallFaces:
// faceAreas, fewFaceCells: cellFaceAddressing).
//
// Sums run in checkMesh's order (face order; per cell: owned faces, then neighbour faces), so
// the figures equal those checkMesh prints with 17 digits to within a few units in the last
// place (test_openfoam_conformance compares every one; formulas: docs/mesh-quality.md).
#pragma once

#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/MeshCheck.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace tsfsl {

// checkMesh's thresholds (primitiveMesh's static defaults and checkGeometry's arguments).
namespace quality {
inline constexpr double kClosedThreshold = 1e-6; // boundary and cell openness
inline constexpr double kAspectThreshold = 1000; // aspect ratio
inline constexpr double kNonOrthThreshold = 70;  // degrees: "severely non-orthogonal"
inline constexpr double kSkewThreshold = 4;      // skewness
inline constexpr double kWarnFlatness = 0.8;     // face flatness
inline constexpr double kWarnDeterminant = 1e-3; // cell determinant
inline constexpr double kMinFaceWeight = 0.05;   // face interpolation weight
inline constexpr double kMinVolumeRatio = 0.01;  // neighbour volume ratio
inline constexpr double kMinTetQuality = 1e-30;  // SMALL^2, face decomposition tets
} // namespace quality

enum class QualityStatus : std::uint8_t {
    Ok,
    Warning, // something to know, that checkMesh does not count as a failed check (here)
    Failed,  // a failed check: counts in the verdict
    Skipped, // not run (an -allGeometry check without allGeometry, or after fatal findings)
};

struct QualityCheck {
    std::string name;        // stable key (docs/stats-json.md)
    std::string description; // what it finds, with checkMesh's threshold
    QualityStatus status = QualityStatus::Ok;
    std::int64_t count = 0; // offending entities, as checkMesh counts them (faceTets: errors)
    std::vector<std::int64_t> firstIds; // the first MeshQualityOptions::maxReportedIds, ascending
    std::string entity;                 // "face", "cell", "point", "edge" or "" (mesh-level)
};

// The figures checkMesh prints. Angles in degrees, lengths in the unit of the mesh. A figure
// over an empty set (no internal faces for non-orthogonality, no face with more than 3
// vertices for flatness) is NaN, as checkMesh prints nothing for it.
struct MeshQualityFigures {
    // "Mesh has N geometric (non-empty/wedge) directions" / "solution (non-empty) directions"
    std::array<bool, 3> geometricDirections{true, true, true};
    std::array<bool, 3> solutionDirections{true, true, true};
    int nGeometricDirections = 3, nSolutionDirections = 3;

    std::int64_t regions = 0; // "Number of regions"
    Vec3 boundaryOpenness;    // "Boundary openness (x y z)"
    double maxCellOpenness = 0;
    std::int64_t openCells = 0; // cell openness > 1e-6
    double maxAspectRatio = 0;
    std::int64_t maxAspectRatioCell = -1;
    std::int64_t highAspectRatioCells = 0; // aspect ratio > 1000
    double minFaceArea = 0, maxFaceArea = 0;
    std::int64_t minFaceAreaFace = -1;
    double minVolume = 0, maxVolume = 0, totalVolume = 0;
    std::int64_t minVolumeCell = -1;
    double maxNonOrthogonality = 0, averageNonOrthogonality = 0; // "Mesh non-orthogonality"
    std::int64_t maxNonOrthogonalityFace = -1;
    std::int64_t severelyNonOrthogonalFaces = 0; // > 70 degrees, < 90 degrees
    std::int64_t nonOrthogonalityErrors = 0;     // 90 degrees or more
    double maxSkewness = 0;
    std::int64_t maxSkewnessFace = -1;
    double minFlatness = 0, averageFlatness = 0; // faces with more than 3 vertices
    double minDeterminant = 0, averageDeterminant = 0;
    std::int64_t minDeterminantCell = -1;
    // allGeometry only (NaN otherwise)
    double minFaceWeight = 0, averageFaceWeight = 0;
    double minVolumeRatio = 0, averageVolumeRatio = 0;
};

struct MeshQualityOptions {
    // Also run (and count) the checks checkMesh runs only with -allGeometry.
    bool allGeometry = false;
    // Count the upper-triangular face order as checkMesh does. Meaningful for OpenFOAM input:
    // other formats have their own face order, which the OpenFOAM writer renumbers.
    bool countFaceOrder = true;
    std::size_t maxReportedIds = 10;
};

struct MeshQualityReport {
    bool computed = false;            // false: fatal findings, only topology checks judged
    MeshQualityFigures figures;       // meaningful when computed
    std::vector<QualityCheck> checks; // every check, in checkMesh's order
    double seconds = 0;               // wall time of the quality pass

    [[nodiscard]] int failedChecks() const {
        int n = 0;
        for (const QualityCheck& c : checks)
            n += c.status == QualityStatus::Failed;
        return n;
    }
    [[nodiscard]] bool meshOk() const { return failedChecks() == 0; }
    // "Mesh OK." or "Failed N mesh checks." (checkMesh's last line)
    [[nodiscard]] std::string verdict() const;
    [[nodiscard]] const QualityCheck* find(std::string_view name) const {
        for (const QualityCheck& c : checks)
            if (c.name == name) return &c;
        return nullptr;
    }
};

// The quality pass. `checks` is checkMesh()'s report for the same mesh (its topology findings,
// facePyramids and concaveCells are reused); `geometry` is the geometry it computed (ignored, and
// may be empty, when `checks` has fatal findings). Run checkMesh() with allChecks equal to
// options.allGeometry for concaveCells to be judged.
MeshQualityReport computeMeshQuality(const PolyMesh& mesh, const MeshGeometry& geometry,
                                     const MeshCheckReport& checks,
                                     const MeshQualityOptions& options = {});

// Parts, for tests and other callers (labels must be in range).

// checkMesh's number of regions: cells connected through internal faces.
std::int64_t countRegions(const PolyMesh& mesh);

// checkMesh's geometric and solution directions from the empty and wedge patches.
void meshDirections(const PolyMesh& mesh, std::span<const FaceGeometry> faceGeom,
                    MeshQualityFigures& figures);

// primitiveMeshTools::faceOrthogonality: d.S / (|d| |S| + 1e-150), d = neighbour - owner centre.
double faceOrthogonality(const Vec3& ownerCentre, const Vec3& neighbourCentre, const Vec3& area);
// primitiveMeshTools::faceSkewness (internal faces) and boundaryFaceSkewness.
double faceSkewness(std::span<const Vec3> points, std::span<const Label> face,
                    const FaceGeometry& geom, const Vec3& ownerCentre, const Vec3& neighbourCentre);
double boundaryFaceSkewness(std::span<const Vec3> points, std::span<const Label> face,
                            const FaceGeometry& geom, const Vec3& ownerCentre);
// tetrahedron::quality(): signed volume over that of the regular tet with the same circumradius.
double tetQuality(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

} // namespace tsfsl
