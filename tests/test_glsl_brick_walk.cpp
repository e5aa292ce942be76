// The GLSL walk through one brick's submesh (viewer/shaders/BrickWalk.glsl: CellCycle, the
// world-frame BrickWalk's walkSubmesh, findExit, exitAtEntryPoint, keepMoving with its
// ZeroLengthRun, leavesSubmesh, leadsIntoRun, the step bound and emitSegment's clipping to the
// box; paper §4.3.1, Fig. 6) against its C++ original (render/src/BrickTraversal.cpp) on the same
// rays from the same entry faces, on the GPU. The ray setup (§4.2) stays on the CPU: for each ray
// the test finds the entry face with render's own firstEntry (render/src/BoundaryIndex.hpp) on the
// scene's PreparedBrick, as BrickWalk::run does first, and the kernel (WalkRays.comp) walks from
// there until the ray leaves the submesh or the box.
//
// The C++ reference is the public traceRay with a SegmentVisitor that records the segments,
// render/ unchanged: its RayStats (steps, cells, length, lostEvents, foldedCells) and last segment
// (cell index, exit face, exit t, t1) are those of the walk from that entry when the ray's path
// through the brick is that one walk. So each file has one brick (maxBrickCells large), and a ray
// is compared only when there is no second entry after the walk (the setup, asked as run() asks it
// from where the GPU walk left the submesh, finds none; a walk that left the box is always
// alone); the rays with a second entry (non-convex boundaries, grazing rays) are counted and
// reported, not compared, as are the few walks that run into llvmpipe's shared loop budget
// (kLoopBudgetSteps below). How a walk ended and where, which traceRay does not return, follow
// from the segments: it left the box iff its last segment's exit t reaches tb1 (or, without
// segments, iff the entry is at tb1 already), and the t where it left the submesh is the last
// segment's exit t (zero-length steps after it change no t), plus tol for a lost walk.
//
// Meshes (render/'s bricks of buildTsfslFile): regular hexahedra (rays through vertices and along
// edges: runs of zero-length steps), jittered hexahedra, Kuhn tetrahedra with rays along their
// edges (axis, face and body diagonals), hexahedra with faces split into triangle fans, polygon
// faces (short fans, non-planar, explicitly triangulated), 1e-5 slivers, a mesh translated by 1e6,
// and a long bar whose brick claims 4 cells, so that maxSteps = 4 * 4 + 64 = 80 loses the rays
// along it (the step bound). Rays: random through the box, aimed at random vertices and edge
// midpoints along random directions and along the axes (the zero-length-step cases), and along
// edges. Each field must equal the C++ one exactly, the doubles to the last bit: the same double
// operations in the same order (llvmpipe's fp64 rounds correctly, as RayFaceIntersection's test
// found). Mutants of the GLSL (keepMoving disabled, the run test removed, tol halved, the step
// bound off by one or inclusive, no step at the entry point, no raising of the exit to the entry,
// no clipping at tb1) prove that the comparison sees a slip; a text check that every double is
// `precise` stands in for the fusing that llvmpipe does not do.
//
// The context is created in main: without one the program fails with exit code 2 and one line
// (tools/common/ExitCodes.hpp), never skips.
#include "BoundaryIndex.hpp"
#include "BoxInterval.hpp"
#include "ExitCodes.hpp"
#include "RayFaceIntersection.hpp"
#include "support/GlslTestSupport.hpp"
#include "support/HardCaseMeshes.hpp"
#include "support/MeshGenerators.hpp"
#include "tsfsl/builder/TsfslBuilder.hpp"
#include "tsfsl/render/BrickTraversal.hpp"
#include "tsfsl/render/Scene.hpp"
#include "tsfsl/viewer/GlContext.hpp"
#include "tsfsl/viewer/GlError.hpp"
#include "tsfsl/viewer/ShaderProgram.hpp"
#include "tsfsl/viewer/Shaders.hpp"
#include "tsfsl/viewer/StorageBuffer.hpp"
#include "tsfsl/viewer/WalkRays.hpp"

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
namespace walk = tsfsl::viewer::walk;
using render::FaceHit;
using render::PreparedBrick;
using render::Ray;
using render::detail::RayFrame;
using test::glsl::asWords;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Directions of unit length, as render/'s rays have (crossFace's bounding-sphere test takes
// |d| = 1).
Vec3 unit(const Vec3& d) {
    return (1.0 / norm(d)) * d;
}

