#include "CellExchange.hpp"

#include "MpiExchange.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <tbb/parallel_sort.h>

namespace tsfsl::parallel::detail {
namespace {

using Box6 = std::array<double, 6>;

Box6 toArray(const BoundingBox& b) {
    return {b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z};
}
BoundingBox fromArray(const Box6& a) {
    BoundingBox b;
    b.lo = {a[0], a[1], a[2]};
    b.hi = {a[3], a[4], a[5]};
    return b;
}

void putString(Bytes& b, const std::string& s) {
    putSpan<char>(b, {s.data(), s.size()});
}
std::string getString(ByteReader& r) {
    const std::vector<char> v = r.getVector<char>();
    return {v.begin(), v.end()};
}

// A cell's flags as it travels: in the receiving rank's region (else in its halo), and that
// region is the first of the cell's (TsfslPart::home).
constexpr std::uint8_t kInRegion = 1, kHome = 2;

// One face as it travels: the whole mesh's face id, owner, neighbour (kNoCell: a boundary face)
// and patch (-1: internal), its points in the whole mesh's orientation.
struct FaceHeader {
    Label face, owner, neighbour, patch;
    std::uint32_t nPoints;
};

// The indices 0..n-1 in order of key(i), ties by index: sorted as (key, index) pairs, which
// reads each key once instead of at every comparison.
template <class Key> std::vector<std::size_t> orderBy(std::size_t n, Key&& key) {
    std::vector<std::pair<Label, std::uint32_t>> pairs(n);
    for (std::size_t i = 0; i < n; ++i)
        pairs[i] = {key(i), static_cast<std::uint32_t>(i)};
    tbb::parallel_sort(pairs.begin(), pairs.end());
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i)
        order[i] = pairs[i].second;
    return order;
}

} // namespace

CaseLayout caseLayoutOf(const PolyMesh& m) {
    CaseLayout l;
    for (const Patch& p : m.patches)
        if (!isProcessorPatch(p)) l.patches.push_back({p.name, p.type, 0, 0, {}});
    for (const Field& f : m.fields)
        l.fields.push_back({f.name, f.units, f.centring, f.components});
    return l;
}

Bytes encodeLayout(const CaseLayout& l) {
    Bytes b;
    put<std::uint64_t>(b, l.patches.size());
    for (const Patch& p : l.patches)
        putString(b, p.name), putString(b, p.type);
    put<std::uint64_t>(b, l.fields.size());
    for (const CaseLayout::FieldLayout& f : l.fields) {
        putString(b, f.name), putString(b, f.units);
        put(b, f.centring), put(b, f.components);
    }
    return b;
}

CaseLayout decodeLayout(const Bytes& bytes) {
    ByteReader r(bytes);
    CaseLayout l;
    l.patches.resize(r.get<std::uint64_t>());
    for (Patch& p : l.patches)
        p.name = getString(r), p.type = getString(r);
    l.fields.resize(r.get<std::uint64_t>());
    for (CaseLayout::FieldLayout& f : l.fields) {
        f.name = getString(r), f.units = getString(r);
        f.centring = r.get<FieldCentring>(), f.components = r.get<int>();
    }
    return l;
}

void checkLayout(const CaseLayout& l, const PolyMesh& m, const std::string& where) {
    const CaseLayout mine = caseLayoutOf(m);
    if (mine.patches.size() != l.patches.size())
        throw std::runtime_error(where + ": " + std::to_string(mine.patches.size()) +
                                 " patches besides processor patches, processor0 has " +
                                 std::to_string(l.patches.size()) +
                                 " (every subdomain has the whole mesh's patches, in order)");
    for (std::size_t i = 0; i < l.patches.size(); ++i)
        if (mine.patches[i].name != l.patches[i].name)
            throw std::runtime_error(where + ": patch " + std::to_string(i) + " is " +
                                     mine.patches[i].name + ", in processor0 " + l.patches[i].name);
    for (std::size_t i = 0; i < m.patches.size(); ++i)
        if (!isProcessorPatch(m.patches[i]) && i >= l.patches.size())
            throw std::runtime_error(where + ": patch " + m.patches[i].name +
                                     " comes after a processor patch");
    if (mine.fields.size() != l.fields.size())
        throw std::runtime_error(where + ": " + std::to_string(mine.fields.size()) +
                                 " fields, processor0 has " + std::to_string(l.fields.size()));
    for (std::size_t i = 0; i < l.fields.size(); ++i)
        if (mine.fields[i].name != l.fields[i].name ||
            mine.fields[i].centring != l.fields[i].centring ||
            mine.fields[i].components != l.fields[i].components)
            throw std::runtime_error(where + ": field " + mine.fields[i].name +
                                     " differs from processor0's " + l.fields[i].name);
}

