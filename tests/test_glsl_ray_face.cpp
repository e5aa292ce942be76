// The GLSL ray-face intersection (viewer/shaders/RayFaceIntersection.glsl) against its C++
// original (render/src/RayFaceIntersection.hpp: RayFrame and crossFace, the watertight test of
// Woop, Benthin and Wald 2013, paper §4.3.2) on the same words, positions and rays, on the GPU.
// The bricks are the real builder's (buildTsfslFile, validated) from generated meshes: perturbed
// hexahedra with faces split into triangle fans, polygon faces (short fans, non-planar, some not
// star-shaped and so explicitly triangulated), faces of 64 and 128 vertices (long fans), Kuhn
// tetrahedra with 1e-5 slivers, polyhedra translated by 1e6, 16- and 32-bit indices, and a copy of
// a brick with its bounding spheres a little too small; their positions widened to double as
// render/'s PreparedBrick does. The rays (unit directions, as render/'s) are aimed at the faces'
// vertices, edge midpoints and centroids (the hard cases of watertightness: edge functions of
// exactly 0 for the axis-aligned ones), at random points of their triangles, past fans' farthest
// vertices (the bounding sphere's edge), and at random; each from both sides (frontCell true and
// false), with tMin far below, exactly at, one ulp after and after the hit, and an incoming best
// hit of infinity, exactly the hit and one ulp after it. The kernel (CrossFaces.comp) writes
// crossFace's result, every FaceHit field and the RayFrame; each must equal the C++ one to the last
// bit (the same double operations in the same order: llvmpipe's fp64 +, -, *, / and sqrt round
// correctly, as the C++'s do). Mutants of the GLSL (an edge function rounded another way, float
// arithmetic, the tMin rule, the winding swap, the sphere padding) prove that the comparison sees
// a slip; a text check that every double is `precise` stands in for the fusing that llvmpipe
// does not do (EveryDoubleComputedIsPrecise). The GLSL takes every fan in one loop, the C++ a
// fan of up to 64 vertices in two passes (crossFanWedges): the comparison also holds the two
// against each other, on short fans, on fans of exactly 64 vertices and on fans of 128.
//
// The context is created in main: without one the program fails with exit code 2 and one line
// (tools/common/ExitCodes.hpp), never skips.
#include "ExitCodes.hpp"
#include "RayFaceIntersection.hpp"
#include "support/GlslTestSupport.hpp"
#include "support/HardCaseMeshes.hpp"
#include "support/MeshGenerators.hpp"
#include "tsfsl/builder/TsfslBuilder.hpp"
#include "tsfsl/formats/FaceRecord.hpp"
#include "tsfsl/viewer/CrossFaces.hpp"
#include "tsfsl/viewer/GlContext.hpp"
#include "tsfsl/viewer/GlError.hpp"
#include "tsfsl/viewer/ShaderProgram.hpp"
#include "tsfsl/viewer/Shaders.hpp"
#include "tsfsl/viewer/StorageBuffer.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <gtest/gtest.h>
#include <iostream>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

using namespace tsfsl;
namespace viewer = tsfsl::viewer;
namespace cross = tsfsl::viewer::cross;
using render::FaceHit;
using render::detail::BrickArrays;
using render::detail::RayFrame;
using test::glsl::asWords;
using test::glsl::impreciseLines;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- the bricks -------------------------------------------------------------------------------
// A brick as render/ prepares it (Scene.cpp's PreparedBrick): the positions widened to double,
// the tolerance scale of its box and vertices.
struct TestBrick {
    std::string mesh;
    format::Brick brick;
    std::vector<double> positions;
    double scale = 1;
    std::uint32_t base = 0, vertexBase = 0; // in the GPU buffers
    [[nodiscard]] BrickArrays arrays(double sphereSlack) const {
        BrickArrays a;
        a.words = brick.words.data();
        a.nWords = static_cast<std::uint32_t>(brick.words.size());
        a.pos = positions.data();
        a.bits16 = brick.indexBits == 16;
        a.sphereSlack = sphereSlack;
        return a;
    }
};

