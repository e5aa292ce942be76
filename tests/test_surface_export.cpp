// Boundary surfaces as assets (assets/: BoundarySurface, SurfaceFile; issue 17), on generated
// meshes with polygon faces (fans about their centroids): each patch's triangles cover its faces
// (area), the whole boundary closes (every edge in two triangles, once each way), and each file
// (OBJ, PLY, STL, OFF) reads back through OpenMesh's readers and, but for OFF, VTK's, with the
// same triangles, the same points and the same area, watertight; an unknown patch is an error
// naming the patches there are, and a failed write leaves nothing behind. glTF (.glb, .gltf),
// with Draco and without: the Khronos glTF-Validator (npm, through tests/validate_gltf.js) finds
// no error; tinygltf reads back every patch's mesh and node; the positions come back to float
// rounding (plain) or, decoded by Draco's decoder, to within its quantisation step (Draco), and
// the triangles all. Fields: on the surfaces at the mesh's points and at the fan centroids (their
// faces' means), in glTF as "_NAME" attributes holding the values and as COLOR_0 through the colour
// map (linear RGB), described in asset.extras; the Draco streams decode to the same values.
// Decimation keeps the boundary closed, its area (planar patches) and its points' values.
#include "support/HardCaseMeshes.hpp"
#include "support/ScratchDir.hpp"
#include "support/TestSupport.hpp"
#include "tsfsl/assets/BoundarySurface.hpp"
#include "tsfsl/assets/SurfaceDecimation.hpp"
#include "tsfsl/assets/SurfaceFields.hpp"
#include "tsfsl/assets/SurfaceFile.hpp"
#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/math/ColorMaps.hpp"
#include "tsfsl/mesh/Geometry.hpp"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <draco/compression/decode.h>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <system_error>
#include <tiny_gltf.h>
#include <utility>
#include <vector>
#include <vtkAlgorithm.h>
#include <vtkBase64Utilities.h>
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
        const double want = test::patchArea(m, m.patches[i]);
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

// How many files the validator's report passes with 0 errors.
std::size_t filesWithoutErrors(const std::string& report) {
    std::size_t clean = 0;
    for (std::size_t at = report.find("\"errors\":0,"); at != std::string::npos;
         at = report.find("\"errors\":0,", at + 1))
        ++clean;
    return clean;
}

} // namespace

// A glTF file as its JSON and its one buffer's bytes: a .glb's two chunks (glTF 2.0 §4.4), or a
// .gltf with its buffer in a base64 data URI (decoded by VTK's). (tinygltf's loader refuses files
// with KHR_draco_mesh_compression, which it was built without: a required extension.)
struct GltfDocument {
    nlohmann::json json;
    std::vector<unsigned char> bin;
};
GltfDocument readGltf(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    GltfDocument d;
    if (file.extension() == ".glb") {
        auto u32 = [&](std::size_t at) {
            std::uint32_t v;
            std::memcpy(&v, bytes.data() + at, 4);
            return v;
        };
        EXPECT_EQ(bytes.substr(0, 4), "glTF");
        EXPECT_EQ(u32(8), bytes.size());
        const std::uint32_t jsonLength = u32(12);
        d.json = nlohmann::json::parse(bytes.substr(20, jsonLength));
        const std::size_t bin = 20 + jsonLength;
        d.bin.assign(bytes.begin() + static_cast<std::ptrdiff_t>(bin + 8),
                     bytes.begin() + static_cast<std::ptrdiff_t>(bin + 8 + u32(bin)));
    } else {
        d.json = nlohmann::json::parse(bytes);
        const std::string uri = d.json["buffers"][0]["uri"];
        const std::string b64 = uri.substr(uri.find(',') + 1);
        d.bin.resize(b64.size() * 3 / 4 + 3);
        d.bin.resize(
            vtkBase64Utilities::DecodeSafely(reinterpret_cast<const unsigned char*>(b64.data()),
                                             b64.size(), d.bin.data(), d.bin.size()));
    }
    return d;
}

