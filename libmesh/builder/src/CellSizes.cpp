#include "tsfsl/builder/CellSizes.hpp"

#include "FaceRecordShape.hpp"
#include "tsfsl/math/HugePages.hpp"

#include <stdexcept>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

namespace tsfsl {

FaceRecordSizes measureFaceRecords(const PolyMesh& mesh, const FaceTriangulation& tri,
                                   int indexBits, const std::vector<std::uint8_t>* counted) {
    FaceRecordSizes out;
    out.words = hugeVector<std::uint32_t>(static_cast<std::size_t>(mesh.nFaces()));
    struct FaceSums {
        std::int64_t tets = 0, refs = 0;
    };
    const FaceSums sums = tbb::parallel_reduce(
        tbb::blocked_range<Label>(0, mesh.nFaces(), 4096), FaceSums{},
        [&](const tbb::blocked_range<Label>& r, FaceSums acc) {
            for (Label f = r.begin(); f != r.end(); ++f) {
                const Label n = mesh.faceSize(f);
                if (n < 3)
                    throw std::runtime_error("face " + std::to_string(f) + " has " +
                                             std::to_string(n) +
                                             " vertices; a face needs at least 3");
                if (n > 65535)
                    throw std::runtime_error("face " + std::to_string(f) + " has " +
                                             std::to_string(n) +
                                             " vertices, more than the 65,535 a record holds");
                const FaceSplit split = tri.split[static_cast<std::size_t>(f)];
                const auto nt = static_cast<std::int64_t>(
                    split == FaceSplit::Triangulated ? tri.trianglesOf(f).size() : 0);
                out.words[static_cast<std::size_t>(f)] =
                    detail::recordWords(n, split, nt, indexBits);
                if (counted && !(*counted)[static_cast<std::size_t>(f)]) continue;
                acc.tets += detail::subTriangles(n, split, nt) * (mesh.isInternal(f) ? 2 : 1);
                acc.refs += n;
            }
            return acc;
        },
        [](FaceSums a, const FaceSums& b) {
            a.tets += b.tets;
            a.refs += b.refs;
            return a;
        });
    out.equivalentTetrahedra = sums.tets;
    out.faceVertexRefs = sums.refs;
    return out;
}

CellSizes measureCells(const PolyMesh& mesh, const CellFaces& cellFaces,
                       const FaceTriangulation& tri) {
    // r of each point: the cell-sides that reference it (an internal face has two)
    auto pointShare = hugeVector<double>(static_cast<std::size_t>(mesh.nPoints()), 0.0);
    for (Label f = 0; f < mesh.nFaces(); ++f)
        for (const Label p : mesh.face(f))
            pointShare[static_cast<std::size_t>(p)] += mesh.isInternal(f) ? 2.0 : 1.0;
    CellSizes out;
    out.boxes = hugeVector<BoundingBox>(static_cast<std::size_t>(mesh.nCells));
    out.vertexWeight = hugeVector<double>(static_cast<std::size_t>(mesh.nCells), 0.0);
    tbb::parallel_for(tbb::blocked_range<Label>(0, mesh.nCells, 1024),
                      [&](const tbb::blocked_range<Label>& r) {
                          for (Label c = r.begin(); c != r.end(); ++c) {
                              BoundingBox box;
                              double wsum = 0;
                              for (const Label f : cellFaces.of(c)) {
                                  for (const Label p : mesh.face(f)) {
                                      box.add(mesh.points[static_cast<std::size_t>(p)]);
                                      wsum += 1.0 / pointShare[static_cast<std::size_t>(p)];
                                  }
                                  if (detail::hasCentroid(tri.split[static_cast<std::size_t>(f)]))
                                      wsum += mesh.isInternal(f) ? 0.5 : 1.0;
                              }
                              out.boxes[static_cast<std::size_t>(c)] = box;
                              out.vertexWeight[static_cast<std::size_t>(c)] = wsum;
                          }
                      });
    return out;
}

} // namespace tsfsl
