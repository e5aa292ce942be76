// The VTU/VTM writer as VTK itself sees its files, and the .tsfsl importer.
//
// Generated meshes (HardCaseMeshes.hpp): VTK's reader reads each file; a cell is a VTK standard
// cell exactly where checkMesh's shape is a standard one (CellShape.hpp), and VTK's own volume
// of it (vtkMeshQuality, which gives 0 for polyhedra and a negative or wrong volume for a
// misordered cell; and the faces VTK defines for the cell) is positive and equals the mesh's; the
// .vtm holds one block per patch with the patch's faces, readVtk gives names and types back, and
// the patch entries a .vtm drops are reported. A .vtu written in each mode (compressed, raw,
// ASCII) and read back by readVtk keeps the mesh's cells, fields and boundary; bad meshes and
// paths are errors. A .tsfsl file read back gives the source's cells, volumes and fields within
// the file's float32 grid; a damaged one an error naming the file.
//
// With OpenFOAM (registered per import case by tests/CMakeLists.txt):
//   test_vtu_writer foam CASE   CASE as written by us and by foamToVTK (CASE/VTK/CASE_0.vtm,
//                               scripts/export-sample-case.sh): the same VTK type per cell,
//                               volumes per cell and in total, patch blocks and their faces.
#include "support/CheckMeshLog.hpp"
#include "support/HardCaseMeshes.hpp"
#include "support/MeshExpectations.hpp"
#include "support/MeshGenerators.hpp"
#include "support/TestSupport.hpp"
#include "support/VtkCellVolumes.hpp"
#include "tsfsl/builder/TsfslExporter.hpp"
#include "tsfsl/converters/ImportError.hpp"
#include "tsfsl/converters/MeshReader.hpp"
#include "tsfsl/converters/TsfslImporter.hpp"
#include "tsfsl/converters/VtkReader.hpp"
#include "tsfsl/converters/VtuWriter.hpp"
#include "tsfsl/mesh/CellShape.hpp"
#include "tsfsl/mesh/Geometry.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <iomanip>
#include <iostream>
#include <iterator>
#include <map>
#include <string>
#include <system_error>
#include <vector>
#include <vtkCellArray.h>
#include <vtkCompositeDataSet.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkInformation.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLMultiBlockDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>

namespace fs = std::filesystem;
using namespace tsfsl;
using test::ScratchDir;

