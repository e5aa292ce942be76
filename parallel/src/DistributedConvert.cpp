#include "tsfsl/parallel/DistributedConvert.hpp"

#include "BrickMessage.hpp"
#include "CellExchange.hpp"
#include "MpiExchange.hpp"
#include "tsfsl/formats/TsfslWriter.hpp"
#include "tsfsl/mesh/CellShape.hpp"
#include "tsfsl/parallel/RegionTree.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sys/resource.h>

namespace tsfsl::parallel {
namespace {

namespace fs = std::filesystem;
using namespace detail;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::int64_t peakRss() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return static_cast<std::int64_t>(u.ru_maxrss) * 1024;
}

// Runs `stage` on this rank, then agrees with every rank on whether all of them succeeded.
template <class Stage> void collectively(Stage&& stage) {
    std::exception_ptr error;
    try {
        stage();
    } catch (...) {
        error = std::current_exception();
    }
    agree(error);
}

Bytes encodeTree(const RegionTree& t) {
    Bytes b;
    putSpan<format::KdNode>(b, t.nodes);
    putSpan<BoundingBox>(b, t.regions);
    return b;
}

RegionTree decodeTree(const Bytes& b) {
    ByteReader r(b);
    RegionTree t;
    t.nodes = r.getVector<format::KdNode>();
    t.regions = r.getVector<BoundingBox>();
    return t;
}

// The region tree's leaves with each rank's tree below them: one tree, depth-first, whose
// leaves number the bricks rank by rank.
std::uint32_t compose(const RegionTree& top, std::uint32_t node,
                      const std::vector<std::vector<format::KdNode>>& below,
                      const std::vector<std::uint32_t>& firstBrick,
                      std::vector<format::KdNode>& out) {
    const format::KdNode n = top.nodes[node];
    const auto at = static_cast<std::uint32_t>(out.size());
    if (n.axis == format::KdNode::kLeaf) {
        for (format::KdNode k : below[n.low]) {
            if (k.axis == format::KdNode::kLeaf)
                k.low += firstBrick[n.low];
            else
                k.low += at, k.high += at;
            out.push_back(k);
        }
        return at;
    }
    out.push_back(n);
    const std::uint32_t low = compose(top, n.low, below, firstBrick, out);
    const std::uint32_t high = compose(top, n.high, below, firstBrick, out);
    out[at].low = low, out[at].high = high;
    return at;
}

// Depth of each region's leaf in the region tree.
void leafDepths(const RegionTree& t, std::uint32_t node, int depth, std::vector<int>& out) {
    const format::KdNode& n = t.nodes[node];
    if (n.axis == format::KdNode::kLeaf) {
        out[n.low] = depth;
        return;
    }
    leafDepths(t, n.low, depth + 1, out);
    leafDepths(t, n.high, depth + 1, out);
}

// What each rank tells rank 0 after its build.
struct BuildSummary {
    TsfslBuildReport report;
    std::uint64_t bricks = 0;
};

} // namespace