// A Draco-compressed primitive's mesh, decoded by Draco's decoder (null, and a failure, where it
// cannot be).
std::unique_ptr<draco::Mesh> decodeDraco(const GltfDocument& d, const nlohmann::json& prim) {
    const nlohmann::json& ext = prim["extensions"]["KHR_draco_mesh_compression"];
    const nlohmann::json& view = d.json["bufferViews"][ext["bufferView"].get<int>()];
    draco::DecoderBuffer in;
    in.Init(reinterpret_cast<const char*>(d.bin.data() + view.value("byteOffset", std::size_t{0})),
            view["byteLength"].get<std::size_t>());
    draco::Decoder decoder;
    auto decoded = decoder.DecodeMeshFromBuffer(&in);
    if (!decoded.ok()) {
        ADD_FAILURE() << "Draco cannot decode it: " << decoded.status().error_msg_string();
        return nullptr;
    }
    return std::move(decoded).value();
}

// The positions of a primitive as stored (plain: its buffer view; Draco: decoded by Draco's
// decoder), relative to its node; its triangle count.
std::pair<std::vector<Vec3>, std::size_t> storedPrimitive(const GltfDocument& d,
                                                          const nlohmann::json& prim) {
    std::vector<Vec3> points;
    const nlohmann::json& pa = d.json["accessors"][prim["attributes"]["POSITION"].get<int>()];
    const std::size_t count = pa["count"];
    if (!prim.contains("extensions")) {
        const nlohmann::json& view = d.json["bufferViews"][pa["bufferView"].get<int>()];
        const std::size_t at =
            view.value("byteOffset", std::size_t{0}) + pa.value("byteOffset", std::size_t{0});
        for (std::size_t v = 0; v < count; ++v) {
            float f[3];
            std::memcpy(f, d.bin.data() + at + 12 * v, 12);
            points.push_back({f[0], f[1], f[2]});
        }
        return {points,
                d.json["accessors"][prim["indices"].get<int>()]["count"].get<std::size_t>() / 3};
    }
    const nlohmann::json& ext = prim["extensions"]["KHR_draco_mesh_compression"];
    EXPECT_FALSE(pa.contains("bufferView")) << "a Draco attribute keeps no buffer view";
    const std::unique_ptr<draco::Mesh> decoded = decodeDraco(d, prim);
    if (!decoded) return {};
    const draco::Mesh& mesh = *decoded;
    EXPECT_EQ(mesh.num_points(), count);
    const draco::PointAttribute* pos =
        mesh.GetAttributeByUniqueId(ext["attributes"]["POSITION"].get<std::uint32_t>());
    if (!pos) {
        ADD_FAILURE() << "no POSITION attribute of the id the extension names";
        return {};
    }
    for (draco::PointIndex p(0); p < mesh.num_points(); ++p) {
        float xyz[3];
        pos->GetMappedValue(p, xyz);
        points.push_back({xyz[0], xyz[1], xyz[2]});
    }
    return {points, mesh.num_faces()};
}

