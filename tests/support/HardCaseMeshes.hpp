// Generated meshes for the numerical stability suite (test_render_hard_cases): regular,
// rectilinear (graded) and perturbed hexahedral grids, Kuhn tetrahedra, polygon-faced polyhedra
// with non-planar and non-star faces, non-convex cells, concave and disconnected domains. Some
// helpers are copies of test_tsfsl_builder.cpp's local ones, generalised to given coordinates.
#pragma once

#include "MeshGenerators.hpp"
#include "tsfsl/mesh/CellFaceMatching.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

namespace tsfsl::test::hard {

inline PolyMesh hexBox(int nx, int ny, int nz, double jitter = 0, std::uint64_t seed = 1,
                       Vec3 lo = {0, 0, 0}, Vec3 hi = {1, 1, 1}) {
    HexBoxOptions o;
    o.nx = nx, o.ny = ny, o.nz = nz;
    o.lo = lo, o.hi = hi;
    o.jitter = jitter;
    o.seed = seed;
    return makeHexBox(o);
}

// i / n for i = 0..n on [lo, hi] (n a power of two on a dyadic box: exact coordinates).
inline std::vector<double> uniformCoords(int n, double lo = 0, double hi = 1) {
    std::vector<double> c(static_cast<std::size_t>(n) + 1);
    for (int i = 0; i <= n; ++i)
        c[static_cast<std::size_t>(i)] =
            i == n ? hi : lo + (hi - lo) * (static_cast<double>(i) / static_cast<double>(n));
    return c;
}

// n cells on [lo, hi] growing geometrically, the last `ratio` times the first.
inline std::vector<double> gradedCoords(int n, double ratio, double lo = 0, double hi = 1) {
    const double q = n > 1 ? std::pow(ratio, 1.0 / static_cast<double>(n - 1)) : 1.0;
    std::vector<double> w(static_cast<std::size_t>(n));
    double sum = 0;
    for (int i = 0; i < n; ++i)
        sum += w[static_cast<std::size_t>(i)] = std::pow(q, static_cast<double>(i));
    std::vector<double> c(static_cast<std::size_t>(n) + 1, lo);
    double acc = 0;
    for (int i = 0; i < n; ++i) {
        acc += w[static_cast<std::size_t>(i)];
        c[static_cast<std::size_t>(i) + 1] = i + 1 == n ? hi : lo + (hi - lo) * (acc / sum);
    }
    return c;
}

// A rectilinear hexahedral grid with the given coordinates per axis (blockMesh order, patches
// and fields as makeHexBox's).
inline PolyMesh rectilinearHex(const std::vector<double>& xs, const std::vector<double>& ys,
                               const std::vector<double>& zs) {
    const int nx = static_cast<int>(xs.size()) - 1, ny = static_cast<int>(ys.size()) - 1,
              nz = static_cast<int>(zs.size()) - 1;
    PolyMesh m = hexBox(nx, ny, nz);
    for (int k = 0; k <= nz; ++k)
        for (int j = 0; j <= ny; ++j)
            for (int i = 0; i <= nx; ++i)
                m.points[static_cast<std::size_t>(i + (nx + 1) * (j + (ny + 1) * k))] = {
                    xs[static_cast<std::size_t>(i)], ys[static_cast<std::size_t>(j)],
                    zs[static_cast<std::size_t>(k)]};
    for (Field& fl : m.fields)
        if (fl.name == "position" && fl.components == 3) {
            fl.values.clear();
            for (const Vec3& p : m.points)
                fl.values.insert(fl.values.end(), {p.x, p.y, p.z});
        }
    return m;
}

// Kuhn's six tetrahedra per hexahedron of a rectilinear grid (conforming across cells): every
// tetrahedron has the cell's main diagonal as an edge, its faces lie in the grid planes and in
// the cells' diagonal planes.
inline PolyMesh tetGrid(const std::vector<double>& xs, const std::vector<double>& ys,
                        const std::vector<double>& zs) {
    const int nx = static_cast<int>(xs.size()) - 1, ny = static_cast<int>(ys.size()) - 1,
              nz = static_cast<int>(zs.size()) - 1;
    std::vector<Vec3> points;
    auto id = [&](int i, int j, int k) {
        return static_cast<Label>(i + (nx + 1) * (j + (ny + 1) * k));
    };
    for (int k = 0; k <= nz; ++k)
        for (int j = 0; j <= ny; ++j)
            for (int i = 0; i <= nx; ++i)
                points.push_back({xs[static_cast<std::size_t>(i)], ys[static_cast<std::size_t>(j)],
                                  zs[static_cast<std::size_t>(k)]});
    CellFaceLoops loops;
    const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                for (const auto& p : perms) {
                    int c[3] = {i, j, k};
                    Label v[4];
                    v[0] = id(c[0], c[1], c[2]);
                    for (int s = 0; s < 3; ++s) {
                        ++c[p[s]];
                        v[s + 1] = id(c[0], c[1], c[2]);
                    }
                    const Label faces[4][3] = {{v[0], v[2], v[1]},
                                               {v[0], v[1], v[3]},
                                               {v[0], v[3], v[2]},
                                               {v[1], v[2], v[3]}};
                    for (const auto& f : faces)
                        loops.addLoop(f);
                    loops.endCell(); // orientation is repaired by the matcher
                }
    return matchCellFaces(std::move(points), loops);
}

// Two prisms per hexahedron of a rectilinear grid, split along the xy diagonal from (i, j) to
// (i+1, j+1) in every cell (conforming): triangles at the z planes, quads elsewhere.
inline PolyMesh prismGrid(const std::vector<double>& xs, const std::vector<double>& ys,
                          const std::vector<double>& zs) {
    const PolyMesh hex = rectilinearHex(xs, ys, zs);
    const int nx = static_cast<int>(xs.size()) - 1, ny = static_cast<int>(ys.size()) - 1,
              nz = static_cast<int>(zs.size()) - 1;
    auto id = [&](int i, int j, int k) {
        return static_cast<Label>(i + (nx + 1) * (j + (ny + 1) * k));
    };
    CellFaceLoops loops;
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                for (const auto& t :
                     {std::array<int, 6>{0, 0, 1, 0, 1, 1}, std::array<int, 6>{0, 0, 1, 1, 0, 1}}) {
                    Label lo[3], hi[3]; // the triangle (di, dj) pairs at z = k and k + 1
                    for (int v = 0; v < 3; ++v) {
                        lo[v] = id(i + t[2 * v], j + t[2 * v + 1], k);
                        hi[v] = id(i + t[2 * v], j + t[2 * v + 1], k + 1);
                    }
                    loops.addLoop(std::array<Label, 3>{lo[0], lo[1], lo[2]});
                    loops.addLoop(std::array<Label, 3>{hi[0], hi[1], hi[2]});
                    for (int v = 0; v < 3; ++v) {
                        const int w = (v + 1) % 3;
                        loops.addLoop(std::array<Label, 4>{lo[v], lo[w], hi[w], hi[v]});
                    }
                    loops.endCell(); // orientation is repaired by the matcher
                }
    return matchCellFaces(hex.points, loops);
}

// Six pyramids per hexahedron of a rectilinear grid: each hex face the base of one, the cell
// centre their common apex.
inline PolyMesh pyramidGrid(const std::vector<double>& xs, const std::vector<double>& ys,
                            const std::vector<double>& zs) {
    const PolyMesh hex = rectilinearHex(xs, ys, zs);
    const CellFaces cellFaces = buildCellFaces(hex);
    std::vector<Vec3> points = hex.points;
    CellFaceLoops loops;
    for (Label c = 0; c < hex.nCells; ++c) {
        Vec3 centre{0, 0, 0};
        for (const Label f : cellFaces.of(c))
            for (const Label v : hex.face(f))
                centre = centre + hex.points[static_cast<std::size_t>(v)] * (1.0 / 24);
        const auto apex = static_cast<Label>(points.size());
        points.push_back(centre);
        for (const Label f : cellFaces.of(c)) {
            const auto base = hex.face(f);
            loops.addLoop(base);
            for (std::size_t v = 0; v < 4; ++v)
                loops.addLoop(std::array<Label, 3>{base[v], base[(v + 1) % 4], apex});
            loops.endCell();
        }
    }
    return matchCellFaces(std::move(points), loops);
}

// Inserts a point into a random subset of edges, displaced by `dent` times the edge length toward
// a random direction: faces get 5..8 vertices, non-planar, some not star-shaped (polyDualMesh-like
// polygon faces). Boundary edges get points too, so the domain boundary is not planar either.
inline PolyMesh subdivideEdges(const PolyMesh& mesh, double fraction, double dent,
                               std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    std::map<std::pair<Label, Label>, Label> mid;
    PolyMesh out = mesh;
    out.faceVertices.clear();
    out.faceOffsets.assign(1, 0);
    for (Label f = 0; f < mesh.nFaces(); ++f) {
        const auto face = mesh.face(f);
        for (std::size_t k = 0; k < face.size(); ++k) {
            const Label a = face[k], b = face[(k + 1) % face.size()];
            out.faceVertices.push_back(a);
            const auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it == mid.end()) {
                Label m = -1;
                if (u(rng) < fraction) {
                    const Vec3 pa = mesh.points[static_cast<std::size_t>(a)],
                               pb = mesh.points[static_cast<std::size_t>(b)];
                    const Vec3 d{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5};
                    m = out.nPoints();
                    out.points.push_back(0.5 * (pa + pb) + dent * norm(pb - pa) * d);
                }
                it = mid.emplace(key, m).first;
            }
            if (it->second >= 0) out.faceVertices.push_back(it->second);
        }
        out.faceOffsets.push_back(static_cast<Offset>(out.faceVertices.size()));
    }
    for (Field& fl : out.fields)
        if (fl.centring == FieldCentring::Point)
            fl.values.resize(out.points.size() * static_cast<std::size_t>(fl.components), 0.5);
    return out;
}

