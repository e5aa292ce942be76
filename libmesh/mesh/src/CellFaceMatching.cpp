// CellFaceMatching (see CellFaceMatching.hpp).
//
// Passes, each parallel over cells, loops or vertices:
//  1. consistency: per cell, a cheap test that needs no coordinates (the directed edges of a
//     consistently oriented closed surface are their own reverses as a multiset, which a hash sum
//     checks in O(edges)); only a cell failing it gets the exact edge walk (and its volume);
//  2. match: loops are bucketed by their smallest vertex id (a counting sort, O(loops)), and
//     within a bucket loops with the same size and the same order-independent hash of their
//     vertex set are compared exactly; two equal loops are one internal face;
//  3. sign: a consistent cell is either all outward or all inward. Computing every cell's volume
//     would read every point of every cell (random access, the slowest part on large meshes), so
//     the volume sign is taken only where it can be wrong unnoticed: cells on the boundary, and
//     cells whose shared faces run the same way as their neighbour's (one of the two is inward).
//     A flipped cell makes its neighbours suspect in turn, until nothing changes;
//  4. emit: internal faces cell by cell, sorted by neighbour (upper-triangular order), then the
//     boundary faces patch by patch.
#include "tsfsl/mesh/CellFaceMatching.hpp"

#include "tsfsl/math/HugePages.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <numeric>
#include <stdexcept>
#include <string>
#include <tbb/combinable.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

