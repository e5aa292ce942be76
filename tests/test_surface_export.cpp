// Boundary surfaces as assets (assets/: BoundarySurface, SurfaceFile; issue 17), on generated
// meshes with polygon faces (fans about their centroids): each patch's triangles cover its faces
// (area), the whole boundary closes (every edge in two triangles, once each way), and each file
// (OBJ, PLY, STL, OFF) reads back through OpenMesh's readers and, but for OFF, VTK's, with the
// same triangles, the same points and the same area, watertight; an unknown patch is an error
// naming the patches there are, and a failed write leaves nothing behind. glTF (.glb, .gltf):
// the Khronos glTF-Validator (npm, through tests/validate_gltf.js) finds no error, and tinygltf
// reads back every patch's mesh and node, positions to float rounding, the triangles.
#include "support/HardCaseMeshes.hpp"
#include "support/ScratchDir.hpp"
#include "tsfsl/assets/BoundarySurface.hpp"
#include "tsfsl/assets/SurfaceFile.hpp"
#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/mesh/Geometry.hpp"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <gtest/gtest.h>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <system_error>
#include <tiny_gltf.h>
#include <utility>
#include <vector>
#include <vtkAlgorithm.h>
#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkOBJReader.h>
#include <vtkPLYReader.h>
#include <vtkPolyData.h>
#include <vtkSTLReader.h>
#include <vtkSmartPointer.h>
#include <vtkTriangle.h>

using namespace tsfsl;
namespace fs = std::filesystem;

namespace {

struct ReadTraits : OpenMesh::DefaultTraits {
    using Point = OpenMesh::Vec3d;
};
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<ReadTraits>;

// A box of hexahedra with every edge split at its midpoint: boundary faces of 8 vertices (fans),
// planar, so that a face's area is unambiguous; patches as makeHexBox's.
PolyMesh polygonBox() {
    return test::hard::subdivideEdges(test::hard::hexBox(3, 2, 2, 0, 7), 1.0, 0.0, 7);
}

double triangleArea(const Vec3& a, const Vec3& b, const Vec3& c) {
    return 0.5 * norm(cross(b - a, c - a));
}

double surfaceArea(const SurfacePatch& s) {
    double area = 0;
    for (const auto& t : s.triangles)
        area += triangleArea(s.points[t[0]], s.points[t[1]], s.points[t[2]]);
    return area;
}

double patchFaceArea(const PolyMesh& m, const Patch& p) {
    double area = 0;
    for (Label f = p.start; f < p.start + p.size; ++f) {
        const auto b = static_cast<std::size_t>(m.faceOffsets[f]),
                   e = static_cast<std::size_t>(m.faceOffsets[f + 1]);
        area += norm(faceGeometry(m.points, std::span(m.faceVertices).subspan(b, e - b)).area);
    }
    return area;
}

double meshArea(const TriMesh& m) {
    double area = 0;
    for (const auto& f : m.faces()) {
        std::vector<OpenMesh::Vec3d> p;
        for (const auto& v : f.vertices())
            p.push_back(m.point(v));
        area += 0.5 * OpenMesh::cross(p[1] - p[0], p[2] - p[0]).norm();
    }
    return area;
}

double polyDataArea(vtkPolyData* pd) {
    double area = 0;
    for (vtkIdType c = 0; c < pd->GetNumberOfCells(); ++c) {
        double p[3][3];
        vtkIdType n = 0;
        const vtkIdType* ids = nullptr;
        pd->GetCellPoints(c, n, ids);
        if (n != 3) return -1;
        for (int k = 0; k < 3; ++k)
            pd->GetPoint(ids[k], p[k]);
        area += vtkTriangle::TriangleArea(p[0], p[1], p[2]);
    }
    return area;
}

struct Totals {
    std::size_t points = 0, triangles = 0;
    double area = 0;
};
// What one file of all `patches` holds: the patches' points, a mesh point shared by several
// patches once.
Totals totals(const std::vector<SurfacePatch>& patches) {
    Totals t;
    std::set<Label> shared;
    for (const SurfacePatch& s : patches) {
        for (const Label v : s.meshPoints)
            t.points += v == SurfacePatch::kNoPoint || shared.insert(v).second;
        t.triangles += s.triangles.size();
        t.area += surfaceArea(s);
    }
    return t;
}

} // namespace

