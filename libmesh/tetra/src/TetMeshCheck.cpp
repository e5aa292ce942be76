#include "tsfsl/tetra/TetMeshCheck.hpp"

#include "tsfsl/mesh/Geometry.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>
#include <algorithm>
#include <cmath>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

namespace tsfsl {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

Kernel::Point_3 point(const Vec3& p) {
    return {p.x, p.y, p.z};
}

// A triangle as its sorted point ids, with which way round it was seen: +1 for an even
// permutation of the sorted order, -1 for an odd one.
struct Key {
    std::array<Label, 3> ids;
    int parity;
};
Key keyOf(std::array<Label, 3> t) {
    int parity = 1;
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2 - i; ++j)
            if (t[std::size_t(j)] > t[std::size_t(j) + 1])
                std::swap(t[std::size_t(j)], t[std::size_t(j) + 1]), parity = -parity;
    return {t, parity};
}
// One sighting of a triangle: by a tet (its outward face, with the parity keyOf gives it) or as a
// boundary face's triangle (outward from the mesh). Sorted by ids, the sightings of a triangle
// lie together (a sort, not a hash table: 16 bytes a sighting, in parallel).
struct Sighting {
    std::array<Label, 3> ids;
    std::int16_t parity;
    std::int16_t boundary; // 1: a boundary face's triangle
};
bool operator<(const Sighting& a, const Sighting& b) {
    return a.ids < b.ids || (a.ids == b.ids && a.boundary < b.boundary);
}

double tetVolume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    return dot(b - a, cross(c - a, d - a)) / 6;
}

} // namespace

double TetMeshCheck::volumeError() const {
    return enclosedVolume != 0 ? std::fabs(tetVolume - enclosedVolume) / std::fabs(enclosedVolume)
                               : std::fabs(tetVolume);
}

double TetMeshCheck::overlapError() const {
    return enclosedVolume != 0 ? (absoluteTetVolume - enclosedVolume) / std::fabs(enclosedVolume)
                               : absoluteTetVolume;
}

bool TetMeshCheck::exact(double volumeTolerance) const {
    return negativeTets == 0 && flatTets == 0 && nonConformingTriangles == 0 &&
           missingBoundaryTriangles == 0 && extraBoundaryTriangles == 0 &&
           volumeError() <= volumeTolerance;
}

