// Geometry of faces and cells, computed exactly as OpenFOAM computes it, so that non-planar faces
// and non-convex cells get the same centres, areas and volumes as checkMesh reports.
//
//  * Face centre and area vector: triangles about the face's average point (vertex mean);
//    area = sum of the triangle area vectors, centre = area-magnitude weighted triangle centroids
//    (OpenFOAM primitiveMeshFaceCentresAndAreas). Triangles are taken as they are. A face whose
//    fan areas sum below 1e-150 (OpenFOAM's ROOTVSMALL) gets the vertex mean and a zero area.
//  * Cell centre and volume: pyramids from each face to the mean of the cell's face centres
//    (OpenFOAM primitiveMeshCellCentresAndVols); a cell with |volume| <= 1e-300 keeps the estimate.
//    Sums run over a cell's owned faces, then its neighbour faces, each in face order, as
//    OpenFOAM's loops do: results are bit-identical to OpenFOAM v1912 (checked with postProcess
//    -func writeCellVolumes / writeCellCentres) and independent of the thread count.
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <limits>
#include <span>
#include <vector>

namespace tsfsl {

struct FaceGeometry {
    Vec3 centre;
    Vec3 area; // area vector: |area| is the area, direction the right-hand normal
};

struct CellGeometry {
    Vec3 centre;
    double volume = 0;
};

struct BoundingBox {
    Vec3 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
            std::numeric_limits<double>::infinity()};
    Vec3 hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
            -std::numeric_limits<double>::infinity()};

    void add(const Vec3& p) { lo = min(lo, p), hi = max(hi, p); }
    [[nodiscard]] bool empty() const { return !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z); }
    [[nodiscard]] Vec3 size() const { return empty() ? Vec3{} : hi - lo; }
    [[nodiscard]] double diagonal() const { return norm(size()); }
};

// Solver-written meshes number points so that a face's points lie far apart in memory
// (polyDualMesh: anywhere in the array), so loops over faces are bound by memory latency.
// Prefetching the points of the face kPrefetchDistance ahead halves their time.
inline constexpr Label kPrefetchDistance = 8;
// Prefetches the points of face `f` if f < end (a hint: no effect on results).
void prefetchFacePoints(const PolyMesh& mesh, Label f, Label end);

// Face centre and area vector of one face (vertex indices must be valid for `points`).
FaceGeometry faceGeometry(std::span<const Vec3> points, std::span<const Label> face);

// All faces (parallel). Requires valid vertex indices (see checkMesh's index check).
std::vector<FaceGeometry> computeFaceGeometry(const PolyMesh& mesh);

// Centre and volume of one cell from its faces' geometry (a cell without faces: all zero).
CellGeometry cellGeometry(const PolyMesh& mesh, const CellFaces& cellFaces,
                          std::span<const FaceGeometry> faceGeom, Label cell);

// All cells (parallel), from the face geometry. Requires valid owner/neighbour labels.
std::vector<CellGeometry> computeCellGeometry(const PolyMesh& mesh, const CellFaces& cellFaces,
                                              std::span<const FaceGeometry> faceGeom);

// Face flatness as checkMesh defines it: |area vector| / sum of the fan-triangle areas; 1 for a
// planar convex face, smaller the more the face is warped. 1 for a degenerate (zero-area) face.
double faceFlatness(std::span<const Vec3> points, std::span<const Label> face);
// The same from the face's already computed geometry (faceGeometry of the same face).
double faceFlatness(std::span<const Vec3> points, std::span<const Label> face,
                    const FaceGeometry& geom);

// Largest distance of a face vertex from the plane through the face centre normal to its area
// vector, divided by sqrt(|area|): a scale-free non-planarity (0 for a planar face).
double faceNonPlanarity(std::span<const Vec3> points, std::span<const Label> face);

// Convexity test: a cell is convex when no vertex of the cell lies in front of the plane of any
// of its faces (outward normal), by more than `relTol` times the cell's bounding-box diagonal.
// Non-planar faces are tested per fan triangle, so a warped face that dents the cell counts.
bool isCellConvex(const PolyMesh& mesh, const CellFaces& cellFaces, Label cell,
                  double relTol = 1e-6);
// The same, reusing already computed face geometry (computeFaceGeometry of the same mesh).
bool isCellConvex(const PolyMesh& mesh, const CellFaces& cellFaces,
                  std::span<const FaceGeometry> faceGeom, Label cell, double relTol = 1e-6);

BoundingBox boundingBox(std::span<const Vec3> points);

// Everything above, for a whole mesh, computed once and shared by the checks and the statistics.
struct MeshGeometry {
    CellFaces cellFaces;
    std::vector<FaceGeometry> faces;
    std::vector<CellGeometry> cells;
};

// Requires labels in range (checkMesh's index checks clean).
MeshGeometry computeMeshGeometry(const PolyMesh& mesh);

} // namespace tsfsl
