#include "CellExchange.hpp"

#include "MpiExchange.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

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

// One face as it travels: the whole mesh's face id, owner, neighbour (kNoCell: a boundary face)
// and patch (-1: internal), its points in the whole mesh's orientation.
struct FaceHeader {
    Label face, owner, neighbour, patch;
    std::uint32_t nPoints;
};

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
    std::vector<Bytes> cellsOut(nRanks), pointsOut(nRanks);
    std::vector<std::uint64_t> cellCount(nRanks, 0);
    // per rank: the points its cells use, as (whole-mesh id, subdomain, local id)
    struct PointRef {
        Label global;
        std::uint32_t sub;
        Label local;
    };
    std::vector<std::vector<PointRef>> pointRefs(nRanks);
    std::vector<int> regions, targets, scratch;
    std::vector<Label> facePoints;
    for (std::size_t si = 0; si < subs.size(); ++si) {
        const Subdomain& s = subs[si];
        const ProcessorMesh& pm = s.read;
        const PolyMesh& m = pm.mesh;
        const std::size_t nOwnPatches = layout.patches.size();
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
        std::vector<int> patchOf(static_cast<std::size_t>(m.nFaces()), -1);
        for (std::size_t p = 0; p < m.patches.size(); ++p)
            for (Label f = m.patches[p].start; f < m.patches[p].start + m.patches[p].size; ++f)
                patchOf[static_cast<std::size_t>(f)] =
                    isProcessorPatch(m.patches[p]) ? -2 : static_cast<int>(p);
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
                } else if (patchOf[fi] == -2) {
                    regionsOf(tree, s.otherBox[fi], scratch);
                    targets.insert(targets.end(), scratch.begin(), scratch.end());
                }
            }
            std::sort(targets.begin(), targets.end());
            targets.erase(std::unique(targets.begin(), targets.end()), targets.end());
            const Label gCell = pm.cellAddressing[static_cast<std::size_t>(c)];
            for (const int t : targets) {
                Bytes& b = cellsOut[static_cast<std::size_t>(t)];
                ++cellCount[static_cast<std::size_t>(t)];
                put(b, gCell);
                put<std::uint8_t>(b, std::binary_search(own.begin(), own.end(), t) ? 1 : 0);
                put<std::uint32_t>(b, static_cast<std::uint32_t>(s.cellFaces.count(c)));
                for (const Label f : s.cellFaces.of(c)) {
                    const auto fi = static_cast<std::size_t>(f);
                    const Label a = pm.faceAddressing[fi];
                    const bool flipped = a < 0;
                    const Label here = pm.cellAddressing[static_cast<std::size_t>(m.owner[fi])];
                    const Label there =
                        m.neighbour[fi] != kNoCell
                            ? pm.cellAddressing[static_cast<std::size_t>(m.neighbour[fi])]
                            : s.otherCell[fi];
                    const std::span<const Label> pts = m.face(f);
                    put(b,
                        FaceHeader{std::abs(a) - 1, flipped ? there : here, flipped ? here : there,
                                   patchOf[fi] >= 0 &&
                                           static_cast<std::size_t>(patchOf[fi]) < nOwnPatches
                                       ? patchOf[fi]
                                       : -1,
                                   static_cast<std::uint32_t>(pts.size())});
                    // reversed as OpenFOAM reverses a face (face::reverseFace): first point kept
                    facePoints.clear();
                    facePoints.push_back(pts[0]);
                    if (flipped)
                        facePoints.insert(facePoints.end(), pts.rbegin(), pts.rend() - 1);
                    else
                        facePoints.insert(facePoints.end(), pts.begin() + 1, pts.end());
                    for (const Label p : facePoints) {
                        const Label gp = pm.pointAddressing[static_cast<std::size_t>(p)];
                        put(b, gp);
                        pointRefs[static_cast<std::size_t>(t)].push_back(
                            {gp, static_cast<std::uint32_t>(si), p});
                    }
                }
                for (const Field& fl : m.fields)
                    if (fl.centring == FieldCentring::Cell)
                        for (int k = 0; k < fl.components; ++k)
                            put(b, fl.values[static_cast<std::size_t>(c) *
                                                 static_cast<std::size_t>(fl.components) +
                                             static_cast<std::size_t>(k)]);
            }
        }
    }
    std::vector<Bytes> out(nRanks);
    for (std::size_t t = 0; t < nRanks; ++t) {
        std::vector<PointRef>& refs = pointRefs[t];
        std::sort(refs.begin(), refs.end(),
                  [](const PointRef& a, const PointRef& b) { return a.global < b.global; });
        refs.erase(
            std::unique(refs.begin(), refs.end(),
                        [](const PointRef& a, const PointRef& b) { return a.global == b.global; }),
            refs.end());
        Bytes& b = out[t];
        put<std::uint64_t>(b, cellCount[t]);
        b.insert(b.end(), cellsOut[t].begin(), cellsOut[t].end());
        Bytes().swap(cellsOut[t]);
        put<std::uint64_t>(b, refs.size());
        for (const PointRef& r : refs) {
            const PolyMesh& m = subs[r.sub].read.mesh;
            put(b, r.global);
            put(b, m.points[static_cast<std::size_t>(r.local)]);
            for (const Field& fl : m.fields)
                if (fl.centring == FieldCentring::Point)
                    for (int k = 0; k < fl.components; ++k)
                        put(b, fl.values[static_cast<std::size_t>(r.local) *
                                             static_cast<std::size_t>(fl.components) +
                                         static_cast<std::size_t>(k)]);
        }
        std::vector<PointRef>().swap(refs);
    }
    return out;
}

