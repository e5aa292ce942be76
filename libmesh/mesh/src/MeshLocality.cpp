#include "tsfsl/mesh/MeshLocality.hpp"

#include "tsfsl/math/HugePages.hpp"
#include "tsfsl/mesh/Geometry.hpp"

#include <algorithm>
#include <cstdint>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <utility>

namespace tsfsl {
namespace {

// 21 bits per axis, interleaved.
std::uint64_t spread(std::uint64_t v) {
    v &= 0x1FFFFF;
    v = (v | v << 32) & 0x1F00000000FFFFull;
    v = (v | v << 16) & 0x1F0000FF0000FFull;
    v = (v | v << 8) & 0x100F00F00F00F00Full;
    v = (v | v << 4) & 0x10C30C30C30C30C3ull;
    v = (v | v << 2) & 0x1249249249249249ull;
    return v;
}

struct Morton {
    Vec3 lo;
    Vec3 scale;
    explicit Morton(const BoundingBox& box) : lo(box.lo) {
        const Vec3 s = box.size();
        auto f = [](double x) { return x > 0 ? 2097151.0 / x : 0.0; };
        scale = {f(s.x), f(s.y), f(s.z)};
    }
    [[nodiscard]] std::uint64_t operator()(const Vec3& p) const {
        auto q = [](double t) { return static_cast<std::uint64_t>(std::clamp(t, 0.0, 2097151.0)); };
        return spread(q((p.x - lo.x) * scale.x)) | spread(q((p.y - lo.y) * scale.y)) << 1 |
               spread(q((p.z - lo.z) * scale.z)) << 2;
    }
};

// A permutation: the indices 0..n-1 sorted by key (ties by index, so the result is unique).
std::vector<Label> sortedBy(const std::vector<std::uint64_t>& key) {
    auto pairs = hugeVector<std::pair<std::uint64_t, Label>>(key.size());
    tbb::parallel_for(std::size_t{0}, key.size(), [&](std::size_t i) {
        pairs[i] = {key[i], static_cast<Label>(i)};
    });
    tbb::parallel_sort(pairs.begin(), pairs.end());
    auto order = hugeVector<Label>(key.size());
    tbb::parallel_for(std::size_t{0}, key.size(),
                      [&](std::size_t i) { order[i] = pairs[i].second; });
    return order;
}

std::vector<Label> inverse(const std::vector<Label>& perm) {
    auto inv = hugeVector<Label>(perm.size());
    tbb::parallel_for(std::size_t{0}, perm.size(), [&](std::size_t i) {
        inv[static_cast<std::size_t>(perm[i])] = static_cast<Label>(i);
    });
    return inv;
}

template <class T>
std::vector<T> permuted(const std::vector<T>& v, const std::vector<Label>& oldOfNew,
                        std::size_t stride) {
    auto out = hugeVector<T>(v.size());
    tbb::parallel_for(std::size_t{0}, oldOfNew.size(), [&](std::size_t i) {
        const auto o = static_cast<std::size_t>(oldOfNew[i]);
        for (std::size_t k = 0; k < stride; ++k)
            out[i * stride + k] = v[o * stride + k];
    });
    return out;
}

template <class T> void release(std::vector<T>& v) {
    std::vector<T>().swap(v);
}

// renumberForLocality; with `consumed` (the same mesh), each of its arrays is freed once the
// renumbered copy no longer needs it.
PolyMesh renumber(const PolyMesh& mesh, PolyMesh* consumed, MeshRenumbering* renumbering) {
    const auto nCells = static_cast<std::size_t>(mesh.nCells);
    const auto nFaces = static_cast<std::size_t>(mesh.nFaces());
    BoundingBox box;
    for (const Vec3& p : mesh.points)
        box.add(p);
    const Morton morton(box);

    // points by position; cells by their first face's first vertex (faces are grouped by
    // owner, so a cell's first owned face is found without the cell->face table)
    auto key = hugeVector<std::uint64_t>(mesh.points.size());
    tbb::parallel_for(std::size_t{0}, key.size(),
                      [&](std::size_t p) { key[p] = morton(mesh.points[p]); });
    const std::vector<Label> oldPoint = sortedBy(key);
    const std::vector<Label> newPoint = inverse(oldPoint);
    // A cell's representative face: the first face naming it (one sequential pass over the
    // owner and neighbour arrays).
    constexpr Label kUnset = -1;
    auto firstFace = hugeVector<Label>(nCells, kUnset);
    for (std::size_t f = 0; f < nFaces; ++f) {
        for (const Label c : {mesh.owner[f], mesh.neighbour[f]})
            if (c != kNoCell && firstFace[static_cast<std::size_t>(c)] == kUnset)
                firstFace[static_cast<std::size_t>(c)] = static_cast<Label>(f);
    }
    key.assign(nCells, 0);
    tbb::parallel_for(std::size_t{0}, nCells, [&](std::size_t c) {
        if (firstFace[c] != kUnset)
            key[c] = morton(mesh.points[static_cast<std::size_t>(mesh.face(firstFace[c])[0])]);
    });
    const std::vector<Label> oldCell = sortedBy(key);
    const std::vector<Label> newCell = inverse(oldCell);
    std::vector<std::uint64_t>().swap(key);

    // faces: internal by (owner, neighbour) in new numbers (a counting sort by owner, then each
    // owner's few faces by neighbour), boundary faces per patch by owner
    auto order = hugeVector<std::pair<std::uint32_t, Label>>(nFaces); // (neighbour or 0, old face)
    auto ownerOf = hugeVector<Label>(nFaces);
    tbb::parallel_for(std::size_t{0}, nFaces, [&](std::size_t f) {
        const Label own = newCell[static_cast<std::size_t>(mesh.owner[f])];
        const Label nei = mesh.neighbour[f] == kNoCell
                              ? kNoCell
                              : newCell[static_cast<std::size_t>(mesh.neighbour[f])];
        ownerOf[f] = nei == kNoCell ? own : std::min(own, nei);
        order[f].first = static_cast<std::uint32_t>(nei == kNoCell ? 0 : std::max(own, nei));
    });
    auto countingSort = [&](std::size_t begin, std::size_t end) {
        std::vector<Offset> start(nCells + 1, 0);
        for (std::size_t f = begin; f < end; ++f)
            ++start[static_cast<std::size_t>(ownerOf[f]) + 1];
        for (std::size_t c = 0; c < nCells; ++c)
            start[c + 1] += start[c];
        auto sorted = hugeVector<std::pair<std::uint32_t, Label>>(end - begin);
        std::vector<Offset> next(start.begin(), start.end() - 1);
        for (std::size_t f = begin; f < end; ++f)
            sorted[static_cast<std::size_t>(next[static_cast<std::size_t>(ownerOf[f])]++)] = {
                order[f].first, static_cast<Label>(f)};
        tbb::parallel_for(std::size_t{0}, nCells, [&](std::size_t c) {
            std::sort(sorted.begin() + start[c], sorted.begin() + start[c + 1]);
        });
        std::copy(sorted.begin(), sorted.end(), order.begin() + static_cast<std::ptrdiff_t>(begin));
    };
    countingSort(0, static_cast<std::size_t>(mesh.nInternalFaces));
    for (const Patch& p : mesh.patches)
        countingSort(static_cast<std::size_t>(p.start), static_cast<std::size_t>(p.start + p.size));
    std::vector<Label>().swap(ownerOf);

    PolyMesh out;
    out.nCells = mesh.nCells;
    out.nInternalFaces = mesh.nInternalFaces;
    out.patches = mesh.patches;
    out.points = permuted(mesh.points, oldPoint, 1);
    if (consumed) release(consumed->points);
    // owner and neighbour, and which faces are reversed (their cells swap)
    out.owner = hugeVector<Label>(nFaces);
    out.neighbour = hugeVector<Label>(nFaces);
    auto flipped = hugeVector<std::uint8_t>(nFaces);
    tbb::parallel_for(std::size_t{0}, nFaces, [&](std::size_t i) {
        const auto f = static_cast<std::size_t>(order[i].second);
        Label own = newCell[static_cast<std::size_t>(mesh.owner[f])];
        Label nei = mesh.neighbour[f] == kNoCell
                        ? kNoCell
                        : newCell[static_cast<std::size_t>(mesh.neighbour[f])];
        flipped[i] = nei != kNoCell && nei < own;
        if (flipped[i]) std::swap(own, nei);
        out.owner[i] = own;
        out.neighbour[i] = nei;
    });
    if (consumed) release(consumed->owner), release(consumed->neighbour);
    out.faceOffsets = hugeVector<Offset>(nFaces + 1);
    out.faceOffsets[0] = 0;
    tbb::parallel_for(std::size_t{0}, nFaces, [&](std::size_t i) {
        out.faceOffsets[i + 1] = mesh.faceSize(order[i].second);
    });
    for (std::size_t i = 0; i < nFaces; ++i)
        out.faceOffsets[i + 1] += out.faceOffsets[i];
    out.faceVertices = hugeVector<Label>(static_cast<std::size_t>(out.faceOffsets.back()));
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, nFaces, 4096),
        [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                const auto face = mesh.face(order[i].second);
                Label* dst = out.faceVertices.data() + out.faceOffsets[i];
                dst[0] = newPoint[static_cast<std::size_t>(face[0])];
                for (std::size_t k = 1; k < face.size(); ++k)
                    dst[k] =
                        newPoint[static_cast<std::size_t>(face[flipped[i] ? face.size() - k : k])];
            }
        });
    if (consumed) release(consumed->faceVertices), release(consumed->faceOffsets);
    for (std::size_t i = 0; i < mesh.fields.size(); ++i) {
        const Field& f = mesh.fields[i];
        Field g{f.name, f.centring, f.components, {}};
        g.values = permuted(f.values, f.centring == FieldCentring::Cell ? oldCell : oldPoint,
                            static_cast<std::size_t>(f.components));
        out.fields.push_back(std::move(g));
        if (consumed) release(consumed->fields[i].values);
    }
    if (renumbering) *renumbering = {oldCell, oldPoint};
    return out;
}

} // namespace

PolyMesh renumberForLocality(const PolyMesh& mesh, MeshRenumbering* renumbering) {
    return renumber(mesh, nullptr, renumbering);
}

PolyMesh renumberForLocality(PolyMesh&& mesh, MeshRenumbering* renumbering) {
    return renumber(mesh, &mesh, renumbering);
}

} // namespace tsfsl