void prepareSubdomain(Subdomain& s) {
    const PolyMesh& m = s.read.mesh;
    s.cellFaces = buildCellFaces(m);
    s.cellBoxes.assign(static_cast<std::size_t>(m.nCells), BoundingBox{});
    for (Label f = 0; f < m.nFaces(); ++f) {
        BoundingBox fb;
        for (const Label p : m.face(f))
            fb.add(m.points[static_cast<std::size_t>(p)]);
        for (const Label c :
             {m.owner[static_cast<std::size_t>(f)], m.neighbour[static_cast<std::size_t>(f)]}) {
            if (c == kNoCell) continue;
            BoundingBox& b = s.cellBoxes[static_cast<std::size_t>(c)];
            b.add(fb.lo), b.add(fb.hi);
        }
    }
    s.otherCell.assign(static_cast<std::size_t>(m.nFaces()), kNoCell);
    s.otherBox.assign(static_cast<std::size_t>(m.nFaces()), BoundingBox{});
}

void joinProcessorFaces(std::vector<Subdomain>& subs) {
    const int n = worldSize();
    // to rank (face % n): the face, this side's cell and box, and where the answer goes
    struct Entry {
        Label face, cell;
        std::int32_t sub, localFace;
        Box6 box;
    };
    std::vector<Bytes> out(static_cast<std::size_t>(n));
    for (std::size_t si = 0; si < subs.size(); ++si) {
        const PolyMesh& m = subs[si].read.mesh;
        for (const Patch& p : m.patches) {
            if (!isProcessorPatch(p)) continue;
            for (Label f = p.start; f < p.start + p.size; ++f) {
                const auto fi = static_cast<std::size_t>(f);
                const Label g = std::abs(subs[si].read.faceAddressing[fi]) - 1;
                const Label c = m.owner[fi];
                put(out[static_cast<std::size_t>(g % n)],
                    Entry{g, subs[si].read.cellAddressing[static_cast<std::size_t>(c)],
                          static_cast<std::int32_t>(si), f,
                          toArray(subs[si].cellBoxes[static_cast<std::size_t>(c)])});
            }
        }
    }
    std::vector<Bytes> in = exchange(std::move(out));
    struct Got {
        Entry e;
        int from;
    };
    std::vector<Got> got;
    for (std::size_t r = 0; r < in.size(); ++r) {
        ByteReader rd(in[r]);
        while (!rd.done())
            got.push_back({rd.get<Entry>(), static_cast<int>(r)});
        Bytes().swap(in[r]);
    }
    std::sort(got.begin(), got.end(),
              [](const Got& a, const Got& b) { return a.e.face < b.e.face; });
    std::vector<Bytes> answers(static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < got.size();) {
        if (i + 1 >= got.size() || got[i + 1].e.face != got[i].e.face ||
            (i + 2 < got.size() && got[i + 2].e.face == got[i].e.face))
            throw std::runtime_error("face " + std::to_string(got[i].e.face) +
                                     " of the whole mesh is on a processor patch of " +
                                     (i + 1 < got.size() && got[i + 1].e.face == got[i].e.face
                                          ? "more than two subdomains"
                                          : "one subdomain only") +
                                     ": the decomposition is incomplete");
        for (int side = 0; side < 2; ++side) {
            const Got& me = got[i + static_cast<std::size_t>(side)];
            const Got& other = got[i + 1 - static_cast<std::size_t>(side)];
            Entry answer = other.e;
            answer.sub = me.e.sub, answer.localFace = me.e.localFace;
            put(answers[static_cast<std::size_t>(me.from)], answer);
        }
        i += 2;
    }
    std::vector<Bytes> back = exchange(std::move(answers));
    for (const Bytes& b : back) {
        ByteReader rd(b);
        while (!rd.done()) {
            const auto e = rd.get<Entry>();
            Subdomain& s = subs.at(static_cast<std::size_t>(e.sub));
            s.otherCell.at(static_cast<std::size_t>(e.localFace)) = e.cell;
            s.otherBox.at(static_cast<std::size_t>(e.localFace)) = fromArray(e.box);
        }
    }
}

