#include "tsfsl/tetra/MinimalTetrahedralization.hpp"

#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/tetra/TetMeshCheck.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <algorithm>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <utility>

namespace tsfsl {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Tet = std::array<Label, 4>;

bool positive(const std::vector<Vec3>& points, const Tet& t) {
    const auto at = [&](Label v) {
        const Vec3& p = points[std::size_t(v)];
        return Kernel::Point_3(p.x, p.y, p.z);
    };
    return CGAL::orientation(at(t[0]), at(t[1]), at(t[2]), at(t[3])) == CGAL::POSITIVE;
}

// The fan of `face` from vertex `from` (its position in the face): triangles (v_from, v_i, v_i+1),
// if each faces the way the face does (its area vector . the face's > 0; relative to v_from).
bool vertexFan(const std::vector<Vec3>& points, std::span<const Label> face, std::size_t from,
               std::vector<std::array<Label, 3>>& out) {
    const std::size_t n = face.size();
    const Vec3 p0 = points[std::size_t(face[from])];
    const auto rel = [&](std::size_t i) { return points[std::size_t(face[(from + i) % n])] - p0; };
    Vec3 area{};
    for (std::size_t i = 1; i + 1 < n; ++i)
        area = area + cross(rel(i), rel(i + 1));
    for (std::size_t i = 1; i + 1 < n; ++i)
        if (!(dot(cross(rel(i), rel(i + 1)), area) > 0)) return false;
    for (std::size_t i = 1; i + 1 < n; ++i)
        out.push_back({face[from], face[(from + i) % n], face[(from + i + 1) % n]});
    return true;
}

// A hex whose face diagonals meet in four points: those four (the inner tet's), else empty.
// `faceTriangles` holds the cell's 6 faces' 2 triangles each, out of the cell.
std::vector<Label> hexDiagonalClass(std::span<const std::array<Label, 3>> faceTriangles) {
    std::vector<Label> ends;
    for (std::size_t f = 0; f + 1 < faceTriangles.size(); f += 2) {
        // the diagonal: the two ids both triangles of the face share
        const auto& a = faceTriangles[f];
        const auto& b = faceTriangles[f + 1];
        for (const Label v : a)
            if (std::find(b.begin(), b.end(), v) != b.end()) ends.push_back(v);
    }
    std::sort(ends.begin(), ends.end());
    ends.erase(std::unique(ends.begin(), ends.end()), ends.end());
    return ends.size() == 4 ? ends : std::vector<Label>{};
}

// The 5 tets of a hex whose diagonals meet in `inner`, oriented by construction from the
// outward triangles (a swap to fix a sign would hide an overlap): at each other vertex u, its
// triangle (u, q, r) and its third neighbour w give the corner tet (u, r, q, w), positive when u
// lies outside the plane (q, r, w) the inner tet has on the other side; the inner tet (z, q, r, w)
// of the first corner, z its fourth inner point. Empty when the triangles do not fit that pattern.
void fiveTets(std::span<const std::array<Label, 3>> triangles, const std::vector<Label>& inner,
              std::vector<Tet>& tets) {
    const auto isInner = [&](Label v) { return std::binary_search(inner.begin(), inner.end(), v); };
    std::vector<Label> corners;
    for (const auto& t : triangles)
        for (const Label v : t)
            if (!isInner(v) && std::find(corners.begin(), corners.end(), v) == corners.end())
                corners.push_back(v);
    if (corners.size() != 4) return;
    for (const Label u : corners) {
        std::array<Label, 3> first{};
        std::vector<Label> around;
        for (const auto& t : triangles)
            for (std::size_t k = 0; k < 3; ++k) {
                if (t[k] != u) continue;
                if (around.empty()) first = {u, t[(k + 1) % 3], t[(k + 2) % 3]};
                for (std::size_t j = 1; j < 3; ++j)
                    if (std::find(around.begin(), around.end(), t[(k + j) % 3]) == around.end())
                        around.push_back(t[(k + j) % 3]);
            }
        if (around.size() != 3) {
            tets.clear();
            return;
        }
        const Label q = first[1], r = first[2];
        Label w = -1;
        for (const Label v : around)
            if (v != q && v != r) w = v;
        if (w < 0 || !isInner(q) || !isInner(r) || !isInner(w)) {
            tets.clear();
            return;
        }
        tets.push_back({u, r, q, w});
        if (tets.size() == 1) {
            Label z = -1;
            for (const Label v : inner)
                if (v != q && v != r && v != w) z = v;
            tets.push_back({z, q, r, w});
        }
    }
}

} // namespace

