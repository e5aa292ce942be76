#include "tsfsl/render/Scene.hpp"

#include "BoundaryIndex.hpp"
#include "EmbreeDevice.hpp"
#include "tsfsl/formats/BrickScale.hpp"
#include "tsfsl/formats/MeshBounds.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <tbb/parallel_for.h>

namespace tsfsl::render {

namespace {

// The geometry record of a face: every vertex its triangles use (centroid included; a
// triangulated face's corners are polygon vertices).
template <class F>
void forEachRecordVertex(const detail::BrickArrays& b, std::uint32_t face, F&& f) {
    const format::FaceRecord r = b.record(face);
    const std::uint32_t n = r.nPolygon + (format::hasCentroid(r.shape) ? 1 : 0);
    for (std::uint32_t k = 0; k < n; ++k)
        f(b.index(r, k));
}

void boundsOf(const RTCBoundsFunctionArguments* args) {
    const auto* index = static_cast<const BoundaryIndex*>(args->geometryUserPtr);
    const float* b = &index->bounds[6 * std::size_t(args->primID)];
    RTCBounds* out = args->bounds_o;
    out->lower_x = b[0], out->lower_y = b[1], out->lower_z = b[2];
    out->upper_x = b[3], out->upper_y = b[4], out->upper_z = b[5];
}

// The context Embree hands back to our intersection callback: the double-precision ray.
struct EntryQuery {
    RTCIntersectContext context; // first: Embree passes a pointer to it
    const detail::RayFrame* ray;
    double tMin;
    std::span<const std::uint32_t> exclude;
    double excludeBefore; // excluded faces count only for crossings beyond this
    FaceHit hit;
    bool found;
    double tOffset; // the Embree ray starts at t = tOffset of ours
    // nextMeshBoundaryCrossing: mesh boundary faces only, crossed either way (`entering` says
    // which), the excluded faces never.
    bool anyMeshBoundary = false;
    bool entering = false;
};

void intersectEntry(const RTCIntersectFunctionNArguments* args) {
    if (!args->valid[0]) return;
    auto* q = reinterpret_cast<EntryQuery*>(args->context);
    const auto* index = static_cast<const BoundaryIndex*>(args->geometryUserPtr);
    const std::uint32_t face = index->faces[args->primID];
    const bool excluded = std::find(q->exclude.begin(), q->exclude.end(), face) != q->exclude.end();
    if (q->anyMeshBoundary) {
        if (excluded || format::linkOf(index->arrays.words[face]) != format::kLinkOutsideMesh)
            return;
        // Entering the cell in front (the same test as leaving the absent cell behind), or
        // leaving it.
        const bool in = detail::crossFace(index->arrays, *q->ray, face, false, q->tMin, q->hit);
        const bool out =
            !in && detail::crossFace(index->arrays, *q->ray, face, true, q->tMin, q->hit);
        if (!in && !out) return;
        q->entering = in;
    } else if (!detail::crossFace(index->arrays, *q->ray, face, /*frontCell=*/false,
                                  excluded ? std::max(q->tMin, q->excludeBefore) : q->tMin,
                                  q->hit)) {
        return;
    }
    q->found = true;
    auto* rh = reinterpret_cast<RTCRayHit*>(args->rayhit);
    // Let Embree cull boxes beyond the best hit, conservatively (float, rounded up).
    const float tfar = std::nextafter(float(q->hit.t - q->tOffset) * (1 + 1e-6f),
                                      std::numeric_limits<float>::infinity());
    rh->ray.tfar = std::min(rh->ray.tfar, std::max(tfar, rh->ray.tnear));
    rh->hit.geomID = 0;
    rh->hit.primID = args->primID;
}

} // namespace

BoundaryIndex::~BoundaryIndex() {
    if (scene) rtcReleaseScene(scene);
}

void buildBoundaryIndex(BoundaryIndex& index, const detail::BrickArrays& arrays,
                        std::span<const std::uint32_t> faces, double pad) {
    index.arrays = arrays;
    index.faces.assign(faces.begin(), faces.end());
    index.bounds.resize(6 * faces.size());
    constexpr double inf = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a)
        index.lo[a] = inf, index.hi[a] = -inf;
    for (std::size_t i = 0; i < faces.size(); ++i) {
        double lo[3] = {inf, inf, inf}, hi[3] = {-inf, -inf, -inf};
        forEachRecordVertex(arrays, faces[i], [&](std::uint32_t v) {
            const double* p = arrays.vertex(v);
            for (int a = 0; a < 3; ++a)
                lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
        });
        for (int a = 0; a < 3; ++a) {
            index.bounds[6 * i + a] = std::nextafter(float(lo[a] - pad), -HUGE_VALF);
            index.bounds[6 * i + 3 + a] = std::nextafter(float(hi[a] + pad), HUGE_VALF);
            index.lo[a] = std::min(index.lo[a], lo[a] - pad);
            index.hi[a] = std::max(index.hi[a], hi[a] + pad);
        }
    }
    if (faces.empty()) return;
    index.scene = detail::userPrimitiveScene(unsigned(faces.size()), &index, boundsOf,
                                             intersectEntry, "the ray setup BVH");
}