// ---- the scenes -------------------------------------------------------------------------------
struct TestScene {
    std::string mesh;
    std::unique_ptr<format::TsfslFile> file;
    std::unique_ptr<render::Scene> scene;
    std::uint32_t base = 0, vertexBase = 0; // in the GPU buffers
    [[nodiscard]] const PreparedBrick& brick() const { return scene->brick(0); }
};

std::vector<TestScene> makeScenes() {
    struct Source {
        const char* name;
        PolyMesh mesh;
        int indexBits;
    };
    const std::vector<double> slivers{0, 0.25, 0.5, 0.5 + 1e-5, 0.75, 1};
    PolyMesh fans = test::hard::hexBox(5, 5, 5, 0.24, 5);
    fans = splitFacesIntoFans(fans, test::hard::everyKthFace(fans, 3, 1));
    std::vector<Source> sources;
    sources.push_back({"hex-regular", test::hard::hexBox(6, 6, 6), 16});
    sources.push_back({"hex-jittered", test::hard::hexBox(6, 6, 6, 0.25, 7), 32});
    sources.push_back(
        {"kuhn-tets",
         test::hard::tetGrid(test::hard::uniformCoords(4), test::hard::uniformCoords(4),
                             test::hard::uniformCoords(4)),
         16});
    sources.push_back({"hex-fans", std::move(fans), 16});
    sources.push_back(
        {"polygon-faces",
         test::hard::subdivideEdges(test::hard::hexBox(4, 4, 4, 0.15, 12), 0.6, 0.5, 12), 16});
    sources.push_back({"slivers", test::hard::tetGrid(slivers, slivers, slivers), 32});
    sources.push_back(
        {"translated-1e6",
         test::hard::translated(
             test::hard::subdivideEdges(test::hard::hexBox(3, 3, 3, 0.2, 21), 0.5, 0.25, 21),
             {1e6, -1e6, 1e6}),
         16});
    sources.push_back(
        {"bar-step-bound", test::hard::hexBox(100, 2, 2, 0.1, 3, {0, 0, 0}, {10, 0.2, 0.2}), 16});
    std::vector<TestScene> scenes;
    for (Source& s : sources) {
        TsfslBuildOptions o;
        o.indexBits = s.indexBits;
        o.maxBrickCells = 1 << 20; // one brick: the walk covers the whole mesh
        TestScene t;
        t.mesh = s.name;
        t.file = std::make_unique<format::TsfslFile>(buildTsfslFile(s.mesh, o));
        if (t.file->bricks.size() != 1) throw std::runtime_error(t.mesh + ": not one brick");
        // The step bound, seen: the brick claims 4 cells, so maxSteps = 80 < the bar's 100 cells
        // (nothing but maxSteps reads nCells: the walk takes cell indices from the words).
        if (t.mesh == "bar-step-bound") t.file->bricks[0].nCells = 4;
        t.scene = std::make_unique<render::Scene>(*t.file);
        scenes.push_back(std::move(t));
    }
    return scenes;
}

// BrickWalk's tolerance, the same formula (BrickTraversal.cpp), for the setup's calls.
double walkTol(const PreparedBrick& pb, double tb1) {
    return 1e-9 * pb.scale + 1e-12 * std::fabs(tb1);
}

// ---- the jobs ---------------------------------------------------------------------------------
struct Jobs {
    std::vector<std::uint32_t> words; // walk::kJobWords per job
    std::vector<double> rays;         // walk::kRayDoubles per job
    std::vector<const TestScene*> scene;
    std::vector<Ray> ray;       // world
    std::vector<FaceHit> entry; // firstEntry's, t not yet raised to tMin
    std::vector<std::string> kind;
    std::size_t missed = 0; // rays with no entry in the box (no walk)
    [[nodiscard]] std::size_t size() const { return scene.size(); }
};

