#include "tsfsl/builder/BrickBuilder.hpp"

#include "BrickSubmesh.hpp"
#include "FaceRecordShape.hpp"
#include "tsfsl/formats/FaceRecord.hpp"
#include "tsfsl/math/HugePages.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace tsfsl {

void BrickScratch::begin(const PolyMesh& mesh) {
    if (cells.empty()) {
        cells = hugeVector<Mark>(static_cast<std::size_t>(mesh.nCells));
        faces = hugeVector<std::uint16_t>(static_cast<std::size_t>(mesh.nFaces()), 0);
        points = hugeVector<Mark>(static_cast<std::size_t>(mesh.nPoints()));
    }
    if (++epoch == 0) {
        std::fill(cells.begin(), cells.end(), Mark{});
        std::fill(faces.begin(), faces.end(), std::uint16_t{0});
        std::fill(points.begin(), points.end(), Mark{});
        epoch = 1;
    }
}

BrickSize measureBrick(const BrickTables& t, std::span<const Label> cells, BrickScratch& s) {
    s.begin(t.mesh);
    const std::uint16_t epoch = s.epoch;
    BrickSize size;
    for (const Label c : cells) {
        for (const Label f : t.cellFaces.of(c)) {
            const auto fi = static_cast<std::size_t>(f);
            if (s.faces[fi] == epoch) continue;
            s.faces[fi] = epoch;
            size.words += t.recordWords[fi];
            if (detail::hasCentroid(t.tri.split[fi])) ++size.vertices;
            for (const Label p : t.mesh.face(f)) {
                const auto pi = static_cast<std::size_t>(p);
                if (s.points[pi].stamp == epoch) continue;
                s.points[pi].stamp = epoch;
                ++size.vertices;
            }
        }
        size.words += 2; // terminator + cell word
    }
    return size;
}

