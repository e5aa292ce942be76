#include "tsfsl/builder/TsfslBuilder.hpp"

#include "tsfsl/builder/FaceSequences.hpp"
#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/builder/KdBricking.hpp"
#include "tsfsl/formats/FaceRecord.hpp"
#include "tsfsl/formats/TsfslReader.hpp"
#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/HugePages.hpp"
#include "tsfsl/mesh/MeshLocality.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/parallel_reduce.h>

namespace tsfsl {
namespace {

using format::Brick;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool hasCentroid(FaceSplit s) {
    return s == FaceSplit::Fan || s == FaceSplit::Unresolved || s == FaceSplit::Triangulated;
}

// The record shape of a face of n vertices (tsfsl/formats/FaceRecord.hpp: the record layout).
std::uint32_t recordShape(Label n, FaceSplit split) {
    switch (split) {
    case FaceSplit::Triangle:
        return 3;
    case FaceSplit::Quad:
    case FaceSplit::QuadRotated:
    case FaceSplit::BadQuad:
        return 4;
    case FaceSplit::Fan:
    case FaceSplit::Unresolved:
        return format::fanShape(static_cast<std::uint32_t>(n));
    case FaceSplit::Triangulated:
        return format::kShapeTriangulated;
    }
    return 0;
}

// The words of a face's header and record.
std::uint32_t recordWords(Label n, FaceSplit split, std::int64_t nTriangles, int indexBits) {
    return format::recordWords(recordShape(n, split), static_cast<std::uint32_t>(n),
                               static_cast<std::uint32_t>(nTriangles), indexBits == 16);
}

// Triangles of a face as the renderer splits it (for the equivalent tetrahedra count, §5.2).
std::int64_t subTriangles(Label n, FaceSplit split, std::int64_t nTriangles) {
    switch (split) {
    case FaceSplit::Triangle:
        return 1;
    case FaceSplit::Quad:
    case FaceSplit::QuadRotated:
    case FaceSplit::BadQuad:
        return 2;
    case FaceSplit::Triangulated:
        return nTriangles;
    default:
        return n;
    }
}

// Per-thread marks for gathering a brick's cells, faces and points without clearing arrays of
// mesh size for every brick: an entry is valid when its stamp equals the current epoch.
struct Scratch {
    struct Mark {
        std::uint32_t stamp = 0;
        Label local = 0; // the brick-local index, valid when stamp == epoch
    };
    std::vector<Mark> cells, points;
    std::vector<std::uint32_t> faces; // stamps only
    std::uint32_t epoch = 0;

