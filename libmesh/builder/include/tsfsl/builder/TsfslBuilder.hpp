// TsfslBuilder: a PolyMesh in, the bricks of a .tsfsl file out (paper §3.2–§3.3, §4.1).
//
// buildTsfsl is a pipeline of stages, each handing plain data to the next:
//  1. renumber for locality (MeshLocality.hpp): a PolyMesh;
//  2. triangulate (FaceTriangulation.hpp): per face its FaceSplit and explicit triangles;
//  3. sizes (CellSizes.hpp): per face its record words (FaceRecordSizes), per cell its box and
//     vertex weight (CellSizes);
//  4. kD tree (KdBricking.hpp): the split planes and each brick's cells (KdBricks). The exact size
//     of a candidate leaf is no sum of per-cell figures (shared faces and points count once), so
//     the split asks measureBrick (BrickBuilder.hpp) for it;
//  5. bricks, in parallel (BrickBuilder.hpp): per brick its submesh, face sequences (two-phase
//     §3.2.2), and 1D TSFSL array (§3.3) with local vertices (points used, then one centroid per
//     fan face), fields and ranges: a format::Brick;
//  6. the sink (TsfslExporter.hpp: the file), which gets the bricks in brick order, so the same
//     mesh always gives the same file.
#pragma once

#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/formats/TsfslFormat.hpp"
#include "tsfsl/mesh/CellShape.hpp"
#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace tsfsl {

// The grid every stored position is snapped to: spacing 2^-23 of the mesh's extent rounded up to
// a power of two, about an anchor on the grid near the mesh's centre; brick origins lie on it
// too. Every stored float32 offset is then exact, so a vertex shared by bricks is the same point
// in each of them (no cracks between bricks), at a precision of 2^-24 of the mesh's extent.
struct PositionGrid {
    double spacing = 1;
    Vec3 anchor;
    [[nodiscard]] double snap(double x, int axis) const {
        return anchor[axis] + spacing * std::round((x - anchor[axis]) / spacing);
    }
    [[nodiscard]] Vec3 snap(const Vec3& p) const {
        return {snap(p.x, 0), snap(p.y, 1), snap(p.z, 2)};
    }
};
[[nodiscard]] PositionGrid tsfslPositionGrid(const PolyMesh& mesh);
// The same from the bounds of the mesh's points (a mesh spread over MPI ranks).
[[nodiscard]] PositionGrid tsfslPositionGrid(const Vec3& lo, const Vec3& hi);

// The mesh given to buildTsfsl is one part of a larger mesh: the cells one MPI rank bricks
// (parallel/DistributedConvert.hpp). Its bricks fill `region`, a node of the whole mesh's kD tree,
// and hold the cells marked in `inRegion`; the other cells of the part (the halo) are there only
// as the neighbours of those, so that a face between a brick's cell and a cell of another rank
// is a face to another brick, not a boundary face.
struct TsfslPart {
    BoundingBox region;
    std::vector<std::uint8_t> inRegion; // per cell of the part: 1 if bricked here
    // per cell of the part: 1 if this is the first of the regions the cell lies in (a cell on a
    // region plane lies in two), so that every cell of the whole mesh is home to one part
    std::vector<std::uint8_t> home;
    std::vector<Label> globalCell; // per cell of the part: its id in the whole mesh
    PositionGrid grid;             // the whole mesh's (tsfslPositionGrid of all its points)
};

struct TsfslBuildOptions {
    std::int64_t maxBrickCells = 65536;
    int indexBits = 16;              // 16: at most 65,536 vertices per brick; 32: no vertex limit
    std::vector<std::string> fields; // empty: every scalar field of the mesh
    bool magnitudes = false;         // also |v| of each vector field (selected or all), "|U|"
    // Run the format's validateBrick on each brick as it is built (in parallel), so that nothing
    // invalid reaches the sink.
    bool validate = true;
    // Renumber a copy of the mesh for memory locality first (MeshLocality.hpp): several times
    // faster on meshes numbered in no spatial order, at the cost of a second copy of the mesh.
    bool renumber = true;
    // Progress: stage name, work done, work total (called from one thread at a time).
    std::function<void(const char* stage, std::int64_t done, std::int64_t total)> progress;
    // Not null: the mesh is this part of a larger one (TsfslPart). The report's mesh figures
    // are then the part's, halo included; its face figures (splits, equivalent tetrahedra,
    // face-vertex references) count the faces whose owner's home is the part, so that the
    // parts' figures add up to the whole mesh's; its brick figures are the region's.
    const TsfslPart* part = nullptr;
};

