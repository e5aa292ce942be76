#include "tsfsl/builder/TsfslBuilder.hpp"

#include "tsfsl/builder/BrickBuilder.hpp"
#include "tsfsl/builder/CellSizes.hpp"
#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/builder/KdBricking.hpp"
#include "tsfsl/formats/TsfslReader.hpp"
#include "tsfsl/mesh/MeshLocality.hpp"

#include <algorithm>
#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/info.h>
#include <tbb/parallel_pipeline.h>

namespace tsfsl {
namespace {

using format::Brick;
using Clock = std::chrono::steady_clock;
using BrickScratches = tbb::enumerable_thread_specific<BrickScratch>;

double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

void reportProgress(const TsfslBuildOptions& options, const char* stage, std::int64_t done,
                    std::int64_t total) {
    if (options.progress) options.progress(stage, done, total);
}

void checkOptions(const PolyMesh& input, const TsfslBuildOptions& options) {
    if (options.indexBits != 16 && options.indexBits != 32)
        throw std::invalid_argument("index bits must be 16 or 32, not " +
                                    std::to_string(options.indexBits));
    if (options.maxBrickCells < 1)
        throw std::invalid_argument("the brick cell limit must be at least 1");
    if (input.nCells < 1) throw std::invalid_argument("the mesh has no cells");
}

// The kD split (§4.1) on the cell boxes and vertex weights. A node it would make a leaf is
// measured exactly by measureBrick: the faces and points its cells share count once, so the
// exact size is no sum of per-cell figures, and only it can say that a brick fits.
BrickingOptions brickingOptions(const TsfslBuildOptions& options) {
    BrickingOptions bo;
    bo.maxCells = options.maxBrickCells;
    bo.maxVertices = options.indexBits == 16 ? 65536 : 0;
    bo.maxWords = format::kMaxBrickWords - 1;
    return bo;
}

KdBricks splitIntoBricks(const BrickTables& t, CellSizes&& cellSizes,
                         const TsfslBuildOptions& options, BrickScratches& scratch) {
    const BrickingOptions bo = brickingOptions(options);
    const BrickMeasure measure = [&](std::span<const Label> cells) {
        return measureBrick(t, cells, scratch.local());
    };
    return buildKdBricksConsuming(std::move(cellSizes.boxes), std::move(cellSizes.vertexWeight), bo,
                                  measure);
}

// The same for a part of a larger mesh (TsfslPart): only the region's cells, their boxes clipped
// to the region, which is the root. Within the region, a plane splits a clipped box as it splits
// the whole one, so the bricks are those the whole mesh's tree would have below that node.
KdBricks splitRegionIntoBricks(const BrickTables& t, const CellSizes& cellSizes,
                               std::span<const std::uint8_t> inRegion, const BoundingBox& region,
                               const TsfslBuildOptions& options, BrickScratches& scratch) {
    std::vector<Label> regionCells; // ascending, so their bricks' lists stay sorted when mapped
    std::vector<BoundingBox> boxes;
    std::vector<double> weight;
    for (std::size_t c = 0; c < inRegion.size(); ++c) {
        if (!inRegion[c]) continue;
        regionCells.push_back(static_cast<Label>(c));
        const BoundingBox& b = cellSizes.boxes[c];
        boxes.push_back({max(b.lo, region.lo), min(b.hi, region.hi)});
        weight.push_back(cellSizes.vertexWeight[c]);
    }
    BrickingOptions bo = brickingOptions(options);
    bo.root = region;
    const BrickMeasure measure = [&](std::span<const Label> cells) {
        std::vector<Label> mapped(cells.size());
        for (std::size_t i = 0; i < cells.size(); ++i)
            mapped[i] = regionCells[static_cast<std::size_t>(cells[i])];
        return measureBrick(t, mapped, scratch.local());
    };
    KdBricks kd = buildKdBricksConsuming(std::move(boxes), std::move(weight), bo, measure);
    for (Label& c : kd.cells)
        c = regionCells[static_cast<std::size_t>(c)];
    return kd;
}

// The kD tree as the file stores it: split planes on the position grid, like brick boxes.
std::vector<format::KdNode> fileNodes(const KdBricks& kd, const PositionGrid& grid) {
    std::vector<format::KdNode> nodes;
    for (const KdTreeNode& n : kd.nodes)
        nodes.push_back({n.axis, n.axis < 3 ? grid.snap(n.split, n.axis) : n.split, n.low, n.high});
    return nodes;
}

// Every brick, built in parallel (and validated with `options.validate`), handed to the sink in
// brick order (a deterministic file); adds the bricks' figures to `rep`.
void buildBricks(const BrickTables& t, const KdBricks& kd, const TsfslBuildOptions& options,
                 const std::vector<format::FieldInfo>& fields, BrickScratches& scratch,
                 const TsfslBrickSink& sink, TsfslBuildReport& rep) {
    struct Built {
        std::uint32_t index = 0;
        std::shared_ptr<Brick> brick;
        BrickStats stats;
    };
    const auto nBricks = static_cast<std::uint32_t>(kd.nBricks());
    std::uint32_t nextIndex = 0;
    reportProgress(options, "building bricks", 0, nBricks);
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
                        format::validateBrick(*r.brick, fields.size(), fields,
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
                reportProgress(options, "building bricks", r.index + 1, nBricks);
            }));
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

std::int64_t standardRepresentationBytes(const TsfslBuildReport& rep,
                                         std::span<const format::FieldInfo> fields) {
    const std::int64_t f = rep.internalFaces, b = rep.boundaryFaces, c = rep.cells;
    std::int64_t fieldBytes = 0;
    for (const format::FieldInfo& info : fields)
        fieldBytes += 4 * (info.centring == format::Centring::Cell ? c : rep.points);
    return 4 * (2 * (f + b)) + 4 * ((b + 2 * f) + c + 1) + 4 * (rep.faceVertexRefs + f + b + 1) +
           12 * rep.points + fieldBytes;
}

namespace {

// buildTsfsl; with `consumed` (the same mesh), renumbering frees the input as it goes.
TsfslBuild build(const PolyMesh& input, PolyMesh* consumed, const TsfslBuildOptions& options,
                 const TsfslBrickSink& sink) {
    const auto tStart = Clock::now();
    checkOptions(input, options);
    if (const TsfslPart* p = options.part;
        p && (p->inRegion.size() != static_cast<std::size_t>(input.nCells) ||
              p->home.size() != static_cast<std::size_t>(input.nCells) ||
              p->globalCell.size() != static_cast<std::size_t>(input.nCells)))
        throw std::invalid_argument("the part's cell lists do not match its mesh's " +
                                    std::to_string(input.nCells) + " cells");
    TsfslBuild out;
    TsfslBuildReport& rep = out.report;
    const std::vector<TsfslFieldSource> fields = selectTsfslFields(input, options);

    // Every later stage walks the mesh region by region: renumber it so that regions are
    // contiguous in memory (MeshLocality.hpp); bricks store the input's cell ids.
    auto t0 = Clock::now();
    MeshRenumbering renumbering;
    PolyMesh renumbered;
    if (options.renumber)
        renumbered = consumed ? renumberForLocality(std::move(*consumed), &renumbering)
                              : renumberForLocality(input, &renumbering);
    std::vector<Label>().swap(renumbering.oldPoint); // (bricks name cells, not points, by input id)
    const PolyMesh& mesh = options.renumber ? renumbered : input;
    rep.renumberSeconds = secondsSince(t0);
    for (const TsfslFieldSource& f : fields)
        out.fields.push_back(f.info);
    rep.cells = mesh.nCells;
    rep.faces = mesh.nFaces();
    rep.internalFaces = mesh.nInternalFaces;
    rep.boundaryFaces = mesh.nBoundaryFaces();
    rep.points = mesh.nPoints();

    // A part's cells are stored by their ids in the whole mesh, and bricked only in its region.
    const TsfslPart* part = options.part;
    std::vector<Label> globalCell;
    std::vector<std::uint8_t> inRegion, home, ownedFaces;
    if (part) {
        globalCell.resize(static_cast<std::size_t>(mesh.nCells));
        inRegion.resize(static_cast<std::size_t>(mesh.nCells));
        home.resize(static_cast<std::size_t>(mesh.nCells));
        for (std::size_t c = 0; c < globalCell.size(); ++c) {
            const std::size_t old =
                options.renumber ? static_cast<std::size_t>(renumbering.oldCell[c]) : c;
            globalCell[c] = part->globalCell[old];
            inRegion[c] = part->inRegion[old];
            home[c] = part->home[old];
        }
        // The faces the part counts in its face figures: those whose cell of the lower whole-mesh
        // id is at home here. Every cell is at home in one part, and the part's halo holds every
        // cell next to its region, so each face of the whole mesh counts once, as internal or
        // boundary as it is there. (Not the owner: renumbering may swap a face's cells.)
        ownedFaces.resize(static_cast<std::size_t>(mesh.nFaces()));
        for (std::size_t f = 0; f < ownedFaces.size(); ++f) {
            auto first = static_cast<std::size_t>(mesh.owner[f]);
            if (const Label n = mesh.neighbour[f];
                n != kNoCell && globalCell[static_cast<std::size_t>(n)] < globalCell[first])
                first = static_cast<std::size_t>(n);
            ownedFaces[f] = home[first];
        }
    }

    // triangulate
    reportProgress(options, "triangulating faces", 0, 1);
    t0 = Clock::now();
    const FaceTriangulation tri = triangulateFaces(mesh);
    if (!part) rep.faceSplits = tri.counts;
    for (std::size_t f = 0; f < ownedFaces.size(); ++f) // (a part: its own faces only)
        rep.faceSplits[static_cast<std::size_t>(tri.split[f])] += ownedFaces[f];
    rep.triangulateSeconds = secondsSince(t0);

    // face records and cell sizes, then the kD tree (timed together as "bricking")
    t0 = Clock::now();
    const CellFaces cellFaces = buildCellFaces(mesh);
    rep.cellShapes = countCellShapes(mesh, cellFaces);
    const FaceRecordSizes records =
        measureFaceRecords(mesh, tri, options.indexBits, part ? &ownedFaces : nullptr);
    rep.equivalentTetrahedra = records.equivalentTetrahedra;
    rep.faceVertexRefs = records.faceVertexRefs;
    if (!part) rep.standardBytes = standardRepresentationBytes(rep, out.fields); // (a part: 0)
    const BrickTables t{mesh,
                        cellFaces,
                        tri,
                        records.words,
                        fields,
                        options.indexBits,
                        part               ? &globalCell
                        : options.renumber ? &renumbering.oldCell
                                           : nullptr,
                        part ? part->grid : tsfslPositionGrid(mesh)};
    BrickScratches scratch;
    const KdBricks kd = [&] {
        CellSizes cellSizes = measureCells(mesh, cellFaces, tri);
        reportProgress(options, "bricking", 0, 1);
        return part ? splitRegionIntoBricks(t, cellSizes, inRegion, part->region, options, scratch)
                    : splitIntoBricks(t, std::move(cellSizes), options, scratch);
    }();
    rep.brickingSeconds = secondsSince(t0);
    rep.bricks = static_cast<std::int64_t>(kd.nBricks());
    rep.brickCells = static_cast<std::int64_t>(kd.cells.size());
    const auto bricked =
        part ? static_cast<Label>(std::count(inRegion.begin(), inRegion.end(), 1)) : mesh.nCells;
    rep.cellOverhead = kd.cellOverhead(bricked);
    rep.kdDepth = kd.depth;
    out.nodes = fileNodes(kd, t.grid);

    // bricks: submesh, face sequences, TSFSL array, fields (BrickBuilder.hpp)
    t0 = Clock::now();
    buildBricks(t, kd, options, out.fields, scratch, sink, rep);
    rep.bricksSeconds = secondsSince(t0);
    rep.totalSeconds = secondsSince(tStart);
    return out;
}

} // namespace

TsfslBuild buildTsfsl(const PolyMesh& mesh, const TsfslBuildOptions& options,
                      const TsfslBrickSink& sink) {
    return build(mesh, nullptr, options, sink);
}

TsfslBuild buildTsfsl(PolyMesh&& mesh, const TsfslBuildOptions& options,
                      const TsfslBrickSink& sink) {
    return build(mesh, &mesh, options, sink);
}

PositionGrid tsfslPositionGrid(const PolyMesh& mesh) {
    Vec3 lo = mesh.points.empty() ? Vec3{} : mesh.points[0], hi = lo;
    for (const Vec3& p : mesh.points)
        lo = min(lo, p), hi = max(hi, p);
    return tsfslPositionGrid(lo, hi);
}

PositionGrid tsfslPositionGrid(const Vec3& lo, const Vec3& hi) {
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
