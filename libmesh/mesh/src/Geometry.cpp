#include "tsfsl/mesh/Geometry.hpp"

#include "tsfsl/math/HugePages.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_reduce.h>
#include <span>
#include <vector>

namespace tsfsl {

namespace {

// OpenFOAM's thresholds for double precision (doubleScalar.H): VSMALL guards the cell-centre
// division, ROOTVSMALL the face-area one. Using the same values keeps degenerate entities
// degenerate in the same way checkMesh sees them.
constexpr double kVSmall = 1e-300;
constexpr double kRootVSmall = 1e-150;

inline const Vec3& pointAt(std::span<const Vec3> points, Label v) {
    return points[static_cast<std::size_t>(v)];
}

} // namespace

void prefetchFacePoints(const PolyMesh& mesh, Label f, Label end) {
    if (f >= end) return;
    for (const Label v : mesh.face(f))
        __builtin_prefetch(mesh.points.data() + v);
}

FaceGeometry faceGeometry(std::span<const Vec3> points, std::span<const Label> face) {
    const std::size_t n = face.size();
    if (n == 0) return {};
    if (n == 3) {
        // Direct formula, as OpenFOAM does, to avoid the round-off of the fan decomposition.
        const Vec3& p0 = pointAt(points, face[0]);
        const Vec3& p1 = pointAt(points, face[1]);
        const Vec3& p2 = pointAt(points, face[2]);
        return {(1.0 / 3.0) * (p0 + p1 + p2), 0.5 * cross(p1 - p0, p2 - p0)};
    }

    Vec3 fCentre = pointAt(points, face[0]);
    for (std::size_t i = 1; i < n; ++i)
        fCentre += pointAt(points, face[i]);
    fCentre /= static_cast<double>(n);

    Vec3 sumN;
    double sumA = 0;
    Vec3 sumAc;
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3& p = pointAt(points, face[i]);
        const Vec3& next = pointAt(points, face[i + 1 == n ? 0 : i + 1]);
        const Vec3 c = p + next + fCentre;
        const Vec3 nrm = cross(next - p, fCentre - p);
        const double a = norm(nrm);
        sumN += nrm;
        sumA += a;
        sumAc += a * c;
    }
    if (sumA < kRootVSmall) return {fCentre, Vec3{}};
    // Same operation order as OpenFOAM ((1/3)*sumAc first, then /sumA): bit-identical centres.
    return {((1.0 / 3.0) * sumAc) / sumA, 0.5 * sumN};
}

std::vector<FaceGeometry> computeFaceGeometry(const PolyMesh& mesh) {
    std::vector<FaceGeometry> geom;
    reserveHugePages(geom, static_cast<std::size_t>(mesh.nFaces()));
    geom.resize(static_cast<std::size_t>(mesh.nFaces()));
    const std::span<const Vec3> points(mesh.points);
    tbb::parallel_for(
        tbb::blocked_range<Label>(0, mesh.nFaces(), 4096), [&](const tbb::blocked_range<Label>& r) {
            for (Label f = r.begin(); f != r.end(); ++f) {
                prefetchFacePoints(mesh, f + kPrefetchDistance, r.end());
                geom[static_cast<std::size_t>(f)] = faceGeometry(points, mesh.face(f));
            }
        });
    return geom;
}

