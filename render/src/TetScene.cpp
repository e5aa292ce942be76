#include "tsfsl/render/TetScene.hpp"

#include "BoxInterval.hpp"
#include "EmbreeDevice.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <embree3/rtcore.h>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <utility>

namespace tsfsl::render {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A face as its sorted point ids, and whether sorting its outward winding took an odd
// permutation: the two tets of an inside face see it with opposite windings, so opposite parities.
struct FaceKey {
    std::uint32_t a, b, c;
    bool odd;
};

FaceKey faceKey(const std::array<std::uint32_t, 4>& tet, int k) {
    const std::uint8_t* f = TetScene::kFaceVertices[k];
    std::uint32_t x = tet[f[0]], y = tet[f[1]], z = tet[f[2]];
    bool odd = false;
    if (x > y) std::swap(x, y), odd = !odd;
    if (y > z) std::swap(y, z), odd = !odd;
    if (x > y) std::swap(x, y), odd = !odd;
    return {x, y, z, odd};
}

// A face of a bucket (the faces whose smallest point id is the bucket's), sorted by the other two.
struct BucketEntry {
    std::uint64_t key;  // the two larger point ids
    std::uint32_t face; // 4 * tet + k
    bool odd;
    bool operator<(const BucketEntry& o) const {
        return key != o.key ? key < o.key : face < o.face;
    }
};

// Pairs the faces of a sorted bucket into neighbours. False if a face is in more than two tets,
// or in two on the same side of it (their neighbours are then left as they are).
bool matchBucket(std::span<const BucketEntry> bucket,
                 std::vector<std::array<std::uint32_t, 4>>& neighbours) {
    bool ok = true;
    for (std::size_t i = 0; i < bucket.size();) {
        std::size_t j = i + 1;
        while (j < bucket.size() && bucket[j].key == bucket[i].key)
            ++j;
        if (j - i > 2 || (j - i == 2 && bucket[i].odd == bucket[i + 1].odd)) {
            ok = false;
        } else if (j - i == 2) {
            const std::uint32_t e = bucket[i].face, f = bucket[i + 1].face;
            neighbours[e / 4][e % 4] = f / 4;
            neighbours[f / 4][f % 4] = e / 4;
        }
        i = j;
    }
    return ok;
}

// What matchBucket refused in bucket v, naming the face and its tets.
std::string bucketProblem(std::uint32_t v, std::span<const BucketEntry> bucket) {
    for (std::size_t i = 0; i < bucket.size();) {
        std::size_t j = i + 1;
        while (j < bucket.size() && bucket[j].key == bucket[i].key)
            ++j;
        const bool sameSide = j - i == 2 && bucket[i].odd == bucket[i + 1].odd;
        if (j - i > 2 || sameSide) {
            std::string m = "TetScene: the face (";
            m += std::to_string(v);
            m += ", ";
            m += std::to_string(bucket[i].key >> 32);
            m += ", ";
            m += std::to_string(bucket[i].key & 0xFFFFFFFFu);
            m += sameSide ? ") has its two tets on the same side: tets " : ") is in tets ";
            for (std::size_t k = i; k < j; ++k) {
                if (k > i) m += ", ";
                m += std::to_string(bucket[k].face / 4);
            }
            if (!sameSide) m += " (more than two)";
            return m;
        }
        i = j;
    }
    return "TetScene: faces do not match";
}

struct Bounds {
    Vec3 lo{kInf, kInf, kInf}, hi{-kInf, -kInf, -kInf};
    bool finite = true;
};

} // namespace

// The ray setup's BVH: one Embree user primitive per boundary face, culled by its box (float,
// padded for Embree's float arithmetic); the crossing itself is decided by the caller's test in
// double, so the setup and the walk agree exactly on the faces a ray enters by (as Scene.cpp's
// BoundaryIndex does for the bricks).
struct TetScene::Bvh {
    RTCScene scene = nullptr;
    const std::uint32_t* faces = nullptr; // TetScene::boundary_
    std::vector<float> bounds;            // 6 per face: lo xyz, hi xyz (local, padded)
    Vec3 lo{kInf, kInf, kInf}, hi{-kInf, -kInf, -kInf}; // of all boxes (local, padded)