namespace {

fs::path gCaseDir; // foam mode

vtkSmartPointer<vtkUnstructuredGrid> readGrid(const fs::path& file) {
    vtkNew<vtkXMLUnstructuredGridReader> r;
    r->SetFileName(file.c_str());
    r->Update();
    EXPECT_EQ(r->GetErrorCode(), 0) << file;
    return r->GetOutput();
}

vtkSmartPointer<vtkMultiBlockDataSet> readMultiblock(const fs::path& file) {
    vtkNew<vtkXMLMultiBlockDataReader> r;
    r->SetFileName(file.c_str());
    r->Update();
    EXPECT_EQ(r->GetErrorCode(), 0) << file;
    return vtkMultiBlockDataSet::SafeDownCast(r->GetOutput());
}

std::string blockName(vtkMultiBlockDataSet* mb, unsigned i) {
    vtkInformation* info = mb->GetMetaData(i);
    const char* n = info ? info->Get(vtkCompositeDataSet::NAME()) : nullptr;
    return n ? n : "";
}

// The VTK type a cell of this checkMesh shape should have (foamToVTK's choice).
int expectedVtkType(CellShape s) {
    switch (s) {
    case CellShape::Hexahedron:
        return VTK_HEXAHEDRON;
    case CellShape::Prism:
        return VTK_WEDGE;
    case CellShape::Pyramid:
        return VTK_PYRAMID;
    case CellShape::Tetrahedron:
        return VTK_TETRA;
    default:
        return VTK_POLYHEDRON;
    }
}

// The volume VTK gives a cell: vtkCellSizeFilter's for standard cells, the face stream's for
// polyhedra (VTK's triangulation of a non-convex polyhedron is not to be trusted).
double vtkVolume(const test::VtkVolumes& v, vtkUnstructuredGrid* g, vtkIdType c) {
    return g->GetCellType(c) == VTK_POLYHEDRON ? v.faces[static_cast<std::size_t>(c)]
                                               : v.size[static_cast<std::size_t>(c)];
}

// --- generated meshes ---------------------------------------------------------------------------

struct Case {
    std::string name;
    PolyMesh mesh;
    bool planar; // every face planar: VTK's volumes are exact
};

std::vector<Case> generatedCases() {
    const auto graded = test::hard::gradedCoords(4, 3.0);
    const auto even = test::hard::uniformCoords(3, 0, 0.5);
    std::vector<Case> cs;
    cs.push_back({"graded hexahedra", test::hard::rectilinearHex(graded, even, graded), true});
    cs.push_back({"tetrahedra", test::hard::tetGrid(graded, even, even), true});
    cs.push_back({"prisms", test::hard::prismGrid(graded, even, graded), true});
    cs.push_back({"pyramids", test::hard::pyramidGrid(even, graded, even), true});
    cs.push_back({"jittered hexahedra", test::hard::hexBox(4, 3, 3, 0.2, 7), false});
    cs.push_back({"polyhedra (split edges)",
                  test::hard::subdivideEdges(test::hard::hexBox(3, 3, 2, 0.1, 3), 0.3, 0.1, 5),
                  false});
    cs.push_back({"non-convex polyhedra", test::hard::lCells(2, 0.1, 9), false});
    return cs;
}

TEST(VtuCells, StandardShapesAsVtkCellsWithVtksOwnVolumes) {
    for (const Case& k : generatedCases()) {
        SCOPED_TRACE(k.name);
        ScratchDir dir("tmp-vtu-cells");
        const fs::path file = dir.path() / "mesh.vtu";
        VtuWriteReport report;
        writeVtu(k.mesh, file, {}, &report);
        const auto grid = readGrid(file);
        ASSERT_EQ(grid->GetNumberOfCells(), k.mesh.nCells);
        ASSERT_EQ(grid->GetNumberOfPoints(), k.mesh.nPoints());

        const MeshGeometry geo = computeMeshGeometry(k.mesh);
        const test::VtkVolumes vols = test::vtkCellVolumes(grid);
        std::map<int, std::int64_t> types;
        for (Label c = 0; c < k.mesh.nCells; ++c) {
            const int type = grid->GetCellType(c);
            ++types[type];
            const CellShape shape = classifyCell(k.mesh, geo.cellFaces, c);
            ASSERT_EQ(type, expectedVtkType(shape)) << "cell " << c << ": " << cellShapeName(shape);
            const double v = geo.cells[static_cast<std::size_t>(c)].volume;
            const auto cu = static_cast<std::size_t>(c);
            // VTK's faces of the cell (its face tables for standard cells) close up around it,
            // outward: the cell's own volume, exactly for planar faces
            EXPECT_NEAR(vols.faces[cu], v, (k.planar ? 1e-12 : 2e-2) * v) << "cell " << c;
            if (type == VTK_POLYHEDRON) continue;
            // vtkMeshQuality's volume where VTK 9.1 has one, else 0 (checked as positive too)
            const bool verdict = type == VTK_TETRA || type == VTK_HEXAHEDRON;
            const double quality = verdict ? vols.quality[cu] : vols.size[cu];
            ASSERT_GT(vols.size[cu], 0) << "cell " << c << " as VTK type " << type;
            ASSERT_GT(quality, 0) << "cell " << c << " as VTK type " << type;
            if (k.planar) {
                EXPECT_NEAR(vols.size[cu], v, 1e-12 * v) << "cell " << c;
                EXPECT_NEAR(quality, v, 1e-12 * v) << "cell " << c;
            }
        }
        EXPECT_EQ(report.hexahedra, types[VTK_HEXAHEDRON]);
        EXPECT_EQ(report.wedges, types[VTK_WEDGE]);
        EXPECT_EQ(report.pyramids, types[VTK_PYRAMID]);
        EXPECT_EQ(report.tetrahedra, types[VTK_TETRA]);
        EXPECT_EQ(report.polyhedra, types[VTK_POLYHEDRON]);
        // and our reader gives the mesh back
        const PolyMesh back = readVtk(file);
        EXPECT_EQ(back.nCells, k.mesh.nCells);
        EXPECT_EQ(back.nInternalFaces, k.mesh.nInternalFaces);
        EXPECT_EQ(back.nFaces(), k.mesh.nFaces());
    }
}

TEST(VtuCells, VtksVolumesSeeAMisorderedCell) {
    // the measures above can fail: each standard cell mirrored (two of its points swapped, as a
    // writer that got VTK's order wrong would give it) has a negative volume
    const auto graded = test::hard::gradedCoords(2, 2.0);
    const std::map<int, std::pair<int, int>> swap = {
        {VTK_HEXAHEDRON, {1, 3}}, {VTK_WEDGE, {1, 2}}, {VTK_PYRAMID, {1, 3}}, {VTK_TETRA, {1, 2}}};
    for (const PolyMesh& m : {test::hard::rectilinearHex(graded, graded, graded),
                              test::hard::prismGrid(graded, graded, graded),
                              test::hard::pyramidGrid(graded, graded, graded),
                              test::hard::tetGrid(graded, graded, graded)}) {
        ScratchDir dir("tmp-vtu-mirror");
        writeVtu(m, dir.path() / "m.vtu");
        const auto grid = readGrid(dir.path() / "m.vtu");
        const int type = grid->GetCellType(0);
        ASSERT_TRUE(swap.contains(type)) << type;
        vtkNew<vtkIdList> ids;
        grid->GetCellPoints(0, ids);
        auto [a, b] = swap.at(type);
        const vtkIdType t = ids->GetId(a);
        ids->SetId(a, ids->GetId(b)), ids->SetId(b, t);
        if (type == VTK_HEXAHEDRON || type == VTK_WEDGE) { // the opposite face too
            const int n = type == VTK_HEXAHEDRON ? 4 : 3;
            const vtkIdType u = ids->GetId(a + n);
            ids->SetId(a + n, ids->GetId(b + n)), ids->SetId(b + n, u);
        }
        vtkNew<vtkUnstructuredGrid> one;
        one->SetPoints(grid->GetPoints());
        one->InsertNextCell(type, ids);
        const test::VtkVolumes v = test::vtkCellVolumes(one);
        EXPECT_LT(v.size[0], 0) << "VTK type " << type;
        EXPECT_LT(v.faces[0], 0) << "VTK type " << type;
        if (type == VTK_TETRA || type == VTK_HEXAHEDRON) {
            EXPECT_LT(v.quality[0], 0) << "VTK type " << type;
        }
    }
}

TEST(VtuCells, EveryStandardShapeIsMet) {
    // the cases above cover each VTK type (else the test above proves less than it says)
    std::map<CellShape, std::int64_t> seen;
    for (const Case& k : generatedCases()) {
        const auto counts = countCellShapes(k.mesh, buildCellFaces(k.mesh));
        for (int s = 0; s < kCellShapeCount; ++s)
            seen[static_cast<CellShape>(s)] += counts[static_cast<std::size_t>(s)];
    }
    for (CellShape s : {CellShape::Hexahedron, CellShape::Prism, CellShape::Pyramid,
                        CellShape::Tetrahedron, CellShape::Polyhedron})
        EXPECT_GT(seen[s], 0) << cellShapeName(s);
}

TEST(VtuCells, VtuNamesThePatchesItCannotHold) {
    ScratchDir dir("tmp-vtu");
    const PolyMesh box = test::hard::hexBox(2, 2, 2);
    VtuWriteReport report;
    writeVtu(box, dir.path() / "box.vtu", {}, &report);
    ASSERT_EQ(report.warnings.size(), 1u);
    EXPECT_NE(report.warnings[0].find("patches not written"), std::string::npos);
    for (const Patch& p : box.patches)
        EXPECT_NE(report.warnings[0].find(p.name), std::string::npos) << p.name;
    const auto grid = readGrid(dir.path() / "box.vtu");
    auto* names =
        vtkStringArray::SafeDownCast(grid->GetFieldData()->GetAbstractArray("PatchNames"));
    ASSERT_NE(names, nullptr);
    ASSERT_EQ(names->GetNumberOfValues(), static_cast<vtkIdType>(box.patches.size()));
    EXPECT_EQ(names->GetValue(0), box.patches[0].name);
}

// --- multiblock ---------------------------------------------------------------------------------

PolyMesh patchedBox() {
    PolyMesh m = test::hard::hexBox(3, 2, 2, 0.1, 4);
    m.patches[0].name = "in let/1"; // no file name: the block keeps it
    m.patches[0].type = "cyclic";
    m.patches[0].entries = {{"neighbourPatch", "xMax"}, {"transform", "translational"}};
    m.patches[1].type = "wall";
    m.patches[1].entries = {{"inGroups", "List<word> 1(wall)"}};
    // an empty patch at the end
    m.patches.push_back({"unused", "empty", m.nFaces(), 0, {}});
    return m;
}

TEST(Vtm, OneBlockPerPatchAndBackThroughReadVtk) {
    ScratchDir dir("tmp-vtm");
    const PolyMesh m = patchedBox();
    const fs::path file = dir.path() / "box.vtm";
    VtuWriteReport report;
    writeVtm(m, file, {}, &report);
    // what a .vtm drops: the dictionary entries of the cyclic and the wall patch, by name
    ASSERT_EQ(report.warnings.size(), 1u);
    const std::string& w = report.warnings[0];
    EXPECT_NE(w.find("in let/1 (neighbourPatch, transform)"), std::string::npos) << w;
    EXPECT_NE(w.find("xMax (inGroups)"), std::string::npos) << w;
    EXPECT_EQ(w.find("yMin"), std::string::npos) << w;
    // nothing but the file and its directory (no temporary left)
    EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 2);