// 2x2x1 blocks of hexahedra of a 2n x 2n x n grid: three cells of each block merged into an L
// (non-convex: a ray can leave it and enter it again), the fourth kept on its own.
inline PolyMesh lCells(int n, double jitter, std::uint64_t seed) {
    const PolyMesh box = hexBox(2 * n, 2 * n, n, jitter, seed);
    std::vector<Label> map(static_cast<std::size_t>(box.nCells));
    Label next = 0;
    std::map<std::array<int, 3>, Label> block;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < 2 * n; ++j)
            for (int i = 0; i < 2 * n; ++i) {
                const Label c = i + 2 * n * (j + 2 * n * k);
                const std::array<int, 3> b{i / 2, j / 2, k};
                if (i % 2 == 1 && j % 2 == 1) {
                    map[static_cast<std::size_t>(c)] = next++;
                } else {
                    auto it = block.find(b);
                    if (it == block.end()) it = block.emplace(b, next++).first;
                    map[static_cast<std::size_t>(c)] = it->second;
                }
            }
    return agglomerateCells(box, map, next);
}

// A comb: an n^3 grid on the unit box without the cells of every odd x column in the upper half
// of y (slots open at y = 1): rays along x through the teeth leave and re-enter the domain n/2
// times, and the slots' bottom edges are reflex edges of the domain.
inline PolyMesh comb(int n, double jitter = 0, std::uint64_t seed = 1) {
    const PolyMesh box = hexBox(n, n, n, jitter, seed);
    std::vector<std::uint8_t> keep(static_cast<std::size_t>(box.nCells), 1);
    for (int k = 0; k < n; ++k)
        for (int j = n / 2; j < n; ++j)
            for (int i = 1; i < n; i += 2)
                keep[static_cast<std::size_t>(i + n * (j + n * k))] = 0;
    return extractCells(box, keep);
}