TEST(SurfaceExport, EachPatchCoversItsFaces) {
    const PolyMesh m = polygonBox();
    const std::vector<SurfacePatch> patches = boundarySurfaces(m, triangulateFaces(m));
    ASSERT_EQ(patches.size(), m.patches.size());
    for (std::size_t i = 0; i < patches.size(); ++i) {
        SCOPED_TRACE(m.patches[i].name);
        EXPECT_EQ(patches[i].name, m.patches[i].name);
        // each face of 8 vertices: a fan of 8 triangles about one added centroid
        EXPECT_EQ(patches[i].triangles.size(), 8 * static_cast<std::size_t>(m.patches[i].size));
        const double want = patchFaceArea(m, m.patches[i]);
        EXPECT_NEAR(surfaceArea(patches[i]), want, 1e-12 * want);
        for (std::size_t p = 0; p < patches[i].points.size(); ++p)
            if (const Label v = patches[i].meshPoints[p]; v != SurfacePatch::kNoPoint) {
                EXPECT_EQ(patches[i].points[p], m.points[static_cast<std::size_t>(v)]);
            }
    }
}

TEST(SurfaceExport, TheBoundaryClosesOrientedOutward) {
    const PolyMesh m = polygonBox();
    const std::vector<SurfacePatch> patches = boundarySurfaces(m, triangulateFaces(m));
    // Every directed edge once, and its reverse once: each edge in exactly two triangles, which
    // agree on the orientation. Points by mesh point; a centroid by (patch, local index).
    using Key = std::pair<long long, long long>;
    std::map<std::pair<Key, Key>, int> directed;
    double volume = 0; // enclosed, by the divergence theorem
    for (std::size_t i = 0; i < patches.size(); ++i) {
        const SurfacePatch& s = patches[i];
        auto key = [&](std::uint32_t l) {
            const Label v = s.meshPoints[l];
            return v == SurfacePatch::kNoPoint ? Key{-1 - static_cast<long long>(i), l} : Key{v, 0};
        };
        for (const auto& t : s.triangles) {
            for (int k = 0; k < 3; ++k)
                ++directed[{key(t[k]), key(t[(k + 1) % 3])}];
            const Vec3 &a = s.points[t[0]], &b = s.points[t[1]], &c = s.points[t[2]];
            volume += dot(a, cross(b, c)) / 6;
        }
    }
    for (const auto& [edge, count] : directed) {
        EXPECT_EQ(count, 1);
        const auto back = directed.find({edge.second, edge.first});
        EXPECT_TRUE(back != directed.end() && back->second == 1);
    }
    // outward: the enclosed volume comes out positive, and is the box's
    EXPECT_NEAR(volume, 1.0, 1e-12);
}

TEST(SurfaceExport, OnlyThePatchesNamed) {
    const PolyMesh m = polygonBox();
    const FaceTriangulation tri = triangulateFaces(m);
    const std::vector<std::string> names{m.patches.back().name, m.patches.front().name};
    const std::vector<SurfacePatch> two = boundarySurfaces(m, tri, names);
    ASSERT_EQ(two.size(), 2u);
    EXPECT_EQ(two[0].name, names[0]);
    EXPECT_EQ(two[1].name, names[1]);
    EXPECT_EQ(two[0].triangles.size(), 8 * static_cast<std::size_t>(m.patches.back().size));
    try {
        (void)boundarySurfaces(m, tri, std::vector<std::string>{"inlet-that-is-not"});
        FAIL() << "an unknown patch was accepted";
    } catch (const std::invalid_argument& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("inlet-that-is-not"), std::string::npos) << what;
        for (const Patch& p : m.patches)
            EXPECT_NE(what.find(p.name), std::string::npos) << what;
    }
}