    const auto mb = readMultiblock(file);
    ASSERT_NE(mb, nullptr);
    ASSERT_EQ(mb->GetNumberOfBlocks(), 2u);
    EXPECT_EQ(blockName(mb, 0), "internal");
    EXPECT_EQ(blockName(mb, 1), "boundary");
    EXPECT_EQ(vtkUnstructuredGrid::SafeDownCast(mb->GetBlock(0))->GetNumberOfCells(), m.nCells);
    auto* boundary = vtkMultiBlockDataSet::SafeDownCast(mb->GetBlock(1));
    ASSERT_NE(boundary, nullptr);
    ASSERT_EQ(boundary->GetNumberOfBlocks(), m.patches.size());
    for (unsigned i = 0; i < boundary->GetNumberOfBlocks(); ++i) {
        const Patch& p = m.patches[i];
        EXPECT_EQ(blockName(boundary, i), p.name);
        auto* poly = vtkPolyData::SafeDownCast(boundary->GetBlock(i));
        ASSERT_NE(poly, nullptr) << p.name;
        EXPECT_EQ(poly->GetNumberOfPolys(), p.size) << p.name;
        // cell fields on the faces, as foamToVTK writes them
        if (p.size > 0) {
            EXPECT_NE(poly->GetCellData()->GetArray("cellId"), nullptr) << p.name;
        }
    }