// An L-shaped (concave) domain: a box without one quarter column.
inline PolyMesh concaveBox(int n, double jitter, std::uint64_t seed) {
    const PolyMesh box = hexBox(n, n, n, jitter, seed);
    std::vector<std::uint8_t> keep(static_cast<std::size_t>(box.nCells), 1);
    for (int k = 0; k < n; ++k)
        for (int j = n / 2; j < n; ++j)
            for (int i = n / 2; i < n; ++i)
                keep[static_cast<std::size_t>(i + n * (j + n * k))] = 0;
    return extractCells(box, keep);
}

inline PolyMesh translated(PolyMesh mesh, const Vec3& by) {
    for (Vec3& p : mesh.points)
        p += by;
    for (Field& fl : mesh.fields)
        if (fl.name == "position" && fl.components == 3)
            for (std::size_t i = 0; i + 2 < fl.values.size(); i += 3)
                fl.values[i] += by.x, fl.values[i + 1] += by.y, fl.values[i + 2] += by.z;
    return mesh;
}

// Every k-th face (from `first`), for splitFacesIntoFans.
inline std::vector<Label> everyKthFace(const PolyMesh& mesh, Label k, Label first = 0) {
    std::vector<Label> f;
    for (Label i = first; i < mesh.nFaces(); i += k)
        f.push_back(i);
    return f;
}

} // namespace tsfsl::test::hard
