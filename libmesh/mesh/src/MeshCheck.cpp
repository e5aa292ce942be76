#include "tsfsl/mesh/MeshCheck.hpp"

#include "tsfsl/math/HugePages.hpp"
#include "tsfsl/mesh/Geometry.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <span>
#include <unordered_map>
#include <utility>

namespace tsfsl {

namespace {

using std::size_t;

// Report order and texts. The names are a stable interface (docs/stats-json.md).
enum Check : size_t {
    kIndexRange,
    kSmallFaces,
    kRepeatedVertices,
    kDuplicateFaces,
    kUnusedPoints,
    kFewFaceCells,
    kOpenCells,
    kInconsistentOrientation,
    kNegativeVolumes,
    kFacePyramids,
    kWarpedFaces,
    kConcaveCells,
    kCheckCount
};

struct CheckSpec {
    const char* name;
    const char* description;
    const char* entity;
    CheckSeverity severity;
};

constexpr std::array<CheckSpec, kCheckCount> kSpecs{{
    {"indexRange",
     "faces with a vertex, owner or neighbour label out of range, owner == neighbour, or a "
     "boundary face among the internal ones (or an internal face among the boundary ones)",
     "face", CheckSeverity::Fatal},
    {"smallFaces", "faces with fewer than 3 vertices", "face", CheckSeverity::Fatal},
    {"repeatedVertices", "faces naming a vertex more than once", "face", CheckSeverity::Warning},
    {"duplicateFaces", "faces with the same vertex set as an earlier face", "face",
     CheckSeverity::Warning},
    {"unusedPoints", "points no face uses", "point", CheckSeverity::Warning},
    {"fewFaceCells", "cells with fewer than 4 faces", "cell", CheckSeverity::Fatal},
    {"openCells", "open cells (sum of outward area vectors != 0)", "cell", CheckSeverity::Warning},
    {"inconsistentOrientation",
     "faces with an edge that another face of the same cell runs in the same direction "
     "(inconsistently oriented cell surface)",
     "face", CheckSeverity::Warning},
    {"negativeVolumes", "cells with zero or negative volume", "cell", CheckSeverity::Warning},
    {"facePyramids",
     "incorrectly oriented faces (the pyramid from the face to its owner or neighbour centre "
     "has the wrong sign)",
     "face", CheckSeverity::Warning},
    {"warpedFaces", "warped faces (flatness < 0.8)", "face", CheckSeverity::Warning},
    {"concaveCells", "concave cells (a cell vertex in front of one of its face planes)", "cell",
     CheckSeverity::Warning},
}};

constexpr double kWarpedFlatness = 0.8;
// checkMesh's tolerances: SMALL for face pyramid volumes, planarCosAngle for concave cells.
constexpr double kPyramidVolumeTol = 1e-15;
constexpr double kPlanarCosAngle = 1e-6;

// Runs `run` and adds its wall time to `finding.seconds`.
template <typename Run> void timed(CheckFinding& finding, Run&& run) {
    const auto t0 = std::chrono::steady_clock::now();
    run();
    finding.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Counts the set flags and records the first ids (ascending, since the scan is in id order).
template <typename IsSet> void finish(CheckFinding& finding, size_t n, IsSet isSet, size_t maxIds) {
    for (size_t i = 0; i < n; ++i)
        if (isSet(i)) {
            if (finding.firstIds.size() < maxIds)
                finding.firstIds.push_back(static_cast<std::int64_t>(i));
            ++finding.count;
        }
}

void finish(CheckFinding& finding, const std::vector<std::uint8_t>& flags, size_t maxIds) {
    finish(
        finding, flags.size(), [&](size_t i) { return flags[i] != 0; }, maxIds);
}

// A short list kept on the stack for ordinary faces and cells; larger ones spill to
// the heap (rare: only big polygons or polyhedra).
template <typename T, size_t N> class SmallBuffer {
public:
    explicit SmallBuffer(size_t n) : size_(n) {
        if (n > N) heap_.resize(n);
    }
    T* data() { return size_ > N ? heap_.data() : inline_.data(); }

private:
    size_t size_;
    std::array<T, N> inline_; // left uninitialised: callers write before they read
    std::vector<T> heap_;
};

// Sorted, duplicate-free copy of a face's vertices: `out` must hold face.size() labels.
size_t sortedUnique(std::span<const Label> face, Label* out) {
    std::copy(face.begin(), face.end(), out);
    std::sort(out, out + face.size());
    return static_cast<size_t>(std::unique(out, out + face.size()) - out);
}

constexpr std::uint64_t mix64(std::uint64_t x) {
    // splitmix64 finaliser: cheap and well distributed.
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

// What the index pass learned about one face, for the checks that follow it.
enum FaceState : std::uint8_t {
    kOffsetsUsable = 1, // [offsets[f], offsets[f+1]) is a valid range of faceVertices
    kLabelsValid = 2,   // ... and every vertex label in it names a point
};

struct Context {
    const PolyMesh& mesh;
    const MeshCheckOptions& options;
    size_t nFacesAll = 0;            // longest of the per-face lists (owner, neighbour, offsets)
    std::vector<std::uint8_t> state; // FaceState bits per face

    [[nodiscard]] std::span<const Label> faceAt(size_t f) const {
        const auto b = static_cast<size_t>(mesh.faceOffsets[f]);
        const auto e = static_cast<size_t>(mesh.faceOffsets[f + 1]);
        return {mesh.faceVertices.data() + b, e - b};
    }
};

void checkIndexRange(Context& ctx, CheckFinding& finding) {
    const PolyMesh& mesh = ctx.mesh;
    const size_t nOwner = mesh.owner.size(), nNei = mesh.neighbour.size();
    const size_t nOff = mesh.faceOffsets.size();
    const auto nVertRefs = static_cast<Offset>(mesh.faceVertices.size());
    const auto nPoints = static_cast<std::int64_t>(mesh.points.size());
    const std::int64_t nCells = mesh.nCells;
    // Clamped so a bad nInternalFaces still lets every face be judged (it is reported below).
    const size_t nInternal =
        mesh.nInternalFaces < 0 ? 0 : std::min(static_cast<size_t>(mesh.nInternalFaces), nOwner);

    // Mesh-level faults name no single face: each counts once and is spelled out in the text.
    std::string meshFaults;
    const auto meshFault = [&](const char* what) {
        meshFaults += meshFaults.empty() ? "; mesh-level: " : ", ";
        meshFaults += what;
        ++finding.count;
    };
    if (nNei != nOwner) meshFault("neighbour list length differs from owner list length");
    if (nOff != nOwner + 1) meshFault("faceOffsets length is not nFaces + 1");
    if (nOff > 0 && mesh.faceOffsets.front() != 0) meshFault("faceOffsets[0] is not 0");
    if (nOff > 0 && mesh.faceOffsets.back() != nVertRefs)
        meshFault("faceOffsets.back() is not the length of faceVertices");
    if (mesh.nInternalFaces < 0 || static_cast<size_t>(mesh.nInternalFaces) > nOwner)
        meshFault("nInternalFaces outside [0, nFaces]");
    if (mesh.nCells < 0) meshFault("nCells is negative");
    finding.description += meshFaults;

    ctx.state.assign(ctx.nFacesAll, 0);
    std::vector<std::uint8_t> bad(ctx.nFacesAll, 0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, ctx.nFacesAll, 4096), [&](const auto& r) {
        for (size_t f = r.begin(); f != r.end(); ++f) {
            bool ok = f < nOwner && f < nNei;
            if (f + 1 < nOff) {
                const Offset b = mesh.faceOffsets[f], e = mesh.faceOffsets[f + 1];
                if (b >= 0 && b <= e && e <= nVertRefs) {
                    std::uint8_t st = kOffsetsUsable | kLabelsValid;
                    for (const Label v : ctx.faceAt(f))
                        if (v < 0 || v >= nPoints) st = kOffsetsUsable;
                    ctx.state[f] = st;
                    ok = ok && (st & kLabelsValid);
                } else {
                    ok = false;
                }
            } else {
                ok = false;
            }
            if (f < nOwner) {
                const Label o = mesh.owner[f];
                ok = ok && o >= 0 && o < nCells;
                if (f < nNei) {
                    const Label n = mesh.neighbour[f];
                    ok = ok && (f < nInternal ? (n >= 0 && n < nCells && n != o) : n == kNoCell);
                }
            }
            bad[f] = ok ? 0 : 1;
        }
    });
    finish(finding, bad, ctx.options.maxReportedIds);
}

void checkSmallFaces(const Context& ctx, CheckFinding& finding) {
    std::vector<std::uint8_t> bad(ctx.nFacesAll, 0);
    for (size_t f = 0; f < ctx.nFacesAll; ++f)
        if ((ctx.state[f] & kOffsetsUsable) && ctx.faceAt(f).size() < 3) bad[f] = 1;
    finish(finding, bad, ctx.options.maxReportedIds);
}

void checkRepeatedVertices(const Context& ctx, CheckFinding& finding) {
    std::vector<std::uint8_t> bad(ctx.nFacesAll, 0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, ctx.nFacesAll, 4096), [&](const auto& r) {
        for (size_t f = r.begin(); f != r.end(); ++f) {
            if (!(ctx.state[f] & kOffsetsUsable)) continue;
            const std::span<const Label> fv = ctx.faceAt(f);
            if (fv.size() <= 16) {
                // Quadratic, but on a handful of labels that beats sorting a copy.
                for (size_t i = 1; i < fv.size() && !bad[f]; ++i)
                    for (size_t j = 0; j < i; ++j)
                        if (fv[i] == fv[j]) {
                            bad[f] = 1;
                            break;
                        }
            } else {
                SmallBuffer<Label, 64> buf(fv.size());
                if (sortedUnique(fv, buf.data()) != fv.size()) bad[f] = 1;
            }
        }
    });
    finish(finding, bad, ctx.options.maxReportedIds);
}

// Faces with equal vertex sets have equal order-independent hashes (a sum of mixed vertex
// labels, each distinct vertex once). One pass over the faces (sequential memory) hashes them;
// a counting sort on the hash's low bits groups them into buckets of about four; only faces with
// equal full hashes are then compared exactly. Unlike grouping by a shared vertex, nothing but
// the 8-byte hashes is read out of order.
void checkDuplicateFaces(const Context& ctx, CheckFinding& finding) {
    const size_t nF = ctx.nFacesAll;
    std::vector<std::uint64_t> hash = hugeVector<std::uint64_t>(nF);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nF, 4096), [&](const auto& r) {
        for (size_t f = r.begin(); f != r.end(); ++f) {
            if (!(ctx.state[f] & kLabelsValid)) {
                hash[f] = 0; // not compared: the index check has reported it
                continue;
            }
            const std::span<const Label> fv = ctx.faceAt(f);
            std::uint64_t sum = 0, distinct = 0;
            if (fv.size() <= 16) {
                for (size_t i = 0; i < fv.size(); ++i) {
                    bool seen = false;
                    for (size_t j = 0; j < i && !seen; ++j)
                        seen = fv[j] == fv[i];
                    if (!seen) sum += mix64(static_cast<std::uint32_t>(fv[i])), ++distinct;
                }
            } else {
                SmallBuffer<Label, 64> buf(fv.size());
                distinct = sortedUnique(fv, buf.data());
                for (size_t i = 0; i < distinct; ++i)
                    sum += mix64(static_cast<std::uint32_t>(buf.data()[i]));
            }
            const std::uint64_t h = mix64(sum ^ mix64(distinct));
            hash[f] = h == 0 ? 1 : h;
        }
    });

