#include "tsfsl/mesh/MeshQuality.hpp"

#include "tsfsl/math/HugePages.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>
#include <utility>

namespace tsfsl {

namespace {

using std::size_t;

// OpenFOAM's double-precision constants (doubleScalar.H, mathematicalConstants.H).
constexpr double kVSmall = 1e-300;
constexpr double kRootVSmall = 1e-150;
constexpr double kSmall = 1e-15;
constexpr double kGreat = 1e15;
constexpr double kVGreat = 1e300;
constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// unitConversion.H, in its operation order.
double radToDeg(double rad) {
    return rad * 180.0 / kPi;
}
double degToRad(double deg) {
    return deg * kPi / 180.0;
}
double clampUnit(double x) {
    return std::min(1.0, std::max(-1.0, x));
}
Vec3 cmptMag(const Vec3& v) {
    return {std::abs(v.x), std::abs(v.y), std::abs(v.z)};
}
double sign(double s) {
    return s >= 0 ? 1.0 : -1.0; // OpenFOAM's sign(0) is 1
}

const Vec3& at(std::span<const Vec3> points, Label v) {
    return points[static_cast<size_t>(v)];
}

// Visits the faces of cell c in the order of OpenFOAM's cells(): owned faces, then neighbour
// faces, each in increasing face order (primitiveMesh::calcCells). Sums over a cell's faces in
// that order round as checkMesh's do.
template <typename Visit>
void forCellFacesFoamOrder(const PolyMesh& mesh, const CellFaces& cellFaces, Label c,
                           Visit&& visit) {
    const std::span<const Label> faces = cellFaces.of(c);
    for (const Label f : faces)
        if (mesh.owner[static_cast<size_t>(f)] == c) visit(f, true);
    for (const Label f : faces)
        if (mesh.owner[static_cast<size_t>(f)] != c) visit(f, false);
}

// Up to `maxIds` ids of the set entries, ascending, and their number.
template <typename IsSet> void collect(QualityCheck& check, size_t n, IsSet isSet, size_t maxIds) {
    check.count = 0;
    check.firstIds.clear();
    for (size_t i = 0; i < n; ++i)
        if (isSet(i)) {
            if (check.firstIds.size() < maxIds)
                check.firstIds.push_back(static_cast<std::int64_t>(i));
            ++check.count;
        }
}

QualityCheck makeCheck(const char* name, const char* entity, std::string description) {
    QualityCheck c;
    c.name = name;
    c.entity = entity;
    c.description = std::move(description);
    return c;
}

// SymmTensor in OpenFOAM's component order (xx xy xz yy yz zz).
struct SymmTensor {
    double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
};

// det(SymmTensor), as OpenFOAM's SymmTensorI.H writes it.
double det(const SymmTensor& t) {
    return t.xx * t.yy * t.zz + t.xy * t.yz * t.xz + t.xz * t.xy * t.yz - t.xx * t.yz * t.yz -
           t.xy * t.xy * t.zz - t.xz * t.yy * t.xz;
}

double circumRadius(const Vec3& pa, const Vec3& pb, const Vec3& pc, const Vec3& pd) {
    const Vec3 a = pb - pa, b = pc - pa, c = pd - pa;
    const double lambda = dot(c, c) - dot(a, c);
    const double mu = dot(b, b) - dot(a, b);
    const Vec3 ba = cross(b, a), ca = cross(c, a);
    const Vec3 num = lambda * ba - mu * ca;
    const double denom = dot(c, ba);
    if (std::abs(denom) < kRootVSmall) return kGreat; // degenerate tetrahedron
    return norm(0.5 * (a + num / denom));
}

// polyMeshTetDecomposition::findSharedBasePoint (nei != nullptr) and findBasePoint: the first
// face vertex from which every decomposition tet has quality above tol, or -1.
int findBasePoint(std::span<const Vec3> points, std::span<const Label> f, const Vec3& ownCc,
                  const Vec3* neiCc, double tol) {
    const size_t n = f.size();
    for (size_t base = 0; base < n; ++base) {
        double thisBaseMin = kVGreat;
        const Vec3& basePt = at(points, f[base]);
        for (size_t tetPt = 1; tetPt + 1 < n; ++tetPt) {
            const size_t facePt = (tetPt + base) % n;
            const size_t otherPt = facePt + 1 == n ? 0 : facePt + 1;
            const Vec3& pA = at(points, f[facePt]);
            const Vec3& pB = at(points, f[otherPt]);
            double q = tetQuality(ownCc, basePt, pA, pB);
            if (neiCc) q = std::min(q, tetQuality(*neiCc, basePt, pB, pA));
            thisBaseMin = std::min(thisBaseMin, q);
        }
        if (thisBaseMin > tol) return static_cast<int>(base);
    }
    return -1;
}

// polyMeshTetDecomposition::checkFaceTets for one face: its number of errors (0 to 3).
std::uint8_t faceTetErrors(std::span<const Vec3> points, std::span<const Label> f, const Vec3& fc,
                           const Vec3& ownCc, const Vec3* neiCc) {
    constexpr double tol = quality::kMinTetQuality;
    const size_t n = f.size();
    std::uint8_t errors = 0;
    for (size_t i = 0; i < n; ++i)
        if (tetQuality(at(points, f[i]), at(points, f[i + 1 == n ? 0 : i + 1]), fc, ownCc) > -tol) {
            ++errors;
            break;
        }
    if (neiCc) {
        for (size_t i = 0; i < n; ++i)
            if (tetQuality(at(points, f[i]), at(points, f[i + 1 == n ? 0 : i + 1]), fc, *neiCc) <
                tol) {
                ++errors;
                break;
            }
    }
    if (findBasePoint(points, f, ownCc, neiCc, tol) == -1) ++errors;
    return errors;
}

// checkMesh's checkUpperTriangular: flags faces out of upper-triangular order.
std::vector<std::uint8_t> faceOrderFlags(const PolyMesh& mesh, const CellFaces& cellFaces) {
    const auto nFaces = static_cast<size_t>(mesh.nFaces());
    const auto nInternal = static_cast<size_t>(mesh.nInternalFaces);
    std::vector<std::uint8_t> bad(nFaces, 0);
    for (size_t f = 0; f < nInternal; ++f)
        if (mesh.owner[f] >= mesh.neighbour[f]) bad[f] = 1;
    // Per cell: its faces to higher-numbered cells, stably sorted by that cell, must have
    // increasing face labels (faces between the same two cells are allowed in any order).
    tbb::enumerable_thread_specific<std::vector<std::pair<Label, Label>>> buffers;
    std::vector<std::uint8_t> late(nFaces, 0);
    tbb::parallel_for(tbb::blocked_range<Label>(0, mesh.nCells, 1024), [&](const auto& r) {
        auto& nbr = buffers.local();
        for (Label c = r.begin(); c != r.end(); ++c) {
            nbr.clear();
            forCellFacesFoamOrder(mesh, cellFaces, c, [&](Label f, bool) {
                if (static_cast<size_t>(f) >= nInternal) return;
                Label other = mesh.neighbour[static_cast<size_t>(f)];
                if (other == c) other = mesh.owner[static_cast<size_t>(f)];
                if (c < other) nbr.emplace_back(other, f);
            });
            std::stable_sort(nbr.begin(), nbr.end(),
                             [](const auto& a, const auto& b) { return a.first < b.first; });
            for (size_t i = 1; i < nbr.size(); ++i)
                if (nbr[i].first != nbr[i - 1].first && nbr[i].second < nbr[i - 1].second)
                    late[static_cast<size_t>(nbr[i].second)] = 1; // one writer: its lower cell
        }
    });
    for (size_t f = 0; f < nFaces; ++f)
        bad[f] |= late[f];
    return bad;
}

// polyMesh::checkEdgeAlignment: edges (first vertex < second, as faces run them) with a component
// in an empty direction that are not purely in empty directions.
std::int64_t misalignedEdges(const PolyMesh& mesh, const std::array<bool, 3>& valid) {
    tbb::enumerable_thread_specific<std::vector<std::uint64_t>> found;
    tbb::parallel_for(tbb::blocked_range<Label>(0, mesh.nFaces(), 4096), [&](const auto& r) {
        auto& out = found.local();
        for (Label f = r.begin(); f != r.end(); ++f) {
            const std::span<const Label> fv = mesh.face(f);
            for (size_t k = 0; k < fv.size(); ++k) {
                const Label p0 = fv[k], p1 = fv[k + 1 == fv.size() ? 0 : k + 1];
                if (!(p0 < p1)) continue;
                Vec3 d = at(mesh.points, p1) - at(mesh.points, p0);
                const double magD = norm(d);
                if (!(magD > kRootVSmall)) continue;
                d /= magD;
                int nEmpty = 0, nNonEmpty = 0;
                for (int i = 0; i < 3; ++i)
                    if (std::abs(d[i]) > 1e-6)
                        (valid[static_cast<size_t>(i)] ? nNonEmpty : nEmpty)++;
                if ((nEmpty == 1 && nNonEmpty > 0) || nEmpty > 1)
                    out.push_back((std::uint64_t{static_cast<std::uint32_t>(p0)} << 32) |
                                  static_cast<std::uint32_t>(p1));
            }
        }
    });
    std::vector<std::uint64_t> edges;
    for (const auto& v : found)
        edges.insert(edges.end(), v.begin(), v.end());
    std::sort(edges.begin(), edges.end());
    return std::unique(edges.begin(), edges.end()) - edges.begin();
}

// checkMesh's skewness (primitiveMeshTools::faceSkewness) for a face whose centre is `cpf` from
// the owner's and whose centre line is `d`: the skewness vector, from where that line meets the
// face plane to the face centre, normalised by the distance from the face centre to the face's
// edge along it (at least `fdFloor` |d|).
double skewnessAlong(std::span<const Vec3> points, std::span<const Label> face,
                     const FaceGeometry& geom, const Vec3& cpf, const Vec3& d, double fdFloor) {
    const Vec3 sv = cpf - (dot(geom.area, cpf) / (dot(geom.area, d) + kRootVSmall)) * d;
    const Vec3 svHat = sv / (norm(sv) + kRootVSmall);
    double fd = fdFloor * norm(d) + kRootVSmall;
    for (const Label v : face)
        fd = std::max(fd, std::abs(dot(svHat, at(points, v) - geom.centre)));
    return norm(sv) / fd;
}

} // namespace

double faceOrthogonality(const Vec3& ownerCentre, const Vec3& neighbourCentre, const Vec3& area) {
    const Vec3 d = neighbourCentre - ownerCentre;
    return dot(d, area) / (norm(d) * norm(area) + kRootVSmall);
}

double faceSkewness(std::span<const Vec3> points, std::span<const Label> face,
                    const FaceGeometry& geom, const Vec3& ownerCentre,
                    const Vec3& neighbourCentre) {
    const Vec3 cpf = geom.centre - ownerCentre;
    const Vec3 d = neighbourCentre - ownerCentre;
    return skewnessAlong(points, face, geom, cpf, d, 0.2);
}

double boundaryFaceSkewness(std::span<const Vec3> points, std::span<const Label> face,
                            const FaceGeometry& geom, const Vec3& ownerCentre) {
    // As if a mirror cell were on the other side: only the tangential offset counts.
    const Vec3 cpf = geom.centre - ownerCentre;
    Vec3 normal = geom.area;
    normal /= norm(normal) + kRootVSmall;
    const Vec3 d = normal * dot(normal, cpf);
    return skewnessAlong(points, face, geom, cpf, d, 0.4);
}

double tetQuality(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    const double vol = (1.0 / 6.0) * dot(cross(b - a, c - a), d - a);
    const double r = std::min(circumRadius(a, b, c, d), kGreat);
    return vol / (8.0 / (9.0 * std::sqrt(3.0)) * (r * r * r) + kRootVSmall);
}

std::int64_t countRegions(const PolyMesh& mesh) {
    // Union-find over the internal faces (regionSplit without blocked faces).
    std::vector<Label> parent(static_cast<size_t>(mesh.nCells));
    std::iota(parent.begin(), parent.end(), 0);
    const auto find = [&](Label x) {
        while (parent[static_cast<size_t>(x)] != x) {
            Label& p = parent[static_cast<size_t>(x)];
            p = parent[static_cast<size_t>(p)]; // path halving
            x = p;
        }
        return x;
    };
    std::int64_t regions = mesh.nCells;
    for (Label f = 0; f < mesh.nInternalFaces; ++f) {
        Label a = find(mesh.owner[static_cast<size_t>(f)]);
        Label b = find(mesh.neighbour[static_cast<size_t>(f)]);
        if (a == b) continue;
        if (a > b) std::swap(a, b);
        parent[static_cast<size_t>(b)] = a;
        --regions;
    }
    return regions;
}

void meshDirections(const PolyMesh& mesh, std::span<const FaceGeometry> faceGeom,
                    MeshQualityFigures& figures) {
    // polyMesh::calcDirections: empty patches knock out the directions their faces face
    // (solution and geometric), wedge patches those of their centre normals (geometric only).
    int nEmpty = 0, nWedge = 0;
    Vec3 emptyDir, wedgeDir;
    for (const Patch& p : mesh.patches) {
        if (p.size <= 0) continue;
        const auto faces =
            faceGeom.subspan(static_cast<size_t>(p.start), static_cast<size_t>(p.size));
        if (p.type == "empty") {
            ++nEmpty;
            Vec3 sum;
            for (const FaceGeometry& g : faces)
                sum += cmptMag(g.area);
            emptyDir += sum;
        } else if (p.type == "wedge") {
            ++nWedge;
            // wedgePolyPatch::calcGeometry: the patch normal is the average face normal, its
            // centre normal the nearest coordinate direction's share of it.
            Vec3 n;
            for (const FaceGeometry& g : faces)
                n += g.area / (norm(g.area) + kVSmall);
            n /= static_cast<double>(faces.size());
            Vec3 centre{sign(n.x) * (std::max(std::abs(n.x), 0.5) - 0.5),
                        sign(n.y) * (std::max(std::abs(n.y), 0.5) - 0.5),
                        sign(n.z) * (std::max(std::abs(n.z), 0.5) - 0.5)};
            centre /= norm(centre);
            wedgeDir += cmptMag(centre);
        }
    }
    figures.solutionDirections = {true, true, true};
    if (nEmpty) {
        emptyDir /= norm(emptyDir);
        for (int i = 0; i < 3; ++i)
            figures.solutionDirections[static_cast<size_t>(i)] = !(emptyDir[i] > 1e-6);
    }
    figures.geometricDirections = figures.solutionDirections;
    if (nWedge) {
        wedgeDir /= norm(wedgeDir);
        for (int i = 0; i < 3; ++i)
            figures.geometricDirections[static_cast<size_t>(i)] = !(wedgeDir[i] > 1e-6);
    }
    figures.nSolutionDirections = static_cast<int>(
        std::count(figures.solutionDirections.begin(), figures.solutionDirections.end(), true));
    figures.nGeometricDirections = static_cast<int>(
        std::count(figures.geometricDirections.begin(), figures.geometricDirections.end(), true));
}

std::string MeshQualityReport::verdict() const {
    const int n = failedChecks();
    return n == 0 ? std::string("Mesh OK.") : "Failed " + std::to_string(n) + " mesh checks.";
}

MeshQualityReport computeMeshQuality(const PolyMesh& mesh, const MeshGeometry& geometry,
                                     const MeshCheckReport& checks,
                                     const MeshQualityOptions& options) {
    const auto t0 = std::chrono::steady_clock::now();
    using quality::kAspectThreshold;
    using quality::kClosedThreshold;
    using quality::kSkewThreshold;
    const size_t maxIds = options.maxReportedIds;
    const bool all = options.allGeometry;

    MeshQualityReport report;
    std::vector<QualityCheck>& list = report.checks;
    const auto add = [&](const char* name, const char* entity, std::string description) -> size_t {
        list.push_back(makeCheck(name, entity, std::move(description)));
        return list.size() - 1;
    };
    const size_t iCellFaces = add("cellFaceAddressing", "cell", "cells with fewer than 4 faces");
    const size_t iPoints = add("pointUsage", "point", "points no face uses");
    const size_t iOrder = add("faceOrder", "face",
                              "faces out of upper-triangular order (owner >= neighbour, or not "
                              "in increasing order of the neighbour cell)");
    const size_t iVertices =
        add("faceVertices", "face", "faces with a vertex label out of range or repeated");
    const size_t iRegions =
        add("regions", "", "more than one region (cells not connected through faces)");
    const size_t iEdges = add("edgeAlignment", "edge",
                              "edges not aligned with or normal to the non-empty directions (2D)");
    const size_t iBoundary = add("boundaryOpenness", "",
                                 "boundary not closed (|sum of area vectors| / sum |area| > 1e-6)");
    const size_t iClosed =
        add("cellClosedness", "cell", "open cells (openness > 1e-6) or aspect ratio > 1000");
    const size_t iAreas = add("faceAreas", "face", "faces with zero area (< 1e-300)");
    const size_t iVolumes =
        add("cellVolumes", "cell", "cells with zero or negative volume (< 1e-300)");
    const size_t iOrtho = add("nonOrthogonality", "face",
                              "faces at 90 degrees or more (failed), above 70 degrees (warning)");
    const size_t iPyramids =
        add("facePyramids", "face", "incorrectly oriented faces (face pyramid volume sign)");
    const size_t iSkew = add("skewness", "face", "faces with skewness > 4");
    const size_t iTets = add(
        "faceTets", "face", "faces with low-quality or negative decomposition tets (-allGeometry)");
    const size_t iFlat = add("faceFlatness", "face", "warped faces (flatness < 0.8; a warning)");
    const size_t iDet =
        add("cellDeterminant", "cell", "cells with determinant < 0.001 (-allGeometry)");
    const size_t iConcave =
        add("concaveCells", "cell", "concave cells, using face planes (-allGeometry)");
    const size_t iWeights =
        add("faceWeights", "face", "faces with interpolation weight < 0.05 (-allGeometry)");
    const size_t iVolRatio =
        add("volumeRatio", "face", "faces with neighbour volume ratio < 0.01 (-allGeometry)");

    const auto setFromFinding = [&](size_t i, std::initializer_list<const char*> names) {
        QualityCheck& q = list[i];
        for (const char* name : names)
            if (const CheckFinding* f = checks.find(name)) {
                if (f->skipped) continue;
                if (q.firstIds.empty()) q.firstIds = f->firstIds;
                q.count += f->count;
            }
        q.status = q.count > 0 ? QualityStatus::Failed : QualityStatus::Ok;
    };
    setFromFinding(iCellFaces, {"fewFaceCells"});
    setFromFinding(iPoints, {"unusedPoints"});
    setFromFinding(iVertices, {"indexRange", "repeatedVertices"});

    if (checks.fatal() || geometry.cells.size() != static_cast<size_t>(mesh.nCells) ||
        geometry.faces.size() != static_cast<size_t>(mesh.nFaces())) {
        // Geometry cannot be trusted: every other check is skipped; a mesh without any
        // vertex is a zero-area face to checkMesh.
        for (size_t i = 0; i < list.size(); ++i)
            if (i != iCellFaces && i != iPoints && i != iVertices)
                list[i].status = QualityStatus::Skipped;
        if (const CheckFinding* f = checks.find("smallFaces"); f && f->count > 0) {
            list[iAreas].status = QualityStatus::Failed;
            list[iAreas].count = f->count;
            list[iAreas].firstIds = f->firstIds;
        }
        report.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return report;
    }
    report.computed = true;
    MeshQualityFigures& fig = report.figures;

    const std::span<const Vec3> points(mesh.points);
    const std::vector<FaceGeometry>& faceGeom = geometry.faces;
    const std::vector<CellGeometry>& cellGeom = geometry.cells;
    const CellFaces& cellFaces = geometry.cellFaces;
    const auto nFaces = static_cast<size_t>(mesh.nFaces());
    const auto nCells = static_cast<size_t>(mesh.nCells);
    const auto nInternal = static_cast<size_t>(mesh.nInternalFaces);
    const auto centre = [&](Label c) -> const Vec3& {
        return cellGeom[static_cast<size_t>(c)].centre;
    };

    // --- topology -------------------------------------------------------------------------
    {
        const std::vector<std::uint8_t> bad = faceOrderFlags(mesh, cellFaces);
        QualityCheck& q = list[iOrder];
        collect(
            q, nFaces, [&](size_t f) { return bad[f] != 0; }, maxIds);
        q.status = q.count == 0
                       ? QualityStatus::Ok
                       : (options.countFaceOrder ? QualityStatus::Failed : QualityStatus::Warning);
    }
    fig.regions = countRegions(mesh);
    list[iRegions].count = fig.regions > 1 ? fig.regions : 0;
    list[iRegions].status = fig.regions > 1 ? QualityStatus::Warning : QualityStatus::Ok;

    // --- directions, edge alignment, boundary openness ---------------------------------------
    meshDirections(mesh, faceGeom, fig);
    if (fig.nGeometricDirections < 3 && fig.geometricDirections == fig.solutionDirections) {
        list[iEdges].count = misalignedEdges(mesh, fig.geometricDirections);
        list[iEdges].status = list[iEdges].count > 0 ? QualityStatus::Failed : QualityStatus::Ok;
    } else if (fig.nGeometricDirections < 3) {
        list[iEdges].status = QualityStatus::Skipped; // wedges: checkMesh's checkWedges, not run
    }
    {
        Vec3 sum;
        double sumMag = 0;
        for (size_t f = nInternal; f < nFaces; ++f) {
            sum += faceGeom[f].area;
            sumMag += norm(faceGeom[f].area);
        }
        fig.boundaryOpenness = sum / (sumMag + kVSmall);
        const Vec3 m = cmptMag(fig.boundaryOpenness);
        const bool open = std::max({m.x, m.y, m.z}) > kClosedThreshold;
        list[iBoundary].status = open ? QualityStatus::Failed : QualityStatus::Ok;
        list[iBoundary].count = open ? 1 : 0;
    }

    // --- per face: orthogonality, skewness, flatness (and -allGeometry's tets, weights) --------
    std::vector<double> ortho = hugeVector<double>(nInternal), skew = hugeVector<double>(nFaces),
                        flatness = hugeVector<double>(nFaces);
    std::vector<double> weight(all ? nInternal : 0), volRatio(all ? nInternal : 0);
    std::vector<std::uint8_t> tetErrors(all ? nFaces : 0);
    tbb::parallel_for(tbb::blocked_range<Label>(0, mesh.nFaces(), 2048), [&](const auto& r) {
        for (Label f = r.begin(); f != r.end(); ++f) {
            prefetchFacePoints(mesh, f + kPrefetchDistance, r.end());
            const auto i = static_cast<size_t>(f);
            const std::span<const Label> fv = mesh.face(f);
            const FaceGeometry& g = faceGeom[i];
            const Vec3& own = centre(mesh.owner[i]);
            if (i < nInternal) {
                const Vec3& nei = centre(mesh.neighbour[i]);
                ortho[i] = faceOrthogonality(own, nei, g.area);
                skew[i] = faceSkewness(points, fv, g, own, nei);
                if (all) {
                    tetErrors[i] = faceTetErrors(points, fv, g.centre, own, &nei);
                    const double dOwn = std::abs(dot(g.area, g.centre - own));
                    const double dNei = std::abs(dot(g.area, nei - g.centre));
                    weight[i] = std::min(dNei, dOwn) / (dNei + dOwn + kVSmall);
                    const double vOwn = cellGeom[static_cast<size_t>(mesh.owner[i])].volume;
                    const double vNei = cellGeom[static_cast<size_t>(mesh.neighbour[i])].volume;
                    volRatio[i] = std::min(vOwn, vNei) / (std::max(vOwn, vNei) + kVSmall);
                }
            } else {
                skew[i] = boundaryFaceSkewness(points, fv, g, own);
                if (all) tetErrors[i] = faceTetErrors(points, fv, g.centre, own, nullptr);
            }
            flatness[i] = faceFlatness(points, fv, g);
        }
    });

    {
        // Face areas: min and max of |area|, zero-area faces.
        fig.minFaceArea = kGreat, fig.maxFaceArea = -kGreat;
        for (size_t f = 0; f < nFaces; ++f) {
            const double a = norm(faceGeom[f].area);
            if (a < fig.minFaceArea)
                fig.minFaceArea = a, fig.minFaceAreaFace = static_cast<std::int64_t>(f);
            fig.maxFaceArea = std::max(fig.maxFaceArea, a);
        }
        if (nFaces == 0) fig.minFaceArea = fig.maxFaceArea = kNaN;
        QualityCheck& q = list[iAreas];
        collect(
            q, nFaces, [&](size_t f) { return norm(faceGeom[f].area) < kVSmall; }, maxIds);
        q.status = fig.minFaceArea < kVSmall ? QualityStatus::Failed : QualityStatus::Ok;
    }
    {
        // Non-orthogonality: statistics over internal faces in face order; 90 degrees or more
        // fails, above 70 degrees is severe.
        const double severe = std::cos(degToRad(quality::kNonOrthThreshold));
        double minDDotS = kGreat, sumDDotS = 0;
        for (size_t f = 0; f < nInternal; ++f) {
            if (ortho[f] < minDDotS)
                minDDotS = ortho[f], fig.maxNonOrthogonalityFace = static_cast<std::int64_t>(f);
            sumDDotS += ortho[f];
        }
        if (nInternal > 0) {
            fig.maxNonOrthogonality = radToDeg(std::acos(clampUnit(minDDotS)));
            fig.averageNonOrthogonality =
                radToDeg(std::acos(clampUnit(sumDDotS / static_cast<double>(nInternal))));
        } else {
            fig.maxNonOrthogonality = fig.averageNonOrthogonality = kNaN;
        }
        QualityCheck& q = list[iOrtho];
        std::int64_t nSevere = 0;
        for (size_t f = 0; f < nInternal; ++f)
            nSevere += ortho[f] < severe && ortho[f] > kSmall;
        fig.severelyNonOrthogonalFaces = nSevere;
        collect(
            q, nInternal, [&](size_t f) { return ortho[f] < severe && !(ortho[f] > kSmall); },
            maxIds);
        fig.nonOrthogonalityErrors = q.count;
        if (q.count > 0) {
            q.status = QualityStatus::Failed;
        } else if (nSevere > 0) {
            q.status = QualityStatus::Warning;
            collect(
                q, nInternal, [&](size_t f) { return ortho[f] < severe; }, maxIds);
        }
    }
    setFromFinding(iPyramids, {"facePyramids"});
    {
        // Skewness over every face (boundary faces by the boundary formula).
        fig.maxSkewness = nFaces ? -kVGreat : 0;
        for (size_t f = 0; f < nFaces; ++f)
            if (skew[f] > fig.maxSkewness)
                fig.maxSkewness = skew[f], fig.maxSkewnessFace = static_cast<std::int64_t>(f);
        QualityCheck& q = list[iSkew];
        collect(
            q, nFaces, [&](size_t f) { return skew[f] > kSkewThreshold; }, maxIds);
        q.status = q.count > 0 ? QualityStatus::Failed : QualityStatus::Ok;
    }
    {
        // Flatness: statistics over faces with more than 3 vertices and an area.
        double minFlat = kGreat, sumFlat = 0;
        std::int64_t nSummed = 0;
        const auto counted = [&](size_t f) {
            return mesh.faceSize(static_cast<Label>(f)) > 3 && norm(faceGeom[f].area) > kVSmall;
        };
        for (size_t f = 0; f < nFaces; ++f)
            if (counted(f)) {
                sumFlat += flatness[f];
                ++nSummed;
                minFlat = std::min(minFlat, flatness[f]);
            }
        fig.minFlatness = nSummed ? minFlat : kNaN;
        fig.averageFlatness = nSummed ? sumFlat / static_cast<double>(nSummed) : kNaN;
        QualityCheck& q = list[iFlat];
        collect(
            q, nFaces, [&](size_t f) { return counted(f) && flatness[f] < quality::kWarnFlatness; },
            maxIds);
        q.status = q.count > 0 ? QualityStatus::Warning : QualityStatus::Ok;
    }

    // --- per cell: closedness, aspect ratio, determinant ---------------------------------------
    std::vector<double> openness = hugeVector<double>(nCells), aspect = hugeVector<double>(nCells),
                        determinant = hugeVector<double>(nCells);
    {
        const std::array<bool, 3>& dims = fig.geometricDirections;
        const int nDims = fig.nGeometricDirections;
        int twoD = -1;
        for (int i = 0; i < 3; ++i)
            if (!dims[static_cast<size_t>(i)]) twoD = i;
        tbb::parallel_for(tbb::blocked_range<Label>(0, mesh.nCells, 1024), [&](const auto& r) {
            for (Label c = r.begin(); c != r.end(); ++c) {
                const auto ci = static_cast<size_t>(c);
                // primitiveMeshTools::cellClosedness
                Vec3 sumClosed, sumMagClosed;
                forCellFacesFoamOrder(mesh, cellFaces, c, [&](Label f, bool owned) {
                    const Vec3& a = faceGeom[static_cast<size_t>(f)].area;
                    if (owned)
                        sumClosed += a;
                    else
                        sumClosed -= a;
                    sumMagClosed += cmptMag(a);
                });
                double maxOpen = 0;
                for (int k = 0; k < 3; ++k)
                    maxOpen =
                        std::max(maxOpen, std::abs(sumClosed[k]) / (sumMagClosed[k] + kRootVSmall));
                openness[ci] = maxOpen;
                double minCmpt = kVGreat, maxCmpt = -kVGreat;
                for (int k = 0; k < 3; ++k)
                    if (dims[static_cast<size_t>(k)]) {
                        minCmpt = std::min(minCmpt, sumMagClosed[k]);
                        maxCmpt = std::max(maxCmpt, sumMagClosed[k]);
                    }
                double ar = maxCmpt / (minCmpt + kRootVSmall);
                if (nDims == 3) {
                    const double v = std::max(kRootVSmall, cellGeom[ci].volume);
                    ar = std::max(ar, 1.0 / 6.0 *
                                          (sumMagClosed.x + sumMagClosed.y + sumMagClosed.z) /
                                          std::pow(v, 2.0 / 3.0));
                }
                aspect[ci] = ar;

                // primitiveMeshTools::cellDeterminant over the internal faces
                if (nDims == 1) {
                    determinant[ci] = 1.0;
                    continue;
                }
                double avgArea = 0;
                int nInt = 0;
                forCellFacesFoamOrder(mesh, cellFaces, c, [&](Label f, bool) {
                    if (static_cast<size_t>(f) >= nInternal) return;
                    avgArea += norm(faceGeom[static_cast<size_t>(f)].area);
                    ++nInt;
                });
                if (nInt == 0 || avgArea < kRootVSmall) {
                    determinant[ci] = 0;
                    continue;
                }
                avgArea /= nInt;
                SymmTensor t;
                forCellFacesFoamOrder(mesh, cellFaces, c, [&](Label f, bool) {
                    if (static_cast<size_t>(f) >= nInternal) return;
                    const Vec3 v = faceGeom[static_cast<size_t>(f)].area / avgArea;
                    t.xx += v.x * v.x, t.xy += v.x * v.y, t.xz += v.x * v.z;
                    t.yy += v.y * v.y, t.yz += v.y * v.z, t.zz += v.z * v.z;
                });
                if (nDims == 2) (twoD == 0 ? t.xx : twoD == 1 ? t.yy : t.zz) = 1;
                determinant[ci] = std::abs(det(t)) / 8.0;
            }
        });
    }
    {
        fig.maxCellOpenness = nCells ? *std::max_element(openness.begin(), openness.end()) : 0;
        fig.maxAspectRatio = 0;
        for (size_t c = 0; c < nCells; ++c)
            if (c == 0 || aspect[c] > fig.maxAspectRatio)
                fig.maxAspectRatio = aspect[c],
                fig.maxAspectRatioCell = static_cast<std::int64_t>(c);
        QualityCheck& q = list[iClosed];
        collect(
            q, nCells, [&](size_t c) { return openness[c] > kClosedThreshold; }, maxIds);
        fig.openCells = q.count;
        QualityCheck high = q;
        collect(
            high, nCells, [&](size_t c) { return aspect[c] > kAspectThreshold; }, maxIds);
        fig.highAspectRatioCells = high.count;
        if (fig.openCells == 0) q = std::move(high); // checkMesh reports open cells first
        q.status = q.count > 0 ? QualityStatus::Failed : QualityStatus::Ok;
    }
    {
        fig.minVolume = kGreat, fig.maxVolume = -kGreat, fig.totalVolume = 0;
        for (size_t c = 0; c < nCells; ++c) {
            const double v = cellGeom[c].volume;
            if (v < fig.minVolume)
                fig.minVolume = v, fig.minVolumeCell = static_cast<std::int64_t>(c);
            fig.maxVolume = std::max(fig.maxVolume, v);
            fig.totalVolume += v;
        }
        if (nCells == 0) fig.minVolume = fig.maxVolume = kNaN;
        QualityCheck& q = list[iVolumes];
        collect(
            q, nCells, [&](size_t c) { return cellGeom[c].volume < kVSmall; }, maxIds);
        q.status = fig.minVolume < kVSmall ? QualityStatus::Failed : QualityStatus::Ok;
    }
    {
        double minDet = kVGreat, sumDet = 0;
        for (size_t c = 0; c < nCells; ++c) {
            if (determinant[c] < minDet)
                minDet = determinant[c], fig.minDeterminantCell = static_cast<std::int64_t>(c);
            sumDet += determinant[c];
        }
        fig.minDeterminant = nCells ? minDet : kNaN;
        fig.averageDeterminant = nCells ? sumDet / static_cast<double>(nCells) : kNaN;
        QualityCheck& q = list[iDet];
        collect(
            q, nCells, [&](size_t c) { return determinant[c] < quality::kWarnDeterminant; },
            maxIds);
        q.status = q.count == 0 ? QualityStatus::Ok
                                : (all ? QualityStatus::Failed : QualityStatus::Warning);
    }

    // --- -allGeometry ------------------------------------------------------------------------
    fig.minFaceWeight = fig.averageFaceWeight = kNaN;
    fig.minVolumeRatio = fig.averageVolumeRatio = kNaN;
    if (!all) {
        for (const size_t i : {iTets, iConcave, iWeights, iVolRatio})
            list[i].status = QualityStatus::Skipped;
    } else {
        {
            QualityCheck& q = list[iTets];
            collect(
                q, nFaces, [&](size_t f) { return tetErrors[f] != 0; }, maxIds);
            q.count = 0;
            for (const std::uint8_t e : tetErrors)
                q.count += e; // checkMesh counts errors, up to three per face
            q.status = q.count > 0 ? QualityStatus::Failed : QualityStatus::Ok;
        }
        setFromFinding(iConcave, {"concaveCells"});
        const auto minAverage = [&](const std::vector<double>& v, double threshold, QualityCheck& q,
                                    double& minOut, double& avgOut) {
            double mn = kGreat, sum = 0;
            for (const double x : v) {
                mn = std::min(mn, x);
                sum += x;
            }
            if (!v.empty()) minOut = mn, avgOut = sum / static_cast<double>(v.size());
            collect(
                q, v.size(), [&](size_t f) { return v[f] < threshold; }, maxIds);
            q.status = q.count > 0 ? QualityStatus::Failed : QualityStatus::Ok;
        };
        minAverage(weight, quality::kMinFaceWeight, list[iWeights], fig.minFaceWeight,
                   fig.averageFaceWeight);
        minAverage(volRatio, quality::kMinVolumeRatio, list[iVolRatio], fig.minVolumeRatio,
                   fig.averageVolumeRatio);
    }
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return report;
}

} // namespace tsfsl