// The ray's job if it enters the submesh within the box: BrickWalk::run's first setup call.
void addRay(Jobs& jobs, const TestScene& ts, const Ray& ray, const char* kind) {
    const PreparedBrick& pb = ts.brick();
    const auto [tb0, tb1] = render::detail::boxInterval(ray, pb.lo, pb.hi, ts.scene->boxTop());
    FaceHit entry;
    if (tb0 < tb1) {
        const double tol = walkTol(pb, tb1);
        const RayFrame setup(pb.local(ray.origin), ray.direction);
        if (render::firstEntry(*pb.boundary, setup, ray.tMin - tol, tb1, {}, -kInf + tol, entry)) {
            jobs.words.insert(jobs.words.end(), walk::kJobWords, 0);
            std::uint32_t* j = &jobs.words[jobs.words.size() - walk::kJobWords];
            j[walk::kJobBase] = ts.base;
            j[walk::kJobWordCount] = static_cast<std::uint32_t>(pb.brick->words.size());
            j[walk::kJobVertexBase] = ts.vertexBase;
            j[walk::kJobBits16] = pb.brick->indexBits == 16;
            j[walk::kJobCellCount] = static_cast<std::uint32_t>(pb.brick->nCells);
            j[walk::kJobFaceCount] = static_cast<std::uint32_t>(pb.walker.faceCount());
            j[walk::kJobEntryFace] = entry.face;
            jobs.rays.insert(jobs.rays.end(), walk::kRayDoubles, 0.0);
            double* q = &jobs.rays[jobs.rays.size() - walk::kRayDoubles];
            q[walk::kRayOriginX] = setup.o[0], q[walk::kRayOriginY] = setup.o[1],
            q[walk::kRayOriginZ] = setup.o[2];
            q[walk::kRayDirectionX] = ray.direction.x, q[walk::kRayDirectionY] = ray.direction.y,
            q[walk::kRayDirectionZ] = ray.direction.z;
            q[walk::kRayEntryT] = std::max(entry.t, ray.tMin); // as run() raises it
            q[walk::kRayTb0] = tb0, q[walk::kRayTb1] = tb1;
            q[walk::kRayScale] = pb.scale;
            q[walk::kRaySphereSlack] = pb.boundary->arrays.sphereSlack;
            jobs.scene.push_back(&ts);
            jobs.ray.push_back(ray);
            jobs.entry.push_back(entry);
            jobs.kind.push_back(kind);
            return;
        }
    }
    ++jobs.missed;
}

// The mesh's vertices (world) and its faces' polygon edges (world end points).
void meshPoints(const TestScene& ts, std::vector<Vec3>& vertices,
                std::vector<std::pair<Vec3, Vec3>>& edges) {
    const PreparedBrick& pb = ts.brick();
    for (std::size_t v = 0; 3 * v + 2 < pb.positions.size(); ++v)
        vertices.push_back(pb.origin + pb.position(static_cast<std::uint32_t>(v)));
    std::vector<std::uint32_t> poly;
    pb.walker.forEachFace([&](std::uint32_t face) {
        pb.walker.faceVertices(face, poly);
        for (std::size_t i = 0; i < poly.size(); ++i)
            edges.emplace_back(pb.origin + pb.position(poly[i]),
                               pb.origin + pb.position(poly[(i + 1) % poly.size()]));
    });
}