TestBrick prepare(std::string mesh, format::Brick&& b) {
    TestBrick t{std::move(mesh), std::move(b), {}, 1, 0, 0};
    t.positions.assign(t.brick.positions.begin(), t.brick.positions.end());
    const Vec3 origin{t.brick.origin[0], t.brick.origin[1], t.brick.origin[2]};
    Vec3 vlo = Vec3{t.brick.lo[0], t.brick.lo[1], t.brick.lo[2]} - origin,
         vhi = Vec3{t.brick.hi[0], t.brick.hi[1], t.brick.hi[2]} - origin;
    for (std::size_t i = 0; i + 2 < t.positions.size(); i += 3) {
        vlo = min(vlo, Vec3{t.positions[i], t.positions[i + 1], t.positions[i + 2]});
        vhi = max(vhi, Vec3{t.positions[i], t.positions[i + 1], t.positions[i + 2]});
    }
    t.scale = norm(vhi - vlo);
    if (!(t.scale > 0) || !std::isfinite(t.scale)) t.scale = 1;
    return t;
}

// Every face header of a brick, in array order.
std::vector<std::uint32_t> faceHeaders(const format::Brick& b) {
    std::vector<std::uint32_t> faces;
    const bool bits16 = b.indexBits == 16;
    for (std::uint32_t f = 0; f < b.words.size(); f = format::nextHeader(b.words.data(), f, bits16))
        faces.push_back(f);
    return faces;
}

// Subdivides every edge `times` times, each new point dented by `dent` of its edge: faces of
// 4 * 2^times vertices (long fans from 5 times on), star-shaped for a small dent.
PolyMesh manyVertexFaces(int times, double dent) {
    PolyMesh m = test::hard::hexBox(2, 2, 2, 0.1, 3);
    for (int i = 0; i < times; ++i)
        m = test::hard::subdivideEdges(m, 1.0, dent, 40 + static_cast<std::uint64_t>(i));
    return m;
}

std::vector<TestBrick> makeBricks() {
    struct Source {
        const char* name;
        PolyMesh mesh;
        int indexBits;
        std::int64_t maxBrickCells;
    };
    const std::vector<double> slivers{0, 0.25, 0.5, 0.5 + 1e-5, 0.75, 1};
    PolyMesh fans = test::hard::hexBox(5, 5, 5, 0.24, 5);
    fans = splitFacesIntoFans(fans, test::hard::everyKthFace(fans, 3, 1));
    std::vector<Source> sources;
    sources.push_back({"hex-fans", std::move(fans), 16, 80});
    sources.push_back(
        {"polygon-faces",
         test::hard::subdivideEdges(test::hard::hexBox(4, 4, 4, 0.15, 12), 0.6, 0.5, 12), 16,
         1 << 20});
    sources.push_back(
        {"polygon-faces-32",
         test::hard::subdivideEdges(test::hard::hexBox(3, 3, 3, 0.2, 13), 0.6, 0.45, 13), 32,
         1 << 20});
    sources.push_back({"fans-of-64", manyVertexFaces(4, 0.02), 16, 1 << 20});
    sources.push_back({"long-fans", manyVertexFaces(5, 0.02), 16, 1 << 20});
    sources.push_back({"slivers", test::hard::tetGrid(slivers, slivers, slivers), 32, 1 << 20});
    sources.push_back(
        {"translated-1e6",
         test::hard::translated(
             test::hard::subdivideEdges(test::hard::hexBox(3, 3, 3, 0.2, 21), 0.5, 0.25, 21),
             {1e6, -1e6, 1e6}),
         16, 1 << 20});
    std::vector<TestBrick> bricks;
    for (Source& s : sources) {
        TsfslBuildOptions o;
        o.indexBits = s.indexBits;
        o.maxBrickCells = s.maxBrickCells;
        format::TsfslFile file = buildTsfslFile(s.mesh, o);
        for (format::Brick& b : file.bricks)
            bricks.push_back(prepare(s.name, std::move(b)));
    }
    // A copy of a brick of short fans with every r2 set 1e-6 below the largest squared distance of
    // its fan's stored vertices from its stored centroid (the radius 5e-7 short): as when r2 was
    // computed from positions before their rounding to float32, the case crossFace's (1 + 1e-6)
    // padding is for. The builder pads r2 by the position grid's slack, so on its own bricks the
    // padding changes no result, and only this brick can see it go.
    TestBrick tight = *std::find_if(bricks.begin(), bricks.end(),
                                    [](const TestBrick& t) { return t.mesh == "polygon-faces"; });
    tight.mesh = "polygon-faces-tight-r2";
    const bool bits16 = tight.brick.indexBits == 16;
    for (std::uint32_t face : faceHeaders(tight.brick)) {
        const std::uint32_t* w = tight.brick.words.data();
        const format::FaceRecord rec = format::decodeRecord(w, face, bits16);
        if (!format::hasCentroid(rec.shape)) continue;
        const auto at = [&](std::uint32_t i) {
            return &tight.positions[3 * std::size_t(format::recordIndex(w, rec.stream, i, bits16))];
        };
        const double* c = at(0);
        double r2 = 0;
        for (std::uint32_t i = 1; i <= rec.nPolygon; ++i) {
            const double* v = at(i);
            const double x = v[0] - c[0], y = v[1] - c[1], z = v[2] - c[2];
            r2 = std::max(r2, x * x + y * y + z * z);
        }
        tight.brick.words[rec.r2Word] = std::bit_cast<std::uint32_t>(float(r2 * (1 - 1e-6)));
    }
    bricks.push_back(std::move(tight));
    return bricks;
}