TEST(SurfaceExport, GltfPassesTheValidatorAndReadsBack) {
    // far from the origin, so that the node translation is tested too; and an empty patch, as
    // OpenFOAM's often are
    PolyMesh m = test::hard::translated(polygonBox(), {1e6, -2e6, 3e6});
    m.patches.push_back({"empty", "patch", m.nFaces(), 0});
    const std::vector<SurfacePatch> patches = boundarySurfaces(m, triangulateFaces(m));
    test::ScratchDir dir("tmp-surface-gltf");
    SurfaceFileOptions plain;
    plain.generator = "tsfsl test";
    plain.source = "polygonBox";
    plain.draco = false;
    SurfaceFileOptions draco = plain;
    draco.draco = true;
    draco.positionBits = 12;
    struct Case {
        fs::path file;
        SurfaceFileOptions options;
    };
    const std::vector<Case> cases{{dir.path() / "plain.glb", plain},
                                  {dir.path() / "plain.gltf", plain},
                                  {dir.path() / "draco.glb", draco},
                                  {dir.path() / "draco.gltf", draco}};
    std::vector<fs::path> files;
    for (const Case& c : cases)
        writeSurfaceFile(patches, c.file, c.options), files.push_back(c.file);
    const auto [rc, report] = validateGltf(files);
    EXPECT_EQ(rc, 0) << report << "(the validator: scripts/setup.sh installs it)";
    EXPECT_EQ(filesWithoutErrors(report), files.size()) << report;

    for (const Case& c : cases) {
        SCOPED_TRACE(c.file.filename().string());
        if (!c.options.draco) { // tinygltf reads it (a Draco file it refuses: see readGltf)
            tinygltf::Model model;
            tinygltf::TinyGLTF loader;
            std::string err, warn;
            const bool ok = c.file.extension() == ".glb"
                                ? loader.LoadBinaryFromFile(&model, &err, &warn, c.file.string())
                                : loader.LoadASCIIFromFile(&model, &err, &warn, c.file.string());
            EXPECT_TRUE(ok) << err;
            EXPECT_EQ(model.meshes.size(), patches.size() - 1);
        }
        const GltfDocument d = readGltf(c.file);
        EXPECT_EQ(d.json["asset"]["generator"], "tsfsl test");
        EXPECT_EQ(d.json["asset"]["extras"]["source"], "polygonBox");
        EXPECT_EQ(d.json.value("extensionsRequired", nlohmann::json::array()).size(),
                  c.options.draco ? 1u : 0u);
        ASSERT_EQ(d.json["meshes"].size(), patches.size() - 1);
        ASSERT_EQ(d.json["nodes"].size(), patches.size());
        EXPECT_EQ(d.json["nodes"].back()["name"], "empty");
        EXPECT_FALSE(d.json["nodes"].back().contains("mesh"));
        for (std::size_t i = 0; i + 1 < patches.size(); ++i) {
            const SurfacePatch& s = patches[i];
            const nlohmann::json& mesh = d.json["meshes"][i];
            const nlohmann::json& node = d.json["nodes"][i];
            EXPECT_EQ(mesh["name"], s.name);
            EXPECT_EQ(node["name"], s.name);
            EXPECT_EQ(node["mesh"], i);
            const std::vector<double> t = node["translation"];
            ASSERT_EQ(t.size(), 3u);
            const auto [stored, triangles] = storedPrimitive(d, mesh["primitives"][0]);
            EXPECT_EQ(triangles, s.triangles.size());
            ASSERT_EQ(stored.size(), s.points.size());
            // Draco's step: the patch's extent over 2^bits - 1 (a box patch: extent 1); plain:
            // float32 relative to the corner, a rounding of the box's size, not of 1e6
            const double bound = c.options.draco ? 1.0 / ((1 << c.options.positionBits) - 1) : 1e-6;
            // (Draco orders the points its own way: each is matched to the nearest original)
            double worst = 0;
            for (const Vec3& q : stored) {
                const Vec3 back{t[0] + q.x, t[1] + q.y, t[2] + q.z};
                double nearest = std::numeric_limits<double>::infinity();
                for (const Vec3& p : s.points)
                    nearest = std::min(nearest, norm(back - p));
                worst = std::max(worst, nearest);
            }
            EXPECT_LT(worst, bound);
        }
    }
}