TetMeshCheck checkTetMesh(const PolyMesh& mesh, const FaceTriangulation& triangulation,
                          const TetMesh& tets, std::span<const Label> fanCentroid) {
    TetMeshCheck out;
    const auto at = [&](Label v) -> const Vec3& {
        return tets.points[static_cast<std::size_t>(v)];
    };
    // The boundary faces' triangles, outward (a boundary face's area vector points out of its
    // owner, out of the mesh), and the volume they enclose, measured from a point near the mesh.
    std::vector<std::array<Label, 3>> boundary;
    for (Label f = mesh.nInternalFaces; f < mesh.nFaces(); ++f)
        appendFaceTriangles(mesh, triangulation, f, fanCentroid[static_cast<std::size_t>(f)],
                            boundary);
    const Vec3 ref = tets.points.empty() ? Vec3{} : tets.points.front();
    for (const auto& t : boundary)
        out.enclosedVolume += tetVolume(ref, at(t[0]), at(t[1]), at(t[2]));

    // Per tet (in parallel): its orientation, its volume, its four outward faces.
    const std::size_t nTets = tets.size();
    std::vector<Sighting> seen(4 * nTets + boundary.size());
    struct Sums {
        double volume = 0, absolute = 0;
        std::int64_t negative = 0, flat = 0;
    };
    tbb::enumerable_thread_specific<std::vector<Label>> bad;
    const Sums sums = tbb::parallel_deterministic_reduce(
        tbb::blocked_range<std::size_t>(0, nTets, 4096), Sums{},
        [&](const tbb::blocked_range<std::size_t>& r, Sums s) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                const std::array<Label, 4>& t = tets.tets[i];
                const CGAL::Orientation o = CGAL::orientation(point(at(t[0])), point(at(t[1])),
                                                              point(at(t[2])), point(at(t[3])));
                if (o != CGAL::POSITIVE) {
                    (o == CGAL::NEGATIVE ? s.negative : s.flat) += 1;
                    bad.local().push_back(tets.tetCell[i]);
                }
                const double v = tetVolume(at(t[0]), at(t[1]), at(t[2]), at(t[3]));
                s.volume += v;
                s.absolute += std::fabs(v);
                // The faces, each oriented so that its right-hand normal points out of the tet.
                const std::array<std::array<Label, 3>, 4> faces{{{t[0], t[2], t[1]},
                                                                 {t[0], t[1], t[3]},
                                                                 {t[1], t[2], t[3]},
                                                                 {t[0], t[3], t[2]}}};
                for (std::size_t k = 0; k < 4; ++k) {
                    const Key key = keyOf(faces[k]);
                    seen[4 * i + k] = {key.ids, std::int16_t(key.parity), 0};
                }
            }
            return s;
        },
        [](Sums a, const Sums& b) {
            a.volume += b.volume, a.absolute += b.absolute;
            a.negative += b.negative, a.flat += b.flat;
            return a;
        });
    out.tetVolume = sums.volume;
    out.absoluteTetVolume = sums.absolute;
    out.negativeTets = sums.negative;
    out.flatTets = sums.flat;
    for (const auto& b : bad)
        out.badCells.insert(out.badCells.end(), b.begin(), b.end());
    std::sort(out.badCells.begin(), out.badCells.end());
    out.badCells.erase(std::unique(out.badCells.begin(), out.badCells.end()), out.badCells.end());
    for (std::size_t i = 0; i < boundary.size(); ++i) {
        const Key key = keyOf(boundary[i]);
        seen[4 * nTets + i] = {key.ids, std::int16_t(key.parity), 1};
    }
    tbb::parallel_sort(seen.begin(), seen.end());

    // Each triangle: a boundary one once, from the inside (the tet's outward face is the
    // boundary's outward triangle); an inside one in two tets, one on each side.
    for (std::size_t i = 0; i < seen.size();) {
        std::size_t j = i;
        int count = 0, orientation = 0, boundaryParity = 0, boundaryCount = 0;
        for (; j < seen.size() && seen[j].ids == seen[i].ids; ++j) {
            if (seen[j].boundary) {
                ++boundaryCount, boundaryParity = seen[j].parity;
            } else {
                ++count, orientation += seen[j].parity;
            }
        }
        if (boundaryCount > 0) {
            if (count == 0)
                out.missingBoundaryTriangles += boundaryCount;
            else if (boundaryCount != 1 || count != 1 || orientation != boundaryParity)
                ++out.nonConformingTriangles;
        } else if (count == 1) {
            ++out.extraBoundaryTriangles;
        } else if (count != 2 || orientation != 0) {
            ++out.nonConformingTriangles;
        }
        i = j;
    }
    return out;
}

std::vector<Label> cellsWithBadTets(const TetMesh& tets) {
    const auto at = [&](Label v) { return point(tets.points[static_cast<std::size_t>(v)]); };
    tbb::enumerable_thread_specific<std::vector<Label>> found;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tets.size(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          std::vector<Label>& f = found.local();
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                              const auto& t = tets.tets[i];
                              if (CGAL::orientation(at(t[0]), at(t[1]), at(t[2]), at(t[3])) !=
                                  CGAL::POSITIVE)
                                  f.push_back(tets.tetCell[i]);
                          }
                      });
    std::vector<Label> cells;
    for (const auto& f : found)
        cells.insert(cells.end(), f.begin(), f.end());
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    return cells;
}

bool cellBoundaryIntersectsItself(const PolyMesh& mesh, const FaceTriangulation& triangulation,
                                  std::span<const Label> fanCentroid, const TetMesh& tets,
                                  const CellFaces& cellFaces, Label cell) {
    std::vector<std::array<Label, 3>> triangles;
    for (const Label f : cellFaces.of(cell))
        appendFaceTriangles(mesh, triangulation, f, fanCentroid[std::size_t(f)], triangles);
    const auto tri = [&](const std::array<Label, 3>& t) {
        return Kernel::Triangle_3(point(tets.points[std::size_t(t[0])]),
                                  point(tets.points[std::size_t(t[1])]),
                                  point(tets.points[std::size_t(t[2])]));
    };
    for (std::size_t i = 0; i < triangles.size(); ++i)
        for (std::size_t j = i + 1; j < triangles.size(); ++j) {
            const auto& a = triangles[i];
            const auto& b = triangles[j];
            const bool share = std::any_of(a.begin(), a.end(), [&](Label v) {
                return std::find(b.begin(), b.end(), v) != b.end();
            });
            if (!share && CGAL::do_intersect(tri(a), tri(b))) return true;
        }
    return false;
}

} // namespace tsfsl