Jobs makeJobs(const std::vector<TestScene>& scenes, std::size_t perKind) {
    Jobs jobs;
    std::mt19937_64 rng(20261223);
    std::normal_distribution<double> gauss(0, 1);
    std::uniform_real_distribution<double> u(0, 1);
    const auto randomUnit = [&] { return unit(Vec3{gauss(rng), gauss(rng), gauss(rng)}); };
    const auto randomAxis = [&] {
        Vec3 d{0, 0, 0};
        const int axis = static_cast<int>(rng() % 3);
        (axis == 0 ? d.x : axis == 1 ? d.y : d.z) = rng() % 2 ? 1.0 : -1.0;
        return d;
    };
    for (const TestScene& ts : scenes) {
        const PreparedBrick& pb = ts.brick();
        const double back = 1.5 * pb.scale; // from outside the box
        std::vector<Vec3> vertices;
        std::vector<std::pair<Vec3, Vec3>> edges;
        meshPoints(ts, vertices, edges);
        const auto at = [&](const Vec3& target, const Vec3& d, const char* kind) {
            addRay(jobs, ts, Ray{target - back * d, d}, kind);
        };
        for (std::size_t i = 0; i < perKind; ++i) {
            const Vec3 target =
                pb.lo + Vec3{u(rng) * (pb.hi.x - pb.lo.x), u(rng) * (pb.hi.y - pb.lo.y),
                             u(rng) * (pb.hi.z - pb.lo.z)};
            at(target, randomUnit(), "random");
            const Vec3& v = vertices[rng() % vertices.size()];
            at(v, randomUnit(), "vertex");
            at(v, randomAxis(), "vertex-axis");
            const auto& [a, b] = edges[rng() % edges.size()];
            at(0.5 * (a + b), randomUnit(), "edge");
            at(0.5 * (a + b), randomAxis(), "edge-axis");
            // along the edge itself (Kuhn tets: axis, face and body diagonals)
            if (!(norm(b - a) > 0)) continue;
            const Vec3 d = unit(b - a);
            at(a, d, "along-edge");
        }
    }
    return jobs;
}

// ---- the GPU run ------------------------------------------------------------------------------
struct GpuBuffers {
    std::vector<std::uint32_t> words;
    std::vector<double> positions;
};

// The scenes' bricks back to back (each at an odd base after a gap, as the viewer packs them),
// setting each one's base and vertexBase.
GpuBuffers layOut(std::vector<TestScene>& scenes) {
    GpuBuffers g;
    for (TestScene& ts : scenes) {
        const PreparedBrick& pb = ts.brick();
        g.words.insert(g.words.end(), (g.words.size() % 2 == 0) ? 3 : 2, 0xDEADBEEFu);
        ts.base = static_cast<std::uint32_t>(g.words.size());
        g.words.insert(g.words.end(), pb.brick->words.begin(), pb.brick->words.end());
        g.positions.insert(g.positions.end(), 3, std::numeric_limits<double>::quiet_NaN());
        ts.vertexBase = static_cast<std::uint32_t>(g.positions.size() / 3);
        g.positions.insert(g.positions.end(), pb.positions.begin(), pb.positions.end());
    }
    return g;
}

// What one walk did, GLSL or C++, in the kernel's fields.
struct Result {
    std::array<std::uint32_t, walk::kResultCount> words{};
    std::array<double, walk::kResultValueCount> values{};
};

std::vector<Result> runKernel(const std::vector<viewer::ShaderSource>& parts, const GpuBuffers& g,
                              const Jobs& jobs) {
    const test::glsl::JobKernel kernel{"walk-rays",
                                       parts,
                                       walk::kWalkJobsBinding,
                                       walk::kWalkRaysBinding,
                                       walk::kWalkResultsBinding,
                                       walk::kWalkResultValuesBinding,
                                       walk::kResultCount,
                                       walk::kResultValueCount};
    const test::glsl::JobResults r =
        test::glsl::runJobKernel(kernel, g.words, g.positions, jobs.words, jobs.rays, jobs.size());
    std::vector<Result> out(jobs.size());
    for (std::size_t i = 0; i < jobs.size(); ++i) {
        std::copy_n(&r.words[i * walk::kResultCount], walk::kResultCount, out[i].words.begin());
        std::copy_n(&r.values[i * walk::kResultValueCount], walk::kResultValueCount,
                    out[i].values.begin());
    }
    return out;
}

// ---- the C++ reference ------------------------------------------------------------------------
// Whether the ray's path through the brick is more than the one walk from its entry: after a walk
// that left the submesh at tFrom, run() asks the setup again, excluding the faces entered at that
// t (RecentEntries: just the one entry here).
bool hasSecondEntry(const Jobs& jobs, std::size_t job, const Result& gpu) {
    if (gpu.words[walk::kResultWalked] == walk::kWalkedLeftBox) return false;
    const PreparedBrick& pb = jobs.scene[job]->brick();
    const double* q = &jobs.rays[job * walk::kRayDoubles];
    const double tb1 = q[walk::kRayTb1], tol = walkTol(pb, tb1);
    const FaceHit& first = jobs.entry[job];
    const double tFrom = gpu.values[walk::kValueTFrom];
    const std::uint32_t recent[] = {first.face};
    const bool sameT = !(tFrom > first.t + tol);
    FaceHit next;
    return render::firstEntry(
        *pb.boundary, RayFrame(pb.local(jobs.ray[job].origin), jobs.ray[job].direction),
        tFrom - tol, tb1,
        sameT ? std::span<const std::uint32_t>(recent) : std::span<const std::uint32_t>(),
        first.t + tol, next);
}