std::vector<Bytes> cellMessages(const std::vector<Subdomain>& subs, const RegionTree& tree,
                                const CaseLayout& layout) {
    const std::size_t nRanks = tree.regions.size();
    std::size_t cellValues = 0, pointValues = 0; // doubles per cell and per point
    for (const CaseLayout::FieldLayout& f : layout.fields)
        (f.centring == FieldCentring::Cell ? cellValues : pointValues) +=
            static_cast<std::size_t>(f.components);
    // Per rank: the cell count and its cells, the face count and the faces they have, the point
    // count and the points those use (faces and points once per subdomain).
    // Pass 1 finds each cell's ranks and the bytes each rank gets, so that pass 2 writes every
    // message into a buffer of its final size.
    struct Plan {
        std::vector<std::uint32_t> offsets{0};
        std::vector<std::int32_t> targets; // per cell, its ranks; negative: -(rank + 1) as halo
    };
    std::vector<Plan> plans(subs.size());
    std::vector<std::uint64_t> bytes(nRanks, 0), cellCount(nRanks, 0), pointCount(nRanks, 0);
    std::vector<int> regions, targets, scratch;
    std::vector<std::vector<std::uint8_t>> pointSent(nRanks), faceSent(nRanks);
    // [sub * nRanks + rank]: the points and faces that rank gets from that subdomain
    std::vector<std::vector<Label>> pointsOf(nRanks * subs.size()), facesOf(nRanks * subs.size());
    for (std::size_t si = 0; si < subs.size(); ++si) {
        const Subdomain& s = subs[si];
        const PolyMesh& m = s.read.mesh;
        // the regions of each cell, once (CSR)
        std::vector<std::uint32_t> regOff{0};
        std::vector<int> reg;
        for (Label c = 0; c < m.nCells; ++c) {
            regionsOf(tree, s.cellBoxes[static_cast<std::size_t>(c)], regions);
            reg.insert(reg.end(), regions.begin(), regions.end());
            regOff.push_back(static_cast<std::uint32_t>(reg.size()));
        }
        const auto regionsOfCell = [&](Label c) {
            return std::span<const int>(reg.data() + regOff[static_cast<std::size_t>(c)],
                                        reg.data() + regOff[static_cast<std::size_t>(c) + 1]);
        };
        for (std::vector<std::uint8_t>& sent : pointSent)
            sent.assign(m.points.size(), 0);
        for (std::vector<std::uint8_t>& sent : faceSent)
            sent.assign(static_cast<std::size_t>(m.nFaces()), 0);
        Plan& plan = plans[si];
        for (Label c = 0; c < m.nCells; ++c) {
            // where the cell goes: its regions, and those of its neighbours (as halo)
            const std::span<const int> own = regionsOfCell(c);
            targets.assign(own.begin(), own.end());
            for (const Label f : s.cellFaces.of(c)) {
                const auto fi = static_cast<std::size_t>(f);
                if (m.neighbour[fi] != kNoCell) {
                    const Label o = m.owner[fi] == c ? m.neighbour[fi] : m.owner[fi];
                    const std::span<const int> r = regionsOfCell(o);
                    targets.insert(targets.end(), r.begin(), r.end());
                } else if (s.otherCell[fi] != kNoCell) { // a processor face
                    regionsOf(tree, s.otherBox[fi], scratch);
                    targets.insert(targets.end(), scratch.begin(), scratch.end());
                }
            }
            std::sort(targets.begin(), targets.end());
            targets.erase(std::unique(targets.begin(), targets.end()), targets.end());
            for (const int t : targets) {
                const auto tu = static_cast<std::size_t>(t);
                plan.targets.push_back(std::binary_search(own.begin(), own.end(), t) ? t : -t - 1);
                ++cellCount[tu];
                std::vector<std::uint8_t>& fSent = faceSent[tu];
                std::vector<std::uint8_t>& pSent = pointSent[tu];
                std::vector<Label>& fList = facesOf[si * nRanks + tu];
                std::vector<Label>& pList = pointsOf[si * nRanks + tu];
                for (const Label f : s.cellFaces.of(c)) {
                    if (fSent[static_cast<std::size_t>(f)]) continue;
                    fSent[static_cast<std::size_t>(f)] = 1;
                    fList.push_back(f);
                    bytes[tu] += sizeof(FaceHeader) +
                                 sizeof(Label) * static_cast<std::size_t>(m.faceSize(f));
                    for (const Label p : m.face(f))
                        if (!pSent[static_cast<std::size_t>(p)]) {
                            pSent[static_cast<std::size_t>(p)] = 1;
                            pList.push_back(p);
                        }
                }
            }
            plan.offsets.push_back(static_cast<std::uint32_t>(plan.targets.size()));
        }
        for (std::size_t t = 0; t < nRanks; ++t)
            pointCount[t] += pointsOf[si * nRanks + t].size();
    }
    std::vector<Bytes> out(nRanks);
    std::vector<std::uint64_t> faceCount(nRanks, 0);
    for (std::size_t si = 0; si < subs.size(); ++si)
        for (std::size_t t = 0; t < nRanks; ++t)
            faceCount[t] += facesOf[si * nRanks + t].size();
    for (std::size_t t = 0; t < nRanks; ++t) {
        out[t].reserve(3 * sizeof(std::uint64_t) + bytes[t] +
                       cellCount[t] * (sizeof(Label) + 1 + cellValues * sizeof(double)) +
                       pointCount[t] *
                           (sizeof(Label) + sizeof(Vec3) + pointValues * sizeof(double)));
        put<std::uint64_t>(out[t], cellCount[t]);
    }

    // pass 2: the cells, then the faces, then the points
    for (std::size_t si = 0; si < subs.size(); ++si) {
        const ProcessorMesh& pm = subs[si].read;
        const PolyMesh& m = pm.mesh;
        const Plan& plan = plans[si];
        for (Label c = 0; c < m.nCells; ++c) {
            const Label gCell = pm.cellAddressing[static_cast<std::size_t>(c)];
            bool homeSent = false; // the targets ascend: the first region is the cell's home
            for (std::uint32_t k = plan.offsets[static_cast<std::size_t>(c)];
                 k < plan.offsets[static_cast<std::size_t>(c) + 1]; ++k) {
                const std::int32_t t = plan.targets[k];
                Bytes& b = out[static_cast<std::size_t>(t >= 0 ? t : -t - 1)];
                put(b, gCell);
                const bool home = t >= 0 && !homeSent;
                homeSent = homeSent || home;
                put<std::uint8_t>(b, (t >= 0 ? kInRegion : 0) | (home ? kHome : 0));
                for (const Field& fl : m.fields)
                    if (fl.centring == FieldCentring::Cell)
                        for (int k2 = 0; k2 < fl.components; ++k2)
                            put(b, fl.values[static_cast<std::size_t>(c) *
                                                 static_cast<std::size_t>(fl.components) +
                                             static_cast<std::size_t>(k2)]);
            }
        }
    }
    for (std::size_t t = 0; t < nRanks; ++t)
        put<std::uint64_t>(out[t], faceCount[t]);
    std::vector<Label> facePoints;
    for (std::size_t si = 0; si < subs.size(); ++si) {
        const Subdomain& s = subs[si];
        const ProcessorMesh& pm = s.read;
        const PolyMesh& m = pm.mesh;
        std::vector<int> patchOf(static_cast<std::size_t>(m.nFaces()), -1);
        for (std::size_t p = 0; p < m.patches.size() && p < layout.patches.size(); ++p)
            for (Label f = m.patches[p].start; f < m.patches[p].start + m.patches[p].size; ++f)
                patchOf[static_cast<std::size_t>(f)] = static_cast<int>(p);
        for (std::size_t t = 0; t < nRanks; ++t) {
            Bytes& b = out[t];
            for (const Label f : facesOf[si * nRanks + t]) {
                const auto fi = static_cast<std::size_t>(f);
                const Label a = pm.faceAddressing[fi];
                const bool flipped = a < 0;
                const Label here = pm.cellAddressing[static_cast<std::size_t>(m.owner[fi])];
                const Label there =
                    m.neighbour[fi] != kNoCell
                        ? pm.cellAddressing[static_cast<std::size_t>(m.neighbour[fi])]
                        : s.otherCell[fi];
                const std::span<const Label> pts = m.face(f);
                put(b, FaceHeader{std::abs(a) - 1, flipped ? there : here, flipped ? here : there,
                                  patchOf[fi], static_cast<std::uint32_t>(pts.size())});
                // reversed as OpenFOAM reverses a face (face::reverseFace): first point kept
                facePoints.clear();
                facePoints.push_back(pts[0]);
                if (flipped)
                    facePoints.insert(facePoints.end(), pts.rbegin(), pts.rend() - 1);
                else
                    facePoints.insert(facePoints.end(), pts.begin() + 1, pts.end());
                for (const Label p : facePoints)
                    put(b, pm.pointAddressing[static_cast<std::size_t>(p)]);
            }
            std::vector<Label>().swap(facesOf[si * nRanks + t]);
        }
    }
    for (std::size_t t = 0; t < nRanks; ++t) {
        Bytes& b = out[t];
        put<std::uint64_t>(b, pointCount[t]);
        for (std::size_t si = 0; si < subs.size(); ++si) {
            const ProcessorMesh& pm = subs[si].read;
            for (const Label p : pointsOf[si * nRanks + t]) {
                put(b, pm.pointAddressing[static_cast<std::size_t>(p)]);
                put(b, pm.mesh.points[static_cast<std::size_t>(p)]);
                for (const Field& fl : pm.mesh.fields)
                    if (fl.centring == FieldCentring::Point)
                        for (int k = 0; k < fl.components; ++k)
                            put(b, fl.values[static_cast<std::size_t>(p) *
                                                 static_cast<std::size_t>(fl.components) +
                                             static_cast<std::size_t>(k)]);
            }
            std::vector<Label>().swap(pointsOf[si * nRanks + t]);
        }
    }
    return out;
}