DistributedConvertResult convertDecomposedCase(const fs::path& caseDir, const fs::path& output,
                                               const OpenFoamReadOptions& read,
                                               const TsfslBuildOptions& build) {
    const auto tStart = Clock::now();
    const int me = worldRank(), nRanks = worldSize();
    RankReport rr;
    DistributedConvertResult result;

    // 1. read this rank's share of the subdomains
    auto t0 = Clock::now();
    std::vector<Subdomain> subs;
    std::array<std::int64_t, kCellShapeCount> shapes{};
    std::int64_t internalFaces = 0, maxFace = -1, maxPoint = -1;
    collectively([&] {
        const std::vector<fs::path> dirs = processorDirectories(caseDir);
        const std::size_t nDirs = dirs.size();
        // contiguous shares, rounded up: rank 0 reads processor0 even with more ranks than
        // subdomains
        const auto share = [&](int r) {
            return (nDirs * static_cast<std::size_t>(r) + static_cast<std::size_t>(nRanks) - 1) /
                   static_cast<std::size_t>(nRanks);
        };
        const std::size_t first = share(me), last = share(me + 1);
        for (std::size_t i = first; i < last; ++i) {
            Subdomain s;
            s.read = readOpenFoamProcessor(dirs[i], read);
            s.name = dirs[i].filename().string();
            prepareSubdomain(s);
            subs.push_back(std::move(s));
        }
    });
    CaseLayout layout;
    {
        Bytes b;
        if (me == 0) b = encodeLayout(caseLayoutOf(subs.at(0).read.mesh));
        broadcast(b);
        layout = decodeLayout(b);
    }
    collectively([&] {
        for (const Subdomain& s : subs) {
            checkLayout(layout, s.read.mesh, (caseDir / s.name).string());
            const PolyMesh& m = s.read.mesh;
            rr.cellsRead += m.nCells;
            const auto counts = countCellShapes(m, s.cellFaces);
            for (std::size_t k = 0; k < shapes.size(); ++k)
                shapes[k] += counts[k];
            // a processor face is in two subdomains: count it on its owner's side
            internalFaces += m.nInternalFaces;
            for (const Label a : s.read.faceAddressing)
                maxFace = std::max<std::int64_t>(maxFace, std::abs(a) - 1);
            for (const Patch& p : m.patches)
                if (isProcessorPatch(p))
                    for (Label f = p.start; f < p.start + p.size; ++f)
                        internalFaces += s.read.faceAddressing[static_cast<std::size_t>(f)] > 0;
            for (const Label g : s.read.pointAddressing)
                maxPoint = std::max<std::int64_t>(maxPoint, g);
        }
    });
    rr.subdomains = static_cast<std::int32_t>(subs.size());
    rr.readSeconds = secondsSince(t0);

    // 2. the regions: the whole mesh's box and grid, the top planes on a sample of cell boxes
    t0 = Clock::now();
    double lo[3], hi[3];
    std::fill(lo, lo + 3, std::numeric_limits<double>::infinity());
    std::fill(hi, hi + 3, -std::numeric_limits<double>::infinity());
    double plo[3], phi[3];
    std::copy(lo, lo + 3, plo), std::copy(hi, hi + 3, phi);
    std::vector<BoundingBox> mineSample;
    {
        std::size_t nBoxes = 0;
        for (const Subdomain& s : subs)
            nBoxes += s.cellBoxes.size();
        const std::size_t cap =
            std::max<std::size_t>(512, 65536 / static_cast<std::size_t>(nRanks));
        const std::size_t stride = std::max<std::size_t>(1, (nBoxes + cap - 1) / cap);
        std::size_t k = 0;
        for (const Subdomain& s : subs) {
            for (const Vec3& p : s.read.mesh.points)
                for (int a = 0; a < 3; ++a)
                    plo[a] = std::min(plo[a], p[a]), phi[a] = std::max(phi[a], p[a]);
            for (const BoundingBox& b : s.cellBoxes) {
                if (!b.empty())
                    for (int a = 0; a < 3; ++a)
                        lo[a] = std::min(lo[a], b.lo[a]), hi[a] = std::max(hi[a], b.hi[a]);
                if (k++ % stride == 0) mineSample.push_back(b);
            }
        }
    }
    minMaxOf(lo, hi);
    minMaxOf(plo, phi);
    const PositionGrid grid = tsfslPositionGrid({plo[0], plo[1], plo[2]}, {phi[0], phi[1], phi[2]});
    RegionTree tree;
    {
        Bytes sample;
        putSpan<BoundingBox>(sample, mineSample);
        const std::vector<Bytes> all = gatherToRoot(sample);
        Bytes encoded;
        collectively([&] {
            if (me != 0) return;
            std::vector<BoundingBox> boxes;
            for (const Bytes& b : all) {
                ByteReader r(b);
                const std::vector<BoundingBox> v = r.getVector<BoundingBox>();
                boxes.insert(boxes.end(), v.begin(), v.end());
            }
            BoundingBox root;
            root.lo = {lo[0], lo[1], lo[2]}, root.hi = {hi[0], hi[1], hi[2]};
            encoded = encodeTree(buildRegionTree(boxes, root, nRanks, grid));
        });
        broadcast(encoded);
        tree = decodeTree(encoded);
    }
    rr.regionSeconds = secondsSince(t0);

    // 3. the exchange: processor faces joined, then each region's cells (and halo) to its rank
    t0 = Clock::now();
    collectively([&] { joinProcessorFaces(subs); });
    std::vector<Bytes> messages;
    collectively([&] { messages = cellMessages(subs, tree, layout); });
    std::vector<Subdomain>().swap(subs);
    messages = exchange(std::move(messages));
    AssembledPart part;
    collectively([&] {
        part = assemblePart(std::move(messages), layout, tree.regions[static_cast<std::size_t>(me)],
                            grid);
        if (part.regionCells == 0)
            throw std::runtime_error("region " + std::to_string(me) +
                                     " of the kD tree holds no cells: run on fewer ranks");
    });
    std::vector<Bytes>().swap(messages);
    rr.regionCells = part.regionCells;
    rr.haloCells = part.haloCells;
    rr.exchangeSeconds = secondsSince(t0);

    // 4. build this rank's bricks
    t0 = Clock::now();
    TsfslBuildOptions options = build;
    options.part = &part.part;
    if (me != 0) options.progress = nullptr;
    std::vector<Bytes> bricks;
    TsfslBuild built;
    std::vector<TsfslFieldSource> fields;
    collectively([&] {
        fields = selectTsfslFields(part.mesh, options);
        // (consumed: its renumbered copy replaces it; its field names stay for the metadata)
        built = buildTsfsl(std::move(part.mesh), options,
                           [&](std::uint32_t index, format::Brick&& brick) {
                               if (bricks.size() <= index) bricks.resize(index + 1);
                               putBrick(bricks[index], brick);
                           });
    });
    rr.bricks = static_cast<std::int64_t>(bricks.size());
    rr.buildSeconds = secondsSince(t0);

    // 5. rank 0 writes: its bricks, then each rank's, as they come
    t0 = Clock::now();
    Bytes summary;
    put(summary, BuildSummary{built.report, bricks.size()});
    putSpan<format::KdNode>(summary, built.nodes);
    const std::vector<Bytes> summaries = gatherToRoot(summary);
    const std::int64_t totalCells = sumOf(rr.cellsRead);
    const std::int64_t totalInternal = sumOf(internalFaces);
    const std::int64_t totalFaces = maxOf(maxFace) + 1, totalPoints = maxOf(maxPoint) + 1;
    std::array<std::int64_t, kCellShapeCount> totalShapes{};
    for (std::size_t k = 0; k < shapes.size(); ++k)
        totalShapes[k] = sumOf(shapes[k]);
    std::exception_ptr writeError;
    if (me == 0) {
        std::vector<std::vector<format::KdNode>> below(static_cast<std::size_t>(nRanks));
        std::vector<std::uint32_t> firstBrick(static_cast<std::size_t>(nRanks) + 1, 0);
        TsfslBuildReport& rep = result.file.build;
        rep.cells = totalCells, rep.faces = totalFaces, rep.internalFaces = totalInternal;
        rep.boundaryFaces = totalFaces - totalInternal, rep.points = totalPoints;
        rep.cellShapes = totalShapes;
        std::vector<int> depths(static_cast<std::size_t>(nRanks), 0);
        leafDepths(tree, 0, 0, depths);
        for (int r = 0; r < nRanks; ++r) {
            ByteReader rd(summaries[static_cast<std::size_t>(r)]);
            const auto s = rd.get<BuildSummary>();
            below[static_cast<std::size_t>(r)] = rd.getVector<format::KdNode>();
            firstBrick[static_cast<std::size_t>(r) + 1] =
                firstBrick[static_cast<std::size_t>(r)] + static_cast<std::uint32_t>(s.bricks);
            const TsfslBuildReport& b = s.report;
            rep.bricks += b.bricks, rep.brickCells += b.brickCells, rep.brickFaces += b.brickFaces;
            rep.brickVertices += b.brickVertices, rep.brickWords += b.brickWords;
            rep.links += b.links, rep.repairedCells += b.repairedCells;
            // (each rank counts the faces whose owner is in its region: TsfslBuildOptions::part)
            rep.equivalentTetrahedra += b.equivalentTetrahedra;
            rep.faceVertexRefs += b.faceVertexRefs;
            for (std::size_t k = 0; k < rep.faceSplits.size(); ++k)
                rep.faceSplits[k] += b.faceSplits[k];
            rep.longestChain = std::max(rep.longestChain, b.longestChain);
            for (std::size_t k = 0; k < rep.bricksByKind.size(); ++k)
                rep.bricksByKind[k] += b.bricksByKind[k];
            rep.kdDepth = std::max(rep.kdDepth, b.kdDepth + depths[static_cast<std::size_t>(r)]);
            rep.renumberSeconds = std::max(rep.renumberSeconds, b.renumberSeconds);
            rep.triangulateSeconds = std::max(rep.triangulateSeconds, b.triangulateSeconds);
            rep.brickingSeconds = std::max(rep.brickingSeconds, b.brickingSeconds);
            rep.bricksSeconds = std::max(rep.bricksSeconds, b.bricksSeconds);
        }
        std::vector<format::FieldInfo> infos;
        for (const TsfslFieldSource& f : fields)
            infos.push_back(f.info);
        rep.standardBytes = standardRepresentationBytes(rep, infos);
        rep.cellOverhead = totalCells > 0 ? static_cast<double>(rep.brickCells - totalCells) /
                                                static_cast<double>(totalCells)
                                          : 0;
        std::vector<format::KdNode> nodes;
        compose(tree, 0, below, firstBrick, nodes);

        // the writer goes on taking every rank's bricks after a failure, so that none waits
        std::unique_ptr<format::TsfslWriter> writer;
        const auto attempt = [&](auto&& step) {
            if (writeError) return;
            try {
                step();
            } catch (...) {
                writeError = std::current_exception();
            }
        };
        attempt([&] {
            writer = std::make_unique<format::TsfslWriter>(output.string(), !options.validate);
            for (const format::FieldInfo& f : infos)
                result.file.fieldNames.push_back(f.name);
            writer->writeFields(infos);
        });
        for (int r = 0; r < nRanks; ++r) {
            const std::uint32_t count = firstBrick[static_cast<std::size_t>(r) + 1] -
                                        firstBrick[static_cast<std::size_t>(r)];
            for (std::uint32_t i = 0; i < count; ++i) {
                Bytes b;
                if (r == 0)
                    b.swap(bricks[i]);
                else
                    b = receive(r);
                attempt([&] {
                    ByteReader rd(b);
                    writer->writeBrick(firstBrick[static_cast<std::size_t>(r)] + i, getBrick(rd));
                });
            }
        }
        attempt([&] {
            result.file.creationSeconds = secondsSince(tStart) - rr.readSeconds;
            const TsfslSourceInfo source{caseDir.string(), "OpenFOAM",
                                         "decomposed, " + std::to_string(nRanks) + " ranks"};
            result.file.metadata =
                tsfslMetadata(result.file, source, fields, part.mesh.fields, options);
            writer->finish(nodes, result.file.metadata);
            result.file.fileBytes = writer->bytesWritten();
        });
        writer.reset();
    } else {
        for (const Bytes& b : bricks)
            send(b, 0);
    }
    std::vector<Bytes>().swap(bricks);
    agree(writeError);
    rr.writeSeconds = secondsSince(t0);
    rr.peakRssBytes = peakRss();

    Bytes mine;
    put(mine, rr);
    const std::vector<Bytes> reports = gatherToRoot(mine);
    if (me == 0)
        for (const Bytes& b : reports) {
            ByteReader rd(b);
            result.ranks.push_back(rd.get<RankReport>());
        }
    else
        result.ranks.push_back(rr);
    result.seconds = secondsSince(tStart);
    return result;
}

} // namespace tsfsl::parallel