FaceTriangulation minimalFaceTriangulation(const PolyMesh& mesh, const FaceTriangulation& tsfsl,
                                           std::span<const Label> keepTsfsl) {
    FaceTriangulation out;
    out.split = tsfsl.split;
    const Label nFaces = mesh.nFaces();
    // the lowest-id fans of polygons, per face (parallel), gathered in face order after
    std::vector<std::vector<std::array<Label, 3>>> fans(static_cast<std::size_t>(nFaces));
    tbb::parallel_for(
        tbb::blocked_range<Label>(0, nFaces, 1024), [&](const tbb::blocked_range<Label>& r) {
            for (Label f = r.begin(); f != r.end(); ++f) {
                if (std::binary_search(keepTsfsl.begin(), keepTsfsl.end(), f)) continue;
                const auto face = mesh.face(f);
                const std::size_t low =
                    std::size_t(std::min_element(face.begin(), face.end()) - face.begin());
                FaceSplit& s = out.split[std::size_t(f)];
                if (face.size() == 4 && (s == FaceSplit::Quad || s == FaceSplit::QuadRotated)) {
                    const FaceSplit wanted =
                        low % 2 == 0 ? FaceSplit::Quad : FaceSplit::QuadRotated;
                    std::vector<std::array<Label, 3>> t;
                    if (wanted != s && vertexFan(mesh.points, face, low, t)) s = wanted;
                } else if (face.size() > 4 && s != FaceSplit::Unresolved) {
                    if (vertexFan(mesh.points, face, low, fans[std::size_t(f)]))
                        s = FaceSplit::Triangulated;
                }
            }
        });
    for (Label f = 0; f < nFaces; ++f) {
        const FaceSplit s = out.split[std::size_t(f)];
        ++out.counts[std::size_t(s)];
        if (s != FaceSplit::Triangulated) continue;
        const auto& t = fans[std::size_t(f)].empty()
                            ? tsfsl.trianglesOf(f)
                            : std::span<const std::array<Label, 3>>(fans[std::size_t(f)]);
        out.triangulatedFaces.push_back(f);
        out.triangles.insert(out.triangles.end(), t.begin(), t.end());
        out.triangleOffsets.push_back(static_cast<Offset>(out.triangles.size()));
    }
    return out;
}

MinimalTets minimalTetrahedralization(const PolyMesh& mesh,
                                      const FaceTriangulation& triangulation) {
    MinimalTets out;
    TetMesh& tm = out.tets;
    tm.nSourcePoints = mesh.nPoints();
    tm.points = mesh.points;
    const std::vector<Label> fanIds = fanCentroidIds(mesh, triangulation);
    for (Label f = 0; f < mesh.nFaces(); ++f)
        if (fanIds[std::size_t(f)] >= 0)
            tm.addPoint(faceFan(mesh.points, mesh.face(f)).centroid,
                        {AddedPointKind::FaceCentroid, f});
    const CellFaces cellFaces = buildCellFaces(mesh);

    // per cell, in parallel: its cone from v0 (or the 5 tets of a hex), or nothing if a tet of it
    // is not positive
    const std::size_t nCells = std::size_t(mesh.nCells);
    std::vector<std::vector<Tet>> cellTets(nCells);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nCells, 256),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          std::vector<std::array<Label, 3>> triangles, faceTriangles;
                          for (std::size_t c = r.begin(); c != r.end(); ++c) {
                              triangles.clear();
                              bool allQuads = true;
                              for (const Label f : cellFaces.of(Label(c))) {
                                  faceTriangles.clear();
                                  appendFaceTriangles(mesh, triangulation, f,
                                                      fanIds[std::size_t(f)], faceTriangles);
                                  allQuads = allQuads && faceTriangles.size() == 2 &&
                                             mesh.face(f).size() == 4;
                                  const bool owned = mesh.owner[std::size_t(f)] == Label(c);
                                  for (std::array<Label, 3> t : faceTriangles) {
                                      if (!owned) std::swap(t[1], t[2]); // out of the cell
                                      triangles.push_back(t);
                                  }
                              }
                              std::vector<Tet>& tets = cellTets[c];
                              const auto keepIfPositive = [&] {
                                  for (const Tet& t : tets)
                                      if (!positive(tm.points, t)) {
                                          tets.clear();
                                          return;
                                      }
                              };
                              if (allQuads && triangles.size() == 12) {
                                  const std::vector<Label> inner = hexDiagonalClass(triangles);
                                  if (!inner.empty()) fiveTets(triangles, inner, tets);
                                  keepIfPositive();
                              }
                              if (tets.empty()) {
                                  Label v0 = triangles.empty() ? 0 : triangles[0][0];
                                  for (const auto& t : triangles)
                                      v0 = std::min({v0, t[0], t[1], t[2]});
                                  for (const auto& t : triangles)
                                      if (t[0] != v0 && t[1] != v0 && t[2] != v0)
                                          tets.push_back({t[0], t[2], t[1], v0});
                                  keepIfPositive();
                              }
                          }
                      });

    // the cells left without tets: coned from their centre
    std::vector<Label> centred;
    for (std::size_t c = 0; c < nCells; ++c)
        if (cellTets[c].empty()) centred.push_back(Label(c));
    if (!centred.empty()) {
        const MeshGeometry geometry = computeMeshGeometry(mesh);
        std::vector<std::array<Label, 3>> faceTriangles;
        for (const Label c : centred) {
            const Label centre =
                tm.addPoint(geometry.cells[std::size_t(c)].centre, {AddedPointKind::CellCentre, c});
            bool good = true;
            for (const Label f : cellFaces.of(c)) {
                faceTriangles.clear();
                appendFaceTriangles(mesh, triangulation, f, fanIds[std::size_t(f)], faceTriangles);
                const bool owned = mesh.owner[std::size_t(f)] == c;
                for (std::array<Label, 3> t : faceTriangles) {
                    if (owned) std::swap(t[1], t[2]);
                    const Tet tet{t[0], t[1], t[2], centre};
                    good = good && positive(tm.points, tet);
                    cellTets[std::size_t(c)].push_back(tet);
                }
            }
            if (!good) out.badCells.push_back(c);
        }
    }
    out.centredCells = std::move(centred);
    std::size_t total = 0;
    for (const auto& t : cellTets)
        total += t.size();
    tm.tets.reserve(total);
    tm.tetCell.reserve(total);
    for (std::size_t c = 0; c < nCells; ++c)
        for (const Tet& t : cellTets[c]) {
            tm.tets.push_back(t);
            tm.tetCell.push_back(Label(c));
        }
    return out;
}

} // namespace tsfsl