// ---- the jobs ---------------------------------------------------------------------------------
struct Jobs {
    std::vector<std::uint32_t> words; // cross::kJobWords per job
    std::vector<double> rays;         // cross::kRayDoubles per job
    std::vector<const TestBrick*> brick;
    [[nodiscard]] std::size_t size() const { return brick.size(); }
};

// What crossFace did, C++ or GLSL, in the kernel's fields.
struct Result {
    std::array<std::uint32_t, cross::kHitCount> hits{};
    std::array<double, cross::kHitValueCount> values{};
};

Result cppCross(const TestBrick& tb, const std::uint32_t* job, const double* ray) {
    const BrickArrays a = tb.arrays(ray[cross::kRaySphereSlack]);
    const RayFrame r(
        Vec3{ray[cross::kRayOriginX], ray[cross::kRayOriginY], ray[cross::kRayOriginZ]},
        Vec3{ray[cross::kRayDirectionX], ray[cross::kRayDirectionY], ray[cross::kRayDirectionZ]});
    FaceHit hit;
    hit.t = ray[cross::kRayHitT];
    hit.face = cross::kUntouched;
    hit.vertices = {cross::kUntouched, cross::kUntouched, cross::kUntouched};
    hit.weights = {0, 0, 0};
    const bool found = render::detail::crossFace(
        a, r, job[cross::kJobFace], job[cross::kJobFrontCell] != 0, ray[cross::kRayTMin], hit);
    Result out;
    out.hits[cross::kHitFound] = found;
    out.hits[cross::kHitFace] = hit.face;
    out.hits[cross::kHitVertex0] = hit.vertices[0];
    out.hits[cross::kHitVertex1] = hit.vertices[1];
    out.hits[cross::kHitVertex2] = hit.vertices[2];
    out.hits[cross::kHitKx] = static_cast<std::uint32_t>(r.kx);
    out.hits[cross::kHitKy] = static_cast<std::uint32_t>(r.ky);
    out.hits[cross::kHitKz] = static_cast<std::uint32_t>(r.kz);
    out.values[cross::kValueT] = hit.t;
    out.values[cross::kValueWeight0] = hit.weights[0];
    out.values[cross::kValueWeight1] = hit.weights[1];
    out.values[cross::kValueWeight2] = hit.weights[2];
    out.values[cross::kValueSx] = r.sx;
    out.values[cross::kValueSy] = r.sy;
    out.values[cross::kValueSz] = r.sz;
    return out;
}

void addJob(Jobs& jobs, const TestBrick& tb, std::uint32_t face, bool frontCell, const Vec3& o,
            const Vec3& d, double tMin, double hitT, double sphereSlack) {
    jobs.words.insert(jobs.words.end(), cross::kJobWords, 0);
    std::uint32_t* j = &jobs.words[jobs.words.size() - cross::kJobWords];
    j[cross::kJobBase] = tb.base;
    j[cross::kJobVertexBase] = tb.vertexBase;
    j[cross::kJobBits16] = tb.brick.indexBits == 16;
    j[cross::kJobFace] = face;
    j[cross::kJobFrontCell] = frontCell;
    jobs.rays.insert(jobs.rays.end(), cross::kRayDoubles, 0.0);
    double* q = &jobs.rays[jobs.rays.size() - cross::kRayDoubles];
    q[cross::kRayOriginX] = o.x, q[cross::kRayOriginY] = o.y, q[cross::kRayOriginZ] = o.z;
    q[cross::kRayDirectionX] = d.x, q[cross::kRayDirectionY] = d.y, q[cross::kRayDirectionZ] = d.z;
    q[cross::kRayTMin] = tMin;
    q[cross::kRayHitT] = hitT;
    q[cross::kRaySphereSlack] = sphereSlack;
    jobs.brick.push_back(&tb);
}