    VtkFileInfo info;
    const PolyMesh back = readVtk(file, {}, &info);
    EXPECT_EQ(back.nCells, m.nCells);
    EXPECT_EQ(back.nFaces(), m.nFaces());
    ASSERT_EQ(back.patches.size(), m.patches.size());
    for (std::size_t i = 0; i < m.patches.size(); ++i) {
        EXPECT_EQ(back.patches[i].name, m.patches[i].name);
        EXPECT_EQ(back.patches[i].type, m.patches[i].type);
        EXPECT_EQ(back.patches[i].size, m.patches[i].size) << m.patches[i].name;
    }

    // written again over itself: the same; a directory of someone else's is left alone
    writeVtm(m, file);
    EXPECT_EQ(readVtk(file).patches.size(), m.patches.size());
    fs::create_directories(dir.path() / "other");
    std::ofstream(dir.path() / "other" / "notes.txt") << "mine\n";
    EXPECT_THROW(writeVtm(m, dir.path() / "other.vtm"), std::system_error);
    EXPECT_TRUE(fs::exists(dir.path() / "other" / "notes.txt"));
    EXPECT_FALSE(fs::exists(dir.path() / "other.vtm"));
}

TEST(Vtm, PatchesOutsideTheBoundaryAreRefused) {
    ScratchDir dir("tmp-vtm");
    PolyMesh m = test::hard::hexBox(2, 2, 2);
    m.patches[0].start = 0; // internal faces
    EXPECT_THROW(writeVtm(m, dir.path() / "bad.vtm"), std::invalid_argument);
    EXPECT_TRUE(fs::is_empty(dir.path()));
}

// --- writeVtu round trips through readVtk ------------------------------------------------------

