// A 2D edge mesh extruded one cell thick (see Extrude2D.hpp).
#include "Extrude2D.hpp"

#include "tsfsl/mesh/FaceOrdering.hpp"

#include <initializer_list>
#include <utility>

namespace tsfsl::detail {

PolyMesh extrudeOneCellThick(const EdgeMesh2D& in, double depth, std::vector<Patch> patches) {
    const auto n2 = static_cast<std::int64_t>(in.points.size());
    const std::int64_t nCells = in.nCells;
    const std::span<const Label> c0 = in.left, c1 = in.right;
    const std::size_t nF = c0.size();
    auto fa = [&](std::size_t f) { return in.edgeVertices[2 * f]; };
    auto fb = [&](std::size_t f) { return in.edgeVertices[2 * f + 1]; };

    // Each cell's boundary as directed edges running counter-clockwise seen from +z: a-b for c0
    // (on the left of a-b), b-a for c1.
    std::vector<std::int64_t> start(static_cast<std::size_t>(nCells) + 1, 0);
    for (std::size_t f = 0; f < nF; ++f) {
        if (c0[f]) ++start[static_cast<std::size_t>(c0[f])];
        if (c1[f]) ++start[static_cast<std::size_t>(c1[f])];
    }
    for (std::size_t c = 1; c <= static_cast<std::size_t>(nCells); ++c)
        start[c] += start[c - 1];
    // start[c] = end of cell c's edges (1-based cells); shift to 0-based begin positions.
    std::vector<std::int64_t> fill(start.begin(), start.end() - 1);
    std::vector<std::pair<Label, Label>> edges(static_cast<std::size_t>(start.back()));
    for (std::size_t f = 0; f < nF; ++f) {
        if (c0[f])
            edges[static_cast<std::size_t>(fill[static_cast<std::size_t>(c0[f] - 1)]++)] = {fa(f),
                                                                                            fb(f)};
        if (c1[f])
            edges[static_cast<std::size_t>(fill[static_cast<std::size_t>(c1[f] - 1)]++)] = {fb(f),
                                                                                            fa(f)};
    }

    PolyMesh mesh;
    mesh.points.resize(static_cast<std::size_t>(2 * n2));
    for (std::int64_t i = 0; i < n2; ++i) {
        const Vec3 p = in.points[static_cast<std::size_t>(i)];
        mesh.points[static_cast<std::size_t>(i)] = Vec3{p.x, p.y, depth / 2};
        mesh.points[static_cast<std::size_t>(n2 + i)] = Vec3{p.x, p.y, -depth / 2};
    }
    const auto off = static_cast<Label>(n2);
    std::vector<Label> facePatch;
    facePatch.reserve(nF + 2 * static_cast<std::size_t>(nCells));
    auto add = [&](std::initializer_list<Label> v, Label own, Label nei, Label patch) {
        mesh.faceVertices.insert(mesh.faceVertices.end(), v);
        mesh.faceOffsets.push_back(static_cast<Offset>(mesh.faceVertices.size()));
        mesh.owner.push_back(own);
        mesh.neighbour.push_back(nei);
        facePatch.push_back(patch);
    };
    for (std::size_t f = 0; f < nF; ++f) {
        const Label a = fa(f), b = fb(f);
        const Label patch = in.edgePatch[f];
        if (c1[f] == 0)
            add({a + off, b + off, b, a}, c0[f] - 1, kNoCell, patch);
        else
            add({a, b, b + off, a + off}, c1[f] - 1, c0[f] == 0 ? kNoCell : c0[f] - 1,
                c0[f] == 0 ? patch : -1);
    }
    const auto fb2 = static_cast<Label>(patches.size());
    patches.push_back({"frontAndBackPlanes", "empty", 0, 0});
    std::vector<Label> loop;
    std::vector<char> usedEdge;
    for (std::int64_t c = 0; c < nCells; ++c) {
        const auto b = static_cast<std::size_t>(start[static_cast<std::size_t>(c)]);
        const auto e = static_cast<std::size_t>(start[static_cast<std::size_t>(c) + 1]);
        // Chain the edges into one loop.
        loop.clear();
        const std::size_t k = e - b;
        bool ok = k >= 3;
        Label cur = ok ? edges[b].first : 0;
        usedEdge.assign(k, 0);
        for (std::size_t step = 0; step < k && ok; ++step) {
            std::size_t hit = k;
            for (std::size_t i = 0; i < k; ++i)
                if (!usedEdge[i] && edges[b + i].first == cur) {
                    hit = i;
                    break;
                }
            if (hit == k) {
                ok = false;
                break;
            }
            usedEdge[hit] = 1;
            loop.push_back(cur);
            cur = edges[b + hit].second;
        }
        if (!ok || cur != loop.front()) throw OpenCellLoop(c, k);
        const auto cell = static_cast<Label>(c);
        // Front (z = +depth/2): counter-clockwise, normal +z. Back: reversed, normal -z.
        mesh.faceVertices.insert(mesh.faceVertices.end(), loop.begin(), loop.end());
        mesh.faceOffsets.push_back(static_cast<Offset>(mesh.faceVertices.size()));
        mesh.owner.push_back(cell);
        mesh.neighbour.push_back(kNoCell);
        facePatch.push_back(fb2);
        for (auto it = loop.rbegin(); it != loop.rend(); ++it)
            mesh.faceVertices.push_back(*it + off);
        mesh.faceOffsets.push_back(static_cast<Offset>(mesh.faceVertices.size()));
        mesh.owner.push_back(cell);
        mesh.neighbour.push_back(kNoCell);
        facePatch.push_back(fb2);
    }
    mesh.nCells = static_cast<Label>(nCells);
    mesh.patches = std::move(patches);
    orderFacesUpperTriangular(mesh, facePatch);
    return mesh;
}

} // namespace tsfsl::detail
