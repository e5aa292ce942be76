#include "MeshGenerators.hpp"

#include "tsfsl/mesh/FaceOrdering.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <random>
#include <stdexcept>
#include <string>

namespace tsfsl {

namespace {

// Uniform in [-1, 1) from the raw 64-bit output. std::uniform_real_distribution is
// implementation-defined, so it would make the "same seed, same mesh" promise library-dependent.
double symmetricUnit(std::mt19937_64& rng) {
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53; // [0, 1)
    return 2.0 * u - 1.0;
}

// Grid coordinate i of n along [lo, hi]; the ends are exact so the boundary planes are the box.
double gridCoord(double lo, double hi, int i, int n) {
    if (i == 0) return lo;
    if (i == n) return hi;
    return lo + (hi - lo) * (static_cast<double>(i) / static_cast<double>(n));
}

} // namespace

PolyMesh makeHexBox(const HexBoxOptions& o) {
    if (o.nx < 1 || o.ny < 1 || o.nz < 1)
        throw std::invalid_argument("makeHexBox: nx, ny and nz must be at least 1");
    if (!(o.lo.x < o.hi.x && o.lo.y < o.hi.y && o.lo.z < o.hi.z))
        throw std::invalid_argument("makeHexBox: lo must be below hi in every direction");
    // Beyond half a cell, neighbouring points may cross and cells turn inside out.
    if (!(o.jitter >= 0 && o.jitter < 0.5))
        throw std::invalid_argument("makeHexBox: jitter must be in [0, 0.5)");

    const std::int64_t nx = o.nx, ny = o.ny, nz = o.nz;
    const std::int64_t nCells = nx * ny * nz;
    const std::int64_t nPoints = (nx + 1) * (ny + 1) * (nz + 1);
    const std::int64_t nInternal = (nx - 1) * ny * nz + nx * (ny - 1) * nz + nx * ny * (nz - 1);
    const std::int64_t nBoundary = 2 * (ny * nz + nx * nz + nx * ny);
    if (nPoints > kMaxLabel || nInternal + nBoundary > kMaxLabel)
        throw std::length_error("makeHexBox: mesh too large for 32-bit labels");

    PolyMesh mesh;
    mesh.nCells = static_cast<Label>(nCells);
    mesh.nInternalFaces = static_cast<Label>(nInternal);

    const auto pointId = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
        return static_cast<Label>(i + (nx + 1) * (j + (ny + 1) * k));
    };
    const auto cellId = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
        return static_cast<Label>(i + nx * (j + ny * k));
    };

    // Points, x fastest (blockMesh order). Three draws per point whatever its position, so the
    // random sequence (and thus the mesh) only depends on the seed and the grid size.
    mesh.points.resize(static_cast<std::size_t>(nPoints));
    std::mt19937_64 rng(o.seed);
    // One displacement scale for all three directions, the smallest cell edge: scaling each
    // direction by its own cell size would warp the faces of stretched cells badly (a thin
    // cell's side face moving out of plane by a fraction of the long edge).
    const double h = std::min({(o.hi.x - o.lo.x) / static_cast<double>(nx),
                               (o.hi.y - o.lo.y) / static_cast<double>(ny),
                               (o.hi.z - o.lo.z) / static_cast<double>(nz)});
    const double amplitude = o.jitter * h;
    for (std::int64_t k = 0; k <= nz; ++k)
        for (std::int64_t j = 0; j <= ny; ++j)
            for (std::int64_t i = 0; i <= nx; ++i) {
                Vec3 p{gridCoord(o.lo.x, o.hi.x, static_cast<int>(i), o.nx),
                       gridCoord(o.lo.y, o.hi.y, static_cast<int>(j), o.ny),
                       gridCoord(o.lo.z, o.hi.z, static_cast<int>(k), o.nz)};
                const double dx = symmetricUnit(rng), dy = symmetricUnit(rng),
                             dz = symmetricUnit(rng);
                if (o.jitter > 0) {
                    // A coordinate on a boundary plane stays there: the domain remains the box.
                    if (i != 0 && i != nx) p.x += amplitude * dx;
                    if (j != 0 && j != ny) p.y += amplitude * dy;
                    if (k != 0 && k != nz) p.z += amplitude * dz;
                }
                mesh.points[static_cast<std::size_t>(pointId(i, j, k))] = p;
            }

    const std::size_t nFaces = static_cast<std::size_t>(nInternal + nBoundary);
    mesh.faceOffsets.clear();
    mesh.faceOffsets.reserve(nFaces + 1);
    mesh.faceOffsets.push_back(0);
    mesh.faceVertices.reserve(4 * nFaces);
    mesh.owner.reserve(nFaces);
    mesh.neighbour.reserve(nFaces);
    const auto addFace = [&](std::array<Label, 4> v, Label own, Label nei) {
        mesh.faceVertices.insert(mesh.faceVertices.end(), v.begin(), v.end());
        mesh.faceOffsets.push_back(static_cast<Offset>(mesh.faceVertices.size()));
        mesh.owner.push_back(own);
        mesh.neighbour.push_back(nei);
    };

    // The face of cell (i,j,k) on its high side in direction d, normal +d (right-hand rule).
    const auto highFace = [&](int d, std::int64_t i, std::int64_t j,
                              std::int64_t k) -> std::array<Label, 4> {
        if (d == 0)
            return {pointId(i + 1, j, k), pointId(i + 1, j + 1, k), pointId(i + 1, j + 1, k + 1),
                    pointId(i + 1, j, k + 1)};
        if (d == 1)
            return {pointId(i, j + 1, k), pointId(i, j + 1, k + 1), pointId(i + 1, j + 1, k + 1),
                    pointId(i + 1, j + 1, k)};
        return {pointId(i, j, k + 1), pointId(i + 1, j, k + 1), pointId(i + 1, j + 1, k + 1),
                pointId(i, j + 1, k + 1)};
    };
    const auto reversed = [](std::array<Label, 4> v) -> std::array<Label, 4> {
        return {v[0], v[3], v[2], v[1]};
    };

    // Internal faces in upper-triangular order: by owner, then by neighbour. The +x, +y, +z
    // neighbours of a cell have increasing ids (c+1 < c+nx < c+nx*ny), so that is the loop order.
    for (std::int64_t k = 0; k < nz; ++k)
        for (std::int64_t j = 0; j < ny; ++j)
            for (std::int64_t i = 0; i < nx; ++i) {
                const Label c = cellId(i, j, k);
                if (i + 1 < nx) addFace(highFace(0, i, j, k), c, cellId(i + 1, j, k));
                if (j + 1 < ny) addFace(highFace(1, i, j, k), c, cellId(i, j + 1, k));
                if (k + 1 < nz) addFace(highFace(2, i, j, k), c, cellId(i, j, k + 1));
            }

    // Boundary patches, each ordered by owner cell. A low-side face is the high-side face of the
    // cell before it, reversed so that it points out of the domain.
    static constexpr std::array<const char*, 6> kNames{"xMin", "xMax", "yMin",
                                                       "yMax", "zMin", "zMax"};
    const std::array<std::int64_t, 3> n{nx, ny, nz};
    for (int d = 0; d < 3; ++d)
        for (int side = 0; side < 2; ++side) {
            Patch patch{kNames[static_cast<std::size_t>(2 * d + side)], "patch", mesh.nFaces(), 0};
            for (std::int64_t k = 0; k < nz; ++k)
                for (std::int64_t j = 0; j < ny; ++j)
                    for (std::int64_t i = 0; i < nx; ++i) {
                        const std::array<std::int64_t, 3> ijk{i, j, k};
                        const std::int64_t at = ijk[static_cast<std::size_t>(d)];
                        if (at != (side == 0 ? 0 : n[static_cast<std::size_t>(d)] - 1)) continue;
                        const Label c = cellId(i, j, k);
                        if (side == 1) {
                            addFace(highFace(d, i, j, k), c, kNoCell);
                        } else {
                            std::array<std::int64_t, 3> below = ijk;
                            below[static_cast<std::size_t>(d)] -= 1;
                            addFace(reversed(highFace(d, below[0], below[1], below[2])), c,
                                    kNoCell);
                        }
                        ++patch.size;
                    }
            mesh.patches.push_back(std::move(patch));
        }

    Field cellField{"cellId", FieldCentring::Cell, 1, {}};
    cellField.values.resize(static_cast<std::size_t>(nCells));
    for (std::size_t c = 0; c < cellField.values.size(); ++c)
        cellField.values[c] = static_cast<double>(c);
    Field pointField{"position", FieldCentring::Point, 3, {}};
    pointField.values.reserve(3 * mesh.points.size());
    for (const Vec3& p : mesh.points)
        pointField.values.insert(pointField.values.end(), {p.x, p.y, p.z});
    mesh.fields.push_back(std::move(cellField));
    mesh.fields.push_back(std::move(pointField));
    return mesh;
}

} // namespace tsfsl