// Each format: OpenMesh reads back the same triangles over the same points, closed, with the same
// area; VTK's reader (no OFF reader in VTK) the same counts and area. OBJ and OFF keep 17 digits
// and read back as written; PLY and STL readers take float32 coordinates.
class SurfaceFiles : public ::testing::TestWithParam<const char*> {};

TEST_P(SurfaceFiles, ReadBackThroughOpenMeshAndVtk) {
    const std::string ext = GetParam();
    const PolyMesh m = polygonBox();
    const std::vector<SurfacePatch> patches = boundarySurfaces(m, triangulateFaces(m));
    const Totals want = totals(patches);
    test::ScratchDir dir("tmp-surface-files");
    const fs::path file = dir.path() / ("box" + ext);
    writeSurfaceFile(patches, file);
    for (const auto& e : fs::directory_iterator(dir.path()))
        EXPECT_EQ(e.path(), file) << "left behind: " << e.path();
    const bool exact = ext == ".obj" || ext == ".off";
    const double areaTol = (exact ? 1e-9 : 1e-6) * want.area;

    TriMesh back;
    ASSERT_TRUE(OpenMesh::IO::read_mesh(back, file.string()));
    EXPECT_EQ(back.n_faces(), want.triangles);
    EXPECT_EQ(back.n_vertices(), want.points);
    EXPECT_NEAR(meshArea(back), want.area, areaTol);
    std::size_t open = 0;
    for (const auto& h : back.halfedges())
        open += back.is_boundary(h);
    EXPECT_EQ(open, 0u) << "the re-read boundary is not closed";

    vtkSmartPointer<vtkAlgorithm> reader;
    if (ext == ".obj") {
        auto r = vtkSmartPointer<vtkOBJReader>::New();
        r->SetFileName(file.c_str());
        reader = r;
    } else if (ext == ".ply") {
        auto r = vtkSmartPointer<vtkPLYReader>::New();
        r->SetFileName(file.c_str());
        reader = r;
    } else if (ext == ".stl") {
        auto r = vtkSmartPointer<vtkSTLReader>::New(); // merges equal points, as OpenMesh
        r->SetFileName(file.c_str());
        reader = r;
    } else {
        return; // VTK has no OFF reader
    }
    reader->Update();
    vtkPolyData* pd = vtkPolyData::SafeDownCast(reader->GetOutputDataObject(0));
    ASSERT_NE(pd, nullptr);
    EXPECT_EQ(static_cast<std::size_t>(pd->GetNumberOfCells()), want.triangles);
    EXPECT_EQ(static_cast<std::size_t>(pd->GetNumberOfPoints()), want.points);
    EXPECT_NEAR(polyDataArea(pd), want.area, 1e-6 * want.area);
}

INSTANTIATE_TEST_SUITE_P(Formats, SurfaceFiles, ::testing::Values(".obj", ".ply", ".stl", ".off"),
                         [](const auto& info) { return std::string(info.param).substr(1); });

TEST(SurfaceExport, AFailedWriteLeavesNothingBehind) {
    const PolyMesh m = polygonBox();
    const std::vector<SurfacePatch> patches = boundarySurfaces(m, triangulateFaces(m));
    test::ScratchDir dir("tmp-surface-fail");
    const fs::path target = dir.path() / "taken.obj";
    fs::create_directories(target / "inside"); // a directory where the file should go
    EXPECT_THROW(writeSurfaceFile(patches, target), std::system_error);
    std::size_t entries = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path()))
        ++entries;
    EXPECT_EQ(entries, 1u) << "a temporary was left behind";
    EXPECT_TRUE(fs::is_directory(target / "inside"));
    EXPECT_THROW(writeSurfaceFile(patches, dir.path() / "box.dae"), std::invalid_argument);
}