// Two hexahedra whose shared face is split into two triangles: polyhedra of 7 faces each.
PolyMesh splitFacePair() {
    PolyMesh m;
    for (int k = 0; k < 2; ++k)
        for (int j = 0; j < 2; ++j)
            for (int i = 0; i < 3; ++i)
                m.points.push_back({0.5 * i, 1.0 * j, 1.0 * k});
    const auto p = [](int i, int j, int k) { return static_cast<Label>(i + 3 * (j + 2 * k)); };
    // shared face x = 0.5, out of cell 0, split along its diagonal
    test::addFace(m, {p(1, 0, 0), p(1, 1, 0), p(1, 1, 1)}, 0, 1);
    test::addFace(m, {p(1, 0, 0), p(1, 1, 1), p(1, 0, 1)}, 0, 1);
    for (int c = 0; c < 2; ++c) {
        const int i = c;
        test::addFace(m, {p(i, 0, 0), p(i + 1, 0, 0), p(i + 1, 0, 1), p(i, 0, 1)}, c, kNoCell);
        test::addFace(m, {p(i, 1, 0), p(i, 1, 1), p(i + 1, 1, 1), p(i + 1, 1, 0)}, c, kNoCell);
        test::addFace(m, {p(i, 0, 0), p(i, 1, 0), p(i + 1, 1, 0), p(i + 1, 0, 0)}, c, kNoCell);
        test::addFace(m, {p(i, 0, 1), p(i + 1, 0, 1), p(i + 1, 1, 1), p(i, 1, 1)}, c, kNoCell);
    }
    test::addFace(m, {p(0, 0, 0), p(0, 0, 1), p(0, 1, 1), p(0, 1, 0)}, 0, kNoCell);
    test::addFace(m, {p(2, 0, 0), p(2, 1, 0), p(2, 1, 1), p(2, 0, 1)}, 1, kNoCell);
    m.nInternalFaces = 2;
    m.nCells = 2;
    m.patches.push_back({"walls", "wall", 2, 10});
    m.fields.push_back({"T", FieldCentring::Cell, 1, {1.5, -2.25}});
    return m;
}

class WriteVtu : public testing::TestWithParam<VtuWriteOptions> {};

TEST_P(WriteVtu, RoundTrip) {
    HexBoxOptions o;
    o.nx = 4, o.ny = 3, o.nz = 2, o.jitter = 0.2;
    for (const PolyMesh& source : {makeHexBox(o), splitFacePair()}) {
        ScratchDir dir("tmp-vtu");
        const fs::path path = dir.path() / "mesh.vtu";
        writeVtu(source, path, GetParam());
        // Atomic: nothing but the file is left.
        EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
        VtkFileInfo info;
        const PolyMesh m = readVtk(path, {}, &info);
        EXPECT_EQ(info.kind, "xml");
        EXPECT_EQ(info.reorientedCells, 0) << "faces are written out of each cell";
        EXPECT_EQ(m.nPoints(), source.nPoints());
        EXPECT_EQ(m.nFaces(), source.nFaces());
        EXPECT_EQ(m.nInternalFaces, source.nInternalFaces);
        test::expectClean(m);
        test::expectSameCells(m, source, GetParam().ascii ? 1e-9 : 1e-14);
        const auto boundaryArea = [](const PolyMesh& mesh) {
            double a = 0;
            for (const Patch& p : mesh.patches)
                a += test::patchArea(mesh, p);
            return a;
        };
        EXPECT_NEAR(boundaryArea(m), boundaryArea(source), 1e-9);
        ASSERT_EQ(m.fields.size(), source.fields.size());
        for (const Field& f : source.fields) {
            const Field* r = m.findField(f.name);
            ASSERT_NE(r, nullptr) << f.name;
            EXPECT_EQ(r->centring, f.centring);
            EXPECT_EQ(r->components, f.components);
            ASSERT_EQ(r->values.size(), f.values.size());
            for (std::size_t i = 0; i < f.values.size(); ++i)
                EXPECT_NEAR(r->values[i], f.values[i], GetParam().ascii ? 1e-9 : 0);
        }
        // Overwriting an existing file works the same way.
        writeVtu(source, path, GetParam());
        EXPECT_EQ(readVtk(path).nCells, source.nCells);
    }
}

INSTANTIATE_TEST_SUITE_P(
    Modes, WriteVtu,
    testing::Values(VtuWriteOptions{}, VtuWriteOptions{false, false}, VtuWriteOptions{true, false}),
    [](const auto& info) {
        return std::string(info.param.ascii ? "ascii" : info.param.compress ? "compressed" : "raw");
    });

