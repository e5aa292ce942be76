// Test support: a reference encoder of TSFSL bricks, written from the specification alone
// (formats/tsfsl-format.md), so that the tests do not check the validator against itself.
// Header-only, standard library only. Not part of the library.
//
// A brick is given as its cells, each as its face sequence: the faces that face toward the cell
// (vertices oriented so the right-hand normal points into the cell), each with the local cell
// behind it or kOutsideMesh / kOutsideBrick. assignSequences() turns plain polyhedra (faces
// oriented outward) into that form at random.
#pragma once

#include "tsfsl/formats/TsfslFormat.hpp"
#include "tsfsl/formats/TsfslTraversal.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <random>
#include <stdexcept>
#include <vector>

namespace tsfsl::format::testing {

using Point = std::array<double, 3>;

inline constexpr int kOutsideMesh = -1;
inline constexpr int kOutsideBrick = -2;

enum class Record {
    Auto,         // 3: triangle, 4: quad, 5..62: fan, more: long fan
    Triangulated, // shape 0 with explicit triangles
};

struct FaceSpec {
    std::vector<std::uint32_t> vertices; // point indices, oriented toward the cell in front
    int behind = kOutsideMesh;           // local cell behind, or kOutsideMesh / kOutsideBrick
    Record record = Record::Auto;
    std::vector<std::array<std::uint32_t, 3>> triangles; // Triangulated; empty: (v0, vi, vi+1)
};
using CellSpec = std::vector<FaceSpec>; // a cell's face sequence, in order

struct BuildOptions {
    unsigned indexBits = 16;
    std::optional<GeometryKind> kind; // default: the cheapest kind that holds every record
    std::uint64_t backOrderSeed = 0;  // 0: faces behind a cell in array order; else shuffled
    std::vector<FieldInfo> fields;    // values: simple functions of the index / position
    std::uint32_t firstCellId = 100;  // cell ids: firstCellId + 7 c
};

struct BuiltBrick {
    Brick brick;
    std::vector<std::vector<std::uint32_t>> sequence; // per cell: its faces' header addresses
    std::vector<std::vector<FaceSide>> cycle;         // per cell: its cycle from its first face
    std::vector<std::vector<FaceSpec>> cells;         // the input (for comparisons)
};

namespace detail {

inline std::uint32_t shapeFor(const FaceSpec& f) {
    const auto n = static_cast<std::uint32_t>(f.vertices.size());
    if (f.record == Record::Triangulated) return kShapeTriangulated;
    if (n == 3 || n == 4) return n;
    if (n >= 5 && n <= kMaxShortFan) return n;
    if (n > kMaxShortFan) return kShapeLongFan;
    throw std::invalid_argument("BrickBuilder: a face needs 3 vertices");
}

inline void pack(std::vector<std::uint32_t>& w, const std::vector<std::uint32_t>& idx,
                 unsigned bits) {
    if (bits == 32) {
        w.insert(w.end(), idx.begin(), idx.end());
        return;
    }
    for (std::size_t i = 0; i < idx.size(); i += 2) {
        const std::uint32_t lo = idx[i] & 0xFFFFu;
        const std::uint32_t hi = i + 1 < idx.size() ? idx[i + 1] & 0xFFFFu : 0xFFFFu;
        w.push_back(lo | (hi << 16));
    }
}

} // namespace detail

inline BuiltBrick buildBrick(const std::vector<Point>& points, const std::vector<CellSpec>& cells,
                             const BuildOptions& o = {}) {
    BuiltBrick out;
    out.cells = cells;
    Brick& b = out.brick;
    b.indexBits = static_cast<std::uint8_t>(o.indexBits);
    b.nCells = static_cast<std::uint32_t>(cells.size());
    b.nPoints = static_cast<std::uint32_t>(points.size());
    // box and origin: the points' bounding box and its centre (the writer's convention)
    for (int a = 0; a < 3; ++a) {
        b.lo[a] = points.empty() ? 0 : points[0][a];
        b.hi[a] = b.lo[a];
        for (const Point& p : points) {
            b.lo[a] = std::min(b.lo[a], p[a]);
            b.hi[a] = std::max(b.hi[a], p[a]);
        }
        b.origin[a] = 0.5 * (b.lo[a] + b.hi[a]);
    }
    std::vector<std::array<float, 3>> pos;
    for (const Point& p : points)
        pos.push_back({static_cast<float>(p[0] - b.origin[0]),
                       static_cast<float>(p[1] - b.origin[1]),
                       static_cast<float>(p[2] - b.origin[2])});
    std::vector<std::vector<std::uint32_t>> centroidOf; // per centroid vertex: its face's points

    // pass 1: records, with links left open
    std::vector<std::uint32_t>& w = b.words;
    std::vector<std::uint32_t> term(cells.size());
    out.sequence.resize(cells.size());
    bool onlyTriangles = true, onlyTriQuads = true;
    for (std::uint32_t c = 0; c < cells.size(); ++c) {
        if (cells[c].empty()) throw std::invalid_argument("BrickBuilder: an empty sequence");
        for (std::size_t k = 0; k < cells[c].size(); ++k) {
            const FaceSpec& f = cells[c][k];
            const std::uint32_t shape = detail::shapeFor(f);
            onlyTriangles = onlyTriangles && shape == 3;
            onlyTriQuads = onlyTriQuads && (shape == 3 || shape == 4);
            out.sequence[c].push_back(static_cast<std::uint32_t>(w.size()));
            w.push_back(makeHeader(0, false, k + 1 == cells[c].size(), shape));
            std::vector<std::uint32_t> idx;
            if (shape == 3 || shape == 4) {
                idx = f.vertices;
            } else {
                // centroid vertex and the bounding-sphere radius about it (paper §4.3.2)
                const auto cIndex = static_cast<std::uint32_t>(pos.size());
                std::array<float, 3> cp{0, 0, 0};
                for (std::uint32_t v : f.vertices)
                    for (int a = 0; a < 3; ++a)
                        cp[a] += pos[v][a] / static_cast<float>(f.vertices.size());
                float r2 = 0;
                for (std::uint32_t v : f.vertices) {
                    float d2 = 0;
                    for (int a = 0; a < 3; ++a)
                        d2 += (pos[v][a] - cp[a]) * (pos[v][a] - cp[a]);
                    r2 = std::max(r2, d2);
                }
                pos.push_back(cp);
                centroidOf.push_back(f.vertices);
                const auto n = static_cast<std::uint32_t>(f.vertices.size());
                std::vector<std::array<std::uint32_t, 3>> tris = f.triangles;
                if (shape == kShapeTriangulated && tris.empty())
                    for (std::uint32_t i = 1; i + 1 < n; ++i)
                        tris.push_back({f.vertices[0], f.vertices[i], f.vertices[i + 1]});
                if (shape == kShapeLongFan) w.push_back(n);
                if (shape == kShapeTriangulated)
                    w.push_back(n | (static_cast<std::uint32_t>(tris.size()) << 16));
                w.push_back(std::bit_cast<std::uint32_t>(std::nextafter(r2, 1e30f)));
                idx.push_back(cIndex);
                idx.insert(idx.end(), f.vertices.begin(), f.vertices.end());
                for (const auto& t : tris)
                    idx.insert(idx.end(), t.begin(), t.end());
            }
            detail::pack(w, idx, o.indexBits);
        }
        term[c] = static_cast<std::uint32_t>(w.size());
        w.push_back(0); // terminator, linked below
        w.push_back(c); // cell word
    }
    b.kind = o.kind          ? *o.kind
             : onlyTriangles ? GeometryKind::Triangles
             : onlyTriQuads  ? GeometryKind::TrianglesQuads
                             : GeometryKind::General;

    // pass 2: the cycles. Cell C's cycle: its sequence, then (terminator) the faces behind which
    // C lies, chained by back links (flag 0), the last one back to C's first face (flag 1).
    std::vector<std::vector<std::uint32_t>> behind(cells.size()); // header addresses
    for (std::uint32_t c = 0; c < cells.size(); ++c)
        for (std::size_t k = 0; k < cells[c].size(); ++k) {
            const int d = cells[c][k].behind;
            if (d >= 0) behind.at(static_cast<std::size_t>(d)).push_back(out.sequence[c][k]);
        }
    std::mt19937_64 rng(o.backOrderSeed);
    out.cycle.resize(cells.size());
    for (std::uint32_t c = 0; c < cells.size(); ++c) {
        auto& list = behind[c];
        if (o.backOrderSeed != 0) std::shuffle(list.begin(), list.end(), rng);
        const std::uint32_t first = out.sequence[c][0];
        w[term[c]] = list.empty() ? makeTerminator(first, true) : makeTerminator(list[0], false);
        for (std::size_t j = 0; j < list.size(); ++j) {
            const bool toFirst = j + 1 == list.size();
            const std::uint32_t link = toFirst ? first : list[j + 1];
            w[list[j]] = (w[list[j]] & ~(kLinkMask | kFlagBit)) | link | (toFirst ? kFlagBit : 0u);
        }
        for (std::uint32_t a : out.sequence[c])
            out.cycle[c].push_back({a, true});
        for (std::uint32_t a : list)
            out.cycle[c].push_back({a, false});
    }
    for (std::uint32_t c = 0; c < cells.size(); ++c)
        for (std::size_t k = 0; k < cells[c].size(); ++k) {
            const int d = cells[c][k].behind;
            if (d >= 0) continue;
            const std::uint32_t a = out.sequence[c][k];
            w[a] = (w[a] & ~(kLinkMask | kFlagBit)) |
                   (d == kOutsideMesh ? kLinkOutsideMesh : kLinkOutsideBrick);
            b.boundaryFaces.push_back(a);
        }
    std::sort(b.boundaryFaces.begin(), b.boundaryFaces.end());

    b.nVertices = static_cast<std::uint32_t>(pos.size());
    for (const auto& p : pos)
        b.positions.insert(b.positions.end(), p.begin(), p.end());
    for (std::uint32_t c = 0; c < cells.size(); ++c)
        b.cellIds.push_back(o.firstCellId + 7 * c);
    for (std::size_t f = 0; f < o.fields.size(); ++f) {
        std::vector<float> v;
        if (o.fields[f].centring == Centring::Cell) {
            for (std::uint32_t c = 0; c < cells.size(); ++c)
                v.push_back(static_cast<float>(f) + 0.5f * static_cast<float>(c) - 3.0f);
        } else {
            for (std::uint32_t p = 0; p < b.nPoints; ++p)
                v.push_back(static_cast<float>(points[p][0] + 2 * points[p][1] - points[p][2] + f));
            for (const auto& face : centroidOf) { // a centroid carries its face's mean
                float s = 0;
                for (std::uint32_t p : face)
                    s += v[p];
                v.push_back(s / static_cast<float>(face.size()));
            }
        }
        FieldRange r;
        if (!v.empty()) {
            r.min = *std::min_element(v.begin(), v.end());
            r.max = *std::max_element(v.begin(), v.end());
        }
        b.fields.push_back(std::move(v));
        b.fieldRanges.push_back(r);
    }
    return out;
}

// ---- random face sequences for plain polyhedra ----------------------------------------------

// Orients each face of each (convex) cell outward: normal · (face centre − cell centre) > 0.
inline void orientOutward(const std::vector<Point>& pts,
                          std::vector<std::vector<std::vector<std::uint32_t>>>& cells) {
    for (auto& cell : cells) {
        Point cc{0, 0, 0};
        std::size_t nv = 0;
        for (const auto& f : cell)
            for (std::uint32_t v : f) {
                for (int a = 0; a < 3; ++a)
                    cc[a] += pts[v][a];
                ++nv;
            }
        for (double& x : cc)
            x /= static_cast<double>(nv);
        for (auto& f : cell) {
            Point fc{0, 0, 0}, n{0, 0, 0};
            for (std::uint32_t v : f)
                for (int a = 0; a < 3; ++a)
                    fc[a] += pts[v][a] / static_cast<double>(f.size());
            for (std::size_t i = 0; i < f.size(); ++i) { // Newell's normal
                const Point& p = pts[f[i]];
                const Point& q = pts[f[(i + 1) % f.size()]];
                n[0] += (p[1] - q[1]) * (p[2] + q[2]);
                n[1] += (p[2] - q[2]) * (p[0] + q[0]);
                n[2] += (p[0] - q[0]) * (p[1] + q[1]);
            }
            double d = 0;
            for (int a = 0; a < 3; ++a)
                d += n[a] * (fc[a] - cc[a]);
            if (d < 0) std::reverse(f.begin(), f.end());
        }
    }
}

// cells[c]: the faces of cell c, oriented outward. Shared faces (same vertex set) go to either
// cell's sequence at random, boundary faces to their cell's (outside the brick with probability
// pOutsideBrick, else outside the mesh); sequences are shuffled; an empty sequence takes a face
// from a neighbour that has two or more (the paper's §3.2.2 phase two, simplified).
inline std::vector<CellSpec>
assignSequences(const std::vector<std::vector<std::vector<std::uint32_t>>>& cells,
                std::mt19937_64& rng, double pOutsideBrick = 0) {
    struct F {
        std::vector<std::uint32_t> v; // toward `front`
        int front, behind;
    };
    std::vector<F> faces;
    std::map<std::vector<std::uint32_t>, std::size_t> faceOf;
    for (int c = 0; c < static_cast<int>(cells.size()); ++c)
        for (const auto& f : cells[static_cast<std::size_t>(c)]) {
            auto key = f;
            std::sort(key.begin(), key.end());
            auto it = faceOf.find(key);
            if (it == faceOf.end()) {
                std::vector<std::uint32_t> in(f.rbegin(), f.rend()); // toward c
                faceOf[key] = faces.size();
                faces.push_back({in, c, kOutsideMesh});
            } else {
                F& g = faces[it->second];
                if (g.behind != kOutsideMesh) throw std::invalid_argument("a face of three cells");
                g.behind = c;
            }
        }
    std::uniform_real_distribution<double> u(0, 1);
    for (F& f : faces) {
        if (f.behind >= 0) {
            if (u(rng) < 0.5) {
                std::swap(f.front, f.behind);
                std::reverse(f.v.begin(), f.v.end());
            }
        } else if (u(rng) < pOutsideBrick) {
            f.behind = kOutsideBrick;
        }
    }
    std::vector<int> count(cells.size(), 0);
    for (const F& f : faces)
        ++count[static_cast<std::size_t>(f.front)];
    for (bool changed = true; changed;) {
        changed = false;
        for (F& f : faces)
            if (f.behind >= 0 && count[static_cast<std::size_t>(f.behind)] == 0 &&
                count[static_cast<std::size_t>(f.front)] >= 2) {
                --count[static_cast<std::size_t>(f.front)];
                ++count[static_cast<std::size_t>(f.behind)];
                std::swap(f.front, f.behind);
                std::reverse(f.v.begin(), f.v.end());
                changed = true;
            }
    }
    std::vector<CellSpec> out(cells.size());
    for (const F& f : faces)
        out[static_cast<std::size_t>(f.front)].push_back({f.v, f.behind, Record::Auto, {}});
    for (auto& s : out) {
        if (s.empty()) throw std::runtime_error("assignSequences: a cell without faces");
        std::shuffle(s.begin(), s.end(), rng);
    }
    return out;
}

// A structured grid of nx × ny × nz unit hexahedra (points and outward faces).
inline void hexGrid(int nx, int ny, int nz, std::vector<Point>& pts,
                    std::vector<std::vector<std::vector<std::uint32_t>>>& cells) {
    auto id = [&](int i, int j, int k) {
        return static_cast<std::uint32_t>(i + (nx + 1) * (j + (ny + 1) * k));
    };
    pts.clear();
    cells.clear();
    for (int k = 0; k <= nz; ++k)
        for (int j = 0; j <= ny; ++j)
            for (int i = 0; i <= nx; ++i)
                pts.push_back({double(i), double(j), double(k)});
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const std::uint32_t v[8] = {id(i, j, k),
                                            id(i + 1, j, k),
                                            id(i + 1, j + 1, k),
                                            id(i, j + 1, k),
                                            id(i, j, k + 1),
                                            id(i + 1, j, k + 1),
                                            id(i + 1, j + 1, k + 1),
                                            id(i, j + 1, k + 1)};
                cells.push_back({{v[0], v[1], v[2], v[3]},
                                 {v[4], v[5], v[6], v[7]},
                                 {v[0], v[1], v[5], v[4]},
                                 {v[1], v[2], v[6], v[5]},
                                 {v[2], v[3], v[7], v[6]},
                                 {v[3], v[0], v[4], v[7]}});
            }
    orientOutward(pts, cells);
}

// The same grid, each cube cut into 6 tetrahedra about its main diagonal (Kuhn): conforming.
inline void tetGrid(int nx, int ny, int nz, std::vector<Point>& pts,
                    std::vector<std::vector<std::vector<std::uint32_t>>>& cells) {
    std::vector<std::vector<std::vector<std::uint32_t>>> hexes;
    hexGrid(nx, ny, nz, pts, hexes);
    cells.clear();
    auto id = [&](int i, int j, int k) {
        return static_cast<std::uint32_t>(i + (nx + 1) * (j + (ny + 1) * k));
    };
    const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                for (const auto& p : perms) {
                    int x[3] = {i, j, k};
                    std::uint32_t t[4];
                    t[0] = id(x[0], x[1], x[2]);
                    for (int s = 0; s < 3; ++s) {
                        ++x[p[s]];
                        t[s + 1] = id(x[0], x[1], x[2]);
                    }
                    cells.push_back({{t[0], t[1], t[2]},
                                     {t[0], t[1], t[3]},
                                     {t[0], t[2], t[3]},
                                     {t[1], t[2], t[3]}});
                }
    orientOutward(pts, cells);
}

} // namespace tsfsl::format::testing