    // The context Embree hands back to intersect(): our double-precision query.
    struct Query {
        RTCIntersectContext context; // first: Embree passes a pointer to it
        BoundaryFaceTest* test;
        double tBest;
        double tOffset; // the Embree ray starts at t = tOffset of ours
        bool found;
    };

    Bvh() = default;
    Bvh(const Bvh&) = delete;
    Bvh& operator=(const Bvh&) = delete;
    ~Bvh() {
        if (scene) rtcReleaseScene(scene);
    }

    static void boundsOf(const RTCBoundsFunctionArguments* args) {
        const auto* bvh = static_cast<const Bvh*>(args->geometryUserPtr);
        const float* b = &bvh->bounds[6 * std::size_t(args->primID)];
        RTCBounds* out = args->bounds_o;
        out->lower_x = b[0], out->lower_y = b[1], out->lower_z = b[2];
        out->upper_x = b[3], out->upper_y = b[4], out->upper_z = b[5];
    }

    static void intersect(const RTCIntersectFunctionNArguments* args) {
        if (!args->valid[0]) return;
        auto* q = reinterpret_cast<Query*>(args->context);
        const auto* bvh = static_cast<const Bvh*>(args->geometryUserPtr);
        if (!q->test->cross(bvh->faces[args->primID], q->tBest)) return;
        q->found = true;
        auto* rh = reinterpret_cast<RTCRayHit*>(args->rayhit);
        // Let Embree cull boxes beyond the best hit, conservatively (float, rounded up).
        const float tfar = std::nextafter(float(q->tBest - q->tOffset) * (1 + 1e-6f),
                                          std::numeric_limits<float>::infinity());
        rh->ray.tfar = std::min(rh->ray.tfar, std::max(tfar, rh->ray.tnear));
        rh->hit.geomID = 0;
        rh->hit.primID = args->primID;
    }
};