namespace tsfsl {

namespace {

using std::size_t;

constexpr std::uint64_t mix(std::uint64_t x) { // splitmix64 finaliser
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ULL;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

// A loop as a span of vertex ids.
struct LoopView {
    const Label* v;
    Label n;
};

LoopView loopAt(const CellFaceLoops& c, Offset i) {
    const Offset b = c.loopOffsets[static_cast<size_t>(i)];
    const Offset e = c.loopOffsets[static_cast<size_t>(i) + 1];
    return {c.loopVertices.data() + b, static_cast<Label>(e - b)};
}

// Order-independent hash of a vertex set (and its size), so a face matches itself written from
// the other side, in any rotation.
std::uint64_t setHash(LoopView l) {
    std::uint64_t h = mix(static_cast<std::uint64_t>(l.n) * 0x9e3779b97f4a7c15ULL);
    for (Label k = 0; k < l.n; ++k)
        h += mix(static_cast<std::uint64_t>(static_cast<std::uint32_t>(l.v[k])) + 1);
    return h;
}

bool sameVertexSet(LoopView a, LoopView b) {
    if (a.n != b.n) return false;
    constexpr Label kSmall = 64;
    if (a.n <= kSmall) {
        std::array<Label, kSmall> x{}, y{};
        std::copy_n(a.v, a.n, x.begin());
        std::copy_n(b.v, b.n, y.begin());
        std::sort(x.begin(), x.begin() + a.n);
        std::sort(y.begin(), y.begin() + b.n);
        return std::equal(x.begin(), x.begin() + a.n, y.begin());
    }
    std::vector<Label> x(a.v, a.v + a.n), y(b.v, b.v + b.n);
    std::sort(x.begin(), x.end());
    std::sort(y.begin(), y.end());
    return x == y;
}

std::uint64_t edgeHash(Label a, Label b) {
    return mix((static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
               static_cast<std::uint32_t>(b));
}

// Six times the signed volume the loop's fan triangles enclose with `origin` (the sign flips
// with the loop's direction).
double loopVolume6(const std::vector<Vec3>& points, LoopView l, const Vec3& origin) {
    const Vec3 p0 = points[static_cast<size_t>(l.v[0])] - origin;
    double v = 0;
    for (Label k = 1; k + 1 < l.n; ++k)
        v += dot(p0, cross(points[static_cast<size_t>(l.v[k])] - origin,
                           points[static_cast<size_t>(l.v[k + 1])] - origin));
    return v;
}

enum class Orientation : std::uint8_t { AsGiven, Repaired, Unorientable };

// Six times the signed volume of cell [b, e) with its loops flipped as `flip` says.
double cellVolume6(const std::vector<Vec3>& points, const CellFaceLoops& cells, Offset b, Offset e,
                   const std::uint8_t* flip) {
    if (e <= b) return 0;
    const Vec3 origin = points[static_cast<size_t>(loopAt(cells, b).v[0])];
    double volume6 = 0;
    for (Offset i = b; i < e; ++i) {
        const double v = loopVolume6(points, loopAt(cells, i), origin);
        volume6 += flip[i - b] ? -v : v;
    }
    return volume6;
}

// Flips every loop of a consistently oriented cell whose volume is negative; true if it did.
bool flipByVolume(const std::vector<Vec3>& points, const CellFaceLoops& cells, Offset b, Offset e,
                  std::uint8_t* flip) {
    if (cellVolume6(points, cells, b, e, flip) >= 0) return false;
    for (Offset i = b; i < e; ++i)
        flip[i - b] ^= 1;
    return true;
}

// Decides the flips of one cell's loops [b, e) so that they form a consistently oriented surface.
// A cell that needed the exact walk also gets its volume sign fixed; for the others (AsGiven) the
// sign is settled later, where it can be wrong.
Orientation orientCell(const std::vector<Vec3>& points, const CellFaceLoops& cells, Offset b,
                       Offset e, std::uint8_t* flip) {
    if (e <= b) return Orientation::AsGiven;
    std::uint64_t balance = 0;
    for (Offset i = b; i < e; ++i) {
        const LoopView l = loopAt(cells, i);
        for (Label k = 0; k < l.n; ++k) {
            const Label a = l.v[k], c = l.v[k + 1 == l.n ? 0 : k + 1];
            balance += edgeHash(a, c) - edgeHash(c, a);
        }
    }
    bool repaired = false;
    if (balance != 0) {
        // Exact walk: every undirected edge must be used by exactly two loops; two loops sharing
        // an edge in the same direction need opposite flips.
        struct Edge {
            Label lo, hi;
            Offset loop;
            bool forward;
        };
        std::vector<Edge> edges;
        for (Offset i = b; i < e; ++i) {
            const LoopView l = loopAt(cells, i);
            for (Label k = 0; k < l.n; ++k) {
                const Label a = l.v[k], c = l.v[k + 1 == l.n ? 0 : k + 1];
                edges.push_back({std::min(a, c), std::max(a, c), i - b, a < c});
            }
        }
        std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
            return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi;
        });
        struct Link {
            Offset a, b;
            bool sameDirection;
        };
        std::vector<Link> links;
        for (size_t k = 0; k < edges.size(); k += 2) {
            if (k + 1 >= edges.size() || edges[k + 1].lo != edges[k].lo ||
                edges[k + 1].hi != edges[k].hi ||
                (k + 2 < edges.size() && edges[k + 2].lo == edges[k].lo &&
                 edges[k + 2].hi == edges[k].hi))
                return Orientation::Unorientable;
            links.push_back(
                {edges[k].loop, edges[k + 1].loop, edges[k].forward == edges[k + 1].forward});
        }
        const auto n = static_cast<size_t>(e - b);
        std::vector<std::int8_t> state(n, -1); // -1 unvisited, else the flip
        for (size_t seed = 0; seed < n; ++seed) {
            if (state[seed] >= 0) continue;
            state[seed] = 0;
            for (bool changed = true; changed;) { // cells are small: propagate to a fixpoint
                changed = false;
                for (const Link& lk : links) {
                    auto& sa = state[static_cast<size_t>(lk.a)];
                    auto& sb = state[static_cast<size_t>(lk.b)];
                    const std::int8_t want = lk.sameDirection ? 1 : 0; // flip(a) xor flip(b)
                    if (sa >= 0 && sb < 0)
                        sb = static_cast<std::int8_t>(sa ^ want), changed = true;
                    else if (sb >= 0 && sa < 0)
                        sa = static_cast<std::int8_t>(sb ^ want), changed = true;
                    else if (sa >= 0 && sb >= 0 && (sa ^ sb) != want)
                        return Orientation::Unorientable;
                }
            }
        }
        for (size_t i = 0; i < n; ++i) {
            flip[i] = static_cast<std::uint8_t>(state[i]);
            repaired = repaired || state[i] != 0;
        }
    }
    if (balance != 0 && flipByVolume(points, cells, b, e, flip)) repaired = true;
    return repaired ? Orientation::Repaired : Orientation::AsGiven;
}

// Counting sort of items by a vertex id in [0, nPoints): bucket v holds items
// [start[v], start[v+1]) of `order`.
struct VertexBuckets {
    std::vector<Label> start;
    std::vector<Label> order;
};

template <class KeyOf> VertexBuckets bucketByVertex(Label nPoints, Label nItems, KeyOf keyOf) {
    VertexBuckets b;
    b.start = hugeVector<Label>(static_cast<size_t>(nPoints) + 1, 0);
    for (Label i = 0; i < nItems; ++i)
        ++b.start[static_cast<size_t>(keyOf(i)) + 1];
    std::partial_sum(b.start.begin(), b.start.end(), b.start.begin());
    std::vector<Label> fill(b.start.begin(), b.start.end() - 1);
    b.order = hugeVector<Label>(static_cast<size_t>(nItems));
    for (Label i = 0; i < nItems; ++i)
        b.order[static_cast<size_t>(fill[static_cast<size_t>(keyOf(i))]++)] = i;
    return b;
}

Label minVertex(LoopView l) {
    return *std::min_element(l.v, l.v + l.n);
}

// True if loop b runs the same way round as loop a (b a rotation of a, not of a reversed); both
// hold the same vertex set.
bool runsSameWay(LoopView a, LoopView b) {
    const Label* at = std::find(b.v, b.v + b.n, a.v[0]);
    if (at == b.v + b.n) return false;
    const Label next = (at + 1 == b.v + b.n) ? b.v[0] : at[1];
    return next == a.v[1];
}

} // namespace

PolyMesh matchCellFaces(std::vector<Vec3> points, const CellFaceLoops& cells,
                        const BoundaryFaceLabels* labels, const CellFaceMatchOptions& options,
                        CellFaceMatchReport* report) {
    const Label nCells = cells.nCells();
    if (points.size() > static_cast<size_t>(kMaxLabel))
        throw std::invalid_argument("matchCellFaces: more than 2^31-1 points");
    if (cells.nLoops() > kMaxLabel)
        throw std::invalid_argument("matchCellFaces: more than 2^31-1 cell faces");
    const auto nLoops = static_cast<Label>(cells.nLoops());
    const auto nPoints = static_cast<Label>(points.size());
    if (cells.cellFaceOffsets.empty() || cells.cellFaceOffsets.front() != 0 ||
        cells.cellFaceOffsets.back() != nLoops || cells.loopOffsets.front() != 0 ||
        cells.loopOffsets.back() != static_cast<Offset>(cells.loopVertices.size()))
        throw std::invalid_argument("matchCellFaces: inconsistent cell or loop offsets");
    const auto cellBegin = [&](Label c) {
        return static_cast<Label>(cells.cellFaceOffsets[static_cast<size_t>(c)]);
    };
    const auto cellEnd = [&](Label c) {
        return static_cast<Label>(cells.cellFaceOffsets[static_cast<size_t>(c) + 1]);
    };

    // Loop -> cell, and validation (naming the cell, so an importer can say where).
    std::vector<Label> loopCell = hugeVector<Label>(static_cast<size_t>(nLoops));
    tbb::parallel_for(tbb::blocked_range<Label>(0, nCells), [&](const auto& r) {
        for (Label c = r.begin(); c != r.end(); ++c)
            std::fill(loopCell.begin() + cellBegin(c), loopCell.begin() + cellEnd(c), c);
    });
    std::atomic<Label> badLoop{nLoops};
    tbb::parallel_for(tbb::blocked_range<Label>(0, nLoops), [&](const auto& r) {
        for (Label i = r.begin(); i != r.end(); ++i) {
            const LoopView l = loopAt(cells, i);
            bool bad = l.n < 3;
            for (Label k = 0; k < l.n && !bad; ++k)
                bad = l.v[k] < 0 || l.v[k] >= nPoints;
            if (bad) {
                Label cur = badLoop.load();
                while (i < cur && !badLoop.compare_exchange_weak(cur, i)) {
                }
            }
        }
    });
    if (badLoop.load() < nLoops) {
        const Label i = badLoop.load();
        const LoopView l = loopAt(cells, i);
        const Label c = loopCell[static_cast<size_t>(i)];
        const Label k = i - cellBegin(c);
        if (l.n < 3)
            throw std::invalid_argument("cell " + std::to_string(c) + ", face " +
                                        std::to_string(k) +
                                        ": a face needs at least 3 vertices, "
                                        "it has " +
                                        std::to_string(l.n));
        throw std::invalid_argument("cell " + std::to_string(c) + ", face " + std::to_string(k) +
                                    ": vertex id out of range [0, " + std::to_string(nPoints) +
                                    ")");
    }

    CellFaceMatchReport rep;

    // 1. Consistency of each cell's loops (no coordinates needed unless a cell fails).
    std::vector<std::uint8_t> flip = hugeVector<std::uint8_t>(static_cast<size_t>(nLoops), 0);
    std::vector<std::uint8_t> signKnown(static_cast<size_t>(nCells), 0);
    if (options.orientCells) {
        tbb::combinable<std::pair<Label, Label>> counts; // repaired, unorientable
        tbb::parallel_for(tbb::blocked_range<Label>(0, nCells), [&](const auto& r) {
            auto& [repaired, unorientable] = counts.local();
            for (Label c = r.begin(); c != r.end(); ++c) {
                const Label b = cellBegin(c), e = cellEnd(c);
                switch (orientCell(points, cells, b, e, flip.data() + b)) {
                case Orientation::AsGiven:
                    break;
                case Orientation::Repaired:
                    ++repaired, signKnown[static_cast<size_t>(c)] = 1;
                    break;
                case Orientation::Unorientable:
                    ++unorientable, signKnown[static_cast<size_t>(c)] = 1;
                    break;
                }
            }
        });
        counts.combine_each([&](const auto& p) {
            rep.reorientedCells += p.first;
            rep.unorientableCells += p.second;
        });
    }

    // 2. Matching. Fast path: candidates are pairs with the same smallest vertex and the same
    // 64-bit vertex-set hash, found without touching the loops (the loops of a bucket lie all
    // over memory); each pair is then verified exactly, loop by loop in memory order. Should a
    // verification ever fail (a hash collision), the exact bucket-by-bucket match runs instead.
    std::vector<std::uint64_t> hash = hugeVector<std::uint64_t>(static_cast<size_t>(nLoops));
    tbb::parallel_for(tbb::blocked_range<Label>(0, nLoops), [&](const auto& r) {
        for (Label i = r.begin(); i != r.end(); ++i)
            hash[static_cast<size_t>(i)] = setHash(loopAt(cells, i));
    });
    std::vector<Label> partner = hugeVector<Label>(static_cast<size_t>(nLoops), -1);
    std::atomic<Label> overShared{0};
    {
        const VertexBuckets buckets =
            bucketByVertex(nPoints, nLoops, [&](Label i) { return minVertex(loopAt(cells, i)); });
        std::vector<std::uint64_t> bucketHash =
            hugeVector<std::uint64_t>(static_cast<size_t>(nLoops));
        tbb::parallel_for(tbb::blocked_range<Label>(0, nLoops), [&](const auto& r) {
            for (Label x = r.begin(); x != r.end(); ++x)
                bucketHash[static_cast<size_t>(x)] =
                    hash[static_cast<size_t>(buckets.order[static_cast<size_t>(x)])];
        });
        const auto pairUp = [&](bool exact) {
            tbb::parallel_for(tbb::blocked_range<Label>(0, nPoints, 4096), [&](const auto& r) {
                for (Label v = r.begin(); v != r.end(); ++v) {
                    const Label b = buckets.start[static_cast<size_t>(v)];
                    const Label e = buckets.start[static_cast<size_t>(v) + 1];
                    for (Label x = b; x < e; ++x) {
                        const Label i = buckets.order[static_cast<size_t>(x)];
                        if (partner[static_cast<size_t>(i)] >= 0) continue;
                        for (Label y = x + 1; y < e; ++y) {
                            const Label j = buckets.order[static_cast<size_t>(y)];
                            if (bucketHash[static_cast<size_t>(x)] !=
                                    bucketHash[static_cast<size_t>(y)] ||
                                (exact && !sameVertexSet(loopAt(cells, i), loopAt(cells, j))))
                                continue;
                            if (partner[static_cast<size_t>(j)] >= 0) continue; // counted below
                            if (partner[static_cast<size_t>(i)] < 0) {
                                partner[static_cast<size_t>(i)] = j;
                                partner[static_cast<size_t>(j)] = i;
                            } else {
                                ++overShared; // a third copy stays a boundary face
                            }
                        }
                    }
                }
            });
        };
        pairUp(false);
        std::atomic<bool> collision{false};
        tbb::parallel_for(tbb::blocked_range<Label>(0, nLoops), [&](const auto& r) {
            for (Label i = r.begin(); i != r.end(); ++i) {
                const Label j = partner[static_cast<size_t>(i)];
                if (j > i && !sameVertexSet(loopAt(cells, i), loopAt(cells, j))) collision = true;
            }
        });
        if (collision) { // never seen, but then exactly
            std::fill(partner.begin(), partner.end(), -1);
            overShared = 0;
            pairUp(true);
        }
    }
    rep.overSharedFaces = overShared.load();
    // A face a cell shares with itself is no internal face: keep both copies on the boundary.
    tbb::parallel_for(tbb::blocked_range<Label>(0, nLoops), [&](const auto& r) {
        for (Label i = r.begin(); i != r.end(); ++i) {
            const Label j = partner[static_cast<size_t>(i)];
            if (j >= 0 && loopCell[static_cast<size_t>(j)] == loopCell[static_cast<size_t>(i)])
                partner[static_cast<size_t>(i)] = -1;
        }
    });

    // 3. Volume signs, where they can be wrong: a consistent cell is all outward or all inward.
    // Suspect are cells on the boundary (nothing else vouches for them) and cells sharing a face
    // run the same way round by both (one of the two is inward); flipping a cell makes its
    // neighbours suspect again.
    if (options.orientCells) {
        const auto conflicts = [&](Label i) { // loop i and its partner run the same way
            const Label j = partner[static_cast<size_t>(i)];
            return runsSameWay(loopAt(cells, i), loopAt(cells, j)) !=
                   (flip[static_cast<size_t>(i)] != flip[static_cast<size_t>(j)]);
        };
        const auto suspect = [&](Label c) {
            if (signKnown[static_cast<size_t>(c)]) return false;
            for (Label i = cellBegin(c); i < cellEnd(c); ++i)
                if (partner[static_cast<size_t>(i)] < 0 || conflicts(i)) return true;
            return false;
        };
        std::vector<Label> candidates;
        {
            tbb::enumerable_thread_specific<std::vector<Label>> found;
            tbb::parallel_for(tbb::blocked_range<Label>(0, nCells), [&](const auto& r) {
                auto& out = found.local();
                for (Label c = r.begin(); c != r.end(); ++c)
                    if (suspect(c)) out.push_back(c);
            });
            for (const auto& v : found)
                candidates.insert(candidates.end(), v.begin(), v.end());
        }
        std::vector<std::uint8_t> flipped(static_cast<size_t>(nCells), 0);
        while (!candidates.empty()) {
            std::sort(candidates.begin(), candidates.end());
            candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
            std::atomic<Label> nFlipped{0};
            tbb::parallel_for(tbb::blocked_range<size_t>(0, candidates.size()), [&](const auto& r) {
                for (size_t k = r.begin(); k != r.end(); ++k) {
                    const Label c = candidates[k];
                    signKnown[static_cast<size_t>(c)] = 1;
                    const Label b = cellBegin(c);
                    if (flipByVolume(points, cells, b, cellEnd(c), flip.data() + b)) {
                        flipped[static_cast<size_t>(c)] = 1;
                        ++nFlipped;
                    }
                }
            });
            rep.reorientedCells += nFlipped.load();
            std::vector<Label> next;
            for (Label c : candidates) {
                if (!flipped[static_cast<size_t>(c)]) continue;
                for (Label i = cellBegin(c); i < cellEnd(c); ++i) {
                    const Label j = partner[static_cast<size_t>(i)];
                    if (j < 0) continue;
                    const Label d = loopCell[static_cast<size_t>(j)];
                    if (!signKnown[static_cast<size_t>(d)] && conflicts(i)) next.push_back(d);
                }
            }
            candidates = std::move(next);
        }
    }

    // Patches: labelled faces first, then the default patch. Boundary loops carry -1 - patch in
    // `partner` from here on.
    PolyMesh mesh;
    constexpr Label kUnlabelled = -1;
    const auto encodePatch = [](Label p) { return -2 - p; };
    const auto patchOf = [](Label code) { return -2 - code; };
    if (labels) {
        const auto nLabels = static_cast<Label>(labels->facePatch.size());
        if (labels->faceOffsets.size() != static_cast<size_t>(nLabels) + 1 ||
            labels->faceOffsets.back() != static_cast<Offset>(labels->faceVertices.size()))
            throw std::invalid_argument("matchCellFaces: inconsistent boundary face labels");
        for (Label v : labels->faceVertices)
            if (v < 0 || v >= nPoints)
                throw std::invalid_argument("boundary face labels: vertex id out of range");
        for (Label p : labels->facePatch)
            if (p < 0 || p >= static_cast<Label>(labels->patches.size()))
                throw std::invalid_argument("boundary face labels: patch index out of range");
        auto labelLoop = [&](Label i) {
            const Offset b = labels->faceOffsets[static_cast<size_t>(i)];
            const Offset e = labels->faceOffsets[static_cast<size_t>(i) + 1];
            return LoopView{labels->faceVertices.data() + b, static_cast<Label>(e - b)};
        };
        std::vector<Label> labelMin(static_cast<size_t>(nLabels), 0);
        std::vector<std::uint64_t> labelHash(static_cast<size_t>(nLabels), 0);
        for (Label i = 0; i < nLabels; ++i) {
            const LoopView l = labelLoop(i);
            if (l.n < 3) continue; // matches nothing
            labelMin[static_cast<size_t>(i)] = minVertex(l);
            labelHash[static_cast<size_t>(i)] = setHash(l);
        }
        const VertexBuckets lb = bucketByVertex(
            nPoints, nLabels, [&](Label i) { return labelMin[static_cast<size_t>(i)]; });
        std::vector<std::uint8_t> used(static_cast<size_t>(nLabels), 0);
        tbb::parallel_for(tbb::blocked_range<Label>(0, nLoops), [&](const auto& r) {
            for (Label i = r.begin(); i != r.end(); ++i) {
                if (partner[static_cast<size_t>(i)] >= 0) continue;
                const LoopView l = loopAt(cells, i);
                const auto v = static_cast<size_t>(minVertex(l));
                for (Label x = lb.start[v]; x < lb.start[v + 1]; ++x) {
                    const Label j = lb.order[static_cast<size_t>(x)];
                    if (labelHash[static_cast<size_t>(j)] == hash[static_cast<size_t>(i)] &&
                        sameVertexSet(l, labelLoop(j))) {
                        partner[static_cast<size_t>(i)] =
                            encodePatch(labels->facePatch[static_cast<size_t>(j)]);
                        used[static_cast<size_t>(j)] = 1; // only ever set to 1: no race
                        break;
                    }
                }
            }
        });
        for (std::uint8_t u : used)
            rep.unmatchedLabels += u ? 0 : 1;
        for (const Patch& p : labels->patches)
            mesh.patches.push_back({p.name, p.type, 0, 0});
    }
    const auto defaultPatch = static_cast<Label>(mesh.patches.size());
    for (Label& code : partner)
        if (code == kUnlabelled) {
            code = encodePatch(defaultPatch);
            ++rep.defaultPatchFaces;
        }
    if (rep.defaultPatchFaces > 0 || mesh.patches.empty())
        mesh.patches.push_back({options.defaultPatchName, options.defaultPatchType, 0, 0});
    hash = {};

    // 4. Emit. Internal faces: owned by the lower cell, in (owner, neighbour) order.
    std::vector<Label> cellInternalStart(static_cast<size_t>(nCells) + 1, 0);
    tbb::parallel_for(tbb::blocked_range<Label>(0, nCells), [&](const auto& r) {
        for (Label c = r.begin(); c != r.end(); ++c) {
            Label n = 0;
            for (Label i = cellBegin(c); i < cellEnd(c); ++i) {
                const Label j = partner[static_cast<size_t>(i)];
                n += (j >= 0 && loopCell[static_cast<size_t>(j)] > c) ? 1 : 0;
            }
            cellInternalStart[static_cast<size_t>(c) + 1] = n;
        }
    });
    std::partial_sum(cellInternalStart.begin(), cellInternalStart.end(), cellInternalStart.begin());
    const Label nInternal = cellInternalStart.back();
    Label nBoundary = 0;
    for (Label code : partner)
        nBoundary += code < 0 ? 1 : 0;
    const auto nFaces = static_cast<Label>(nInternal + nBoundary); // <= nLoops

    std::vector<Label> faceLoop = hugeVector<Label>(static_cast<size_t>(nFaces));
    mesh.owner = hugeVector<Label>(static_cast<size_t>(nFaces));
    mesh.neighbour = hugeVector<Label>(static_cast<size_t>(nFaces));
    tbb::parallel_for(tbb::blocked_range<Label>(0, nCells), [&](const auto& r) {
        for (Label c = r.begin(); c != r.end(); ++c) {
            const Label s = cellInternalStart[static_cast<size_t>(c)];
            Label at = s;
            for (Label i = cellBegin(c); i < cellEnd(c); ++i) {
                const Label j = partner[static_cast<size_t>(i)];
                if (j >= 0 && loopCell[static_cast<size_t>(j)] > c)
                    faceLoop[static_cast<size_t>(at++)] = i;
            }
            auto nbr = [&](Label i) {
                return loopCell[static_cast<size_t>(partner[static_cast<size_t>(i)])];
            };
            std::stable_sort(faceLoop.begin() + s, faceLoop.begin() + at,
                             [&](Label a, Label b) { return nbr(a) < nbr(b); });
            for (Label f = s; f < at; ++f) {
                mesh.owner[static_cast<size_t>(f)] = c;
                mesh.neighbour[static_cast<size_t>(f)] = nbr(faceLoop[static_cast<size_t>(f)]);
            }
        }
    });
    // Boundary faces, grouped by patch in loop order.
    {
        std::vector<Label> patchStart(mesh.patches.size() + 1, 0);
        for (Label code : partner)
            if (code < 0) ++patchStart[static_cast<size_t>(patchOf(code)) + 1];
        std::partial_sum(patchStart.begin(), patchStart.end(), patchStart.begin());
        for (size_t p = 0; p < mesh.patches.size(); ++p) {
            mesh.patches[p].start = nInternal + patchStart[p];
            mesh.patches[p].size = patchStart[p + 1] - patchStart[p];
        }
        for (Label i = 0; i < nLoops; ++i) {
            const Label code = partner[static_cast<size_t>(i)];
            if (code >= 0) continue;
            const auto f =
                static_cast<size_t>(nInternal + patchStart[static_cast<size_t>(patchOf(code))]++);
            faceLoop[f] = i;
            mesh.owner[f] = loopCell[static_cast<size_t>(i)];
            mesh.neighbour[f] = kNoCell;
        }
    }
    partner = {};
    loopCell = {};
    // Vertices, each face as its owner's (possibly flipped) loop.
    mesh.faceOffsets = hugeVector<Offset>(static_cast<size_t>(nFaces) + 1);
    mesh.faceOffsets[0] = 0;
    for (Label f = 0; f < nFaces; ++f)
        mesh.faceOffsets[static_cast<size_t>(f) + 1] =
            mesh.faceOffsets[static_cast<size_t>(f)] +
            loopAt(cells, faceLoop[static_cast<size_t>(f)]).n;
    mesh.faceVertices = hugeVector<Label>(static_cast<size_t>(mesh.faceOffsets.back()));
    tbb::parallel_for(tbb::blocked_range<Label>(0, nFaces), [&](const auto& r) {
        for (Label f = r.begin(); f != r.end(); ++f) {
            const Label i = faceLoop[static_cast<size_t>(f)];
            const LoopView l = loopAt(cells, i);
            Label* out = mesh.faceVertices.data() + mesh.faceOffsets[static_cast<size_t>(f)];
            if (flip[static_cast<size_t>(i)]) {
                out[0] = l.v[0]; // reversed, same first vertex
                std::reverse_copy(l.v + 1, l.v + l.n, out + 1);
            } else {
                std::copy_n(l.v, l.n, out);
            }
        }
    });
    mesh.nInternalFaces = nInternal;
    mesh.nCells = nCells;
    mesh.points = std::move(points);
    if (report) *report = rep;
    return mesh;
}

} // namespace tsfsl