AssembledPart assemblePart(std::vector<Bytes>&& messages, const CaseLayout& layout,
                           const BoundingBox& region, const PositionGrid& grid) {
    std::size_t cellComponents = 0, pointComponents = 0;
    for (const CaseLayout::FieldLayout& f : layout.fields)
        (f.centring == FieldCentring::Cell ? cellComponents : pointComponents) +=
            static_cast<std::size_t>(f.components);
    struct CellIn {
        Label global;
        std::uint8_t flags; // kInRegion, kHome
        std::size_t values; // first of its cellComponents values
    };
    struct FaceIn {
        FaceHeader h;
        std::size_t points; // first of its h.nPoints labels in `labels`
    };
    std::vector<CellIn> cells;
    std::vector<FaceIn> faces;
    std::vector<Label> labels;
    std::vector<double> cellValues, pointValues;
    std::vector<std::pair<Label, Vec3>> points;
    // Reserved from the bytes that came, as bounds: a face takes at least 32 bytes, a label 4
    // (pages reserved and never written cost no memory).
    std::size_t total = 0;
    for (const Bytes& msg : messages)
        total += msg.size();
    faces.reserve(total / (sizeof(FaceHeader) + 3 * sizeof(Label)));
    labels.reserve(total / sizeof(Label));
    for (Bytes& msg : messages) {
        ByteReader r(msg);
        const auto nc = r.get<std::uint64_t>();
        cells.reserve(cells.size() + nc);
        cellValues.reserve(cellValues.size() + nc * cellComponents);
        for (std::uint64_t i = 0; i < nc; ++i) {
            CellIn c{};
            c.global = r.get<Label>();
            c.flags = r.get<std::uint8_t>();
            c.values = cellValues.size();
            for (std::size_t k = 0; k < cellComponents; ++k)
                cellValues.push_back(r.get<double>());
            cells.push_back(c);
        }
        const auto nf = r.get<std::uint64_t>();
        for (std::uint64_t i = 0; i < nf; ++i) {
            FaceIn f{r.get<FaceHeader>(), labels.size()};
            for (std::uint32_t v = 0; v < f.h.nPoints; ++v)
                labels.push_back(r.get<Label>());
            faces.push_back(f);
        }
        const auto np = r.get<std::uint64_t>();
        points.reserve(points.size() + np);
        pointValues.reserve(pointValues.size() + np * pointComponents);
        for (std::uint64_t i = 0; i < np; ++i) {
            const auto g = r.get<Label>();
            points.emplace_back(g, r.get<Vec3>());
            for (std::size_t k = 0; k < pointComponents; ++k)
                pointValues.push_back(r.get<double>());
        }
        if (!r.done()) throw std::runtime_error("a cell message has bytes left over");
        Bytes().swap(msg);
    }

    AssembledPart out;
    PolyMesh& mesh = out.mesh;
    // cells in the whole mesh's order (so owner < neighbour stays true)
    std::vector<std::size_t> cellOrder =
        orderBy(cells.size(), [&](std::size_t i) { return cells[i].global; });
    // The whole mesh's ids to this part's: dense tables up to the largest id that arrived (4
    // bytes per cell and per point of the whole mesh; a hash table would take less on many ranks)
    std::vector<Label> globalCells(cells.size());
    Label maxCell = -1;
    for (std::size_t i = 0; i < cellOrder.size(); ++i) {
        globalCells[i] = cells[cellOrder[i]].global;
        if (i > 0 && globalCells[i] == globalCells[i - 1])
            throw std::runtime_error("cell " + std::to_string(globalCells[i]) +
                                     " arrived twice (two subdomains hold it)");
        maxCell = std::max(maxCell, globalCells[i]);
    }
    for (const FaceIn& f : faces)
        maxCell = std::max({maxCell, f.h.owner, f.h.neighbour});
    std::vector<Label> cellHere(static_cast<std::size_t>(maxCell) + 1, kNoCell);
    for (std::size_t i = 0; i < globalCells.size(); ++i)
        cellHere[static_cast<std::size_t>(globalCells[i])] = static_cast<Label>(i);
    const auto localCell = [&](Label g) -> Label {
        return g == kNoCell ? kNoCell : cellHere[static_cast<std::size_t>(g)];
    };
    // points in the whole mesh's order
    const std::vector<std::size_t> pointOrder =
        orderBy(points.size(), [&](std::size_t i) { return points[i].first; });
    std::vector<Label> globalPoints;
    std::vector<std::size_t> pointSource;
    globalPoints.reserve(points.size()), pointSource.reserve(points.size());
    mesh.points.reserve(points.size());
    for (const std::size_t i : pointOrder)
        if (globalPoints.empty() || globalPoints.back() != points[i].first) {
            globalPoints.push_back(points[i].first);
            pointSource.push_back(i);
            mesh.points.push_back(points[i].second);
        }
    Label maxPoint = globalPoints.empty() ? -1 : globalPoints.back();
    for (const Label g : labels)
        maxPoint = std::max(maxPoint, g);
    std::vector<Label> pointHere(static_cast<std::size_t>(maxPoint) + 1, -1);
    for (std::size_t i = 0; i < globalPoints.size(); ++i)
        pointHere[static_cast<std::size_t>(globalPoints[i])] = static_cast<Label>(i);
    const auto localPoint = [&](Label g) -> Label {
        const Label l = g >= 0 ? pointHere[static_cast<std::size_t>(g)] : -1;
        if (l < 0)
            throw std::runtime_error("point " + std::to_string(g) + " of a face did not arrive");
        return l;
    };

    // faces once each, internal ones first (by owner, neighbour), then by patch (the halo's last)
    std::vector<std::size_t> faceOrder =
        orderBy(faces.size(), [&](std::size_t i) { return faces[i].h.face; });
    faceOrder.erase(std::unique(faceOrder.begin(), faceOrder.end(),
                                [&](std::size_t a, std::size_t b) {
                                    return faces[a].h.face == faces[b].h.face;
                                }),
                    faceOrder.end());
    const auto haloPatch = static_cast<int>(layout.patches.size());
    struct Placed {
        Label owner, neighbour;
        int patch; // -1 internal
        bool reversed;
        std::size_t face;
    };
    std::vector<Placed> placed;
    placed.reserve(faceOrder.size());
    for (const std::size_t i : faceOrder) {
        const FaceHeader& h = faces[i].h;
        const Label o = localCell(h.owner), n = localCell(h.neighbour);
        if (o != kNoCell && n != kNoCell)
            placed.push_back({o, n, -1, false, i});
        else if (o != kNoCell)
            placed.push_back({o, kNoCell, h.neighbour == kNoCell ? h.patch : haloPatch, false, i});
        else if (n != kNoCell)
            placed.push_back({n, kNoCell, haloPatch, true, i});
        if (h.neighbour == kNoCell && (h.patch < 0 || h.patch >= haloPatch))
            throw std::runtime_error("boundary face " + std::to_string(h.face) +
                                     " of the whole mesh has no patch");
    }
    std::stable_sort(placed.begin(), placed.end(), [](const Placed& a, const Placed& b) {
        const bool ai = a.patch < 0, bi = b.patch < 0;
        if (ai != bi) return ai;
        if (ai) return a.owner != b.owner ? a.owner < b.owner : a.neighbour < b.neighbour;
        return a.patch < b.patch;
    });
    mesh.faceOffsets.reserve(placed.size() + 1);
    mesh.owner.reserve(placed.size()), mesh.neighbour.reserve(placed.size());
    mesh.faceVertices.reserve(labels.size());
    for (const Placed& p : placed) {
        const FaceIn& f = faces[p.face];
        const Label* pts = labels.data() + f.points;
        mesh.faceVertices.push_back(localPoint(pts[0]));
        if (p.reversed)
            for (std::uint32_t v = f.h.nPoints - 1; v >= 1; --v)
                mesh.faceVertices.push_back(localPoint(pts[v]));
        else
            for (std::uint32_t v = 1; v < f.h.nPoints; ++v)
                mesh.faceVertices.push_back(localPoint(pts[v]));
        mesh.faceOffsets.push_back(static_cast<Offset>(mesh.faceVertices.size()));
        mesh.owner.push_back(p.owner);
        mesh.neighbour.push_back(p.neighbour);
        mesh.nInternalFaces += p.patch < 0;
    }
    mesh.nCells = static_cast<Label>(cells.size());
    std::vector<Label> patchSize(static_cast<std::size_t>(haloPatch) + 1, 0);
    for (const Placed& q : placed)
        if (q.patch >= 0) ++patchSize[static_cast<std::size_t>(q.patch)];
    Label start = mesh.nInternalFaces;
    for (int p = 0; p <= haloPatch; ++p) {
        Patch patch = p < haloPatch ? layout.patches[static_cast<std::size_t>(p)]
                                    : Patch{"tsfslHalo", "processor", 0, 0, {}};
        patch.start = start;
        patch.size = patchSize[static_cast<std::size_t>(p)];
        start += patch.size;
        mesh.patches.push_back(std::move(patch));
    }

    // fields, in the layout's order
    std::size_t cellAt = 0, pointAt = 0;
    for (const CaseLayout::FieldLayout& fl : layout.fields) {
        Field f;
        f.name = fl.name, f.units = fl.units, f.centring = fl.centring;
        f.components = fl.components;
        const auto k = static_cast<std::size_t>(fl.components);
        if (fl.centring == FieldCentring::Cell) {
            for (const std::size_t c : cellOrder)
                for (std::size_t j = 0; j < k; ++j)
                    f.values.push_back(cellValues[cells[c].values + cellAt + j]);
            cellAt += k;
        } else {
            for (const std::size_t p : pointSource)
                for (std::size_t j = 0; j < k; ++j)
                    f.values.push_back(pointValues[p * pointComponents + pointAt + j]);
            pointAt += k;
        }
        mesh.fields.push_back(std::move(f));
    }

    out.part.region = region;
    out.part.grid = grid;
    out.part.globalCell = std::move(globalCells);
    out.part.inRegion.resize(cells.size());
    out.part.home.resize(cells.size());
    for (std::size_t i = 0; i < cellOrder.size(); ++i) {
        out.part.inRegion[i] = (cells[cellOrder[i]].flags & kInRegion) != 0;
        out.part.home[i] = (cells[cellOrder[i]].flags & kHome) != 0;
        (out.part.inRegion[i] ? out.regionCells : out.haloCells) += 1;
    }
    return out;
}

} // namespace tsfsl::parallel::detail