    // Counting sort of the faces by bucket = low bits of the hash, faces ascending per bucket.
    size_t nBuckets = 1;
    while (nBuckets * 4 < nF)
        nBuckets *= 2;
    const std::uint64_t mask = nBuckets - 1;
    std::vector<std::uint32_t> end(nBuckets + 1, 0);
    for (size_t f = 0; f < nF; ++f)
        if (hash[f] != 0) ++end[(hash[f] & mask) + 1];
    for (size_t b = 0; b < nBuckets; ++b)
        end[b + 1] += end[b];
    std::vector<std::uint32_t> bucketed = hugeVector<std::uint32_t>(end[nBuckets]);
    {
        std::vector<std::uint32_t> fill(end.begin(), end.end() - 1);
        for (size_t f = 0; f < nF; ++f)
            if (hash[f] != 0) bucketed[fill[hash[f] & mask]++] = static_cast<std::uint32_t>(f);
    }

    const auto sameSet = [&](size_t f, size_t g) {
        const std::span<const Label> a = ctx.faceAt(f), b = ctx.faceAt(g);
        SmallBuffer<Label, 64> x(a.size()), y(b.size());
        const size_t nx = sortedUnique(a, x.data()), ny = sortedUnique(b, y.data());
        return nx == ny && std::equal(x.data(), x.data() + nx, y.data());
    };
    std::vector<std::uint8_t> bad(nF, 0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nBuckets, 4096), [&](const auto& r) {
        for (size_t b = r.begin(); b != r.end(); ++b)
            for (std::uint32_t i = end[b] + 1; i < end[b + 1]; ++i)
                for (std::uint32_t j = end[b]; j < i; ++j) {
                    const size_t f = bucketed[i], g = bucketed[j];
                    if (hash[f] == hash[g] && sameSet(f, g)) {
                        bad[f] = 1; // the later face is the duplicate
                        break;
                    }
                }
    });
    finish(finding, bad, ctx.options.maxReportedIds);
}