// The C++ walk's fields, from traceRay's stats and segments (see the top of the file). The
// kernel's tFrom is compared where it follows from them, else copied from the GPU's.
Result cppWalk(const Jobs& jobs, std::size_t job, const Result& gpu) {
    const TestScene& ts = *jobs.scene[job];
    const PreparedBrick& pb = ts.brick();
    const double* q = &jobs.rays[job * walk::kRayDoubles];
    const double tb1 = q[walk::kRayTb1];
    std::vector<render::Segment> segments;
    const std::uint32_t order[] = {0};
    const render::RayStats stats =
        render::traceRay(*ts.scene, jobs.ray[job], order, [&](const render::Segment& s) {
            segments.push_back(s);
            return true;
        });
    Result out;
    out.words[walk::kResultSteps] = static_cast<std::uint32_t>(stats.steps);
    out.words[walk::kResultCells] = stats.cells;
    out.words[walk::kResultLostEvents] = stats.lostEvents;
    out.words[walk::kResultFoldedCells] = stats.foldedCells;
    out.values[walk::kValueLength] = stats.length;
    const bool lost = stats.lostEvents > 0;
    if (stats.lost != lost) out.words[walk::kResultLostEvents] = walk::kNone; // (never)
    if (segments.empty()) {
        out.words[walk::kResultLastCell] = walk::kNone;
        out.words[walk::kResultLastExitFace] = walk::kNone;
        out.values[walk::kValueLastExitT] = 0;
        out.values[walk::kValueLastT1] = 0;
        const bool leftBox = !lost && q[walk::kRayEntryT] >= tb1;
        out.words[walk::kResultWalked] = leftBox ? walk::kWalkedLeftBox : walk::kWalkedLeftSubmesh;
        out.values[walk::kValueTFrom] = gpu.values[walk::kValueTFrom];
    } else {
        const render::Segment& last = segments.back();
        out.words[walk::kResultLastCell] = last.cellIndex;
        out.words[walk::kResultLastExitFace] = last.exit.face;
        out.values[walk::kValueLastExitT] = last.exit.t;
        out.values[walk::kValueLastT1] = last.t1;
        const bool leftBox = !lost && last.exit.t >= tb1;
        out.words[walk::kResultWalked] = leftBox ? walk::kWalkedLeftBox : walk::kWalkedLeftSubmesh;
        // left the box: tFrom is as it was (the GPU's); left the submesh: the last exit t;
        // lost: just beyond it
        out.values[walk::kValueTFrom] = leftBox ? gpu.values[walk::kValueTFrom]
                                        : lost  ? last.exit.t + walkTol(pb, tb1)
                                                : last.exit.t;
    }
    return out;
}

const char* fieldName(std::uint32_t k) {
#define TSFSL_NAME(name) #name,
    static constexpr const char* kNames[] = {TSFSL_WALK_RESULTS(TSFSL_NAME)};
    static constexpr const char* kValueNames[] = {TSFSL_WALK_RESULT_VALUES(TSFSL_NAME)};
#undef TSFSL_NAME
    return k < walk::kResultCount ? kNames[k] : kValueNames[k - walk::kResultCount];
}

// llvmpipe stops every loop of a shader invocation once all of them together have run 65,535
// iterations (gallivm's LP_MAX_TGSI_LOOP_ITERATIONS, "shared between every loop in a TGSI
// shader"): a walk that runs to the step bound of a 216-cell brick (929 steps of cycles of about
// ten faces, and the rare path's cycles and cellOf walks) is cut off there (its loop ends with
// the walk still going), though the GLSL is right. Such walks are counted, not compared: those
// whose C++ walk takes more than kLoopBudgetSteps steps. The step bound itself is compared on
// the bar's brick, whose bound is 80 steps.
constexpr std::uint32_t kLoopBudgetSteps = 500;