TetScene::TetScene(std::span<const Vec3> points, std::span<const std::array<std::uint32_t, 4>> tets,
                   std::vector<TetField> fields)
    : tets_(tets.begin(), tets.end()), fields_(std::move(fields)), bvh_(std::make_unique<Bvh>()) {
    // (face ids 4 * tet + k, and the face counts, fit 32 bits)
    if (tets.size() >= (std::size_t(1) << 30))
        throw std::length_error("TetScene: 2^30 tets or more");
    if (points.size() >= kBoundary) throw std::length_error("TetScene: 2^32 - 1 points or more");
    const std::size_t nPoints = points.size(), nTets = tets.size();

    // Bounds, and the positions relative to their centre.
    const Bounds b = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, nPoints, 4096), Bounds{},
        [&](const tbb::blocked_range<std::size_t>& r, Bounds acc) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                const Vec3& p = points[i];
                acc.finite &= std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
                acc.lo = min(acc.lo, p), acc.hi = max(acc.hi, p);
            }
            return acc;
        },
        [](Bounds x, const Bounds& y) {
            x.lo = min(x.lo, y.lo), x.hi = max(x.hi, y.hi), x.finite &= y.finite;
            return x;
        });
    if (!b.finite) throw std::invalid_argument("TetScene: a point is not finite");
    lo_ = b.lo, hi_ = b.hi;
    origin_ = nPoints ? 0.5 * (lo_ + hi_) : Vec3{};
    const double diagonal = nPoints ? norm(hi_ - lo_) : 0;
    scale_ = diagonal > 0 ? diagonal : 1;
    positions_.resize(3 * nPoints);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nPoints, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i != r.end(); ++i) {
                              const Vec3 q = points[i] - origin_;
                              positions_[3 * i] = q.x, positions_[3 * i + 1] = q.y;
                              positions_[3 * i + 2] = q.z;
                          }
                      });

    // Point ids: the first bad tet, for a message that does not depend on the threads.
    std::atomic<std::size_t> firstBad{nTets};
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nTets, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t t = r.begin(); t != r.end(); ++t) {
                              const auto& v = tets[t];
                              bool bad = false;
                              for (int i = 0; i < 4; ++i) {
                                  bad |= v[i] >= nPoints;
                                  for (int j = 0; j < i; ++j)
                                      bad |= v[i] == v[j];
                              }
                              if (!bad) continue;
                              std::size_t seen = firstBad.load();
                              while (t < seen && !firstBad.compare_exchange_weak(seen, t)) {
                              }
                              break;
                          }
                      });
    if (firstBad < nTets) {
        const auto& v = tets[firstBad];
        std::string m = "TetScene: tet ";
        m += std::to_string(firstBad.load());
        m += " (";
        for (int i = 0; i < 4; ++i) {
            m += std::to_string(v[i]);
            m += i < 3 ? ", " : ") has a point id out of range (";
        }
        m += std::to_string(nPoints);
        m += " points) or a point twice";
        throw std::invalid_argument(m);
    }
    for (const TetField& f : fields_) {
        const bool cell = f.centring == format::Centring::Cell;
        const std::size_t want = cell ? nTets : nPoints;
        if (f.values.size() != want) {
            std::string m = "TetScene: field '";
            m += f.name;
            m += "' has ";
            m += std::to_string(f.values.size());
            m += cell ? " values, not one per tet (" : " values, not one per point (";
            m += std::to_string(want);
            m += ")";
            throw std::invalid_argument(m);
        }
        fieldInfos_.push_back({f.name, f.centring});
    }

    // Neighbours: the faces bucketed by their smallest point id (a counting sort, so memory stays
    // at one id per face), then matched within each bucket by the other two ids.
    std::vector<std::uint32_t> offsets(nPoints + 1, 0);
    auto forEachFace = [&](auto&& f) {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nTets, 4096),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                              for (std::size_t t = r.begin(); t != r.end(); ++t)
                                  for (int k = 0; k < 4; ++k)
                                      f(std::uint32_t(t), k, faceKey(tets_[t], k));
                          });
    };
    forEachFace([&](std::uint32_t, int, const FaceKey& key) {
        std::atomic_ref<std::uint32_t>(offsets[key.a + 1]).fetch_add(1, std::memory_order_relaxed);
    });
    for (std::size_t i = 0; i < nPoints; ++i)
        offsets[i + 1] += offsets[i];
    std::vector<std::uint32_t> cursor(offsets.begin(), offsets.end() - 1);
    std::vector<std::uint32_t> bucketed(4 * nTets);
    forEachFace([&](std::uint32_t t, int k, const FaceKey& key) {
        const std::uint32_t at =
            std::atomic_ref<std::uint32_t>(cursor[key.a]).fetch_add(1, std::memory_order_relaxed);
        bucketed[at] = 4 * t + std::uint32_t(k);
    });
    cursor = {};
    neighbours_.assign(nTets, {kBoundary, kBoundary, kBoundary, kBoundary});
    auto gather = [&](std::size_t v, std::vector<BucketEntry>& bucket) {
        bucket.clear();
        for (std::uint32_t i = offsets[v]; i < offsets[v + 1]; ++i) {
            const std::uint32_t face = bucketed[i];
            const FaceKey key = faceKey(tets_[face / 4], int(face % 4));
            bucket.push_back({(std::uint64_t(key.b) << 32) | key.c, face, key.odd});
        }
        std::sort(bucket.begin(), bucket.end());
    };
    std::atomic<std::size_t> badBucket{nPoints}; // the first, for a message independent of threads
    tbb::enumerable_thread_specific<std::vector<BucketEntry>> scratch;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nPoints, 1024),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          std::vector<BucketEntry>& bucket = scratch.local();
                          for (std::size_t v = r.begin(); v != r.end(); ++v) {
                              gather(v, bucket);
                              if (matchBucket(bucket, neighbours_)) continue;
                              std::size_t seen = badBucket.load();
                              while (v < seen && !badBucket.compare_exchange_weak(seen, v)) {
                              }
                          }
                      });
    if (badBucket < nPoints) {
        std::vector<BucketEntry> bucket;
        gather(badBucket, bucket);
        throw std::invalid_argument(bucketProblem(std::uint32_t(badBucket.load()), bucket));
    }
    bucketed = {};
    offsets = {};
    for (std::uint32_t t = 0; t < nTets; ++t)
        for (std::uint32_t k = 0; k < 4; ++k)
            if (neighbours_[t][k] == kBoundary) boundary_.push_back(4 * t + k);

    // The BVH over the boundary faces. Embree's ray is float: its origin and direction round by
    // ~1e-7 of the mesh's size, so every box is padded by 1e-6 of it.
    Bvh& bvh = *bvh_;
    bvh.faces = boundary_.data();
    bvh.bounds.resize(6 * boundary_.size());
    const double pad = 1e-6 * scale_;
    tbb::parallel_for(std::size_t(0), boundary_.size(), [&](std::size_t i) {
        const std::uint32_t face = boundary_[i];
        const auto& v = tets_[face / 4];
        double l[3] = {kInf, kInf, kInf}, h[3] = {-kInf, -kInf, -kInf};
        for (const std::uint8_t c : kFaceVertices[face % 4]) {
            const double* p = localPosition(v[c]);
            for (int a = 0; a < 3; ++a)
                l[a] = std::min(l[a], p[a]), h[a] = std::max(h[a], p[a]);
        }
        for (int a = 0; a < 3; ++a) {
            bvh.bounds[6 * i + a] = std::nextafter(float(l[a] - pad), -HUGE_VALF);
            bvh.bounds[6 * i + 3 + a] = std::nextafter(float(h[a] + pad), HUGE_VALF);
        }
    });
    if (boundary_.empty()) return;
    const Vec3 padding{pad, pad, pad};
    bvh.lo = lo_ - origin_ - 2 * padding, bvh.hi = hi_ - origin_ + 2 * padding;
    bvh.scene = detail::userPrimitiveScene(unsigned(boundary_.size()), &bvh, Bvh::boundsOf,
                                           Bvh::intersect, "the tet scene's BVH");
}