AssembledPart assemblePart(const std::vector<Bytes>& messages, const CaseLayout& layout,
                           const BoundingBox& region, const PositionGrid& grid) {
    std::size_t cellComponents = 0, pointComponents = 0;
    for (const CaseLayout::FieldLayout& f : layout.fields)
        (f.centring == FieldCentring::Cell ? cellComponents : pointComponents) +=
            static_cast<std::size_t>(f.components);
    struct CellIn {
        Label global;
        std::uint8_t inRegion;
        std::uint32_t firstFace, nFaces;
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
    for (const Bytes& msg : messages) {
        ByteReader r(msg);
        const auto nc = r.get<std::uint64_t>();
        for (std::uint64_t i = 0; i < nc; ++i) {
            CellIn c{};
            c.global = r.get<Label>();
            c.inRegion = r.get<std::uint8_t>();
            c.nFaces = r.get<std::uint32_t>();
            c.firstFace = static_cast<std::uint32_t>(faces.size());
            for (std::uint32_t k = 0; k < c.nFaces; ++k) {
                FaceIn f{r.get<FaceHeader>(), labels.size()};
                for (std::uint32_t v = 0; v < f.h.nPoints; ++v)
                    labels.push_back(r.get<Label>());
                faces.push_back(f);
            }
            c.values = cellValues.size();
            for (std::size_t k = 0; k < cellComponents; ++k)
                cellValues.push_back(r.get<double>());
            cells.push_back(c);
        }
        const auto np = r.get<std::uint64_t>();
        for (std::uint64_t i = 0; i < np; ++i) {
            const auto g = r.get<Label>();
            points.emplace_back(g, r.get<Vec3>());
            for (std::size_t k = 0; k < pointComponents; ++k)
                pointValues.push_back(r.get<double>());
        }
        if (!r.done()) throw std::runtime_error("a cell message has bytes left over");
    }

    AssembledPart out;
    PolyMesh& mesh = out.mesh;
    // cells in the whole mesh's order (so owner < neighbour stays true)
    std::vector<std::size_t> cellOrder(cells.size());
    std::iota(cellOrder.begin(), cellOrder.end(), std::size_t{0});
    std::sort(cellOrder.begin(), cellOrder.end(),
              [&](std::size_t a, std::size_t b) { return cells[a].global < cells[b].global; });
    std::vector<Label> globalCells(cells.size());
    for (std::size_t i = 0; i < cellOrder.size(); ++i) {
        globalCells[i] = cells[cellOrder[i]].global;
        if (i > 0 && globalCells[i] == globalCells[i - 1])
            throw std::runtime_error("cell " + std::to_string(globalCells[i]) +
                                     " arrived twice (two subdomains hold it)");
    }
    const auto localCell = [&](Label g) -> Label {
        if (g == kNoCell) return kNoCell;
        const auto it = std::lower_bound(globalCells.begin(), globalCells.end(), g);
        return it != globalCells.end() && *it == g ? static_cast<Label>(it - globalCells.begin())
                                                   : kNoCell;
    };
    // points in the whole mesh's order
    std::vector<std::size_t> pointOrder(points.size());
    std::iota(pointOrder.begin(), pointOrder.end(), std::size_t{0});
    std::sort(pointOrder.begin(), pointOrder.end(),
              [&](std::size_t a, std::size_t b) { return points[a].first < points[b].first; });
    std::vector<Label> globalPoints;
    std::vector<std::size_t> pointSource;
    for (const std::size_t i : pointOrder)
        if (globalPoints.empty() || globalPoints.back() != points[i].first) {
            globalPoints.push_back(points[i].first);
            pointSource.push_back(i);
            mesh.points.push_back(points[i].second);
        }
    const auto localPoint = [&](Label g) -> Label {
        const auto it = std::lower_bound(globalPoints.begin(), globalPoints.end(), g);
        if (it == globalPoints.end() || *it != g)
            throw std::runtime_error("point " + std::to_string(g) + " of a face did not arrive");
        return static_cast<Label>(it - globalPoints.begin());
    };

    // faces once each, internal ones first (by owner, neighbour), then by patch (the halo's last)
    std::vector<std::size_t> faceOrder(faces.size());
    std::iota(faceOrder.begin(), faceOrder.end(), std::size_t{0});
    std::sort(faceOrder.begin(), faceOrder.end(),
              [&](std::size_t a, std::size_t b) { return faces[a].h.face < faces[b].h.face; });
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
    Label start = mesh.nInternalFaces;
    for (int p = 0; p <= haloPatch; ++p) {
        Patch patch = p < haloPatch ? layout.patches[static_cast<std::size_t>(p)]
                                    : Patch{"tsfslHalo", "processor", 0, 0, {}};
        patch.start = start;
        for (const Placed& q : placed)
            patch.size += q.patch == p;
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
    for (std::size_t i = 0; i < cellOrder.size(); ++i) {
        out.part.inRegion[i] = cells[cellOrder[i]].inRegion;
        (out.part.inRegion[i] ? out.regionCells : out.haloCells) += 1;
    }
    return out;
}

} // namespace tsfsl::parallel::detail
