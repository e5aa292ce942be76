// How each face is split into triangles for ray-face intersection (paper §3.3, §4.3.2).
//
//  * triangles are taken as they are;
//  * quads are split at intersection time into (v0,v1,v2) and (v0,v2,v3); a quad for which that
//    diagonal lies outside the face (one of the two triangles flips against the face's area vector,
//    a non-convex "dart" quad) is stored starting at v1 instead, so the split uses the other
//    diagonal;
//  * faces with more than 4 vertices become a fan of triangles (c, v_i, v_(i+1)) about the centroid
//    c of their vertices (the vertex mean, as OpenFOAM's face centre estimate), with the squared
//    radius of the sphere about c that holds all vertices;
//  * a face with more than 4 vertices that is not star-shaped about c (a fan triangle whose area
//    vector points against the face's area vector) is triangulated without new vertices by a
//    constrained Delaunay triangulation of the polygon projected onto the plane normal to its area
//    vector (CGAL). A face whose projection self-intersects keeps its fan and is counted as
//    unresolved.
//
// Every split covers the face: the triangles' area vectors sum to the face's area vector (a
// triangulation of the boundary loop without interior vertices has the loop's vector area). That
// holds for BadQuad and Unresolved faces too; what is wrong with those is that triangles flip
// (overlap), not the sum.
//
// Classification rules in detail (A = the face's area vector, OpenFOAM's, as faceGeometry defines
// it; computed here relative to the face's first vertex, equal to faceGeometry's up to round-off):
//  * a triangle "flips" when its area vector . A < 0: a zero-area triangle (or a zero A) is not a
//    flip, nor is a NaN;
//  * faces with fewer than 3 vertices (a broken mesh) are Fan: a degenerate fan of zero area;
//  * Triangulated: the constrained triangulation must use exactly the face's n vertices (a repeated
//    point or a constraint intersection rejects it), give n - 2 triangles, use every polygon edge
//    once in the face's direction and every diagonal once each way. Every triangle is then
//    counter-clockwise in the projection (exact predicates), and its 3D area vector has the same
//    component along A as its projection has: however non-planar the face, a triangle can point
//    against A only if its projection is flipped, so no separate 3D check is made (a sliver whose
//    projected area is at round-off level may show a 3D dot of either sign). A warped face whose
//    projection self-intersects is Unresolved.
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace tsfsl {

enum class FaceSplit : std::uint8_t {
    Triangle = 0,
    Quad = 1,         // diagonal v0-v2
    QuadRotated = 2,  // diagonal v1-v3: stored as v1 v2 v3 v0
    Fan = 3,          // fan about the vertex centroid
    Triangulated = 4, // not star-shaped: explicit triangles (FaceTriangulation::triangles)
    Unresolved = 5,   // not star-shaped, and its projection self-intersects, touches itself or
                      // repeats a point: fan kept
    BadQuad = 6,      // quad with both diagonals outside (bow-tie): kept as v0-v2
};
inline constexpr std::size_t kFaceSplitCount = 7;
// The names of FaceSplit values, in enum order (for reports).
inline constexpr std::array<std::string_view, kFaceSplitCount> kFaceSplitNames = {
    "triangles", "quads", "quadsRotated", "fans", "triangulated", "unresolved", "badQuads"};
[[nodiscard]] constexpr std::string_view faceSplitName(FaceSplit s) {
    return kFaceSplitNames[static_cast<std::size_t>(s)];
}

struct FaceFan {
    Vec3 centroid;      // vertex mean
    double radius2 = 0; // max squared distance of a vertex from the centroid
};

// Centroid and bounding-sphere radius of one face (valid vertex indices). The centroid is the
// vertex mean taken relative to the first vertex (full precision for meshes far from the origin);
// radius2 is measured from the centroid as returned (rounded), so the sphere holds every vertex.
// The classification's fan check uses the same centroid. An empty face: all zero.
FaceFan faceFan(std::span<const Vec3> points, std::span<const Label> face);

struct FaceTriangulation {
    std::vector<FaceSplit> split; // per face
    // Explicit triangles of the Triangulated faces, in increasing face order: face
    // triangulatedFaces[i] has triangles [triangleOffsets[i], triangleOffsets[i+1]) of `triangles`,
    // each given as 3 global point ids, oriented like the face (right-hand normal along its area).
    std::vector<Label> triangulatedFaces;
    std::vector<Offset> triangleOffsets{0};
    std::vector<std::array<Label, 3>> triangles;

    // counts per FaceSplit value
    std::array<std::int64_t, kFaceSplitCount> counts{};

    // The triangles of Triangulated face f (empty for other faces); binary search in
    // triangulatedFaces.
    [[nodiscard]] std::span<const std::array<Label, 3>> trianglesOf(Label f) const;
};

// Classifies every face of the mesh (parallel over faces; the constrained triangulations, only for
// the faces that are not star-shaped, run after). Requires valid vertex indices. The result does
// not depend on the thread count.
FaceTriangulation triangulateFaces(const PolyMesh& mesh);

// The triangles of face f as `split` says (for Triangulated faces from `tri`), appended to `out`
// as global point ids, oriented like the face; fan triangles use `centroidId` for the centroid.
void appendFaceTriangles(const PolyMesh& mesh, const FaceTriangulation& tri, Label f,
                         Label centroidId, std::vector<std::array<Label, 3>>& out);

} // namespace tsfsl
