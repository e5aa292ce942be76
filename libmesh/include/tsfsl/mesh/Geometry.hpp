// Geometry of faces and cells, computed exactly as OpenFOAM computes it, so that non-planar faces
// and non-convex cells get the same centres, areas and volumes as checkMesh reports.
//
//  * Face centre and area vector: triangles about the face's average point (vertex mean);
//    area = sum of the triangle area vectors, centre = area-magnitude weighted triangle centroids
//    (OpenFOAM primitiveMeshFaceCentresAndAreas). Triangles are taken as they are.
//  * Cell centre and volume: pyramids from each face to the mean of the cell's face centres
//    (OpenFOAM primitiveMeshCellCentresAndVols); a cell with |volume| <= 1e-300 keeps the estimate.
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

// Face centre and area vector of one face (vertex indices must be valid for `points`).
FaceGeometry faceGeometry(std::span<const Vec3> points, std::span<const Label> face);

// All faces (parallel). Requires valid vertex indices (see checkMesh's index check).
std::vector<FaceGeometry> computeFaceGeometry(const PolyMesh& mesh);

// All cells (parallel), from the face geometry. Requires valid owner/neighbour labels.
std::vector<CellGeometry> computeCellGeometry(const PolyMesh& mesh, const CellFaces& cellFaces,
                                              std::span<const FaceGeometry> faceGeom);

// Face flatness as checkMesh defines it: |area vector| / sum of the fan-triangle areas; 1 for a
// planar convex face, smaller the more the face is warped. 1 for a degenerate (zero-area) face.
double faceFlatness(std::span<const Vec3> points, std::span<const Label> face);

// Largest distance of a face vertex from the plane through the face centre normal to its area
// vector, divided by sqrt(|area|): a scale-free non-planarity (0 for a planar face).
double faceNonPlanarity(std::span<const Vec3> points, std::span<const Label> face);

// Convexity test: a cell is convex when no vertex of the cell lies in front of the plane of any
// of its faces (outward normal), by more than `relTol` times the cell's bounding-box diagonal.
// Non-planar faces are tested per fan triangle, so a warped face that dents the cell counts.
bool isCellConvex(const PolyMesh& mesh, const CellFaces& cellFaces, Label cell,
                  double relTol = 1e-6);

BoundingBox boundingBox(std::span<const Vec3> points);

} // namespace tsfsl