TEST(WriteVtuErrors, MissingDirectoryAndInconsistentMesh) {
    ScratchDir dir("tmp-vtu");
    const PolyMesh box = makeHexBox({});
    try {
        writeVtu(box, dir.path() / "no" / "such" / "dir" / "mesh.vtu");
        ADD_FAILURE() << "no error";
    } catch (const std::system_error& e) {
        EXPECT_NE(std::string(e.what()).find("mesh.vtu"), std::string::npos) << e.what();
    }
    // VTK's writer cannot open its temporary file (no file can be made in /proc, even by
    // root): an error naming the file, nothing on stderr, nothing left behind.
    const fs::path blocked = "/proc/tsfsl-blocked.vtu";
    testing::internal::CaptureStderr();
    try {
        writeVtu(box, blocked);
        ADD_FAILURE() << "no error";
    } catch (const std::system_error& e) {
        EXPECT_NE(std::string(e.what()).find("blocked.vtu"), std::string::npos) << e.what();
    }
    EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
    EXPECT_FALSE(fs::exists(blocked));
    PolyMesh bad = box;
    bad.faceVertices[3] = 100000;
    EXPECT_THROW(writeVtu(bad, dir.path() / "bad.vtu"), std::invalid_argument);
    bad = box;
    bad.fields[0].values.pop_back();
    EXPECT_THROW(writeVtu(bad, dir.path() / "bad.vtu"), std::invalid_argument);
    EXPECT_FALSE(fs::exists(dir.path() / "bad.vtu"));
}

// --- .tsfsl read back ---------------------------------------------------------------------------

// A polyhedral mesh with a cell field and a point field linear in the coordinates, bricked small
// (cells cut by split planes are in several bricks, points shared between bricks).
PolyMesh tsfslSource() {
    PolyMesh m = test::hard::subdivideEdges(test::hard::hexBox(6, 5, 4, 0.15, 2), 0.3, 0.1, 8);
    m.fields.clear();
    Field t{"T", FieldCentring::Cell, 1, {}, {}, {}};
    for (Label c = 0; c < m.nCells; ++c)
        t.values.push_back(0.1 * c - 3);
    Field p{"p", FieldCentring::Point, 1, {}, {}, {}};
    for (const Vec3& x : m.points)
        p.values.push_back(x.x + 2 * x.y - 3 * x.z);
    m.fields = {t, p};
    return m;
}

fs::path writeTsfsl(const PolyMesh& m, const fs::path& file) {
    TsfslBuildOptions o;
    o.maxBrickCells = 20;
    exportTsfsl(m, {"generated", "generated", ""}, file, o);
    return file;
}

TEST(TsfslImport, CellsVolumesAndFieldsWithinTheFloat32Grid) {
    ScratchDir dir("tmp-tsfsl");
    const PolyMesh src = tsfslSource();
    const fs::path file = writeTsfsl(src, dir.path() / "m.tsfsl");
    TsfslImportInfo info;
    const PolyMesh m = readTsfslMesh(file, {}, &info);
    EXPECT_GT(info.bricks, 1);
    EXPECT_GT(info.duplicateCells, 0) << "no cell in two bricks: the merge is not tested";
    EXPECT_EQ(info.missingCells, 0);
    EXPECT_EQ(info.sourcePath, "generated");

    ASSERT_EQ(m.nCells, src.nCells);
    EXPECT_EQ(m.nInternalFaces, src.nInternalFaces);
    EXPECT_EQ(m.nFaces(), src.nFaces());
    EXPECT_EQ(m.nPoints(), src.nPoints()); // shared points merged across bricks, none lost
    ASSERT_EQ(m.patches.size(), 1u);       // the file holds no patches
    EXPECT_EQ(m.patches[0].size, m.nFaces() - m.nInternalFaces);

    // the grid: 2^-23 of the next power of two above the extent (1 here)
    const double g = std::ldexp(1.0, -23);
    const MeshGeometry gs = computeMeshGeometry(src), gm = computeMeshGeometry(m);
    const CellFaces& fs = gs.cellFaces;
    for (Label c = 0; c < m.nCells; ++c) {
        const auto cu = static_cast<std::size_t>(c);
        EXPECT_EQ(gm.cellFaces.count(c), fs.count(c)) << "cell " << c;
        EXPECT_NEAR(gm.cells[cu].volume, gs.cells[cu].volume, 1e-5 * gs.cells[cu].volume);
        EXPECT_LT(norm(gm.cells[cu].centre - gs.cells[cu].centre), 2 * g) << "cell " << c;
    }
    const Field* t = m.findField("T");
    const Field* p = m.findField("p");
    ASSERT_TRUE(t && p);
    ASSERT_EQ(t->centring, FieldCentring::Cell);
    ASSERT_EQ(p->centring, FieldCentring::Point);
    for (std::size_t c = 0; c < src.fields[0].values.size(); ++c)
        EXPECT_EQ(t->values[c], static_cast<double>(static_cast<float>(src.fields[0].values[c])));
    for (std::size_t i = 0; i < m.points.size(); ++i) {
        const Vec3& x = m.points[i];
        EXPECT_NEAR(p->values[i], x.x + 2 * x.y - 3 * x.z, 6 * g + 1e-6) << "point " << i;
    }

    // through readMesh (format detected), and asked for one field
    MeshSource source;
    MeshReadOptions ro;
    ro.fields = {"T"};
    const PolyMesh viaReader = readMesh(file, ro, &source);
    EXPECT_EQ(source.format, MeshFormat::Tsfsl);
    EXPECT_EQ(viaReader.nCells, m.nCells);
    ASSERT_EQ(viaReader.fields.size(), 1u);
    EXPECT_EQ(viaReader.fields[0].name, "T");
    ro.fields = {"U"};
    EXPECT_THROW((void)readMesh(file, ro), ImportError);

    // and on to a .vtu: the cells VTK sees have the source's volumes
    writeVtu(m, dir.path() / "m.vtu");
    const auto grid = readGrid(dir.path() / "m.vtu");
    const test::VtkVolumes vols = test::vtkCellVolumes(grid);
    double total = 0, srcTotal = 0;
    for (Label c = 0; c < m.nCells; ++c)
        total += vtkVolume(vols, grid, c), srcTotal += gs.cells[static_cast<std::size_t>(c)].volume;
    EXPECT_NEAR(total, srcTotal, 1e-4 * srcTotal);
}