// The points a face's rays aim at: its vertices, the midpoints of its polygon's edges, its
// centroid (a fan's stored one, else the vertex mean), and a random point of each triangle; at
// most kMaxTargets of them, picked at random (a long fan has hundreds). And the face's Newell
// normal and centre, for rays perpendicular to the centre's offset: their line passes at the
// target's distance from the centre, so through a fan's farthest vertex at the bounding sphere's
// radius.
constexpr std::size_t kMaxTargets = 24;
struct Targets {
    std::vector<Vec3> points;
    Vec3 normal, centre;
    bool fan = false; // has a centroid (fan or triangulated)
    Vec3 farthest;    // of the polygon's vertices from the centre
};
Targets targets(const TestBrick& tb, std::uint32_t face, std::mt19937_64& rng) {
    const std::uint32_t* w = tb.brick.words.data();
    const bool bits16 = tb.brick.indexBits == 16;
    const format::FaceRecord rec = format::decodeRecord(w, face, bits16);
    const auto p = [&](std::uint32_t i) {
        const double* v =
            &tb.positions[3 * std::size_t(format::recordIndex(w, rec.stream, i, bits16))];
        return Vec3{v[0], v[1], v[2]};
    };
    const std::uint32_t first = format::hasCentroid(rec.shape) ? 1 : 0;
    std::vector<Vec3> poly;
    for (std::uint32_t i = 0; i < rec.nPolygon; ++i)
        poly.push_back(p(first + i));
    std::vector<Vec3> out = poly;
    Vec3 mean{0, 0, 0}, normal{0, 0, 0};
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec3 &a = poly[i], &b = poly[(i + 1) % poly.size()];
        out.push_back(0.5 * (a + b));
        mean += a;
        normal +=
            Vec3{(a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y)};
    }
    const Vec3 centre = first ? p(0) : (1.0 / double(poly.size())) * mean;
    out.push_back(centre);
    std::uniform_real_distribution<double> u(0, 1);
    const auto inTriangle = [&](const Vec3& a, const Vec3& b, const Vec3& c) {
        double s = u(rng), t = u(rng);
        if (s + t > 1) s = 1 - s, t = 1 - t;
        out.push_back(a + s * (b - a) + t * (c - a));
    };
    if (rec.shape == format::kShapeTriangulated) {
        for (std::uint32_t k = 0; k < rec.nTriangles; ++k) {
            const std::uint32_t t0 = 1 + rec.nPolygon + 3 * k;
            inTriangle(p(t0), p(t0 + 1), p(t0 + 2));
        }
    } else {
        for (std::size_t i = 0; i + (first ? 0 : 2) < poly.size(); ++i)
            inTriangle(first ? p(0) : poly[0], poly[first ? i : i + 1],
                       poly[first ? (i + 1) % poly.size() : i + 2]);
    }
    std::shuffle(out.begin(), out.end(), rng);
    out.resize(std::min(out.size(), kMaxTargets));
    Vec3 farthest = poly[0];
    for (const Vec3& v : poly)
        if (norm(v - centre) > norm(farthest - centre)) farthest = v;
    return {out, normal, centre, first == 1, farthest};
}