struct Comparison {
    std::size_t compared = 0, secondEntry = 0, overBudget = 0;
    std::size_t differences = 0; // fields not equal (bit-equal for doubles)
    std::size_t raysDiffering = 0;
    std::size_t steps = 0, zeroLengthRays = 0, lost = 0, leftBox = 0, folded = 0;
    std::string report;
};

// Every field of every single-walk ray, GPU against C++.
Comparison compare(const Jobs& jobs, const std::vector<Result>& gpu) {
    Comparison c;
    std::ostringstream out;
    out.precision(17);
    for (std::size_t job = 0; job < jobs.size(); ++job) {
        if (hasSecondEntry(jobs, job, gpu[job])) {
            ++c.secondEntry;
            continue;
        }
        const Result want = cppWalk(jobs, job, gpu[job]);
        if (want.words[walk::kResultSteps] > kLoopBudgetSteps) {
            ++c.overBudget;
            continue;
        }
        ++c.compared;
        c.steps += want.words[walk::kResultSteps];
        c.zeroLengthRays += want.words[walk::kResultSteps] > want.words[walk::kResultCells];
        c.lost += want.words[walk::kResultLostEvents] > 0;
        c.leftBox += want.words[walk::kResultWalked] == walk::kWalkedLeftBox;
        c.folded += want.words[walk::kResultFoldedCells] > 0;
        bool differs = false;
        const auto note = [&](std::uint32_t k, const std::string& a, const std::string& b) {
            differs = true;
            if (++c.differences > 12) return;
            const Ray& r = jobs.ray[job];
            out << "job " << job << " (" << jobs.scene[job]->mesh << ", " << jobs.kind[job]
                << ", o " << r.origin.x << " " << r.origin.y << " " << r.origin.z << ", d "
                << r.direction.x << " " << r.direction.y << " " << r.direction.z << ", entry "
                << jobs.entry[job].face << "): " << fieldName(k) << ": C++ " << a << ", GLSL " << b
                << "\n";
        };
        for (std::uint32_t k = 0; k < walk::kResultCount; ++k)
            if (want.words[k] != gpu[job].words[k])
                note(k, std::to_string(want.words[k]), std::to_string(gpu[job].words[k]));
        for (std::uint32_t k = 0; k < walk::kResultValueCount; ++k)
            if (std::bit_cast<std::uint64_t>(want.values[k]) !=
                std::bit_cast<std::uint64_t>(gpu[job].values[k])) {
                std::ostringstream a, b;
                a.precision(17), b.precision(17);
                a << want.values[k], b << gpu[job].values[k];
                note(walk::kResultCount + k, a.str(), b.str());
            }
        c.raysDiffering += differs;
    }
    c.report = out.str();
    return c;
}

std::vector<viewer::ShaderSource> walkParts() {
    namespace s = viewer::shaders;
    return {s::kFaceRecordConstants, s::kRayFaceConstants, s::kWalkRaysLayout, s::kFaceRecord,
            s::kRayFaceIntersection, s::kBrickWalk,        s::kWalkRays};
}
constexpr std::size_t kBrickWalkPart = 5; // in walkParts()

class GlslBrickWalk : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        scenes_ = std::make_unique<std::vector<TestScene>>(makeScenes());
        buffers_ = layOut(*scenes_);
        jobs_ = makeJobs(*scenes_, 500);
    }
    static void TearDownTestSuite() { scenes_.reset(); }

    static std::unique_ptr<std::vector<TestScene>> scenes_;
    static GpuBuffers buffers_;
    static Jobs jobs_;
};
std::unique_ptr<std::vector<TestScene>> GlslBrickWalk::scenes_;
GpuBuffers GlslBrickWalk::buffers_;
Jobs GlslBrickWalk::jobs_;