namespace tsfsl {

PolyMesh splitFacesIntoFans(const PolyMesh& mesh, std::span<const Label> faces) {
    std::vector<char> split(static_cast<std::size_t>(mesh.nFaces()), 0);
    for (Label f : faces) {
        if (f < 0 || f >= mesh.nFaces())
            throw std::invalid_argument("splitFacesIntoFans: face " + std::to_string(f) +
                                        " out of range");
        split[static_cast<std::size_t>(f)] = 1;
    }
    PolyMesh out;
    out.points = mesh.points;
    out.nCells = mesh.nCells;
    out.fields = mesh.fields;
    std::vector<Label> newFaceOf(static_cast<std::size_t>(mesh.nFaces()) + 1, 0);
    for (Label f = 0; f < mesh.nFaces(); ++f) {
        newFaceOf[static_cast<std::size_t>(f)] = out.nFaces();
        const auto face = mesh.face(f);
        const Label own = mesh.owner[static_cast<std::size_t>(f)];
        const Label nei = mesh.neighbour[static_cast<std::size_t>(f)];
        auto add = [&](std::initializer_list<Label> verts) {
            out.faceVertices.insert(out.faceVertices.end(), verts);
            out.faceOffsets.push_back(static_cast<Offset>(out.faceVertices.size()));
            out.owner.push_back(own);
            out.neighbour.push_back(nei);
        };
        if (!split[static_cast<std::size_t>(f)]) {
            out.faceVertices.insert(out.faceVertices.end(), face.begin(), face.end());
            out.faceOffsets.push_back(static_cast<Offset>(out.faceVertices.size()));
            out.owner.push_back(own);
            out.neighbour.push_back(nei);
            continue;
        }
        Vec3 c{};
        for (Label v : face)
            c += mesh.points[static_cast<std::size_t>(v)];
        c /= static_cast<double>(face.size());
        const Label centre = out.nPoints();
        out.points.push_back(c);
        for (Field& fl : out.fields) {
            if (fl.centring != FieldCentring::Point) continue;
            for (int k = 0; k < fl.components; ++k) {
                double sum = 0;
                for (Label v : face)
                    sum += fl.values[static_cast<std::size_t>(v) *
                                         static_cast<std::size_t>(fl.components) +
                                     static_cast<std::size_t>(k)];
                fl.values.push_back(sum / static_cast<double>(face.size()));
            }
        }
        for (std::size_t k = 0; k < face.size(); ++k)
            add({face[k], face[(k + 1) % face.size()], centre});
    }
    newFaceOf[static_cast<std::size_t>(mesh.nFaces())] = out.nFaces();
    out.nInternalFaces = newFaceOf[static_cast<std::size_t>(mesh.nInternalFaces)];
    for (const Patch& p : mesh.patches) {
        const Label start = newFaceOf[static_cast<std::size_t>(p.start)];
        out.patches.push_back(
            {p.name, p.type, start, newFaceOf[static_cast<std::size_t>(p.start + p.size)] - start});
    }
    return out;
}

} // namespace tsfsl