// A field of the output and where it comes from.
struct TsfslFieldSource {
    format::FieldInfo info;
    std::size_t meshField = 0; // index into PolyMesh::fields
    bool magnitude = false;    // |v| of a vector field, else the scalar itself
};

// The fields `options` select, in output order. Throws std::invalid_argument for a name the mesh
// does not have or a vector field asked for by name without `magnitudes`.
std::vector<TsfslFieldSource> selectTsfslFields(const PolyMesh& mesh,
                                                const TsfslBuildOptions& options);

struct TsfslBuildReport {
    // the mesh
    std::int64_t cells = 0, faces = 0, internalFaces = 0, boundaryFaces = 0, points = 0;
    std::array<std::int64_t, kCellShapeCount> cellShapes{}; // per CellShape, as checkMesh counts
    // paper §5.2: each sub-triangle of an internal face gives two tetrahedra (with the two cell
    // centroids), of a boundary face one
    std::int64_t equivalentTetrahedra = 0;
    // face triangulation, per FaceSplit value
    std::array<std::int64_t, kFaceSplitCount> faceSplits{};
    std::int64_t faceVertexRefs = 0; // the sum of face sizes
    // bricking (paper Fig. 7: bricks / cell overhead)
    std::int64_t bricks = 0, brickCells = 0, brickFaces = 0, brickVertices = 0, brickWords = 0;
    int kdDepth = 0;
    std::array<std::int64_t, 4> bricksByKind{}; // index: format::GeometryKind
    double cellOverhead = 0;                    // (brickCells - cells) / cells
    // face sequences (§3.2.2), summed over bricks
    std::int64_t repairedCells = 0, longestChain = 0;
    std::int64_t links = 0; // stored links: internal back links + terminators (= f + c per brick)
    // the bytes the standard cell-face / face-cell representation (paper Fig. 2a) needs for the
    // same mesh and fields: face->cell 2(f+b), cell->face (b+2f)+c+1, face->vertex refs + F+1
    // offsets, all 4-byte; float32 positions and field values
    std::int64_t standardBytes = 0;
    // wall time per stage, seconds
    double renumberSeconds = 0, triangulateSeconds = 0, brickingSeconds = 0, bricksSeconds = 0,
           totalSeconds = 0;
};

// The bytes of the standard representation (TsfslBuildReport::standardBytes) of the mesh that
// `report` counts, with `fields`.
std::int64_t standardRepresentationBytes(const TsfslBuildReport& report,
                                         std::span<const format::FieldInfo> fields);

using TsfslBrickSink = std::function<void(std::uint32_t index, format::Brick&& brick)>;

struct TsfslBuild {
    std::vector<format::FieldInfo> fields;
    std::vector<format::KdNode> nodes;
    TsfslBuildReport report;
};

// Builds every brick and passes it to `sink` (in brick order, from one thread at a time).
// The mesh must be valid (checkMesh without fatal findings, faces oriented out of their owner).
// Throws std::runtime_error when a brick cannot be made to fit (e.g. one cell with more than
// 65,536 vertices and 16-bit indices), std::invalid_argument for bad options.
TsfslBuild buildTsfsl(const PolyMesh& mesh, const TsfslBuildOptions& options,
                      const TsfslBrickSink& sink);
// The same, consuming `mesh` (with TsfslBuildOptions::renumber): the renumbered copy replaces it
// array by array instead of beside it, which saves most of a mesh's memory at the peak. What is
// left of `mesh` afterwards: its sizes, patches and field names (MeshLocality.hpp).
TsfslBuild buildTsfsl(PolyMesh&& mesh, const TsfslBuildOptions& options,
                      const TsfslBrickSink& sink);

// The whole file in memory (tests, small meshes). `metadata` becomes the file's metadata text.
format::TsfslFile buildTsfslFile(const PolyMesh& mesh, const TsfslBuildOptions& options,
                                 TsfslBuildReport* report = nullptr, std::string metadata = "{}");

} // namespace tsfsl