CellGeometry cellGeometry(const PolyMesh& mesh, const CellFaces& cellFaces,
                          std::span<const FaceGeometry> faceGeom, Label cell) {
    const std::span<const Label> faces = cellFaces.of(cell);
    if (faces.empty()) return {};
    const auto owns = [&](Label f) { return mesh.owner[static_cast<std::size_t>(f)] == cell; };

    // Owned faces first, then neighbour faces, each in increasing face order: the order in
    // which OpenFOAM's two loops (over owner, then over neighbour) accumulate, so the sums round
    // identically (and do not depend on the thread count).
    Vec3 cEst;
    int nCellFaces = 0;
    for (int pass = 0; pass < 2; ++pass)
        for (const Label f : faces)
            if (owns(f) == (pass == 0)) {
                cEst += faceGeom[static_cast<std::size_t>(f)].centre;
                ++nCellFaces;
            }
    cEst /= static_cast<double>(nCellFaces);

    Vec3 sumVc;
    double sumV = 0;
    for (int pass = 0; pass < 2; ++pass)
        for (const Label f : faces) {
            const bool owned = owns(f);
            if (owned != (pass == 0)) continue;
            const FaceGeometry& fg = faceGeom[static_cast<std::size_t>(f)];
            const double pyr3Vol =
                owned ? dot(fg.area, fg.centre - cEst) : dot(fg.area, cEst - fg.centre);
            const Vec3 pc = (3.0 / 4.0) * fg.centre + (1.0 / 4.0) * cEst;
            sumVc += pyr3Vol * pc;
            sumV += pyr3Vol;
        }
    return {std::abs(sumV) > kVSmall ? sumVc / sumV : cEst, sumV * (1.0 / 3.0)};
}

std::vector<CellGeometry> computeCellGeometry(const PolyMesh& mesh, const CellFaces& cellFaces,
                                              std::span<const FaceGeometry> faceGeom) {
    std::vector<CellGeometry> geom;
    reserveHugePages(geom, static_cast<std::size_t>(mesh.nCells));
    geom.resize(static_cast<std::size_t>(mesh.nCells));
    tbb::parallel_for(
        tbb::blocked_range<Label>(0, mesh.nCells, 1024), [&](const tbb::blocked_range<Label>& r) {
            for (Label c = r.begin(); c != r.end(); ++c)
                geom[static_cast<std::size_t>(c)] = cellGeometry(mesh, cellFaces, faceGeom, c);
        });
    return geom;
}

double faceFlatness(std::span<const Vec3> points, std::span<const Label> face) {
    if (face.size() <= 3) return 1.0;
    return faceFlatness(points, face, faceGeometry(points, face));
}

double faceFlatness(std::span<const Vec3> points, std::span<const Label> face,
                    const FaceGeometry& geom) {
    // primitiveMeshTools::faceFlatness: triangles are flat by definition; the fan is taken about
    // the (area-weighted) face centre, not the vertex mean.
    if (face.size() <= 3) return 1.0;
    const double magArea = norm(geom.area);
    if (magArea <= kRootVSmall) return 1.0;
    double sumA = 0;
    const std::size_t n = face.size();
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3& p = pointAt(points, face[i]);
        const Vec3& next = pointAt(points, face[i + 1 == n ? 0 : i + 1]);
        sumA += norm(0.5 * cross(next - p, geom.centre - p));
    }
    return magArea / (sumA + kRootVSmall);
}

double faceNonPlanarity(std::span<const Vec3> points, std::span<const Label> face) {
    if (face.size() <= 3) return 0.0;
    const FaceGeometry fg = faceGeometry(points, face);
    const double magArea = norm(fg.area);
    if (magArea <= kRootVSmall) return 0.0;
    const Vec3 nHat = fg.area / magArea;
    double maxDist = 0;
    for (const Label v : face)
        maxDist = std::max(maxDist, std::abs(dot(pointAt(points, v) - fg.centre, nHat)));
    return maxDist / std::sqrt(magArea);
}