namespace tsfsl {
namespace {

// Drops points no face uses and renumbers the rest in order (point fields follow).
void compactPoints(PolyMesh& mesh) {
    std::vector<Label> newId(mesh.points.size(), -1);
    for (const Label p : mesh.faceVertices)
        newId[static_cast<std::size_t>(p)] = 0;
    Label n = 0;
    for (Label& id : newId)
        if (id == 0) id = n++;
    if (n == mesh.nPoints()) return;
    std::vector<Vec3> points(static_cast<std::size_t>(n));
    for (std::size_t p = 0; p < newId.size(); ++p)
        if (newId[p] >= 0) points[static_cast<std::size_t>(newId[p])] = mesh.points[p];
    mesh.points = std::move(points);
    for (Label& p : mesh.faceVertices)
        p = newId[static_cast<std::size_t>(p)];
    for (Field& f : mesh.fields) {
        if (f.centring != FieldCentring::Point) continue;
        const auto nc = static_cast<std::size_t>(f.components);
        std::vector<double> v(static_cast<std::size_t>(n) * nc);
        for (std::size_t p = 0; p < newId.size(); ++p)
            if (newId[p] >= 0)
                for (std::size_t k = 0; k < nc; ++k)
                    v[static_cast<std::size_t>(newId[p]) * nc + k] = f.values[p * nc + k];
        f.values = std::move(v);
    }
}

void appendFace(PolyMesh& m, std::span<const Label> verts, bool reversed, Label own, Label nei) {
    if (reversed) {
        m.faceVertices.push_back(verts[0]);
        for (std::size_t k = verts.size() - 1; k >= 1; --k)
            m.faceVertices.push_back(verts[k]);
    } else {
        m.faceVertices.insert(m.faceVertices.end(), verts.begin(), verts.end());
    }
    m.faceOffsets.push_back(static_cast<Offset>(m.faceVertices.size()));
    m.owner.push_back(own);
    m.neighbour.push_back(nei);
}

std::vector<Label> patchOfFaces(const PolyMesh& mesh) {
    std::vector<Label> patch(static_cast<std::size_t>(mesh.nFaces()), -1);
    for (std::size_t p = 0; p < mesh.patches.size(); ++p)
        for (Label f = mesh.patches[p].start; f < mesh.patches[p].start + mesh.patches[p].size; ++f)
            patch[static_cast<std::size_t>(f)] = static_cast<Label>(p);
    return patch;
}

// Puts faces into OpenFOAM order (which also counts the internal faces) and drops unused points.
void finishMesh(PolyMesh& m, const std::vector<Label>& facePatch) {
    orderFacesUpperTriangular(m, facePatch);
    compactPoints(m);
}

} // namespace

PolyMesh extractCells(const PolyMesh& mesh, std::span<const std::uint8_t> keep,
                      const std::string& cutPatch) {
    if (keep.size() != static_cast<std::size_t>(mesh.nCells))
        throw std::invalid_argument("extractCells: keep has " + std::to_string(keep.size()) +
                                    " entries for " + std::to_string(mesh.nCells) + " cells");
    std::vector<Label> newCell(keep.size(), kNoCell);
    PolyMesh out;
    for (std::size_t c = 0; c < keep.size(); ++c)
        if (keep[c]) newCell[c] = out.nCells++;
    out.points = mesh.points;
    out.patches = mesh.patches;
    out.patches.push_back({cutPatch, "patch", 0, 0});
    const auto cut = static_cast<Label>(out.patches.size() - 1);
    const std::vector<Label> oldPatch = patchOfFaces(mesh);
    std::vector<Label> facePatch;
    for (Label f = 0; f < mesh.nFaces(); ++f) {
        const auto fu = static_cast<std::size_t>(f);
        const Label own = newCell[static_cast<std::size_t>(mesh.owner[fu])];
        const Label nei = mesh.neighbour[fu] == kNoCell
                              ? kNoCell
                              : newCell[static_cast<std::size_t>(mesh.neighbour[fu])];
        if (own == kNoCell && nei == kNoCell) continue;
        if (own != kNoCell && nei != kNoCell) {
            appendFace(out, mesh.face(f), false, own, nei);
            facePatch.push_back(-1);
        } else if (own != kNoCell) {
            appendFace(out, mesh.face(f), false, own, kNoCell);
            facePatch.push_back(mesh.neighbour[fu] == kNoCell ? oldPatch[fu] : cut);
        } else {
            appendFace(out, mesh.face(f), true, nei, kNoCell);
            facePatch.push_back(cut);
        }
    }
    for (const Field& f : mesh.fields) {
        if (f.centring == FieldCentring::Point) {
            out.fields.push_back(f);
            continue;
        }
        Field g{f.name, f.centring, f.components, {}};
        const auto nc = static_cast<std::size_t>(f.components);
        for (std::size_t c = 0; c < keep.size(); ++c)
            if (keep[c])
                g.values.insert(g.values.end(),
                                f.values.begin() + static_cast<std::ptrdiff_t>(c * nc),
                                f.values.begin() + static_cast<std::ptrdiff_t>((c + 1) * nc));
        out.fields.push_back(std::move(g));
    }
    finishMesh(out, facePatch);
    return out;
}

PolyMesh mergeMeshes(const PolyMesh& a, const PolyMesh& b, const std::string& bPrefix) {
    PolyMesh out;
    out.points = a.points;
    out.points.insert(out.points.end(), b.points.begin(), b.points.end());
    out.nCells = a.nCells + b.nCells;
    out.patches = a.patches;
    for (const Patch& p : b.patches)
        out.patches.push_back({bPrefix + p.name, p.type, 0, 0});
    std::vector<Label> facePatch;
    const std::vector<Label> pa = patchOfFaces(a), pb = patchOfFaces(b);
    for (Label f = 0; f < a.nFaces(); ++f) {
        appendFace(out, a.face(f), false, a.owner[static_cast<std::size_t>(f)],
                   a.neighbour[static_cast<std::size_t>(f)]);
        facePatch.push_back(pa[static_cast<std::size_t>(f)]);
    }
    std::vector<Label> verts;
    for (Label f = 0; f < b.nFaces(); ++f) {
        verts.clear();
        for (const Label p : b.face(f))
            verts.push_back(p + a.nPoints());
        const Label nei = b.neighbour[static_cast<std::size_t>(f)];
        appendFace(out, verts, false, b.owner[static_cast<std::size_t>(f)] + a.nCells,
                   nei == kNoCell ? kNoCell : nei + a.nCells);
        const Label p = pb[static_cast<std::size_t>(f)];
        facePatch.push_back(p < 0 ? -1 : p + static_cast<Label>(a.patches.size()));
    }
    for (const Field& fa : a.fields) {
        const Field* fb = b.findField(fa.name);
        if (!fb || fb->centring != fa.centring || fb->components != fa.components) continue;
        Field g = fa;
        g.values.insert(g.values.end(), fb->values.begin(), fb->values.end());
        out.fields.push_back(std::move(g));
    }
    finishMesh(out, facePatch);
    return out;
}

PolyMesh agglomerateCells(const PolyMesh& mesh, std::span<const Label> cellMap, Label nNewCells) {
    if (cellMap.size() != static_cast<std::size_t>(mesh.nCells))
        throw std::invalid_argument("agglomerateCells: the map has " +
                                    std::to_string(cellMap.size()) + " entries for " +
                                    std::to_string(mesh.nCells) + " cells");
    std::vector<std::uint8_t> used(static_cast<std::size_t>(nNewCells), 0);
    for (const Label c : cellMap) {
        if (c < 0 || c >= nNewCells)
            throw std::invalid_argument("agglomerateCells: new cell " + std::to_string(c) +
                                        " out of range");
        used[static_cast<std::size_t>(c)] = 1;
    }
    for (Label c = 0; c < nNewCells; ++c)
        if (!used[static_cast<std::size_t>(c)])
            throw std::invalid_argument("agglomerateCells: new cell " + std::to_string(c) +
                                        " gets no old cell");
    PolyMesh out;
    out.points = mesh.points;
    out.nCells = nNewCells;
    out.patches = mesh.patches;
    const std::vector<Label> oldPatch = patchOfFaces(mesh);
    std::vector<Label> facePatch;
    for (Label f = 0; f < mesh.nFaces(); ++f) {
        const auto fu = static_cast<std::size_t>(f);
        const Label own = cellMap[static_cast<std::size_t>(mesh.owner[fu])];
        if (mesh.neighbour[fu] == kNoCell) {
            appendFace(out, mesh.face(f), false, own, kNoCell);
            facePatch.push_back(oldPatch[fu]);
            continue;
        }
        const Label nei = cellMap[static_cast<std::size_t>(mesh.neighbour[fu])];
        if (own == nei) continue;
        appendFace(out, mesh.face(f), false, own, nei); // the orderer flips owner > neighbour
        facePatch.push_back(-1);
    }
    for (const Field& f : mesh.fields)
        if (f.centring == FieldCentring::Point) out.fields.push_back(f);
    finishMesh(out, facePatch);
    return out;
}

} // namespace tsfsl