    void begin(const PolyMesh& mesh) {
        if (cells.empty()) {
            cells = hugeVector<Mark>(static_cast<std::size_t>(mesh.nCells));
            faces = hugeVector<std::uint32_t>(static_cast<std::size_t>(mesh.nFaces()), 0);
            points = hugeVector<Mark>(static_cast<std::size_t>(mesh.nPoints()));
        }
        if (++epoch == 0) {
            std::fill(cells.begin(), cells.end(), Mark{});
            std::fill(faces.begin(), faces.end(), 0u);
            std::fill(points.begin(), points.end(), Mark{});
            epoch = 1;
        }
    }
};

float fieldValue(const Field& field, bool magnitude, std::size_t i) {
    const std::size_t nc = static_cast<std::size_t>(field.components);
    if (!magnitude) return static_cast<float>(field.values[i * nc]);
    double s = 0;
    for (std::size_t k = 0; k < nc; ++k)
        s += field.values[i * nc + k] * field.values[i * nc + k];
    return static_cast<float>(std::sqrt(s));
}

// Everything the per-brick stage reads, computed once for the mesh.
struct MeshTables {
    const PolyMesh& mesh;
    const CellFaces& cellFaces;
    const FaceTriangulation& tri;
    const std::vector<TsfslFieldSource>& fields;
    std::vector<std::uint32_t> recordWords; // per face: 1 + geometry words
    int indexBits = 16;
    const std::vector<Label>* inputCell = nullptr; // renumbered cell -> the input's cell id
    // Positions are snapped to one grid for the whole mesh, spacing `grid` (a power of two,
    // 2^-23 of the mesh's extent rounded up to a power of two) about `anchor` (on the grid), and
    // brick origins lie on it too: every stored float32 offset is then an exact integer multiple
    // of the spacing, so a vertex shared by two bricks comes back as the same double in both.
    // Without this, bricks rounded their interface vertices differently and the renderer saw
    // cracks and overlaps between bricks.
    double grid = 0;
    Vec3 anchor{};
    [[nodiscard]] double snap(double x, int axis) const {
        return anchor[axis] + grid * std::round((x - anchor[axis]) / grid);
    }
};

struct BrickStats {
    std::int64_t faces = 0, internalFaces = 0, words = 0, repaired = 0, longestChain = 0;
};

// Builds brick `b`: its submesh, face sequences (§3.2.2) and TSFSL array (§3.3).
Brick buildBrick(const MeshTables& t, const KdBricks& kd, std::size_t b, Scratch& s,
                 BrickStats& stats) {
    const PolyMesh& mesh = t.mesh;
    const std::span<const Label> cells = kd.cellsOf(b);
    const Label nLocalCells = static_cast<Label>(cells.size());
    s.begin(mesh);
    const std::uint32_t epoch = s.epoch;
    for (Label i = 0; i < nLocalCells; ++i) {
        const auto c = static_cast<std::size_t>(cells[static_cast<std::size_t>(i)]);
        s.cells[c] = {epoch, i};
    }
    auto localCell = [&](Label c) {
        return c != kNoCell && s.cells[static_cast<std::size_t>(c)].stamp == epoch
                   ? s.cells[static_cast<std::size_t>(c)].local
                   : kNoCell;
    };

    // The submesh's faces: local owner = a cell of the brick, local neighbour = the other cell
    // if it is in the brick (else kNoCell: mesh boundary or another brick's cell).
    std::vector<Label> faceGlobal, subOwner, subNeighbour;
    std::vector<std::uint8_t> outsideBrick; // the missing cell exists, in another brick
    for (Label i = 0; i < nLocalCells; ++i) {
        for (const Label f : t.cellFaces.of(cells[static_cast<std::size_t>(i)])) {
            const auto fi = static_cast<std::size_t>(f);
            if (s.faces[fi] == epoch) continue;
            s.faces[fi] = epoch;
            faceGlobal.push_back(f);
            const Label own = localCell(mesh.owner[fi]);
            const Label nei = localCell(mesh.neighbour[fi]);
            if (own != kNoCell) {
                subOwner.push_back(own);
                subNeighbour.push_back(nei);
                outsideBrick.push_back(nei == kNoCell && mesh.neighbour[fi] != kNoCell);
            } else {
                subOwner.push_back(nei);
                subNeighbour.push_back(kNoCell);
                outsideBrick.push_back(1);
            }
        }
    }
    const auto nLocalFaces = faceGlobal.size();
    const FaceSequences seq = buildFaceSequences(nLocalCells, subOwner, subNeighbour);
    stats.repaired = seq.repairedCells;
    stats.longestChain = seq.longestChain;
    stats.faces = static_cast<std::int64_t>(nLocalFaces);

    // Sequences (faces in front of which each cell lies) and, per cell, the faces it lies behind,
    // both in local face order.
    std::vector<Label> behind(nLocalFaces);
    std::vector<Offset> seqOff(static_cast<std::size_t>(nLocalCells) + 1, 0);
    std::vector<Offset> behOff(static_cast<std::size_t>(nLocalCells) + 1, 0);
    for (std::size_t k = 0; k < nLocalFaces; ++k) {
        const Label front = seq.frontCell[k];
        behind[k] = front == subOwner[k] ? subNeighbour[k] : subOwner[k];
        ++seqOff[static_cast<std::size_t>(front) + 1];
        if (behind[k] != kNoCell) ++behOff[static_cast<std::size_t>(behind[k]) + 1];
    }
    for (std::size_t c = 0; c < static_cast<std::size_t>(nLocalCells); ++c) {
        seqOff[c + 1] += seqOff[c];
        behOff[c + 1] += behOff[c];
    }
    std::vector<Label> seqFaces(nLocalFaces), behFaces(static_cast<std::size_t>(behOff.back()));
    std::vector<Label> behIndex(nLocalFaces, -1); // position of face k in its behind cell's list
    {
        std::vector<Offset> sp(seqOff.begin(), seqOff.end() - 1),
            bp(behOff.begin(), behOff.end() - 1);
        for (std::size_t k = 0; k < nLocalFaces; ++k) {
            seqFaces[static_cast<std::size_t>(sp[static_cast<std::size_t>(seq.frontCell[k])]++)] =
                static_cast<Label>(k);
            if (behind[k] != kNoCell) {
                const auto bc = static_cast<std::size_t>(behind[k]);
                behIndex[k] = static_cast<Label>(bp[bc] - behOff[bc]);
                behFaces[static_cast<std::size_t>(bp[bc]++)] = static_cast<Label>(k);
            }
        }
    }

    // Word addresses, local vertices (points in order of first use, then one centroid per fan
    // face), all in sequence order.
    std::vector<std::uint32_t> address(nLocalFaces);
    std::vector<Label> vertexGlobal;
    std::uint64_t pos = 0;
    Label nCentroids = 0;
    for (Label c = 0; c < nLocalCells; ++c) {
        for (Offset j = seqOff[static_cast<std::size_t>(c)];
             j < seqOff[static_cast<std::size_t>(c) + 1]; ++j) {
            const auto k = static_cast<std::size_t>(seqFaces[static_cast<std::size_t>(j)]);
            const Label f = faceGlobal[k];
            address[k] = static_cast<std::uint32_t>(pos);
            pos += t.recordWords[static_cast<std::size_t>(f)];
            if (hasCentroid(t.tri.split[static_cast<std::size_t>(f)])) ++nCentroids;
            for (const Label p : mesh.face(f)) {
                const auto pi = static_cast<std::size_t>(p);
                if (s.points[pi].stamp == epoch) continue;
                s.points[pi] = {epoch, static_cast<Label>(vertexGlobal.size())};
                vertexGlobal.push_back(p);
            }
        }
        pos += 2; // terminator + cell word
    }
    if (pos >= format::kMaxBrickWords)
        throw std::runtime_error("brick " + std::to_string(b) + " needs " + std::to_string(pos) +
                                 " words, more than the 24-bit links address");
    const Label nPoints = static_cast<Label>(vertexGlobal.size());

    Brick brick;
    brick.indexBits = static_cast<std::uint8_t>(t.indexBits);
    brick.nCells = static_cast<std::uint32_t>(nLocalCells);
    brick.nPoints = static_cast<std::uint32_t>(nPoints);
    brick.nVertices = static_cast<std::uint32_t>(nPoints + nCentroids);
    const BoundingBox& box = kd.boxes[b];
    for (int a = 0; a < 3; ++a) {
        // on the position grid like the split planes, so that a ray in a split plane lies
        // where the stored vertices of that plane lie
        brick.lo[static_cast<std::size_t>(a)] = t.snap(box.lo[a], a);
        brick.hi[static_cast<std::size_t>(a)] = t.snap(box.hi[a], a);
        // the grid point nearest the box's centre
        brick.origin[static_cast<std::size_t>(a)] =
            t.anchor[a] +
            t.grid * std::round((0.5 * (box.lo[a] + box.hi[a]) - t.anchor[a]) / t.grid);
    }
    brick.positions.resize(3 * static_cast<std::size_t>(brick.nVertices));
    // (integer grid steps of the origin from the anchor, per axis)
    const std::array<double, 3> originSteps = {(brick.origin[0] - t.anchor.x) / t.grid,
                                               (brick.origin[1] - t.anchor.y) / t.grid,
                                               (brick.origin[2] - t.anchor.z) / t.grid};
    auto setPosition = [&](std::size_t v, const Vec3& p) {
        for (int a = 0; a < 3; ++a) {
            const double steps =
                std::round((p[a] - t.anchor[a]) / t.grid) - originSteps[std::size_t(a)];
            brick.positions[3 * v + std::size_t(a)] = static_cast<float>(steps * t.grid);
        }
    };
    for (Label v = 0; v < nPoints; ++v)
        setPosition(
            static_cast<std::size_t>(v),
            mesh.points[static_cast<std::size_t>(vertexGlobal[static_cast<std::size_t>(v)])]);
    // float32 positions move by up to half an ulp of the brick's half size: widen each bounding
    // sphere by that (both the centre and a vertex move), so no vertex falls outside it
    const double halfSize = 0.5 * norm(box.size());
    // (and the grid snapping moves each by up to half a grid step per axis)
    const double slack =
        std::max(4.0 * halfSize * std::numeric_limits<float>::epsilon(), 2.0 * t.grid);

    brick.words.assign(static_cast<std::size_t>(pos), 0);
    brick.cellIds.resize(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i)
        brick.cellIds[i] = static_cast<std::uint32_t>(
            t.inputCell ? (*t.inputCell)[static_cast<std::size_t>(cells[i])] : cells[i]);
    std::vector<std::uint32_t>& w = brick.words;
    std::vector<Label> centroidFace; // per centroid vertex: its global face
    centroidFace.reserve(static_cast<std::size_t>(nCentroids));
    std::vector<std::uint32_t> idx; // one record's index stream
    std::vector<Label> verts;
    bool anyQuad = false, anyGeneral = false;
    std::int64_t internalFaces = 0;

    auto link = [&](Label k, bool& flag) -> std::uint32_t {
        // The face that follows face k in the cycle of the cell behind it.
        const auto ku = static_cast<std::size_t>(k);
        const Label bc = behind[ku];
        if (bc == kNoCell) {
            flag = false;
            return outsideBrick[ku] ? format::kLinkOutsideBrick : format::kLinkOutsideMesh;
        }
        const auto bcu = static_cast<std::size_t>(bc);
        const Offset nextPos = behOff[bcu] + behIndex[ku] + 1;
        if (nextPos < behOff[bcu + 1]) {
            flag = false;
            return address[static_cast<std::size_t>(behFaces[static_cast<std::size_t>(nextPos)])];
        }
        flag = true;
        return address[static_cast<std::size_t>(seqFaces[static_cast<std::size_t>(seqOff[bcu])])];
    };

    for (Label c = 0; c < nLocalCells; ++c) {
        const auto cu = static_cast<std::size_t>(c);
        for (Offset j = seqOff[cu]; j < seqOff[cu + 1]; ++j) {
            const auto k = static_cast<std::size_t>(seqFaces[static_cast<std::size_t>(j)]);
            const Label f = faceGlobal[k];
            const auto fu = static_cast<std::size_t>(f);
            const FaceSplit split = t.tri.split[fu];
            const std::span<const Label> face = mesh.face(f);
            const Label n = static_cast<Label>(face.size());
            // stored orientation: the right-hand normal points toward this sequence's cell; the
            // mesh's normal points out of the owner, so a face in its owner's sequence is reversed
            const bool reversed = cells[cu] == mesh.owner[fu];
            if (behind[k] != kNoCell) ++internalFaces;
            verts.assign(face.begin(), face.end());
            if (split == FaceSplit::QuadRotated)
                std::rotate(verts.begin(), verts.begin() + 1, verts.end());
            if (reversed) std::reverse(verts.begin() + 1, verts.end());
            const auto tris = t.tri.trianglesOf(f);
            const std::uint32_t shape = recordShape(n, split);
            if (shape == 4) anyQuad = true;
            if (shape != 3 && shape != 4) anyGeneral = true;

            bool backFlag = false;
            const std::uint32_t back = link(static_cast<Label>(k), backFlag);
            const bool last = j + 1 == seqOff[cu + 1];
            idx.clear();
            std::uint32_t r2Bits = 0;
            if (hasCentroid(split)) {
                const FaceFan fan = faceFan(mesh.points, face);
                const Label cv = nPoints + static_cast<Label>(centroidFace.size());
                centroidFace.push_back(f);
                setPosition(static_cast<std::size_t>(cv), fan.centroid);
                const double r = std::sqrt(fan.radius2) + slack;
                float r2 = static_cast<float>(r * r);
                if (static_cast<double>(r2) < r * r)
                    r2 = std::nextafter(r2, std::numeric_limits<float>::infinity());
                r2Bits = std::bit_cast<std::uint32_t>(r2);
                idx.push_back(static_cast<std::uint32_t>(cv));
            }
            for (const Label p : verts)
                idx.push_back(
                    static_cast<std::uint32_t>(s.points[static_cast<std::size_t>(p)].local));
            if (split == FaceSplit::Triangulated) {
                for (const auto& tr : tris) {
                    const std::array<Label, 3> o =
                        reversed ? std::array<Label, 3>{tr[0], tr[2], tr[1]} : tr;
                    for (const Label p : o)
                        idx.push_back(static_cast<std::uint32_t>(
                            s.points[static_cast<std::size_t>(p)].local));
                }
            }
            const auto nTriangles =
                static_cast<std::uint32_t>(split == FaceSplit::Triangulated ? tris.size() : 0);
            std::size_t at = format::encodeRecord(
                w.data(), address[k], format::makeHeader(back, backFlag, last, shape),
                static_cast<std::uint32_t>(n), nTriangles, r2Bits, idx.data(), t.indexBits == 16);
            if (last) {
                // terminator: the first face the cell lies behind, else back to its first face
                const bool none = behOff[cu] == behOff[cu + 1];
                const std::uint32_t to = none
                                             ? address[static_cast<std::size_t>(
                                                   seqFaces[static_cast<std::size_t>(seqOff[cu])])]
                                             : address[static_cast<std::size_t>(
                                                   behFaces[static_cast<std::size_t>(behOff[cu])])];
                w[at++] = format::makeTerminator(to, none);
                w[at++] = static_cast<std::uint32_t>(c);
            }
            if (behind[k] == kNoCell) brick.boundaryFaces.push_back(address[k]);
        }
    }
    std::sort(brick.boundaryFaces.begin(), brick.boundaryFaces.end());
    brick.kind = anyGeneral ? format::GeometryKind::General
                            : (anyQuad ? format::GeometryKind::TrianglesQuads
                                       : format::GeometryKind::Triangles);
    stats.internalFaces = internalFaces;
    stats.words = static_cast<std::int64_t>(pos);

    // fields: cell fields per local cell, point fields per local vertex (a centroid gets the mean
    // of its face's vertices, so interpolation on fan triangles needs nothing else)
    for (const TsfslFieldSource& src : t.fields) {
        const Field& field = mesh.fields[src.meshField];
        std::vector<float> values;
        if (src.info.centring == format::Centring::Cell) {
            values.resize(cells.size());
            for (std::size_t i = 0; i < cells.size(); ++i)
                values[i] = fieldValue(field, src.magnitude, static_cast<std::size_t>(cells[i]));
        } else {
            values.resize(brick.nVertices);
            for (Label v = 0; v < nPoints; ++v)
                values[static_cast<std::size_t>(v)] =
                    fieldValue(field, src.magnitude,
                               static_cast<std::size_t>(vertexGlobal[static_cast<std::size_t>(v)]));
            for (std::size_t j = 0; j < centroidFace.size(); ++j) {
                double sum = 0;
                const auto face = mesh.face(centroidFace[j]);
                for (const Label p : face)
                    sum += fieldValue(field, src.magnitude, static_cast<std::size_t>(p));
                values[static_cast<std::size_t>(nPoints) + j] =
                    static_cast<float>(sum / static_cast<double>(face.size()));
            }
        }
        format::FieldRange range{std::numeric_limits<float>::infinity(),
                                 -std::numeric_limits<float>::infinity()};
        for (const float v : values) {
            if (!std::isfinite(v))
                throw std::runtime_error("field " + src.info.name +
                                         " has a value that is not finite (" + std::to_string(v) +
                                         ")");
            range.min = std::min(range.min, v);
            range.max = std::max(range.max, v);
        }
        if (values.empty()) range = {};
        brick.fields.push_back(std::move(values));
        brick.fieldRanges.push_back(range);
    }
    return brick;
}

} // namespace

std::vector<TsfslFieldSource> selectTsfslFields(const PolyMesh& mesh,
                                                const TsfslBuildOptions& options) {
    std::vector<TsfslFieldSource> out;
    auto add = [&](std::size_t i, bool magnitude) {
        const Field& f = mesh.fields[i];
        TsfslFieldSource s;
        s.info.name = magnitude ? "|" + f.name + "|" : f.name;
        s.info.centring =
            f.centring == FieldCentring::Cell ? format::Centring::Cell : format::Centring::Point;
        s.meshField = i;
        s.magnitude = magnitude;
        for (const TsfslFieldSource& o : out)
            if (o.info.name == s.info.name && o.info.centring == s.info.centring) return;
        out.push_back(std::move(s));
    };
    auto expected = [&](const Field& f) {
        const std::size_t n = f.centring == FieldCentring::Cell
                                  ? static_cast<std::size_t>(mesh.nCells)
                                  : mesh.points.size();
        if (f.components < 1 || f.values.size() != n * static_cast<std::size_t>(f.components))
            throw std::invalid_argument("field " + f.name + " has " +
                                        std::to_string(f.values.size()) + " values, expected " +
                                        std::to_string(f.components) + " x " + std::to_string(n));
    };
    if (options.fields.empty()) {
        for (std::size_t i = 0; i < mesh.fields.size(); ++i) {
            expected(mesh.fields[i]);
            if (mesh.fields[i].components == 1)
                add(i, false);
            else if (options.magnitudes)
                add(i, true);
        }
        return out;
    }
    for (const std::string& name : options.fields) {
        bool found = false;
        for (std::size_t i = 0; i < mesh.fields.size(); ++i) {
            const Field& f = mesh.fields[i];
            if (f.name != name) continue;
            found = true;
            expected(f);
            if (f.components == 1)
                add(i, false);
            else if (options.magnitudes)
                add(i, true);
            else
                throw std::invalid_argument("field " + name + " has " +
                                            std::to_string(f.components) +
                                            " components; a .tsfsl file holds scalars: add "
                                            "TsfslBuildOptions::magnitudes to store |" +
                                            name + "|");
        }
        if (!found) {
            std::string have;
            for (const Field& f : mesh.fields)
                have += (have.empty() ? "" : ", ") + f.name;
            throw std::invalid_argument("no field named " + name +
                                        " (the mesh has: " + (have.empty() ? "none" : have) + ")");
        }
    }
    return out;
}

TsfslBuild buildTsfsl(const PolyMesh& input, const TsfslBuildOptions& options,
                      const TsfslBrickSink& sink) {
    const auto tStart = Clock::now();
    if (options.indexBits != 16 && options.indexBits != 32)
        throw std::invalid_argument("index bits must be 16 or 32, not " +
                                    std::to_string(options.indexBits));
    if (options.maxBrickCells < 1)
        throw std::invalid_argument("the brick cell limit must be at least 1");
    if (input.nCells < 1) throw std::invalid_argument("the mesh has no cells");
    auto progress = [&](const char* stage, std::int64_t done, std::int64_t total) {
        if (options.progress) options.progress(stage, done, total);
    };

    TsfslBuild out;
    TsfslBuildReport& rep = out.report;
    const std::vector<TsfslFieldSource> fields = selectTsfslFields(input, options);

    // Every later pass walks the mesh region by region: renumber it so that regions are
    // contiguous in memory (MeshLocality.hpp); bricks store the input's cell ids.
    auto t0 = Clock::now();
    MeshRenumbering renumbering;
    PolyMesh renumbered;
    if (options.renumber) renumbered = renumberForLocality(input, &renumbering);
    const PolyMesh& mesh = options.renumber ? renumbered : input;
    rep.renumberSeconds = secondsSince(t0);
    for (const TsfslFieldSource& f : fields)
        out.fields.push_back(f.info);
    rep.cells = mesh.nCells;
    rep.faces = mesh.nFaces();
    rep.internalFaces = mesh.nInternalFaces;
    rep.boundaryFaces = mesh.nBoundaryFaces();
    rep.points = mesh.nPoints();

    progress("triangulating faces", 0, 1);
    t0 = Clock::now();
    const FaceTriangulation tri = triangulateFaces(mesh);
    rep.faceSplits = tri.counts;
    rep.triangulateSeconds = secondsSince(t0);

    // Per face: its record size; the equivalent tetrahedra (§5.2) and the standard
    // representation's face->vertex bytes come with it.
    t0 = Clock::now();
    const CellFaces cellFaces = buildCellFaces(mesh);
    rep.cellShapes = countCellShapes(mesh, cellFaces);
    MeshTables t{mesh,
                 cellFaces,
                 tri,
                 fields,
                 hugeVector<std::uint32_t>(static_cast<std::size_t>(mesh.nFaces())),
                 options.indexBits,
                 options.renumber ? &renumbering.oldCell : nullptr};
    const PositionGrid grid = tsfslPositionGrid(mesh);
    t.grid = grid.spacing;
    t.anchor = grid.anchor;
    struct FaceSums {
        std::int64_t tets = 0, refs = 0;
    };
    const FaceSums sums = tbb::parallel_reduce(
        tbb::blocked_range<Label>(0, mesh.nFaces(), 4096), FaceSums{},
        [&](const tbb::blocked_range<Label>& r, FaceSums acc) {
            for (Label f = r.begin(); f != r.end(); ++f) {
                const Label n = mesh.faceSize(f);
                if (n < 3)
                    throw std::runtime_error("face " + std::to_string(f) + " has " +
                                             std::to_string(n) +
                                             " vertices; a face needs at least 3");
                if (n > 65535)
                    throw std::runtime_error("face " + std::to_string(f) + " has " +
                                             std::to_string(n) +
                                             " vertices, more than the 65,535 a record holds");
                const FaceSplit split = tri.split[static_cast<std::size_t>(f)];
                const auto nt = static_cast<std::int64_t>(
                    split == FaceSplit::Triangulated ? tri.trianglesOf(f).size() : 0);
                t.recordWords[static_cast<std::size_t>(f)] =
                    recordWords(n, split, nt, options.indexBits);
                acc.tets += subTriangles(n, split, nt) * (mesh.isInternal(f) ? 2 : 1);
                acc.refs += n;
            }
            return acc;
        },
        [](FaceSums a, const FaceSums& b) {
            a.tets += b.tets;
            a.refs += b.refs;
            return a;
        });
    rep.equivalentTetrahedra = sums.tets;
    {
        const std::int64_t f = rep.internalFaces, b = rep.boundaryFaces, c = rep.cells;
        std::int64_t fieldBytes = 0;
        for (const TsfslFieldSource& s : fields)
            fieldBytes += 4 * (s.info.centring == format::Centring::Cell ? c : rep.points);
        rep.standardBytes = 4 * (2 * (f + b)) + 4 * ((b + 2 * f) + c + 1) +
                            4 * (sums.refs + f + b + 1) + 12 * rep.points + fieldBytes;
    }

    // Cell boxes, and each cell's share of the vertices of a brick: a face-vertex reference of a
    // point used by r cell-sides counts 1/r, a fan centroid 1/(cells of its face).
    auto pointShare = hugeVector<double>(static_cast<std::size_t>(mesh.nPoints()), 0.0);
    for (Label f = 0; f < mesh.nFaces(); ++f)
        for (const Label p : mesh.face(f))
            pointShare[static_cast<std::size_t>(p)] += mesh.isInternal(f) ? 2.0 : 1.0;
    auto cellBoxes = hugeVector<BoundingBox>(static_cast<std::size_t>(mesh.nCells));
    auto weight = hugeVector<double>(static_cast<std::size_t>(mesh.nCells), 0.0);
    tbb::parallel_for(tbb::blocked_range<Label>(0, mesh.nCells, 1024),
                      [&](const tbb::blocked_range<Label>& r) {
                          for (Label c = r.begin(); c != r.end(); ++c) {
                              BoundingBox box;
                              double wsum = 0;
                              for (const Label f : cellFaces.of(c)) {
                                  for (const Label p : mesh.face(f)) {
                                      box.add(mesh.points[static_cast<std::size_t>(p)]);
                                      wsum += 1.0 / pointShare[static_cast<std::size_t>(p)];
                                  }
                                  if (hasCentroid(tri.split[static_cast<std::size_t>(f)]))
                                      wsum += mesh.isInternal(f) ? 0.5 : 1.0;
                              }
                              cellBoxes[static_cast<std::size_t>(c)] = box;
                              weight[static_cast<std::size_t>(c)] = wsum;
                          }
                      });
    std::vector<double>().swap(pointShare);

    tbb::enumerable_thread_specific<Scratch> scratch;
    const BrickMeasure measure = [&](std::span<const Label> cells) {
        Scratch& s = scratch.local();
        s.begin(mesh);
        const std::uint32_t epoch = s.epoch;
        BrickSize size;
        for (const Label c : cells) {
            for (const Label f : cellFaces.of(c)) {
                const auto fi = static_cast<std::size_t>(f);
                if (s.faces[fi] == epoch) continue;
                s.faces[fi] = epoch;
                size.words += t.recordWords[fi];
                if (hasCentroid(tri.split[fi])) ++size.vertices;
                for (const Label p : mesh.face(f)) {
                    const auto pi = static_cast<std::size_t>(p);
                    if (s.points[pi].stamp == epoch) continue;
                    s.points[pi].stamp = epoch;
                    ++size.vertices;
                }
            }
            size.words += 2;
        }
        return size;
    };
    BrickingOptions bo;
    bo.maxCells = options.maxBrickCells;
    bo.maxVertices = options.indexBits == 16 ? 65536 : 0;
    bo.maxWords = format::kMaxBrickWords - 1;
    progress("bricking", 0, 1);
    const KdBricks kd = buildKdBricks(cellBoxes, weight, bo, measure);
    std::vector<BoundingBox>().swap(cellBoxes);
    std::vector<double>().swap(weight);
    rep.brickingSeconds = secondsSince(t0);
    rep.bricks = static_cast<std::int64_t>(kd.nBricks());
    rep.brickCells = static_cast<std::int64_t>(kd.cells.size());
    rep.cellOverhead = kd.cellOverhead(mesh.nCells);
    rep.kdDepth = kd.depth;
    for (const KdTreeNode& n : kd.nodes)
        out.nodes.push_back(
            {n.axis, n.axis < 3 ? t.snap(n.split, n.axis) : n.split, n.low, n.high});

    // Bricks in parallel, handed to the sink in brick order (a deterministic file).
    t0 = Clock::now();
    struct Built {
        std::uint32_t index = 0;
        std::shared_ptr<Brick> brick;
        BrickStats stats;
    };
    const auto nBricks = static_cast<std::uint32_t>(kd.nBricks());
    std::uint32_t nextIndex = 0;
    progress("building bricks", 0, nBricks);
    tbb::parallel_pipeline(
        static_cast<std::size_t>(2 * tbb::info::default_concurrency()),
        tbb::make_filter<void, std::uint32_t>(tbb::filter_mode::serial_in_order,
                                              [&](tbb::flow_control& fc) -> std::uint32_t {
                                                  if (nextIndex == nBricks) {
                                                      fc.stop();
                                                      return 0;
                                                  }
                                                  return nextIndex++;
                                              }) &
            tbb::make_filter<std::uint32_t, Built>(
                tbb::filter_mode::parallel,
                [&](std::uint32_t b) {
                    Built r;
                    r.index = b;
                    r.brick =
                        std::make_shared<Brick>(buildBrick(t, kd, b, scratch.local(), r.stats));
                    if (options.validate)
                        format::validateBrick(*r.brick, out.fields.size(), out.fields,
                                              "brick " + std::to_string(b));
                    return r;
                }) &
            tbb::make_filter<Built, void>(tbb::filter_mode::serial_in_order, [&](Built r) {
                const Brick& br = *r.brick;
                rep.brickFaces += r.stats.faces;
                rep.brickVertices += br.nVertices;
                rep.brickWords += r.stats.words;
                rep.links += r.stats.internalFaces + br.nCells;
                rep.repairedCells += r.stats.repaired;
                rep.longestChain = std::max(rep.longestChain, r.stats.longestChain);
                ++rep.bricksByKind[static_cast<std::size_t>(br.kind)];
                sink(r.index, std::move(*r.brick));
                r.brick.reset();
                progress("building bricks", r.index + 1, nBricks);
            }));
    rep.bricksSeconds = secondsSince(t0);
    rep.totalSeconds = secondsSince(tStart);
    return out;
}

PositionGrid tsfslPositionGrid(const PolyMesh& mesh) {
    Vec3 lo = mesh.points.empty() ? Vec3{} : mesh.points[0], hi = lo;
    for (const Vec3& p : mesh.points)
        lo = min(lo, p), hi = max(hi, p);
    const double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, 1e-300});
    PositionGrid g;
    g.spacing = std::ldexp(1.0, std::ilogb(extent) + 1 - 23); // 2^-23 of a power of 2 > extent
    const Vec3 c = (lo + hi) * 0.5;
    g.anchor = {g.spacing * std::round(c.x / g.spacing), g.spacing * std::round(c.y / g.spacing),
                g.spacing * std::round(c.z / g.spacing)};
    return g;
}

format::TsfslFile buildTsfslFile(const PolyMesh& mesh, const TsfslBuildOptions& options,
                                 TsfslBuildReport* report, std::string metadata) {
    format::TsfslFile file;
    TsfslBuild build = buildTsfsl(mesh, options, [&](std::uint32_t index, format::Brick&& brick) {
        if (file.bricks.size() <= index) file.bricks.resize(index + 1);
        file.bricks[index] = std::move(brick);
    });
    file.metadata = std::move(metadata);
    file.fields = std::move(build.fields);
    file.nodes = std::move(build.nodes);
    if (report) *report = build.report;
    return file;
}

} // namespace tsfsl