void checkUnusedPoints(const Context& ctx, CheckFinding& finding) {
    const auto nPoints = static_cast<std::int64_t>(ctx.mesh.points.size());
    std::vector<std::uint8_t> used(static_cast<size_t>(nPoints), 0);
    for (size_t f = 0; f < ctx.nFacesAll; ++f)
        if (ctx.state[f] & kOffsetsUsable)
            for (const Label v : ctx.faceAt(f))
                if (v >= 0 && v < nPoints) used[static_cast<size_t>(v)] = 1;
    finish(
        finding, used.size(), [&](size_t p) { return used[p] == 0; }, ctx.options.maxReportedIds);
}

void checkFewFaceCells(const Context& ctx, CheckFinding& finding) {
    const PolyMesh& mesh = ctx.mesh;
    if (mesh.nCells <= 0) return;
    const auto nCells = static_cast<size_t>(mesh.nCells);
    const size_t nPairs = std::min(mesh.owner.size(), mesh.neighbour.size());
    const auto forEachCellOfFace = [&](auto&& visit) {
        for (size_t f = 0; f < nPairs; ++f) {
            const Label o = mesh.owner[f], n = mesh.neighbour[f];
            if (o >= 0 && static_cast<size_t>(o) < nCells) visit(o);
            if (n != kNoCell && n != o && n >= 0 && static_cast<size_t>(n) < nCells) visit(n);
        }
    };

    // Each face closes at most two cells, so more than half a cell per face means most cells
    // are empty: count sparsely rather than allocate for a hostile nCells.
    if (nCells <= 2 * nPairs + 1024) {
        std::vector<std::uint8_t> faces(nCells, 0);
        forEachCellOfFace([&](Label c) {
            auto& n = faces[static_cast<size_t>(c)];
            if (n < 4) ++n;
        });
        finish(
            finding, nCells, [&](size_t c) { return faces[c] < 4; }, ctx.options.maxReportedIds);
        return;
    }
    std::unordered_map<Label, int> faces;
    forEachCellOfFace([&](Label c) { ++faces[c]; });
    std::int64_t closed = 0;
    for (const auto& [c, n] : faces)
        closed += n >= 4;
    finding.count = static_cast<std::int64_t>(nCells) - closed;
    for (size_t c = 0; c < nCells && finding.firstIds.size() < ctx.options.maxReportedIds; ++c) {
        const auto it = faces.find(static_cast<Label>(c));
        if (it == faces.end() || it->second < 4)
            finding.firstIds.push_back(static_cast<std::int64_t>(c));
    }
}