namespace {

using detail::BrickSubmesh;
using detail::SequenceOrder;
using format::Brick;

// Steps 3, 5 and 6 are forced inline into buildBrick, their one caller: compiled apart, GCC 12
// gave the TSFSL creation of a 30k-polyhedra mesh 1.2 % more instructions than the single
// function they were cut from (callgrind, docs/benchmarks.md "Issue 12: the split"); inlined,
// 0.3 % fewer.

// Step 3: where each record goes and which vertices the brick has.
struct BrickLayout {
    std::vector<std::uint32_t> address; // per local face: its record's first word
    std::vector<Label> vertexGlobal;    // local point -> mesh point, in order of first use
    Label nCentroids = 0;               // local vertices after the points: one per fan face
    std::uint64_t words = 0;
};

// Word addresses and local vertices, all in sequence order; marks the points in `s`'s epoch
// with their local numbers.
[[gnu::always_inline]] inline BrickLayout layOutBrick(const BrickTables& t, const BrickSubmesh& sub,
                                                      const SequenceOrder& o, Label nLocalCells,
                                                      BrickScratch& s) {
    const std::uint16_t epoch = s.epoch;
    // (locals, moved into the result: no reloads of members after each store)
    std::vector<std::uint32_t> address(sub.faceGlobal.size());
    std::vector<Label> vertexGlobal;
    Label nCentroids = 0;
    const std::span<const Label> faceGlobal = sub.faceGlobal, seqFaces = o.seqFaces;
    const std::span<const Offset> seqOff = o.seqOff;
    std::uint64_t pos = 0;
    for (Label c = 0; c < nLocalCells; ++c) {
        for (Offset j = seqOff[static_cast<std::size_t>(c)];
             j < seqOff[static_cast<std::size_t>(c) + 1]; ++j) {
            const auto k = static_cast<std::size_t>(seqFaces[static_cast<std::size_t>(j)]);
            const Label f = faceGlobal[k];
            address[k] = static_cast<std::uint32_t>(pos);
            pos += t.recordWords[static_cast<std::size_t>(f)];
            if (detail::hasCentroid(t.tri.split[static_cast<std::size_t>(f)])) ++nCentroids;
            for (const Label p : t.mesh.face(f)) {
                const auto pi = static_cast<std::size_t>(p);
                if (s.points[pi].stamp == epoch) continue;
                s.points[pi] = {static_cast<Label>(vertexGlobal.size()), epoch};
                vertexGlobal.push_back(p);
            }
        }
        pos += 2; // terminator + cell word
    }
    return {std::move(address), std::move(vertexGlobal), nCentroids, pos};
}

// Step 4: the brick's box and origin on the position grid; positions as whole grid steps from
// the origin, so every stored float32 offset is exact.
class BrickFrame {
public:
    BrickFrame(const PositionGrid& grid, const BoundingBox& box, Brick& brick)
        : grid_(grid), positions_(brick.positions) {
        for (int a = 0; a < 3; ++a) {
            // on the position grid like the split planes, so that a ray in a split plane lies
            // where the stored vertices of that plane lie
            brick.lo[static_cast<std::size_t>(a)] = grid.snap(box.lo[a], a);
            brick.hi[static_cast<std::size_t>(a)] = grid.snap(box.hi[a], a);
            // the grid point nearest the box's centre
            brick.origin[static_cast<std::size_t>(a)] = grid.snap(0.5 * (box.lo[a] + box.hi[a]), a);
        }
        // (integer grid steps of the origin from the anchor, per axis)
        for (int a = 0; a < 3; ++a)
            originSteps_[static_cast<std::size_t>(a)] =
                (brick.origin[static_cast<std::size_t>(a)] - grid.anchor[a]) / grid.spacing;
        // float32 positions move by up to half an ulp of the brick's half size: widen each
        // bounding sphere by that (both the centre and a vertex move), so no vertex falls
        // outside it (and the grid snapping moves each by up to half a grid step per axis)
        const double halfSize = 0.5 * norm(box.size());
        slack_ =
            std::max(4.0 * halfSize * std::numeric_limits<float>::epsilon(), 2.0 * grid.spacing);
    }
    void setPosition(std::size_t v, const Vec3& p) {
        for (int a = 0; a < 3; ++a) {
            const double steps =
                std::round((p[a] - grid_.anchor[a]) / grid_.spacing) - originSteps_[std::size_t(a)];
            positions_[3 * v + std::size_t(a)] = static_cast<float>(steps * grid_.spacing);
        }
    }
    // The widening of a fan's bounding sphere that keeps its stored vertices inside.
    [[nodiscard]] double slack() const { return slack_; }

private:
    const PositionGrid& grid_;
    std::vector<float>& positions_;
    std::array<double, 3> originSteps_{};
    double slack_ = 0;
};

// Step 5: every face's record in sequence order, with the back links (§3.3), the cells'
// terminators and the boundary face list; sets the centroids' positions. Returns, per centroid
// vertex, its mesh face.
[[gnu::always_inline]] inline std::vector<Label>
writeRecords(const BrickTables& t, std::span<const Label> cells, const BrickSubmesh& sub,
             const SequenceOrder& o, const BrickLayout& l, const BrickScratch& s, BrickFrame& frame,
             Brick& brick, BrickStats& stats) {
    const PolyMesh& mesh = t.mesh;
    const Label nLocalCells = static_cast<Label>(cells.size());
    const Label nPoints = static_cast<Label>(l.vertexGlobal.size());
    // Local views of the tables: a view's pointer stays in a register, where a member of the
    // structs behind references would be reloaded after each store into the brick's vectors.
    const std::span<const Label> faceGlobal = sub.faceGlobal, behind = o.behind,
                                 seqFaces = o.seqFaces, behFaces = o.behFaces,
                                 behIndex = o.behIndex;
    const std::span<const Offset> seqOff = o.seqOff, behOff = o.behOff;
    const std::span<const std::uint32_t> address = l.address;
    const std::span<const std::uint8_t> outsideBrick = sub.outsideBrick;
    std::vector<std::uint32_t>& w = brick.words;
    std::vector<Label> centroidFace;
    centroidFace.reserve(static_cast<std::size_t>(l.nCentroids));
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
            const std::uint32_t shape = detail::recordShape(n, split);
            if (shape == 4) anyQuad = true;
            if (shape != 3 && shape != 4) anyGeneral = true;

            bool backFlag = false;
            const std::uint32_t back = link(static_cast<Label>(k), backFlag);
            const bool last = j + 1 == seqOff[cu + 1];
            idx.clear();
            std::uint32_t r2Bits = 0;
            if (detail::hasCentroid(split)) {
                const FaceFan fan = faceFan(mesh.points, face);
                const Label cv = nPoints + static_cast<Label>(centroidFace.size());
                centroidFace.push_back(f);
                frame.setPosition(static_cast<std::size_t>(cv), fan.centroid);
                const double r = std::sqrt(fan.radius2) + frame.slack();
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
                    const std::array<Label, 3> ord =
                        reversed ? std::array<Label, 3>{tr[0], tr[2], tr[1]} : tr;
                    for (const Label p : ord)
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
    return centroidFace;
}

float fieldValue(const Field& field, bool magnitude, std::size_t i) {
    const std::size_t nc = static_cast<std::size_t>(field.components);
    if (!magnitude) return static_cast<float>(field.values[i * nc]);
    double s = 0;
    for (std::size_t k = 0; k < nc; ++k)
        s += field.values[i * nc + k] * field.values[i * nc + k];
    return static_cast<float>(std::sqrt(s));
}

// Step 6: cell fields per local cell, point fields per local vertex (a centroid gets the mean
// of its face's vertices, so interpolation on fan triangles needs nothing else), and ranges.
[[gnu::always_inline]] inline void writeFields(const BrickTables& t, std::span<const Label> cells,
                                               std::span<const Label> vertexGlobal,
                                               std::span<const Label> centroidFace, Brick& brick) {
    const PolyMesh& mesh = t.mesh;
    const Label nPoints = static_cast<Label>(vertexGlobal.size());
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
}

} // namespace

Brick buildBrick(const BrickTables& t, const KdBricks& kd, std::size_t b, BrickScratch& s,
                 BrickStats& stats) {
    const std::span<const Label> cells = kd.cellsOf(b);
    const Label nLocalCells = static_cast<Label>(cells.size());

    const BrickSubmesh sub = detail::gatherBrickSubmesh(t.mesh, t.cellFaces, cells, s);
    const FaceSequences seq = buildFaceSequences(nLocalCells, sub.owner, sub.neighbour);
    stats.repaired = seq.repairedCells;
    stats.longestChain = seq.longestChain;
    stats.faces = static_cast<std::int64_t>(sub.faceGlobal.size());
    const SequenceOrder order = detail::orderSequences(sub, seq, nLocalCells);

    const BrickLayout layout = layOutBrick(t, sub, order, nLocalCells, s);
    if (layout.words >= format::kMaxBrickWords)
        throw std::runtime_error("brick " + std::to_string(b) + " needs " +
                                 std::to_string(layout.words) +
                                 " words, more than the 24-bit links address");
    const Label nPoints = static_cast<Label>(layout.vertexGlobal.size());

    Brick brick;
    brick.indexBits = static_cast<std::uint8_t>(t.indexBits);
    brick.nCells = static_cast<std::uint32_t>(nLocalCells);
    brick.nPoints = static_cast<std::uint32_t>(nPoints);
    brick.nVertices = static_cast<std::uint32_t>(nPoints + layout.nCentroids);
    brick.positions.resize(3 * static_cast<std::size_t>(brick.nVertices));
    BrickFrame frame(t.grid, kd.boxes[b], brick);
    for (Label v = 0; v < nPoints; ++v)
        frame.setPosition(static_cast<std::size_t>(v),
                          t.mesh.points[static_cast<std::size_t>(
                              layout.vertexGlobal[static_cast<std::size_t>(v)])]);

    brick.words.assign(static_cast<std::size_t>(layout.words), 0);
    brick.cellIds.resize(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i)
        brick.cellIds[i] = static_cast<std::uint32_t>(
            t.inputCell ? (*t.inputCell)[static_cast<std::size_t>(cells[i])] : cells[i]);
    const std::vector<Label> centroidFace =
        writeRecords(t, cells, sub, order, layout, s, frame, brick, stats);
    stats.words = static_cast<std::int64_t>(layout.words);

    writeFields(t, cells, layout.vertexGlobal, centroidFace, brick);
    return brick;
}

} // namespace tsfsl