TetScene::~TetScene() = default;

std::size_t TetScene::preparedBytes() const {
    std::size_t bytes = positions_.size() * sizeof(double) +
                        tets_.size() * (sizeof(tets_[0]) + sizeof(neighbours_[0])) +
                        boundary_.size() * (sizeof(std::uint32_t) + 6 * sizeof(float) +
                                            64); // ~64 B per BVH primitive, as Scene.cpp counts
    for (const TetField& f : fields_)
        bytes += f.values.size() * sizeof(float);
    return bytes;
}

std::size_t TetScene::standardBytes() const {
    std::size_t bytes = pointCount() * 3 * sizeof(double) + tetCount() * 8 * sizeof(std::uint32_t);
    for (const TetField& f : fields_)
        bytes += f.values.size() * sizeof(float);
    return bytes;
}

bool TetScene::nearestBoundaryFace(const Vec3& o, const Vec3& d, double tLo, double tHi,
                                   BoundaryFaceTest& test) const {
    const Bvh& bvh = *bvh_;
    if (!bvh.scene || !(tLo <= tHi)) return false;
    // Clip to the boxes of all boundary faces first, so that the float ray Embree sees starts near
    // the mesh (its rounding then scales with the mesh, not with the ray origin).
    const auto [t0, t1] = detail::boxInterval(Ray{o, d, tLo, tHi}, bvh.lo, bvh.hi, bvh.hi);
    if (!(t0 <= t1)) return false;
    Bvh::Query q;
    rtcInitIntersectContext(&q.context);
    q.test = &test;
    q.tBest = std::nextafter(tHi, kInf); // (t < tBest kept)
    q.tOffset = t0;
    q.found = false;
    const double origin[3] = {o.x, o.y, o.z}, direction[3] = {d.x, d.y, d.z};
    RTCRayHit rh = detail::segmentQuery(origin, direction, t0, t1);
    rtcIntersect1(bvh.scene, &q.context, &rh);
    return q.found;
}

} // namespace tsfsl::render