namespace {

template <typename T> void insertionSort(T* a, std::size_t n) {
    for (std::size_t i = 1; i < n; ++i) {
        const T x = a[i];
        std::size_t j = i;
        for (; j > 0 && x < a[j - 1]; --j)
            a[j] = a[j - 1];
        a[j] = x;
    }
}

// isCellConvex with the face centres either given or computed on the fly.
bool cellConvex(const PolyMesh& mesh, const CellFaces& cellFaces,
                std::span<const FaceGeometry> faceGeom, Label cell, double relTol) {
    const std::span<const Vec3> points(mesh.points);
    const std::span<const Label> faces = cellFaces.of(cell);

    // The cell's distinct vertices: a fixed buffer covers every common cell type, so the check
    // allocates only for unusually large polyhedra.
    constexpr std::size_t kInline = 64;
    std::array<Label, kInline> inlineVerts; // written before read
    std::vector<Label> heapVerts;
    std::size_t nRefs = 0;
    for (const Label f : faces)
        nRefs += static_cast<std::size_t>(mesh.faceSize(f));
    Label* verts = inlineVerts.data();
    if (nRefs > kInline) {
        heapVerts.resize(nRefs);
        verts = heapVerts.data();
    }
    std::size_t nVerts = 0;
    for (const Label f : faces)
        for (const Label v : mesh.face(f))
            verts[nVerts++] = v;
    if (nVerts <= kInline)
        insertionSort(verts, nVerts);
    else
        std::sort(verts, verts + nVerts);
    nVerts = static_cast<std::size_t>(std::unique(verts, verts + nVerts) - verts);
    if (nVerts == 0) return true;

    BoundingBox box;
    for (std::size_t i = 0; i < nVerts; ++i)
        box.add(pointAt(points, verts[i]));
    const double diag = box.diagonal();
    const double tol = relTol * diag;
    // Fan triangles this small have a normal dominated by round-off: they decide nothing.
    const double minNormal = 1e-14 * diag * diag;

    // Unnormalised test, dot(v - base, n) > tol |n|, to spend one sqrt per triangle, not per
    // vertex.
    const auto inFront = [&](const Vec3& base, const Vec3& normal) {
        const double mag = norm(normal);
        if (mag <= minNormal || mag <= kVSmall) return false;
        const double limit = tol * mag;
        for (std::size_t i = 0; i < nVerts; ++i)
            if (dot(pointAt(points, verts[i]) - base, normal) > limit) return true;
        return false;
    };

    for (const Label f : faces) {
        const std::span<const Label> fv = mesh.face(f);
        const double sign = mesh.owner[static_cast<std::size_t>(f)] == cell ? 1.0 : -1.0;
        const std::size_t n = fv.size();
        if (n < 3) continue;
        if (n == 3) {
            const Vec3& p0 = pointAt(points, fv[0]);
            const Vec3 normal =
                sign * cross(pointAt(points, fv[1]) - p0, pointAt(points, fv[2]) - p0);
            if (inFront(p0, normal)) return false;
            continue;
        }
        const Vec3 centre = faceGeom.empty() ? faceGeometry(points, fv).centre
                                             : faceGeom[static_cast<std::size_t>(f)].centre;
        for (std::size_t i = 0; i < n; ++i) {
            const Vec3& p = pointAt(points, fv[i]);
            const Vec3& next = pointAt(points, fv[i + 1 == n ? 0 : i + 1]);
            if (inFront(centre, sign * cross(p - centre, next - centre))) return false;
        }
    }
    return true;
}

} // namespace

bool isCellConvex(const PolyMesh& mesh, const CellFaces& cellFaces, Label cell, double relTol) {
    return cellConvex(mesh, cellFaces, {}, cell, relTol);
}

bool isCellConvex(const PolyMesh& mesh, const CellFaces& cellFaces,
                  std::span<const FaceGeometry> faceGeom, Label cell, double relTol) {
    return cellConvex(mesh, cellFaces, faceGeom, cell, relTol);
}

MeshGeometry computeMeshGeometry(const PolyMesh& mesh) {
    MeshGeometry g;
    g.cellFaces = buildCellFaces(mesh);
    g.faces = computeFaceGeometry(mesh);
    g.cells = computeCellGeometry(mesh, g.cellFaces, g.faces);
    return g;
}

BoundingBox boundingBox(std::span<const Vec3> points) {
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, points.size(), 1 << 14), BoundingBox{},
        [&](const tbb::blocked_range<std::size_t>& r, BoundingBox box) {
            for (std::size_t i = r.begin(); i != r.end(); ++i)
                box.add(points[i]);
            return box;
        },
        [](BoundingBox a, const BoundingBox& b) {
            if (!b.empty()) a.add(b.lo), a.add(b.hi);
            return a;
        });
}

} // namespace tsfsl