// Rays at a face's targets, along a random axis (the target's other two coordinates exact: edge
// functions of exactly 0 through vertices and axis-parallel edges), along the face's normal made
// perpendicular to the target's offset from the face's centre, and in a random direction; random
// rays from around the face, aimed near its centre (most miss); and for every fan or triangulated
// face of a brick, rays through its farthest vertex perpendicular to its offset (grazing the
// bounding sphere, without sphereSlack). Each from both sides, with the tMin and incoming hit.t
// variants around the C++ hit (found with tMin = -infinity). The targets of at most `perBrick`
// faces per brick, every triangulated face and the rest picked at random.
Jobs makeJobs(const std::vector<TestBrick>& bricks, std::size_t perBrick) {
    Jobs jobs;
    std::mt19937_64 rng(20261223);
    std::normal_distribution<double> gauss(0, 1);
    std::uniform_real_distribution<double> u(0, 1);
    // Directions of unit length, as render/'s rays have: crossFace's bounding-sphere test takes
    // |q x d| as the distance from the ray's line.
    const auto unit = [](const Vec3& d) { return (1.0 / norm(d)) * d; };
    const auto aim = [&](const TestBrick& tb, std::uint32_t face, const Vec3& o, const Vec3& d,
                         double back, double slack) {
        for (bool frontCell : {true, false}) {
            const std::uint32_t job[cross::kJobWords] = {0, 0, 0, face, frontCell};
            double ray[cross::kRayDoubles] = {o.x, o.y, o.z, d.x, d.y, d.z, -kInf, kInf, slack};
            const Result r = cppCross(tb, job, ray);
            addJob(jobs, tb, face, frontCell, o, d, -kInf, kInf, slack);
            if (!r.hits[cross::kHitFound]) continue;
            const double t = r.values[cross::kValueT];
            const double after = std::nextafter(t, kInf);
            addJob(jobs, tb, face, frontCell, o, d, t, kInf, slack);     // at
            addJob(jobs, tb, face, frontCell, o, d, after, kInf, slack); // 1 ulp after
            addJob(jobs, tb, face, frontCell, o, d, t + 0.5 * back, kInf, slack);
            addJob(jobs, tb, face, frontCell, o, d, t - 0.5 * back, kInf, slack);
            addJob(jobs, tb, face, frontCell, o, d, -kInf, t, slack); // not < t
            addJob(jobs, tb, face, frontCell, o, d, -kInf, after, slack);
        }
    };
    const auto perpendicular = [](const Vec3& n, const Vec3& e) {
        return dot(e, e) > 0 ? n - (dot(n, e) / dot(e, e)) * e : n;
    };
    for (const TestBrick& tb : bricks) {
        const bool bits16 = tb.brick.indexBits == 16;
        const std::vector<std::uint32_t> all = faceHeaders(tb.brick);
        std::vector<std::uint32_t> faces, rest;
        for (std::uint32_t f : all)
            (format::decodeRecord(tb.brick.words.data(), f, bits16).shape ==
                     format::kShapeTriangulated
                 ? faces
                 : rest)
                .push_back(f);
        std::shuffle(rest.begin(), rest.end(), rng);
        rest.resize(std::min(rest.size(), perBrick > faces.size() ? perBrick - faces.size() : 0));
        faces.insert(faces.end(), rest.begin(), rest.end());
        for (std::uint32_t face : faces) {
            const Targets ts = targets(tb, face, rng);
            for (int k = 0; k < 4; ++k) {
                const Vec3 o = ts.centre + tb.scale * Vec3{gauss(rng), gauss(rng), gauss(rng)};
                const Vec3 at =
                    ts.centre + 0.05 * tb.scale * Vec3{gauss(rng), gauss(rng), gauss(rng)};
                aim(tb, face, o, unit(at - o), tb.scale, 0.0);
            }
            for (const Vec3& target : ts.points) {
                for (int kind = 0; kind < 3; ++kind) {
                    Vec3 d;
                    if (kind == 0) {
                        const int axis = static_cast<int>(rng() % 3);
                        d = {0, 0, 0};
                        (axis == 0 ? d.x : axis == 1 ? d.y : d.z) = rng() % 2 ? 1.0 : -1.0;
                    } else if (kind == 1) {
                        d = perpendicular(ts.normal, target - ts.centre);
                        if (rng() % 2) d = -1.0 * d;
                    } else {
                        d = {gauss(rng), gauss(rng), gauss(rng)};
                    }
                    d = unit(d);
                    const double back = tb.scale * (0.25 + u(rng));
                    aim(tb, face, target - back * d, d, back, rng() % 2 ? 1e-6 * tb.scale : 0.0);
                }
            }
        }
        for (std::uint32_t face : all) {
            const Targets ts = targets(tb, face, rng);
            if (!ts.fan) continue;
            for (double sign : {1.0, -1.0}) {
                const Vec3 d = sign * unit(perpendicular(ts.normal, ts.farthest - ts.centre));
                const double back = tb.scale * (0.25 + u(rng));
                aim(tb, face, ts.farthest - back * d, d, back, 0.0);
            }
        }
    }
    return jobs;
}