TEST_F(GlslBrickWalk, WalksAsTheCppOnTheSameRaysToTheLastBit) {
    const Comparison c = compare(jobs_, runKernel(walkParts(), buffers_, jobs_));
    EXPECT_EQ(c.differences, 0u) << c.raysDiffering << " rays differ\n" << c.report;
    // the data is what it claims: many walks, zero-length steps, lost rays, box exits
    EXPECT_GT(c.compared, 20000u);
    EXPECT_LT(c.secondEntry, c.compared / 10);
    EXPECT_LT(c.overBudget, 100u);
    EXPECT_GT(c.zeroLengthRays, 500u);
    EXPECT_GT(c.lost, 100u);
    std::cout << "scenes " << scenes_->size() << ", rays " << jobs_.size() + jobs_.missed
              << " (no entry " << jobs_.missed << "), walks " << jobs_.size() << ": compared "
              << c.compared << ", second entry (not compared) " << c.secondEntry
              << ", over llvmpipe's loop budget (not compared) " << c.overBudget << "; steps "
              << c.steps << ", rays with zero-length steps " << c.zeroLengthRays << ", lost "
              << c.lost << ", left the box " << c.leftBox << ", folded " << c.folded
              << "; differences " << c.differences << "\n";
}

// One slip in the GLSL walk, and the comparison finds it.
struct Mutant {
    const char* what;
    std::string from, to;
};

std::vector<Mutant> mutants() {
    return {
        {"keepMoving disabled", "    keepMoving(w, cell, entry.t, exit);\n", "\n"},
        {"the zero-length-run test removed", "    if (!leadsIntoRun(w, exitSide(exit))) return;",
         "    return;"},
        {"leadsIntoRun always false", "return !leavesSubmesh(w, s) &&", "return false &&"},
        {"tol halved", "precise double tol = 1e-9lf * scale + 1e-12lf * abs(tb1);",
         "precise double tol = 0.5lf * (1e-9lf * scale + 1e-12lf * abs(tb1));"},
        {"the step bound off by one", "w.maxSteps = 4u * nCells + 64u;",
         "w.maxSteps = 4u * nCells + 63u;"},
        {"the step bound inclusive", "if (steps > w.maxSteps ||", "if (steps >= w.maxSteps ||"},
        {"no step at the entry point", "return found || exitAtEntryPoint(w, cell, tEntry, exit);",
         "return found;"},
        {"the exit not raised to the entry", "exit.hit.t = walkMax(exit.hit.t, entry.t);", ""},
        {"segments not clipped at tb1", "precise double t1 = walkClamp(exit.t, w.tb0, w.tb1);",
         "precise double t1 = walkClamp(exit.t, w.tb0, exit.t);"},
    };
}

TEST_F(GlslBrickWalk, EveryMutantIsCaught) {
    for (const Mutant& m : mutants()) {
        std::vector<viewer::ShaderSource> parts = walkParts();
        std::string text(parts[kBrickWalkPart].text);
        ASSERT_TRUE(test::glsl::replaceText(text, m.from, m.to, false))
            << m.what << ": '" << m.from << "' not in " << parts[kBrickWalkPart].name;
        parts[kBrickWalkPart].text = text;
        const Comparison c = compare(jobs_, runKernel(parts, buffers_, jobs_));
        EXPECT_GT(c.differences, 0u) << "mutant not caught: " << m.what;
        std::cout << "mutant " << m.what << ": " << c.raysDiffering << " rays differ ("
                  << c.differences << " fields)\n";
    }
}

TEST(GlslBrickWalkText, EveryDoubleComputedIsPrecise) {
    const std::string glsl(viewer::shaders::kBrickWalk.text);
    const std::vector<std::string> bad = test::glsl::impreciseLines(glsl);
    EXPECT_TRUE(bad.empty()) << bad.size() << " lines, the first: " << (bad.empty() ? "" : bad[0]);
    std::string mutant = glsl;
    ASSERT_TRUE(test::glsl::replaceText(mutant, "precise double tol =", "double tol =", false));
    EXPECT_EQ(test::glsl::impreciseLines(mutant).size(), 1u);
}

} // namespace

int main(int argc, char** argv) {
    return tsfsl::test::glsl::runWithGlContext(argc, argv, "test_glsl_brick_walk");
}