namespace {

// polygonBox with a linear point field "f" and its cell field "cellId" (makeHexBox's).
PolyMesh boxWithFields() {
    PolyMesh m = polygonBox();
    Field f;
    f.name = "f";
    f.centring = FieldCentring::Point;
    f.units = "K";
    for (const Vec3& p : m.points)
        f.values.push_back(300 + 10 * p.x - 4 * p.z);
    m.fields.push_back(f);
    return m;
}

double fOf(const Vec3& p) {
    return 300 + 10 * p.x - 4 * p.z;
}

// An attribute of a primitive as floats: plain from its buffer view; Draco through Draco's
// decoder, by the id the extension gives it, each point with its position (Draco reorders them).
struct Attribute {
    std::vector<Vec3> positions;
    std::vector<std::vector<double>> values; // per point
};
Attribute readAttribute(const GltfDocument& d, const nlohmann::json& prim,
                        const std::string& name) {
    Attribute out;
    out.positions = storedPrimitive(d, prim).first;
    const nlohmann::json& acc = d.json["accessors"][prim["attributes"][name].get<int>()];
    const int components = acc["type"] == "SCALAR" ? 1 : acc["type"] == "VEC3" ? 3 : 4;
    const bool u16 = acc["componentType"] == 5123;
    if (!prim.contains("extensions")) {
        const nlohmann::json& view = d.json["bufferViews"][acc["bufferView"].get<int>()];
        const std::size_t at = view.value("byteOffset", std::size_t{0});
        for (std::size_t v = 0; v < acc["count"].get<std::size_t>(); ++v) {
            std::vector<double> value;
            for (int k = 0; k < components; ++k) {
                if (u16) {
                    std::uint16_t x;
                    std::memcpy(&x, d.bin.data() + at + 2 * (components * v + k), 2);
                    value.push_back(x);
                } else {
                    float x;
                    std::memcpy(&x, d.bin.data() + at + 4 * (components * v + k), 4);
                    value.push_back(x);
                }
            }
            out.values.push_back(value);
        }
        return out;
    }
    const nlohmann::json& ext = prim["extensions"]["KHR_draco_mesh_compression"];
    const std::unique_ptr<draco::Mesh> decoded = decodeDraco(d, prim);
    if (!decoded) return out;
    const draco::PointAttribute* a =
        decoded->GetAttributeByUniqueId(ext["attributes"][name].get<std::uint32_t>());
    if (a == nullptr) {
        ADD_FAILURE() << "no Draco attribute for " << name;
        return out;
    }
    EXPECT_EQ(a->num_components(), components);
    for (draco::PointIndex p(0); p < decoded->num_points(); ++p) {
        std::vector<double> value(static_cast<std::size_t>(components));
        if (u16) {
            std::uint16_t x[4];
            a->GetMappedValue(p, x);
            for (int k = 0; k < components; ++k)
                value[k] = x[k];
        } else {
            float x[4];
            a->GetMappedValue(p, x);
            for (int k = 0; k < components; ++k)
                value[k] = x[k];
        }
        out.values.push_back(value);
    }
    return out;
}

} // namespace

TEST(SurfaceExport, FieldsSitAtThePointsAndTheFanCentroids) {
    const PolyMesh m = boxWithFields();
    const std::vector<Field> at = fieldsAtPoints(m, std::vector<std::string>{"f", "cellId"});
    ASSERT_EQ(at.size(), 2u);
    EXPECT_EQ(at[1].centring, FieldCentring::Point) << "a cell field averaged to the points";
    const std::vector<SurfacePatch> patches = boundarySurfaces(m, triangulateFaces(m), {}, at);
    std::size_t centroids = 0;
    for (const SurfacePatch& s : patches) {
        ASSERT_EQ(s.fields.size(), 2u);
        EXPECT_EQ(s.fields[0].units, "K");
        EXPECT_EQ(s.fields[0].centring, FieldCentring::Point);
        EXPECT_EQ(s.fields[1].centring, FieldCentring::Cell);
        for (std::size_t i = 0; i < s.points.size(); ++i) {
            // f is linear and a fan's centroid the mean of its face's vertices: f there exactly
            EXPECT_NEAR(s.fields[0].values[i], fOf(s.points[i]), 1e-12);
            if (s.meshPoints[i] == SurfacePatch::kNoPoint) {
                ++centroids;
            } else {
                EXPECT_EQ(s.fields[1].values[i],
                          at[1].values[static_cast<std::size_t>(s.meshPoints[i])]);
            }
        }
    }
    EXPECT_GT(centroids, 0u);
    try {
        (void)fieldsAtPoints(m, std::vector<std::string>{"nope"});
        ADD_FAILURE() << "an unknown field was taken";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("no field 'nope'; the mesh has: cellId, position, f"),
                  std::string::npos)
            << e.what();
    }
}

