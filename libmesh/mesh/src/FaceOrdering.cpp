// FaceOrdering (see FaceOrdering.hpp).
#include "tsfsl/mesh/FaceOrdering.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

namespace tsfsl {

namespace {

using std::size_t;

// The sort key of a face: internal faces by (min cell, max cell), then boundary faces by patch.
// Packed in 64 bits so one integer sort orders everything; the face index breaks ties, which
// keeps faces between the same two cells (and each patch) in their input order.
struct FaceKey {
    std::uint64_t key;
    Label face;
    bool operator<(const FaceKey& o) const { return key != o.key ? key < o.key : face < o.face; }
};

constexpr std::uint64_t kBoundaryBit = std::uint64_t{1} << 63;

// True, with nInternalFaces and the patch ranges set, when the faces already are in the order
// the sort would give: then it would only copy the arrays to the same result.
bool alreadyOrdered(PolyMesh& mesh, std::span<const Label> facePatch) {
    const auto nFaces = static_cast<size_t>(mesh.nFaces());
    size_t nInternal = 0;
    while (nInternal < nFaces && mesh.neighbour[nInternal] != kNoCell)
        ++nInternal;
    const Label savedInternal = mesh.nInternalFaces;
    mesh.nInternalFaces = static_cast<Label>(nInternal);
    bool ordered = isUpperTriangular(mesh);
    for (size_t f = nInternal + 1; ordered && f < nFaces; ++f)
        ordered = facePatch[f] >= facePatch[f - 1];
    if (ordered && nInternal < nFaces)
        ordered = facePatch[nInternal] >= 0 &&
                  facePatch[nFaces - 1] < static_cast<Label>(mesh.patches.size());
    if (!ordered) {
        mesh.nInternalFaces = savedInternal;
        return false;
    }
    size_t f = nInternal;
    for (size_t p = 0; p < mesh.patches.size(); ++p) {
        Patch& patch = mesh.patches[p];
        patch.start = static_cast<Label>(f);
        while (f < nFaces && facePatch[f] == static_cast<Label>(p))
            ++f;
        patch.size = static_cast<Label>(f) - patch.start;
    }
    return true;
}

} // namespace

FaceOrderingReport orderFacesUpperTriangular(PolyMesh& mesh, std::span<const Label> facePatch) {
    const Label nFaces = mesh.nFaces();
    if (facePatch.size() != static_cast<size_t>(nFaces) ||
        mesh.neighbour.size() != static_cast<size_t>(nFaces) ||
        mesh.faceOffsets.size() != static_cast<size_t>(nFaces) + 1)
        throw std::invalid_argument("orderFacesUpperTriangular: owner, neighbour, faceOffsets "
                                    "and facePatch sizes disagree");
    const auto nPatches = static_cast<Label>(mesh.patches.size());
    if (alreadyOrdered(mesh, facePatch)) return {}; // e.g. foamMeshToFluent's files

    std::vector<FaceKey> keys(static_cast<size_t>(nFaces));
    tbb::parallel_for(tbb::blocked_range<Label>(0, nFaces), [&](const auto& r) {
        for (Label f = r.begin(); f != r.end(); ++f) {
            const auto i = static_cast<size_t>(f);
            const Label o = mesh.owner[i], n = mesh.neighbour[i];
            if (n == kNoCell) {
                keys[i] = {kBoundaryBit | static_cast<std::uint32_t>(facePatch[i]), f};
            } else {
                const auto lo = static_cast<std::uint32_t>(std::min(o, n));
                const auto hi = static_cast<std::uint32_t>(std::max(o, n));
                keys[i] = {(std::uint64_t{lo} << 31) | hi, f};
            }
        }
    });
    for (Label f = 0; f < nFaces; ++f) {
        const auto i = static_cast<size_t>(f);
        if (mesh.neighbour[i] == kNoCell && (facePatch[i] < 0 || facePatch[i] >= nPatches))
            throw std::invalid_argument(
                "orderFacesUpperTriangular: boundary face " + std::to_string(f) + " names patch " +
                std::to_string(facePatch[i]) + " of " + std::to_string(nPatches));
    }
    tbb::parallel_sort(keys.begin(), keys.end());

    FaceOrderingReport report;
    Label nInternal = 0;
    for (const FaceKey& k : keys)
        nInternal += (k.key & kBoundaryBit) ? 0 : 1;
    bool identity = true;
    for (Label f = 0; f < nFaces && identity; ++f)
        identity = keys[static_cast<size_t>(f)].face == f;

    // Gather into the new order, flipping internal faces whose owner is the larger cell.
    std::vector<Offset> offsets(static_cast<size_t>(nFaces) + 1);
    offsets[0] = 0;
    for (Label f = 0; f < nFaces; ++f) {
        const Label src = keys[static_cast<size_t>(f)].face;
        offsets[static_cast<size_t>(f) + 1] = offsets[static_cast<size_t>(f)] + mesh.faceSize(src);
    }
    std::vector<Label> vertices(mesh.faceVertices.size());
    std::vector<Label> owner(static_cast<size_t>(nFaces)), neighbour(static_cast<size_t>(nFaces));
    std::vector<char> flipped(static_cast<size_t>(nFaces), 0);
    tbb::parallel_for(tbb::blocked_range<Label>(0, nFaces), [&](const auto& r) {
        for (Label f = r.begin(); f != r.end(); ++f) {
            const auto i = static_cast<size_t>(f);
            const Label src = keys[i].face;
            const auto s = static_cast<size_t>(src);
            const auto face = mesh.face(src);
            Label* out = vertices.data() + offsets[i];
            Label o = mesh.owner[s], n = mesh.neighbour[s];
            if (n != kNoCell && o > n) {
                // Reversed loop, same first vertex (as OpenFOAM's face::reverseFace does).
                out[0] = face[0];
                std::reverse_copy(face.begin() + 1, face.end(), out + 1);
                std::swap(o, n);
                flipped[i] = 1;
            } else {
                std::copy(face.begin(), face.end(), out);
            }
            owner[i] = o;
            neighbour[i] = n;
        }
    });
    for (char c : flipped)
        report.flippedFaces += c;
    report.changed = !identity || report.flippedFaces > 0;

    mesh.faceOffsets = std::move(offsets);
    mesh.faceVertices = std::move(vertices);
    mesh.owner = std::move(owner);
    mesh.neighbour = std::move(neighbour);
    mesh.nInternalFaces = nInternal;

    // Patch ranges from the sorted boundary faces (patches without faces get size 0).
    Label at = nInternal;
    size_t k = static_cast<size_t>(nInternal);
    for (Label p = 0; p < nPatches; ++p) {
        Patch& patch = mesh.patches[static_cast<size_t>(p)];
        patch.start = at;
        while (k < keys.size() && static_cast<Label>(keys[k].key & ~kBoundaryBit) == p)
            ++k;
        patch.size = static_cast<Label>(k) - at;
        at = static_cast<Label>(k);
    }
    return report;
}

FaceOrderingReport orderFacesUpperTriangular(PolyMesh& mesh) {
    std::vector<Label> facePatch(static_cast<size_t>(mesh.nFaces()), -1);
    for (size_t p = 0; p < mesh.patches.size(); ++p) {
        const Patch& patch = mesh.patches[p];
        if (patch.start < 0 || patch.size < 0 ||
            static_cast<std::int64_t>(patch.start) + patch.size > mesh.nFaces())
            throw std::invalid_argument("orderFacesUpperTriangular: patch '" + patch.name +
                                        "' lies outside the face list");
        std::fill_n(facePatch.begin() + patch.start, patch.size, static_cast<Label>(p));
    }
    return orderFacesUpperTriangular(mesh, facePatch);
}

bool isUpperTriangular(const PolyMesh& mesh) {
    const Label nFaces = mesh.nFaces();
    if (mesh.nInternalFaces < 0 || mesh.nInternalFaces > nFaces) return false;
    for (Label f = 0; f < mesh.nInternalFaces; ++f) {
        const auto i = static_cast<size_t>(f);
        if (mesh.neighbour[i] == kNoCell || mesh.owner[i] >= mesh.neighbour[i]) return false;
        if (f > 0 &&
            (mesh.owner[i - 1] > mesh.owner[i] ||
             (mesh.owner[i - 1] == mesh.owner[i] && mesh.neighbour[i - 1] > mesh.neighbour[i])))
            return false;
    }
    for (Label f = mesh.nInternalFaces; f < nFaces; ++f)
        if (mesh.neighbour[static_cast<size_t>(f)] != kNoCell) return false;
    return true;
}

} // namespace tsfsl