// ---- the GPU run ------------------------------------------------------------------------------

struct GpuBuffers {
    std::vector<std::uint32_t> words;
    std::vector<double> positions;
};

// All bricks back to back (each at an odd base after a gap, as the viewer packs them), setting
// each brick's base and vertexBase.
GpuBuffers layOut(std::vector<TestBrick>& bricks) {
    GpuBuffers g;
    for (TestBrick& tb : bricks) {
        g.words.insert(g.words.end(), (g.words.size() % 2 == 0) ? 3 : 2, 0xDEADBEEFu);
        tb.base = static_cast<std::uint32_t>(g.words.size());
        g.words.insert(g.words.end(), tb.brick.words.begin(), tb.brick.words.end());
        g.positions.insert(g.positions.end(), 3, std::numeric_limits<double>::quiet_NaN());
        tb.vertexBase = static_cast<std::uint32_t>(g.positions.size() / 3);
        g.positions.insert(g.positions.end(), tb.positions.begin(), tb.positions.end());
    }
    return g;
}

std::vector<Result> runKernel(const std::vector<viewer::ShaderSource>& parts, const GpuBuffers& g,
                              const Jobs& jobs) {
    const test::glsl::JobKernel kernel{"cross-faces",
                                       parts,
                                       cross::kCrossJobsBinding,
                                       cross::kCrossRaysBinding,
                                       cross::kCrossHitsBinding,
                                       cross::kCrossHitValuesBinding,
                                       cross::kHitCount,
                                       cross::kHitValueCount};
    const test::glsl::JobResults r =
        test::glsl::runJobKernel(kernel, g.words, g.positions, jobs.words, jobs.rays, jobs.size());
    std::vector<Result> out(jobs.size());
    for (std::size_t i = 0; i < jobs.size(); ++i) {
        std::copy_n(&r.words[i * cross::kHitCount], cross::kHitCount, out[i].hits.begin());
        std::copy_n(&r.values[i * cross::kHitValueCount], cross::kHitValueCount,
                    out[i].values.begin());
    }
    return out;
}

const char* hitName(std::uint32_t k) {
#define TSFSL_NAME(name) #name,
    static constexpr const char* kNames[] = {TSFSL_CROSS_HITS(TSFSL_NAME)};
    static constexpr const char* kValueNames[] = {TSFSL_CROSS_HIT_VALUES(TSFSL_NAME)};
#undef TSFSL_NAME
    return k < cross::kHitCount ? kNames[k] : kValueNames[k - cross::kHitCount];
}

struct Comparison {
    std::size_t differences = 0;  // fields not bit-equal
    std::size_t decisions = 0;    // jobs whose hit/no-hit differs
    std::size_t hitsCompared = 0; // jobs that hit (C++)
    std::string report;
};

// Every field of every job, GPU against C++, bit for bit.
Comparison compare(const Jobs& jobs, const std::vector<Result>& gpu) {
    Comparison c;
    std::ostringstream out;
    const auto note = [&](std::size_t job, std::uint32_t k, const std::string& want,
                          const std::string& got) {
        if (++c.differences > 12) return;
        const std::uint32_t* j = &jobs.words[job * cross::kJobWords];
        const double* q = &jobs.rays[job * cross::kRayDoubles];
        out.precision(17);
        out << "job " << job << " (" << jobs.brick[job]->mesh << ", face " << j[cross::kJobFace]
            << ", front " << j[cross::kJobFrontCell] << ", o " << q[0] << " " << q[1] << " " << q[2]
            << ", d " << q[3] << " " << q[4] << " " << q[5] << ", tMin " << q[6] << ", hit.t "
            << q[7] << "): " << hitName(k) << ": C++ " << want << ", GLSL " << got << "\n";
    };
    for (std::size_t job = 0; job < jobs.size(); ++job) {
        const Result want = cppCross(*jobs.brick[job], &jobs.words[job * cross::kJobWords],
                                     &jobs.rays[job * cross::kRayDoubles]);
        c.hitsCompared += want.hits[cross::kHitFound];
        c.decisions += want.hits[cross::kHitFound] != gpu[job].hits[cross::kHitFound];
        for (std::uint32_t k = 0; k < cross::kHitCount; ++k)
            if (want.hits[k] != gpu[job].hits[k])
                note(job, k, std::to_string(want.hits[k]), std::to_string(gpu[job].hits[k]));
        for (std::uint32_t k = 0; k < cross::kHitValueCount; ++k)
            if (std::bit_cast<std::uint64_t>(want.values[k]) !=
                std::bit_cast<std::uint64_t>(gpu[job].values[k])) {
                std::ostringstream a, b;
                a.precision(17), b.precision(17);
                a << want.values[k], b << gpu[job].values[k];
                note(job, cross::kHitCount + k, a.str(), b.str());
            }
    }
    c.report = out.str();
    return c;
}