namespace {

// The validator's verdict on `files`: its exit code and its report lines.
std::pair<int, std::string> validateGltf(const std::vector<fs::path>& files) {
    std::string cmd = std::string("'") + TSFSL_NODE + "' '" + TSFSL_VALIDATE_GLTF_JS + "' '" +
                      TSFSL_GLTF_VALIDATOR_DIR + "'";
    for (const fs::path& f : files)
        cmd += " '" + f.string() + "'";
    cmd += " 2>&1";
    std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(cmd.c_str(), "r"), ::pclose);
    if (!pipe) return {-1, "cannot run " + cmd};
    std::string out;
    std::array<char, 4096> buf{};
    while (std::fgets(buf.data(), buf.size(), pipe.get()))
        out += buf.data();
    const int status = ::pclose(pipe.release());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

} // namespace

TEST(SurfaceExport, GltfPassesTheValidatorAndReadsBack) {
    // far from the origin, so that the node translation is tested too
    const PolyMesh m = test::hard::translated(polygonBox(), {1e6, -2e6, 3e6});
    const std::vector<SurfacePatch> patches = boundarySurfaces(m, triangulateFaces(m));
    test::ScratchDir dir("tmp-surface-gltf");
    const fs::path glb = dir.path() / "box.glb", gltf = dir.path() / "box.gltf";
    writeSurfaceFile(patches, glb, {"tsfsl test", "polygonBox"});
    writeSurfaceFile(patches, gltf, {"tsfsl test", "polygonBox"});
    const auto [rc, report] = validateGltf({glb, gltf});
    EXPECT_EQ(rc, 0) << report << "(the validator: scripts/setup.sh installs it)";
    EXPECT_NE(report.find("\"errors\":0"), std::string::npos) << report;

    for (const fs::path& file : {glb, gltf}) {
        SCOPED_TRACE(file.filename().string());
        tinygltf::Model model;
        tinygltf::TinyGLTF loader;
        std::string err, warn;
        const bool ok = file.extension() == ".glb"
                            ? loader.LoadBinaryFromFile(&model, &err, &warn, file.string())
                            : loader.LoadASCIIFromFile(&model, &err, &warn, file.string());
        ASSERT_TRUE(ok) << err;
        EXPECT_EQ(model.asset.generator, "tsfsl test");
        EXPECT_EQ(model.asset.extras.Get("source").Get<std::string>(), "polygonBox");
        ASSERT_EQ(model.meshes.size(), patches.size());
        ASSERT_EQ(model.nodes.size(), patches.size());
        for (std::size_t i = 0; i < patches.size(); ++i) {
            const SurfacePatch& s = patches[i];
            EXPECT_EQ(model.meshes[i].name, s.name);
            EXPECT_EQ(model.nodes[i].name, s.name);
            ASSERT_EQ(model.nodes[i].translation.size(), 3u);
            const tinygltf::Primitive& prim = model.meshes[i].primitives.at(0);
            const tinygltf::Accessor& ia =
                model.accessors.at(static_cast<std::size_t>(prim.indices));
            EXPECT_EQ(ia.count, 3 * s.triangles.size());
            const tinygltf::Accessor& pa =
                model.accessors.at(static_cast<std::size_t>(prim.attributes.at("POSITION")));
            ASSERT_EQ(pa.count, s.points.size());
            const tinygltf::BufferView& view =
                model.bufferViews.at(static_cast<std::size_t>(pa.bufferView));
            const auto* f = reinterpret_cast<const float*>(model.buffers.at(0).data.data() +
                                                           view.byteOffset + pa.byteOffset);
            const std::vector<double>& t = model.nodes[i].translation;
            double worst = 0;
            for (std::size_t v = 0; v < s.points.size(); ++v) {
                const Vec3 back{t[0] + f[3 * v], t[1] + f[3 * v + 1], t[2] + f[3 * v + 2]};
                worst = std::max(worst, norm(back - s.points[v]));
            }
            // float32 relative to the corner: a rounding of the box's size (1), not of 1e6
            EXPECT_LT(worst, 1e-6) << "points far from the origin lost their precision";
        }
    }
}