TEST(TsfslImport, DamagedFilesGiveAnErrorNamingTheFile) {
    ScratchDir dir("tmp-tsfsl");
    const fs::path good = writeTsfsl(tsfslSource(), dir.path() / "m.tsfsl");
    std::string bytes;
    {
        std::ifstream in(good, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    const auto expectRefused = [&](const std::string& content, const std::string& name,
                                   const std::string& what) {
        const fs::path f = dir.path() / name;
        std::ofstream(f, std::ios::binary) << content;
        try {
            (void)readMesh(f);
            ADD_FAILURE() << name << ": no error";
        } catch (const ImportError& e) {
            const std::string msg = e.what();
            EXPECT_EQ(e.where(), ImportError::Where::Byte) << msg;
            EXPECT_NE(msg.find(f.string()), std::string::npos) << msg;
            EXPECT_NE(msg.find(what), std::string::npos) << msg;
        }
    };
    expectRefused(bytes.substr(0, bytes.size() / 2), "truncated.tsfsl", "byte");
    std::string flipped = bytes;
    flipped[bytes.size() / 3] = static_cast<char>(flipped[bytes.size() / 3] ^ 0x10);
    expectRefused(flipped, "flipped.tsfsl", "byte");
    expectRefused("not a tsfsl file at all, but long enough to have a header .............",
                  "text.tsfsl", "magic");
    expectRefused("", "empty.tsfsl", "byte 0");
}

// --- against foamToVTK --------------------------------------------------------------------------

TEST(VtuFoam, AgreesWithFoamToVtk) {
    const std::string name = gCaseDir.filename().string();
    const fs::path theirs = gCaseDir / "VTK" / (name + "_0.vtm");
    ASSERT_TRUE(fs::exists(theirs)) << theirs;
    const PolyMesh mesh = readMesh(gCaseDir);
    ScratchDir dir("tmp-vtu-foam");
    const fs::path ours = dir.path() / (name + ".vtm");
    writeVtm(mesh, ours);

    const auto og = readGrid(dir.path() / name / "internal.vtu");
    const auto tg = readGrid(theirs.parent_path() / (name + "_0") / "internal.vtu");
    ASSERT_EQ(og->GetNumberOfCells(), mesh.nCells);
    ASSERT_EQ(tg->GetNumberOfCells(), mesh.nCells) << "foamToVTK decomposed cells?";
    const test::VtkVolumes ov = test::vtkCellVolumes(og), tv = test::vtkCellVolumes(tg);
    const MeshGeometry geo = computeMeshGeometry(mesh);
    double oTotal = 0, tTotal = 0;
    std::map<int, std::int64_t> types;
    for (vtkIdType c = 0; c < og->GetNumberOfCells(); ++c) {
        ASSERT_EQ(og->GetCellType(c), tg->GetCellType(c)) << "cell " << c;
        ++types[og->GetCellType(c)];
        const double o = vtkVolume(ov, og, c), t = vtkVolume(tv, tg, c);
        ASSERT_GT(o, 0) << "cell " << c;
        // foamToVTK's points are float32
        EXPECT_NEAR(o, t, 1e-5 * std::abs(t)) << "cell " << c;
        if (og->GetCellType(c) != VTK_POLYHEDRON) { // OpenFOAM's volume of a standard cell
            EXPECT_NEAR(o, geo.cells[static_cast<std::size_t>(c)].volume, 1e-9 * o) << "cell " << c;
        }
        oTotal += o, tTotal += t;
    }
    EXPECT_NEAR(oTotal, tTotal, 1e-6 * tTotal);
    // and the types are checkMesh's shapes
    const test::CheckMeshLog log = test::parseCheckMeshLog(gCaseDir / "log.checkMesh");
    EXPECT_EQ(types[VTK_HEXAHEDRON], log.cellTypes.at("hexahedra"));
    EXPECT_EQ(types[VTK_WEDGE], log.cellTypes.at("prisms"));
    EXPECT_EQ(types[VTK_PYRAMID], log.cellTypes.at("pyramids"));
    EXPECT_EQ(types[VTK_TETRA], log.cellTypes.at("tetrahedra"));
    EXPECT_EQ(types[VTK_POLYHEDRON], log.cellTypes.at("polyhedra") + log.cellTypes.at("wedges") +
                                         log.cellTypes.at("tet wedges"));
    std::cout << std::setprecision(9) << name << ": total volume " << oTotal << " (ours), "
              << tTotal << " (foamToVTK); " << types[VTK_HEXAHEDRON] << " hexahedra, "
              << types[VTK_WEDGE] << " wedges, " << types[VTK_PYRAMID] << " pyramids, "
              << types[VTK_TETRA] << " tetrahedra, " << types[VTK_POLYHEDRON] << " polyhedra\n";

    // the boundary blocks: the same names and faces as foamToVTK's
    const auto omb = readMultiblock(ours), tmb = readMultiblock(theirs);
    auto* ob = vtkMultiBlockDataSet::SafeDownCast(omb->GetBlock(1));
    auto* tb = vtkMultiBlockDataSet::SafeDownCast(tmb->GetBlock(1));
    ASSERT_TRUE(ob && tb);
    ASSERT_EQ(blockName(omb, 1), blockName(tmb, 1));
    ASSERT_EQ(ob->GetNumberOfBlocks(), mesh.patches.size());
    ASSERT_LE(tb->GetNumberOfBlocks(), ob->GetNumberOfBlocks());
    std::map<std::string, vtkIdType> theirFaces;
    for (unsigned i = 0; i < tb->GetNumberOfBlocks(); ++i)
        if (auto* poly = vtkPolyData::SafeDownCast(tb->GetBlock(i)))
            theirFaces[blockName(tb, i)] = poly->GetNumberOfPolys();
    for (unsigned i = 0; i < ob->GetNumberOfBlocks(); ++i) {
        const Patch& p = mesh.patches[i];
        EXPECT_EQ(blockName(ob, i), p.name);
        const vtkIdType n = vtkPolyData::SafeDownCast(ob->GetBlock(i))->GetNumberOfPolys();
        EXPECT_EQ(n, p.size) << p.name;
        // foamToVTK leaves out the patches of type empty (2D cases' front and back), we do not
        if (const auto it = theirFaces.find(p.name); it != theirFaces.end())
            EXPECT_EQ(n, it->second) << p.name;
        else
            EXPECT_TRUE(p.type == "empty" || p.size == 0) << p.name << " not in foamToVTK's file";
    }
    const PolyMesh back = readVtk(ours);
    ASSERT_EQ(back.patches.size(), mesh.patches.size());
    for (std::size_t i = 0; i < mesh.patches.size(); ++i)
        EXPECT_EQ(back.patches[i].type, mesh.patches[i].type) << mesh.patches[i].name;
}

} // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    // no arguments: the generated-mesh tests (ctest discovers them); "foam CASE": the comparison
    // with foamToVTK's export of CASE
    std::vector<std::string> args(argv + 1, argv + argc);
    std::string filter = "-VtuFoam.*";
    if (args.size() == 2 && args[0] == "foam") {
        gCaseDir = args[1];
        filter = "VtuFoam.*";
    } else if (!args.empty()) {
        std::cerr << "usage: test_vtu_writer [foam CASE]\n";
        return 2;
    }
    if (GTEST_FLAG_GET(filter) == "*") GTEST_FLAG_SET(filter, filter);
    return RUN_ALL_TESTS();
}