std::vector<viewer::ShaderSource> crossParts() {
    namespace s = viewer::shaders;
    return {s::kFaceRecordConstants, s::kRayFaceConstants,    s::kCrossFacesLayout,
            s::kFaceRecord,          s::kRayFaceIntersection, s::kCrossFaces};
}

class GlslRayFace : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        bricks_ = std::make_unique<std::vector<TestBrick>>(makeBricks());
        buffers_ = layOut(*bricks_);
        jobs_ = makeJobs(*bricks_, 60);
    }
    static void TearDownTestSuite() { bricks_.reset(); }

    static std::unique_ptr<std::vector<TestBrick>> bricks_;
    static GpuBuffers buffers_;
    static Jobs jobs_;
};
std::unique_ptr<std::vector<TestBrick>> GlslRayFace::bricks_;
GpuBuffers GlslRayFace::buffers_;
Jobs GlslRayFace::jobs_;

// The test data is what it claims: every record shape, both index widths, many hits.
TEST_F(GlslRayFace, TheJobsHoldEveryShapeAndCase) {
    std::size_t triangles = 0, quads = 0, fans = 0, longFans = 0, triangulated = 0, bits32 = 0;
    for (std::size_t job = 0; job < jobs_.size(); ++job) {
        const TestBrick& tb = *jobs_.brick[job];
        const std::uint32_t shape =
            format::decodeRecord(tb.brick.words.data(),
                                 jobs_.words[job * cross::kJobWords + cross::kJobFace],
                                 tb.brick.indexBits == 16)
                .shape;
        triangles += shape == 3;
        quads += shape == 4;
        fans += shape != 3 && shape != 4 && shape <= format::kMaxShortFan;
        longFans += shape == format::kShapeLongFan;
        triangulated += shape == format::kShapeTriangulated;
        bits32 += tb.brick.indexBits == 32;
    }
    EXPECT_GT(jobs_.size(), 50000u);
    for (std::size_t n : {triangles, quads, fans, longFans, triangulated, bits32})
        EXPECT_GT(n, 500u);
    std::cout << "bricks " << bricks_->size() << ", jobs " << jobs_.size() << ": triangles "
              << triangles << ", quads " << quads << ", short fans " << fans << ", long fans "
              << longFans << ", triangulated " << triangulated << ", 32-bit " << bits32 << "\n";
}

TEST_F(GlslRayFace, CrossesAsTheCppOnTheSameRaysToTheLastBit) {
    const Comparison c = compare(jobs_, runKernel(crossParts(), buffers_, jobs_));
    EXPECT_EQ(c.differences, 0u) << c.report;
    EXPECT_GT(c.hitsCompared, jobs_.size() / 3);
    std::cout << "jobs " << jobs_.size() << ", C++ hits " << c.hitsCompared << ", differences "
              << c.differences << "\n";
}

// One slip in the GLSL, and the comparison finds it: each mutant is a copy of the sources with
// one text replaced (everywhere if `all`; the text must exist, so that a renamed line does not
// leave a mutant silently unmutated).
struct Mutant {
    const char* what;
    std::size_t part; // in crossParts()
    std::string from, to;
    bool all = false;
};