namespace {

// The nearest hit of the query's kind along the ray at t in [tMin, tMax].
bool nearestHit(const BoundaryIndex& index, const detail::RayFrame& ray, double tMin, double tMax,
                EntryQuery& q) {
    if (!index.scene || !(tMin <= tMax)) return false;
    // Clip to the boxes of all boundary faces first, so that the float ray Embree sees starts
    // near the brick (its rounding error then scales with the brick, not with the ray origin).
    double t0 = tMin, t1 = tMax;
    for (int a = 0; a < 3; ++a) {
        const double inv = 1.0 / ray.d[a];
        double ta = (index.lo[a] - ray.o[a]) * inv, tb = (index.hi[a] - ray.o[a]) * inv;
        if (ta > tb) std::swap(ta, tb);
        if (!std::isnan(ta)) t0 = std::max(t0, ta);
        if (!std::isnan(tb)) t1 = std::min(t1, tb);
        if (ray.d[a] == 0 && (ray.o[a] < index.lo[a] || ray.o[a] > index.hi[a])) return false;
    }
    if (!(t0 <= t1)) return false;
    rtcInitIntersectContext(&q.context);
    q.ray = &ray;
    q.tMin = tMin;
    q.hit.t = std::nextafter(tMax, std::numeric_limits<double>::infinity()); // (t < hit.t kept)
    q.found = false;
    q.tOffset = t0;
    RTCRayHit rh = detail::segmentQuery(ray.o, ray.d, t0, t1);
    rtcIntersect1(index.scene, &q.context, &rh);
    return q.found;
}

} // namespace

bool firstEntry(const BoundaryIndex& index, const detail::RayFrame& ray, double tMin, double tMax,
                std::span<const std::uint32_t> exclude, double excludeBefore, FaceHit& hit) {
    EntryQuery q;
    q.exclude = exclude;
    q.excludeBefore = excludeBefore;
    if (!nearestHit(index, ray, tMin, tMax, q)) return false;
    hit = q.hit;
    return true;
}

bool nextMeshBoundaryCrossing(const BoundaryIndex& index, const detail::RayFrame& ray, double tMin,
                              double tMax, std::span<const std::uint32_t> exclude, FaceHit& hit,
                              bool& entering) {
    EntryQuery q;
    q.exclude = exclude;
    q.excludeBefore = 0;
    q.anyMeshBoundary = true;
    if (!nearestHit(index, ray, tMin, tMax, q)) return false;
    hit = q.hit;
    entering = q.entering;
    return true;
}

PreparedBrick::PreparedBrick(const format::Brick& b) : brick(&b), walker(b) {
    positions.assign(b.positions.begin(), b.positions.end());
    origin = {b.origin[0], b.origin[1], b.origin[2]};
    lo = {b.lo[0], b.lo[1], b.lo[2]};
    hi = {b.hi[0], b.hi[1], b.hi[2]};
    scale = format::brickLengthScale(b);
    boundary = std::make_unique<BoundaryIndex>();
    detail::BrickArrays arrays;
    arrays.words = b.words.data();
    arrays.nWords = static_cast<std::uint32_t>(b.words.size());
    arrays.pos = positions.data();
    arrays.bits16 = b.indexBits == 16;
    arrays.sphereSlack = format::kSphereSlackPerScale * scale;
    buildBoundaryIndex(*boundary, arrays, b.boundaryFaces, 1e-5 * scale);
}

PreparedBrick::PreparedBrick(PreparedBrick&&) noexcept = default;
PreparedBrick::~PreparedBrick() = default;

Scene::Scene(const format::TsfslFile& file) : file_(&file) {
    std::vector<std::unique_ptr<PreparedBrick>> prepared(file.bricks.size());
    tbb::parallel_for(std::size_t(0), file.bricks.size(), [&](std::size_t i) {
        prepared[i] = std::make_unique<PreparedBrick>(file.bricks[i]);
    });
    bricks_.reserve(prepared.size());
    const auto [lo, hi] = format::meshBounds(file);
    lo_ = {lo[0], lo[1], lo[2]}, hi_ = {hi[0], hi[1], hi[2]};
    const auto top = format::treeBoxTop(file);
    boxTop_ = {top[0], top[1], top[2]};
    // The node boxes, children before parents: the reverse of a depth-first preorder (the tree
    // was checked by readTsfsl: every node is reached once, from the root).
    const std::vector<format::KdNode>& nodes = file.nodes;
    nodeLo_.assign(nodes.size(), {}), nodeHi_.assign(nodes.size(), {});
    std::vector<std::uint32_t> preorder, stack;
    if (!nodes.empty()) stack.push_back(0);
    while (!stack.empty()) {
        const std::uint32_t n = stack.back();
        stack.pop_back();
        preorder.push_back(n);
        if (nodes[n].axis != format::KdNode::kLeaf)
            stack.push_back(nodes[n].low), stack.push_back(nodes[n].high);
    }
    for (auto it = preorder.rbegin(); it != preorder.rend(); ++it) {
        const format::KdNode& node = nodes[*it];
        if (node.axis == format::KdNode::kLeaf) {
            nodeLo_[*it] = prepared[node.low]->lo, nodeHi_[*it] = prepared[node.low]->hi;
        } else {
            nodeLo_[*it] = min(nodeLo_[node.low], nodeLo_[node.high]);
            nodeHi_[*it] = max(nodeHi_[node.low], nodeHi_[node.high]);
        }
    }
    for (auto& p : prepared) {
        const PreparedBrick& b = *p;
        preparedBytes_ += b.positions.size() * sizeof(double) +
                          b.boundary->faces.size() * (sizeof(std::uint32_t) + 6 * sizeof(float) +
                                                      64); // ~64 B per BVH primitive
        bricks_.push_back(std::move(*p));
    }
}

Scene::~Scene() = default;

} // namespace tsfsl::render