// An edge of a face oriented out of the cell: the undirected key (low << 32 | high), the
// direction (+1 low -> high, -1 high -> low) and the face's position in the cell.
struct CellEdge {
    std::uint64_t key;
    std::int32_t dir;
    std::uint32_t face;
};

// A face is inconsistently oriented when, oriented out of its cell, it runs an edge in the same
// direction as another face of that cell does. The exact test sorts the cell's directed edges.
// A signed sum of edge hashes screens the cells first: it is zero when every edge is used equally
// often in both directions (a closed, consistent cell) and nonzero otherwise but with probability
// 2^-64, so only open or inconsistent cells pay for the sort.
void checkOrientation(const PolyMesh& mesh, const CellFaces& cellFaces, size_t maxIds,
                      CheckFinding& finding) {
    std::vector<std::atomic<std::uint8_t>> bad(static_cast<size_t>(mesh.nFaces()));
    const auto forEachEdge = [&](Label c, auto&& visit) {
        const std::span<const Label> faces = cellFaces.of(c);
        for (std::uint32_t i = 0; i < faces.size(); ++i) {
            const Label f = faces[i];
            const std::span<const Label> fv = mesh.face(f);
            const bool owned = mesh.owner[static_cast<size_t>(f)] == c;
            for (size_t k = 0; k < fv.size(); ++k) {
                Label a = fv[k], b = fv[k + 1 == fv.size() ? 0 : k + 1];
                if (a == b) continue; // a repeated vertex has its own finding
                if (!owned) std::swap(a, b);
                const auto lo = static_cast<std::uint32_t>(std::min(a, b));
                const auto hi = static_cast<std::uint32_t>(std::max(a, b));
                visit(CellEdge{(std::uint64_t{lo} << 32) | hi, a < b ? 1 : -1, i});
            }
        }
    };
    // The screen runs face by face (sequential memory): a face's signed sum for its stored
    // orientation, added to its owner's total and subtracted from its neighbour's (reversing a
    // face reverses every edge). Gathering per cell instead would miss the cache on every face.
    const auto nFaces = static_cast<size_t>(mesh.nFaces());
    std::vector<std::uint64_t> faceSum = hugeVector<std::uint64_t>(nFaces);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, nFaces, 4096), [&](const auto& r) {
        for (size_t f = r.begin(); f != r.end(); ++f) {
            const std::span<const Label> fv = mesh.face(static_cast<Label>(f));
            std::uint64_t sum = 0; // wraps: arithmetic modulo 2^64
            for (size_t k = 0; k < fv.size(); ++k) {
                const Label a = fv[k], b = fv[k + 1 == fv.size() ? 0 : k + 1];
                if (a == b) continue;
                const auto lo = static_cast<std::uint32_t>(std::min(a, b));
                const auto hi = static_cast<std::uint32_t>(std::max(a, b));
                const std::uint64_t h = mix64((std::uint64_t{lo} << 32) | hi);
                sum += a < b ? h : 0 - h;
            }
            faceSum[f] = sum;
        }
    });
    std::vector<std::uint64_t> cellSum(static_cast<size_t>(mesh.nCells), 0);
    for (size_t f = 0; f < nFaces; ++f) {
        cellSum[static_cast<size_t>(mesh.owner[f])] += faceSum[f];
        if (mesh.neighbour[f] != kNoCell)
            cellSum[static_cast<size_t>(mesh.neighbour[f])] -= faceSum[f];
    }

    tbb::parallel_for(tbb::blocked_range<Label>(0, mesh.nCells, 1024), [&](const auto& r) {
        std::vector<CellEdge> edges;
        for (Label c = r.begin(); c != r.end(); ++c) {
            if (cellSum[static_cast<size_t>(c)] == 0) continue;

            edges.clear();
            forEachEdge(c, [&](const CellEdge& e) { edges.push_back(e); });
            std::sort(edges.begin(), edges.end(),
                      [](const CellEdge& x, const CellEdge& y) { return x.key < y.key; });
            const std::span<const Label> faces = cellFaces.of(c);
            for (size_t i = 0; i < edges.size();) {
                size_t j = i + 1;
                int forward = edges[i].dir > 0, backward = edges[i].dir < 0;
                for (; j < edges.size() && edges[j].key == edges[i].key; ++j)
                    (edges[j].dir > 0 ? forward : backward) += 1;
                for (size_t k = i; k < j; ++k)
                    if ((edges[k].dir > 0 ? forward : backward) > 1)
                        bad[static_cast<size_t>(faces[edges[k].face])].store(
                            1, std::memory_order_relaxed);
                i = j;
            }
        }
    });
    finish(
        finding, bad.size(), [&](size_t f) { return bad[f].load(std::memory_order_relaxed) != 0; },
        maxIds);
}