std::vector<Mutant> mutants() {
    return {
        // the same value by another rounding: the classic edge function relative to a vertex,
        // no longer the exact negative of the neighbouring triangle's (not watertight)
        {"an edge function from a vertex", 4, "precise double u = c.x * b.y - c.y * b.x;",
         "precise double u = (c.x - b.x) * b.y - (c.y - b.y) * b.x;"},
        {"float edge functions", 4, "precise double v = a.x * c.y - a.y * c.x;",
         "precise double v = double(float(a.x) * float(c.y) - float(a.y) * float(c.x));"},
        {"a fan's ring edge from a vertex", 4, "precise double u = sb.x * sa.y - sb.y * sa.x;",
         "precise double u = (sb.x - sa.x) * sa.y - (sb.y - sa.y) * sa.x;"},
        {"a fan's radial edge from a vertex", 4,
         "precise double rb = wrap ? radial0 : sb.x * sc.y - sb.y * sc.x;",
         "precise double rb = wrap ? radial0 : (sb.x - sc.x) * sc.y - (sb.y - sc.y) * sc.x;"},
        {"float shear", 4, "precise double x = a - r.sx * c, y = b - r.sy * c, z = r.sz * c;",
         "precise double x = double(float(a) - float(r.sx) * float(c)), y = b - r.sy * c, "
         "z = r.sz * c;"},
        {"tMin exclusive", 4, "if (!(tt >= tMin && tt < tBest))",
         "if (!(tt > tMin && tt < tBest))"},
        {"no winding swap", 4, "if (r.d[r.kz] < 0.0lf) { // keep the winding",
         "if (false) { // keep the winding"},
        {"no sphere padding", 4, "(1.0lf + 1e-6lf)", "1.0lf"},
    };
}

TEST_F(GlslRayFace, EveryMutantIsCaught) {
    for (const Mutant& m : mutants()) {
        std::vector<viewer::ShaderSource> parts = crossParts();
        std::string text(parts[m.part].text);
        std::size_t at = text.find(m.from);
        ASSERT_NE(at, std::string::npos)
            << m.what << ": '" << m.from << "' not in " << parts[m.part].name;
        while (at != std::string::npos) {
            text.replace(at, m.from.size(), m.to);
            at = m.all ? text.find(m.from, at + m.to.size()) : std::string::npos;
        }
        parts[m.part].text = text;
        const Comparison c = compare(jobs_, runKernel(parts, buffers_, jobs_));
        EXPECT_GT(c.differences, 0u) << "mutant not caught: " << m.what;
        std::cout << "mutant " << m.what << ": " << c.differences << " differences, " << c.decisions
                  << " hit decisions\n";
    }
}

// Every double the GLSL computes is `precise`, and it calls no fma(): what keeps a compiler that
// fuses (most GPU compilers do) from breaking the exact negation of shared edge functions. This is
// checked on the text, because on llvmpipe it cannot be seen by running: Mesa 22.3 / LLVM 15
// neither contracts fp64 nor fuses an explicit fma() here (the mutants "precise dropped" and
// "u = fma(c.x, b.y, -(c.y * b.x))" gave 0 differences on all jobs), so the GPU comparison above
// would pass without them. The check (impreciseLines): no line declares a double or dvec3 local
// with an initialiser unless it is precise.
TEST(GlslRayFaceText, EveryDoubleComputedIsPrecise) {
    const std::string glsl(viewer::shaders::kRayFaceIntersection.text);
    const std::vector<std::string> bad = impreciseLines(glsl);
    EXPECT_TRUE(bad.empty()) << bad.size() << " lines, the first: " << (bad.empty() ? "" : bad[0]);
    // the check's own mutants: one precise dropped, an fma
    for (const auto& [from, to] :
         {std::pair<std::string, std::string>{"precise double u = c.x", "double u = c.x"},
          {"c.x * b.y - c.y * b.x;", "fma(c.x, b.y, -(c.y * b.x));"}}) {
        std::string mutant = glsl;
        const std::size_t at = mutant.find(from);
        ASSERT_NE(at, std::string::npos) << from;
        mutant.replace(at, from.size(), to);
        EXPECT_EQ(impreciseLines(mutant).size(), 1u) << "not seen: " << to;
    }
}

} // namespace

int main(int argc, char** argv) {
    return tsfsl::test::glsl::runWithGlContext(argc, argv, "test_glsl_ray_face");
}