TEST(SurfaceExport, GltfCarriesFieldsAsColoursAndValues) {
    const PolyMesh m = boxWithFields();
    const std::vector<Field> at = fieldsAtPoints(m, std::vector<std::string>{"f", "position"});
    const std::vector<SurfacePatch> patches = boundarySurfaces(m, triangulateFaces(m), {}, at);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const SurfacePatch& s : patches)
        for (const double v : s.fields[0].values)
            lo = std::min(lo, v), hi = std::max(hi, v);
    test::ScratchDir dir("tmp-surface-fields");
    SurfaceFileOptions o;
    o.colorField = "f";
    o.colormap = "inferno";
    o.draco = false;
    SurfaceFileOptions windowed = o;
    windowed.window = std::array<double, 2>{302, 306};
    windowed.draco = true;
    const std::vector<std::pair<fs::path, SurfaceFileOptions>> cases{
        {dir.path() / "plain.glb", o}, {dir.path() / "draco.gltf", windowed}};
    std::vector<fs::path> files;
    for (const auto& [file, options] : cases)
        writeSurfaceFile(patches, file, options), files.push_back(file);
    const auto [rc, report] = validateGltf(files);
    EXPECT_EQ(rc, 0) << report;
    EXPECT_EQ(filesWithoutErrors(report), files.size()) << report;

    const std::vector<ColorPoint> inferno = namedColormap("inferno");
    for (const auto& [file, options] : cases) {
        SCOPED_TRACE(file.filename().string());
        const GltfDocument d = readGltf(file);
        const nlohmann::json& extras = d.json["asset"]["extras"];
        ASSERT_EQ(extras["fields"].size(), 2u);
        EXPECT_EQ(extras["fields"][0]["name"], "f");
        EXPECT_EQ(extras["fields"][0]["attribute"], "_f");
        EXPECT_EQ(extras["fields"][0]["units"], "K");
        EXPECT_EQ(extras["fields"][0]["range"], nlohmann::json::array({lo, hi}));
        EXPECT_EQ(extras["fields"][1]["components"], 3);
        EXPECT_EQ(extras["fields"][1]["componentRanges"].size(), 3u);
        EXPECT_EQ(extras["colors"]["field"], "f");
        EXPECT_EQ(extras["colors"]["colormap"], "inferno");
        const double wlo = options.window ? (*options.window)[0] : lo;
        const double whi = options.window ? (*options.window)[1] : hi;
        EXPECT_EQ(extras["colors"]["window"], nlohmann::json::array({wlo, whi}));
        EXPECT_EQ(d.json["materials"][0]["pbrMetallicRoughness"]["metallicFactor"], 0.0);
        for (std::size_t i = 0; i < patches.size(); ++i) {
            const nlohmann::json& prim = d.json["meshes"][i]["primitives"][0];
            EXPECT_EQ(prim["material"], 0);
            const Vec3 t{d.json["nodes"][i]["translation"][0], d.json["nodes"][i]["translation"][1],
                         d.json["nodes"][i]["translation"][2]};
            const Attribute values = readAttribute(d, prim, "_f");
            const Attribute colors = readAttribute(d, prim, "COLOR_0");
            const Attribute position = readAttribute(d, prim, "_position");
            ASSERT_EQ(values.values.size(), patches[i].points.size());
            ASSERT_EQ(colors.values.size(), values.values.size());
            const SurfacePatch& s = patches[i];
            for (std::size_t v = 0; v < values.values.size(); ++v) {
                // the point it is (Draco quantises positions and reorders them): the nearest
                const Vec3 p = values.positions[v] + t;
                std::size_t nearest = 0;
                for (std::size_t j = 1; j < s.points.size(); ++j)
                    if (norm(s.points[j] - p) < norm(s.points[nearest] - p)) nearest = j;
                ASSERT_LT(norm(s.points[nearest] - p), 1e-3);
                // the values as they are, in float
                EXPECT_EQ(values.values[v][0], static_cast<float>(s.fields[0].values[nearest]));
                for (std::size_t k = 0; k < 3; ++k)
                    EXPECT_EQ(position.values[v][k],
                              static_cast<float>(s.fields[1].values[3 * nearest + k]));
                // COLOR_0: the colour map's sRGB colour of the value, in linear RGB
                const double x = std::clamp((values.values[v][0] - wlo) / (whi - wlo), 0.0, 1.0);
                const std::array<double, 3> srgb = colorAt(inferno, x);
                for (int k = 0; k < 3; ++k) {
                    const double linear = srgb[k] <= 0.04045
                                              ? srgb[k] / 12.92
                                              : std::pow((srgb[k] + 0.055) / 1.055, 2.4);
                    EXPECT_NEAR(colors.values[v][k] / 65535.0, linear, 2e-5);
                }
                EXPECT_EQ(colors.values[v][3], 65535);
            }
        }
    }
    // a colour field the surfaces do not carry, a bad window: errors, nothing written
    SurfaceFileOptions bad = o;
    bad.colorField = "g";
    EXPECT_THROW(writeSurfaceFile(patches, dir.path() / "bad.glb", bad), std::invalid_argument);
    bad = o;
    bad.window = std::array<double, 2>{1, 1};
    EXPECT_THROW(writeSurfaceFile(patches, dir.path() / "bad.glb", bad), std::invalid_argument);
    EXPECT_FALSE(fs::exists(dir.path() / "bad.glb"));
}