void runGeometricChecks(const PolyMesh& mesh, const MeshCheckOptions& options,
                        const MeshGeometry& geometry, std::vector<CheckFinding>& findings) {
    const auto nCells = static_cast<size_t>(mesh.nCells);
    const auto nFaces = static_cast<size_t>(mesh.nFaces());
    const std::span<const Vec3> points(mesh.points);
    const CellFaces& cellFaces = geometry.cellFaces;
    const std::vector<FaceGeometry>& faceGeom = geometry.faces;
    const std::vector<CellGeometry>& cellGeom = geometry.cells;
    const size_t maxIds = options.maxReportedIds;

    timed(findings[kOpenCells], [&] {
        // One pass over each cell's faces serves both per-cell tests: gathering a cell's face
        // geometry misses the cache, testing it once gathered does not.
        //  * open: |sum of outward area vectors| > openCellTol * sum of |area| (checkMesh);
        //  * concave (checkMesh -allGeometry's face-plane test): the centre of one face lies on
        //    or in front of the plane of another, i.e. dot(d, nHat) > -planarCosAngle * |d|,
        //    evaluated without square roots as below.
        const bool concaveTest = options.allChecks;
        std::vector<std::uint8_t> open(nCells, 0), concave(nCells, 0);
        tbb::parallel_for(tbb::blocked_range<Label>(0, mesh.nCells, 1024), [&](const auto& r) {
            for (Label c = r.begin(); c != r.end(); ++c) {
                const std::span<const Label> faces = cellFaces.of(c);
                Vec3 sum;
                double sumMag = 0;
                for (const Label f : faces) {
                    const Vec3& a = faceGeom[static_cast<size_t>(f)].area;
                    sum += mesh.owner[static_cast<size_t>(f)] == c ? a : -a;
                    sumMag += norm(a);
                }
                // Negated so that a NaN (non-finite coordinates) counts as open.
                open[static_cast<size_t>(c)] = !(norm(sum) <= options.openCellTol * sumMag);
                if (!concaveTest) continue;

                bool isConcave = false;
                for (size_t i = 0; i < faces.size() && !isConcave; ++i) {
                    const FaceGeometry& fi = faceGeom[static_cast<size_t>(faces[i])];
                    const Vec3 n =
                        mesh.owner[static_cast<size_t>(faces[i])] == c ? fi.area : -fi.area;
                    const double tol2 = kPlanarCosAngle * kPlanarCosAngle * dot(n, n);
                    for (size_t j = 0; j < faces.size(); ++j) {
                        if (j == i) continue;
                        const Vec3 d = faceGeom[static_cast<size_t>(faces[j])].centre - fi.centre;
                        const double dn = dot(d, n);
                        if (dn >= 0 || dn * dn < tol2 * dot(d, d)) {
                            isConcave = true;
                            break;
                        }
                    }
                }
                concave[static_cast<size_t>(c)] = isConcave;
            }
        });
        finish(findings[kOpenCells], open, maxIds);
        if (concaveTest) finish(findings[kConcaveCells], concave, maxIds);
    });

    timed(findings[kInconsistentOrientation],
          [&] { checkOrientation(mesh, cellFaces, maxIds, findings[kInconsistentOrientation]); });

    finish(
        findings[kNegativeVolumes], nCells, [&](size_t c) { return !(cellGeom[c].volume > 0); },
        maxIds);

    timed(findings[kFacePyramids], [&] {
        // checkMesh's rule: the pyramid from the face to the owner centre must have volume
        // below +1e-15, the one to the neighbour centre above -1e-15 (absolute, as OpenFOAM's
        // SMALL), and every wrong pyramid counts, so that our count equals checkMesh's.
        std::vector<std::uint8_t> wrong(nFaces, 0); // wrong pyramids of the face: 0, 1 or 2
        tbb::parallel_for(tbb::blocked_range<size_t>(0, nFaces, 4096), [&](const auto& r) {
            for (size_t f = r.begin(); f != r.end(); ++f) {
                const FaceGeometry& fg = faceGeom[f];
                const auto pyramid = [&](Label c) {
                    return dot(fg.area, cellGeom[static_cast<size_t>(c)].centre - fg.centre) / 3;
                };
                std::uint8_t w = !(pyramid(mesh.owner[f]) <= kPyramidVolumeTol);
                if (mesh.neighbour[f] != kNoCell)
                    w += !(pyramid(mesh.neighbour[f]) >= -kPyramidVolumeTol);
                wrong[f] = w;
            }
        });
        finish(findings[kFacePyramids], wrong, maxIds);
        findings[kFacePyramids].count = 0;
        for (const std::uint8_t w : wrong)
            findings[kFacePyramids].count += w;
    });

    if (options.allChecks)
        timed(findings[kWarpedFaces], [&] {
            std::vector<std::uint8_t> warped(nFaces, 0);
            tbb::parallel_for(
                tbb::blocked_range<Label>(0, mesh.nFaces(), 4096), [&](const auto& r) {
                    for (Label f = r.begin(); f != r.end(); ++f) {
                        prefetchFacePoints(mesh, f + kPrefetchDistance, r.end());
                        warped[static_cast<size_t>(f)] =
                            faceFlatness(points, mesh.face(f), faceGeom[static_cast<size_t>(f)]) <
                            kWarpedFlatness;
                    }
                });
            finish(findings[kWarpedFaces], warped, maxIds);
        });
}

} // namespace