TEST(SurfaceExport, DecimationKeepsTheBoundaryClosedFlatAndItsValues) {
    const PolyMesh m = boxWithFields();
    const std::vector<Field> at = fieldsAtPoints(m, std::vector<std::string>{"f"});
    const std::vector<SurfacePatch> full = boundarySurfaces(m, triangulateFaces(m), {}, at);
    std::vector<SurfacePatch> fewer = full;
    decimateSurfaces(fewer, 0.3);
    const Totals before = totals(full), after = totals(fewer);
    EXPECT_LT(after.triangles, before.triangles / 2);
    EXPECT_GT(after.triangles, 0u);
    EXPECT_NEAR(after.area, before.area, 1e-12 * before.area) << "planar patches keep their area";
    // closed: every edge, over the patches sharing the mesh's points, once each way
    std::map<std::pair<Label, Label>, int> directed;
    for (const SurfacePatch& s : fewer) {
        EXPECT_EQ(s.fields.size(), 1u);
        for (std::size_t i = 0; i < s.points.size(); ++i) {
            EXPECT_NEAR(s.fields[0].values[i], fOf(s.points[i]), 1e-12) << "a value moved";
            EXPECT_NE(s.meshPoints[i], SurfacePatch::kNoPoint) << "(a box's centroids go)";
        }
        for (const auto& t : s.triangles)
            for (int k = 0; k < 3; ++k)
                ++directed[{s.meshPoints[t[k]], s.meshPoints[t[(k + 1) % 3]]}];
    }
    std::size_t open = 0;
    for (const auto& [e, n] : directed)
        open += n != 1 || !directed.contains({e.second, e.first});
    EXPECT_EQ(open, 0u);
    EXPECT_THROW(decimateSurfaces(fewer, 0), std::invalid_argument);
    EXPECT_THROW(decimateSurfaces(fewer, 1.5), std::invalid_argument);
}

TEST(SurfaceExport, TrianglesOfNoAreaStillPassTheValidator) {
    // a collapsed face's fan (its points in a line) gives points without a normal; glTF wants a
    // unit normal at every point
    SurfacePatch s;
    s.name = "collapsed";
    s.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}, {3, 0, 0}, {4, 0, 0}};
    s.meshPoints = {0, 1, 2, 3, 4, 5};
    s.triangles = {{0, 1, 2}, {3, 4, 5}};
    test::ScratchDir dir("tmp-surface-collapsed");
    std::vector<fs::path> files{dir.path() / "plain.glb", dir.path() / "draco.glb"};
    SurfaceFileOptions o;
    o.draco = false;
    writeSurfaceFile(std::vector<SurfacePatch>{s}, files[0], o);
    writeSurfaceFile(std::vector<SurfacePatch>{s}, files[1]);
    const auto [rc, report] = validateGltf(files);
    EXPECT_EQ(rc, 0) << report;
    EXPECT_EQ(filesWithoutErrors(report), files.size()) << report;
}