MeshCheckReport checkMesh(const PolyMesh& mesh, const MeshCheckOptions& options,
                          MeshGeometry* geometry) {
    MeshCheckReport report;
    report.findings.reserve(kCheckCount);
    for (const CheckSpec& spec : kSpecs)
        report.findings.push_back(
            {spec.name, spec.description, spec.entity, spec.severity, 0, {}, false});
    std::vector<CheckFinding>& findings = report.findings;
    const auto skipFrom = [&](size_t first) {
        for (size_t i = first; i < kCheckCount; ++i)
            findings[i].skipped = true;
    };

    Context ctx{mesh, options, 0, {}};
    ctx.nFacesAll = std::max({mesh.owner.size(), mesh.neighbour.size(),
                              mesh.faceOffsets.empty() ? size_t{0} : mesh.faceOffsets.size() - 1});
    // Labels are 32 bit: longer lists cannot be addressed, and nothing else can be trusted.
    const auto tooLong = [](size_t n) { return n > static_cast<size_t>(kMaxLabel); };
    if (tooLong(ctx.nFacesAll) || tooLong(mesh.points.size())) {
        findings[kIndexRange].count = 1;
        findings[kIndexRange].description +=
            "; mesh-level: more points or faces than 32-bit labels address";
        skipFrom(kSmallFaces);
        return report;
    }

    timed(findings[kIndexRange], [&] { checkIndexRange(ctx, findings[kIndexRange]); });
    timed(findings[kSmallFaces], [&] { checkSmallFaces(ctx, findings[kSmallFaces]); });
    if (options.fatalOnly) {
        findings[kRepeatedVertices].skipped = findings[kDuplicateFaces].skipped =
            findings[kUnusedPoints].skipped = true;
    } else {
        timed(findings[kRepeatedVertices],
              [&] { checkRepeatedVertices(ctx, findings[kRepeatedVertices]); });
        timed(findings[kDuplicateFaces],
              [&] { checkDuplicateFaces(ctx, findings[kDuplicateFaces]); });
        timed(findings[kUnusedPoints], [&] { checkUnusedPoints(ctx, findings[kUnusedPoints]); });
    }
    timed(findings[kFewFaceCells], [&] { checkFewFaceCells(ctx, findings[kFewFaceCells]); });

    // Geometry needs every label in range, faces that span an area and cells that can close.
    if (findings[kIndexRange].count > 0 || findings[kSmallFaces].count > 0 ||
        findings[kFewFaceCells].count > 0 || options.fatalOnly) {
        skipFrom(kOpenCells);
        return report;
    }
    const auto t0 = std::chrono::steady_clock::now();
    MeshGeometry computed = computeMeshGeometry(mesh);
    report.geometrySeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    runGeometricChecks(mesh, options, computed, findings);
    if (!options.allChecks) findings[kWarpedFaces].skipped = findings[kConcaveCells].skipped = true;
    if (geometry) *geometry = std::move(computed);
    return report;
}

} // namespace tsfsl
