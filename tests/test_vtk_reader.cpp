// VTK importer: meshes written by VTK's own writers (legacy 4.2 / 5.1, ASCII and binary; XML
// ASCII, inline binary, appended, compressed; multiblock with patch polydata), read back and
// compared with their source; then bad input, each refused with an ImportError that names the
// file, and without VTK printing anything. (writeVtu's round trips: test_vtu_writer.cpp.)
#include "support/MeshExpectations.hpp"
#include "support/MeshGenerators.hpp"
#include "support/TestSupport.hpp"
#include "tsfsl/converters/ImportError.hpp"
#include "tsfsl/converters/VtkReader.hpp"
#include "tsfsl/converters/VtuWriter.hpp"
#include "tsfsl/mesh/Geometry.hpp"

#if !__has_include(<vtkUnstructuredGrid.h>)
#error                                                                                             \
    "test_vtk_reader writes its inputs with VTK: link it with VTK::CommonCore VTK::CommonDataModel VTK::IOLegacy VTK::IOXML"
#endif

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <gtest/gtest.h>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <tuple>
#include <vector>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkGenericCell.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridWriter.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

// VTK 9.1's XML reader leaks the arrays it converted when it finds that "faces" and
// "faceoffsets" disagree (its error path): not ours to fix, and the bad-input tests hit it. The
// suppression needs whole stacks, which VTK (built without frame pointers) only gives to the slow
// unwinder. Both hooks are read by the sanitizers only.
extern "C" const char* __lsan_default_suppressions() {
    return "leak:vtkXMLUnstructuredDataReader::ReadFaceArray\n";
}
extern "C" const char* __asan_default_options() {
    return "fast_unwind_on_malloc=0";
}

namespace {

using namespace tsfsl;
namespace fs = std::filesystem;
using test::expectClean;
using test::expectSameCells;
using test::ScratchDir;

// --- building grids ---------------------------------------------------------------------------

Vec3 newell(const std::vector<Vec3>& pts, const std::vector<vtkIdType>& loop) {
    Vec3 n;
    for (std::size_t i = 0; i < loop.size(); ++i) {
        const Vec3& a = pts[static_cast<std::size_t>(loop[i])];
        const Vec3& b = pts[static_cast<std::size_t>(loop[(i + 1) % loop.size()])];
        n += cross(a, b);
    }
    return n * 0.5;
}

Vec3 centreOf(const std::vector<Vec3>& pts, const std::vector<vtkIdType>& ids) {
    Vec3 c;
    for (vtkIdType i : ids)
        c += pts[static_cast<std::size_t>(i)];
    return c / static_cast<double>(ids.size());
}

// A vtkUnstructuredGrid under construction, with double points, plus the fields every test
// grid carries: "cellId" (the VTK cell index) and "position" (the point coordinates).
struct GridBuilder {
    std::vector<Vec3> points;
    std::vector<int> types;
    std::vector<std::vector<vtkIdType>> cells;                  // points, or faces flattened
    std::vector<std::vector<std::vector<vtkIdType>>> polyFaces; // per cell; empty if standard
    std::map<std::string, std::vector<int>> intCellArrays;      // extra cell arrays

    void add(int type, std::vector<vtkIdType> ids) {
        types.push_back(type);
        cells.push_back(std::move(ids));
        polyFaces.emplace_back();
    }
    void addPolyhedron(std::vector<std::vector<vtkIdType>> faces) {
        std::vector<vtkIdType> distinct;
        for (const auto& f : faces)
            for (vtkIdType v : f)
                if (std::find(distinct.begin(), distinct.end(), v) == distinct.end())
                    distinct.push_back(v);
        types.push_back(VTK_POLYHEDRON);
        cells.push_back(std::move(distinct));
        polyFaces.push_back(std::move(faces));
    }
    [[nodiscard]] vtkIdType nCells() const { return static_cast<vtkIdType>(types.size()); }

    [[nodiscard]] vtkSmartPointer<vtkUnstructuredGrid> build(bool floatPoints = false) const {
        auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
        auto pts = vtkSmartPointer<vtkPoints>::New();
        pts->SetDataType(floatPoints ? VTK_FLOAT : VTK_DOUBLE);
        for (const Vec3& p : points)
            pts->InsertNextPoint(p.x, p.y, p.z);
        grid->SetPoints(pts);
        grid->AllocateEstimate(nCells(), 8);
        for (std::size_t c = 0; c < types.size(); ++c) {
            if (types[c] == VTK_POLYHEDRON) {
                std::vector<vtkIdType> stream;
                for (const auto& f : polyFaces[c]) {
                    stream.push_back(static_cast<vtkIdType>(f.size()));
                    stream.insert(stream.end(), f.begin(), f.end());
                }
                grid->InsertNextCell(VTK_POLYHEDRON, static_cast<vtkIdType>(cells[c].size()),
                                     cells[c].data(), static_cast<vtkIdType>(polyFaces[c].size()),
                                     stream.data());
            } else {
                grid->InsertNextCell(types[c], static_cast<vtkIdType>(cells[c].size()),
                                     cells[c].data());
            }
        }
        auto cellId = vtkSmartPointer<vtkDoubleArray>::New();
        cellId->SetName("cellId");
        for (vtkIdType c = 0; c < nCells(); ++c)
            cellId->InsertNextValue(static_cast<double>(c));
        grid->GetCellData()->AddArray(cellId);
        for (const auto& [name, values] : intCellArrays) {
            auto a = vtkSmartPointer<vtkIntArray>::New();
            a->SetName(name.c_str());
            for (int v : values)
                a->InsertNextValue(v);
            grid->GetCellData()->AddArray(a);
        }
        auto position = vtkSmartPointer<vtkDoubleArray>::New();
        position->SetName("position");
        position->SetNumberOfComponents(3);
        for (const Vec3& p : points)
            position->InsertNextTuple3(p.x, p.y, p.z);
        grid->GetPointData()->AddArray(position);
        // An array that is no field (9 components) and must be skipped.
        auto tensor = vtkSmartPointer<vtkDoubleArray>::New();
        tensor->SetName("tensor");
        tensor->SetNumberOfComponents(9);
        tensor->SetNumberOfTuples(static_cast<vtkIdType>(points.size()));
        tensor->Fill(1.0);
        grid->GetPointData()->AddArray(tensor);
        return grid;
    }
};

// The hex box's cells as VTK cells of one kind.
enum class Kind { Hexahedron, Voxel, Tetra, Wedge, Pyramid, Polyhedron, MixedPolyhedron };

std::string kindName(Kind k) {
    switch (k) {
    case Kind::Hexahedron:
        return "Hexahedron";
    case Kind::Voxel:
        return "Voxel";
    case Kind::Tetra:
        return "Tetra";
    case Kind::Wedge:
        return "Wedge";
    case Kind::Pyramid:
        return "Pyramid";
    case Kind::Polyhedron:
        return "Polyhedron";
    case Kind::MixedPolyhedron:
        return "MixedPolyhedron";
    }
    return "?";
}

HexBoxOptions boxOptions(Kind k) {
    HexBoxOptions o;
    o.nx = 3, o.ny = 3, o.nz = 2;
    o.jitter = k == Kind::Voxel ? 0.0
               : k == Kind::Hexahedron || k == Kind::Polyhedron || k == Kind::MixedPolyhedron
                   ? 0.2
                   : 0.05;
    o.seed = 7;
    return o;
}

// The 8 points of box cell (i, j, k) in VTK hexahedron order.
std::array<vtkIdType, 8> hexCorners(const HexBoxOptions& o, int i, int j, int k) {
    const auto p = [&](int a, int b, int c) {
        return static_cast<vtkIdType>(a + (o.nx + 1) * (b + (o.ny + 1) * c));
    };
    return {p(i, j, k),     p(i + 1, j, k),     p(i + 1, j + 1, k),     p(i, j + 1, k),
            p(i, j, k + 1), p(i + 1, j, k + 1), p(i + 1, j + 1, k + 1), p(i, j + 1, k + 1)};
}

// A hexahedron's faces (local numbers), each turned to point out of the cell by geometry
// alone (independent of the reader's tables).
std::vector<std::vector<vtkIdType>> outwardHexFaces(const std::vector<Vec3>& pts,
                                                    const std::array<vtkIdType, 8>& h) {
    static const int quads[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                    {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    const Vec3 centre = centreOf(pts, {h.begin(), h.end()});
    std::vector<std::vector<vtkIdType>> out;
    for (const auto& q : quads) {
        std::vector<vtkIdType> f = {h[q[0]], h[q[1]], h[q[2]], h[q[3]]};
        if (dot(newell(pts, f), centreOf(pts, f) - centre) < 0) std::reverse(f.begin(), f.end());
        out.push_back(f);
    }
    return out;
}

double tetVolume(const std::vector<Vec3>& p, vtkIdType a, vtkIdType b, vtkIdType c, vtkIdType d) {
    const auto at = [&](vtkIdType i) { return p[static_cast<std::size_t>(i)]; };
    return dot(cross(at(b) - at(a), at(c) - at(a)), at(d) - at(a)) / 6;
}

struct BoxGrid {
    PolyMesh box; // the source, for comparison
    GridBuilder cells;
    Label reoriented = 0; // cells written with some faces inward
};

BoxGrid boxGrid(Kind kind) {
    const HexBoxOptions o = boxOptions(kind);
    BoxGrid g;
    g.box = makeHexBox(o);
    GridBuilder& b = g.cells;
    b.points = g.box.points;
    int cell = 0;
    for (int k = 0; k < o.nz; ++k)
        for (int j = 0; j < o.ny; ++j)
            for (int i = 0; i < o.nx; ++i, ++cell) {
                const auto h = hexCorners(o, i, j, k);
                switch (kind) {
                case Kind::Hexahedron:
                    b.add(VTK_HEXAHEDRON, {h.begin(), h.end()});
                    break;
                case Kind::Voxel: // x fastest, then y, then z
                    b.add(VTK_VOXEL, {h[0], h[1], h[3], h[2], h[4], h[5], h[7], h[6]});
                    break;
                case Kind::Tetra: {
                    // Kuhn's six tetrahedra along the diagonal 0-6: conforming between cells.
                    const int local[2][2][2] = {{{0, 4}, {3, 7}}, {{1, 5}, {2, 6}}}; // [x][y][z]
                    int perm[3] = {0, 1, 2};
                    do {
                        int at[3] = {0, 0, 0};
                        std::vector<vtkIdType> t = {h[0]};
                        for (int s = 0; s < 3; ++s) {
                            at[perm[s]] = 1;
                            t.push_back(h[static_cast<std::size_t>(local[at[0]][at[1]][at[2]])]);
                        }
                        if (tetVolume(b.points, t[0], t[1], t[2], t[3]) < 0) std::swap(t[1], t[2]);
                        b.add(VTK_TETRA, t);
                    } while (std::next_permutation(perm, perm + 3));
                    break;
                }
                case Kind::Wedge: {
                    // Two prisms split along the diagonal plane 0-2-6-4.
                    for (const auto& tri : {std::array<int, 3>{0, 1, 2}, {0, 2, 3}}) {
                        std::vector<vtkIdType> bottom, top;
                        for (int v : tri)
                            bottom.push_back(h[static_cast<std::size_t>(v)]),
                                top.push_back(h[static_cast<std::size_t>(v + 4)]);
                        // VTK: the bottom triangle's normal points away from the top.
                        if (dot(newell(b.points, bottom),
                                centreOf(b.points, top) - centreOf(b.points, bottom)) > 0)
                            std::swap(bottom[1], bottom[2]), std::swap(top[1], top[2]);
                        b.add(VTK_WEDGE, {bottom[0], bottom[1], bottom[2], top[0], top[1], top[2]});
                    }
                    break;
                }
                case Kind::Pyramid: {
                    // Six pyramids from the hexahedron's faces to its centre (an added point).
                    const auto apex = static_cast<vtkIdType>(b.points.size());
                    b.points.push_back(centreOf(b.points, {h.begin(), h.end()}));
                    for (auto f : outwardHexFaces(b.points, h)) {
                        std::reverse(f.begin(), f.end()); // VTK: base normal towards the apex
                        b.add(VTK_PYRAMID, {f[0], f[1], f[2], f[3], apex});
                    }
                    break;
                }
                case Kind::Polyhedron:
                case Kind::MixedPolyhedron: {
                    auto faces = outwardHexFaces(b.points, h);
                    if (kind == Kind::MixedPolyhedron) {
                        if (cell % 3 == 0) { // two faces inward
                            std::reverse(faces[1].begin(), faces[1].end());
                            std::reverse(faces[4].begin(), faces[4].end());
                            ++g.reoriented;
                        } else if (cell % 7 == 1) { // all inward: a negative volume
                            for (auto& f : faces)
                                std::reverse(f.begin(), f.end());
                            ++g.reoriented;
                        }
                    }
                    // Also rotate the loops: matching must not depend on the first vertex.
                    for (auto& f : faces)
                        std::rotate(f.begin(), f.begin() + (cell % 4), f.end());
                    b.addPolyhedron(faces);
                    break;
                }
                }
            }
    return g;
}

// --- writing grids ------------------------------------------------------------------------------

enum class Flavour {
    Legacy42Ascii,
    Legacy42Binary,
    Legacy51Ascii,
    Legacy51Binary,
    XmlAscii,
    XmlBinary,
    XmlAppended,
    XmlCompressed
};

std::string flavourName(Flavour f) {
    switch (f) {
    case Flavour::Legacy42Ascii:
        return "Legacy42Ascii";
    case Flavour::Legacy42Binary:
        return "Legacy42Binary";
    case Flavour::Legacy51Ascii:
        return "Legacy51Ascii";
    case Flavour::Legacy51Binary:
        return "Legacy51Binary";
    case Flavour::XmlAscii:
        return "XmlAscii";
    case Flavour::XmlBinary:
        return "XmlBinary";
    case Flavour::XmlAppended:
        return "XmlAppended";
    case Flavour::XmlCompressed:
        return "XmlCompressed";
    }
    return "?";
}

bool isLegacy(Flavour f) {
    return f <= Flavour::Legacy51Binary;
}
bool isAscii(Flavour f) {
    return f == Flavour::Legacy42Ascii || f == Flavour::Legacy51Ascii || f == Flavour::XmlAscii;
}
std::string expectedKind(Flavour f) {
    return isLegacy(f) ? (isAscii(f) ? "legacy ascii" : "legacy binary") : "xml";
}

fs::path writeGrid(vtkUnstructuredGrid* grid, const fs::path& stem, Flavour f) {
    if (isLegacy(f)) {
        const fs::path path = stem.string() + ".vtk";
        auto w = vtkSmartPointer<vtkUnstructuredGridWriter>::New();
        w->SetFileName(path.c_str());
        w->SetInputData(grid);
        w->SetFileVersion(f <= Flavour::Legacy42Binary
                              ? vtkUnstructuredGridWriter::VTK_LEGACY_READER_VERSION_4_2
                              : vtkUnstructuredGridWriter::VTK_LEGACY_READER_VERSION_5_1);
        if (isAscii(f))
            w->SetFileTypeToASCII();
        else
            w->SetFileTypeToBinary();
        EXPECT_EQ(w->Write(), 1);
        return path;
    }
    const fs::path path = stem.string() + ".vtu";
    auto w = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
    w->SetFileName(path.c_str());
    w->SetInputData(grid);
    w->SetCompressorTypeToNone();
    switch (f) {
    case Flavour::XmlAscii:
        w->SetDataModeToAscii();
        break;
    case Flavour::XmlBinary:
        w->SetDataModeToBinary();
        break;
    case Flavour::XmlAppended:
        w->SetDataModeToAppended();
        w->EncodeAppendedDataOff();
        break;
    default:
        w->SetDataModeToAppended();
        w->SetCompressorTypeToZLib();
        break;
    }
    EXPECT_EQ(w->Write(), 1);
    return path;
}

void writeText(const fs::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
}

std::string readText(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// --- comparing ----------------------------------------------------------------------------------

double boundaryArea(const PolyMesh&, const MeshGeometry& g, const Patch& p) {
    double a = 0;
    for (Label f = p.start; f < p.start + p.size; ++f)
        a += norm(g.faces[static_cast<std::size_t>(f)].area);
    return a;
}

double totalBoundaryArea(const PolyMesh& m, const MeshGeometry& g) {
    double a = 0;
    for (const Patch& p : m.patches)
        a += boundaryArea(m, g, p);
    return a;
}

double totalVolume(const MeshGeometry& g) {
    double v = 0;
    for (const CellGeometry& c : g.cells)
        v += c.volume;
    return v;
}

void expectFieldsFromBuilder(const PolyMesh& m, const GridBuilder& b,
                             const std::vector<vtkIdType>& cellOfFileCell, double tol) {
    ASSERT_EQ(m.fields.size(), 2u) << "cellId and position; the 9-component array is skipped";
    const Field* id = m.findField("cellId");
    ASSERT_NE(id, nullptr);
    EXPECT_EQ(id->centring, FieldCentring::Cell);
    ASSERT_EQ(id->values.size(), cellOfFileCell.size());
    for (std::size_t c = 0; c < cellOfFileCell.size(); ++c)
        EXPECT_EQ(id->values[c], static_cast<double>(cellOfFileCell[c]));
    const Field* pos = m.findField("position");
    ASSERT_NE(pos, nullptr);
    EXPECT_EQ(pos->centring, FieldCentring::Point);
    EXPECT_EQ(pos->components, 3);
    ASSERT_EQ(pos->values.size(), 3 * b.points.size());
    for (std::size_t i = 0; i < b.points.size(); ++i) {
        EXPECT_NEAR(pos->values[3 * i], b.points[i].x, tol);
        EXPECT_NEAR(pos->values[3 * i + 1], b.points[i].y, tol);
        EXPECT_NEAR(pos->values[3 * i + 2], b.points[i].z, tol);
    }
}

// Runs f, which must throw an ImportError; returns its message.
std::string importError(const std::function<void()>& f) {
    try {
        f();
    } catch (const ImportError& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "not an ImportError: " << e.what();
        return {};
    }
    ADD_FAILURE() << "no ImportError";
    return {};
}

// readVtk(file) must fail naming the file and each word, with nothing on stderr.
std::string expectRefused(const fs::path& file, std::initializer_list<std::string> words,
                          const VtkReadOptions& options = {}) {
    testing::internal::CaptureStderr();
    const std::string msg = importError([&] { readVtk(file, options); });
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(err, "") << "VTK printed to stderr";
    EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
    for (const std::string& w : words)
        EXPECT_NE(msg.find(w), std::string::npos) << "'" << w << "' missing in: " << msg;
    return msg;
}

// --- one cell of each type
// ------------------------------------------------------------------------

struct ShapeCase {
    int type;
    double volume;
};

class OneCell : public testing::TestWithParam<ShapeCase> {};

// VTK's own parametric coordinates of each cell type are a positively oriented cell in VTK's
// vertex order: our face tables must give it a positive volume and a closed surface.
TEST_P(OneCell, ParametricCellHasPositiveVolume) {
    const ShapeCase sc = GetParam();
    auto cell = vtkSmartPointer<vtkGenericCell>::New();
    cell->SetCellType(sc.type);
    const double* pc = cell->GetParametricCoords();
    GridBuilder b;
    std::vector<vtkIdType> ids;
    for (vtkIdType i = 0; i < cell->GetNumberOfPoints(); ++i) {
        b.points.push_back({pc[3 * i], pc[3 * i + 1], pc[3 * i + 2]});
        ids.push_back(i);
    }
    // VTK's parametric wedge has (0,1,2) facing (3,4,5); VTK's documentation, and the writers
    // that follow it (foamToVTK swaps 1-2 and 4-5 of OpenFOAM's prism for it), have (0,1,2)
    // facing away from (3,4,5). The reader takes the documented order.
    if (sc.type == VTK_WEDGE) std::swap(ids[1], ids[2]), std::swap(ids[4], ids[5]);
    b.add(sc.type, ids);
    ScratchDir dir("tmp-vtk");
    const fs::path path = writeGrid(b.build(), dir.path() / "cell", Flavour::XmlAppended);
    VtkFileInfo info;
    const PolyMesh m = readVtk(path, {}, &info);
    ASSERT_EQ(m.nCells, 1);
    EXPECT_EQ(info.reorientedCells, 0) << "the face table is not outward";
    expectClean(m);
    const MeshGeometry g = computeMeshGeometry(m);
    double volume = sc.volume;
    if (volume == 0) { // a prism of height 1 over a polygon: the polygon's area
        const vtkIdType n = cell->GetNumberOfPoints() / 2;
        for (vtkIdType i = 0; i < n; ++i) {
            const Vec3& a = b.points[static_cast<std::size_t>(i)];
            const Vec3& c = b.points[static_cast<std::size_t>((i + 1) % n)];
            volume += 0.5 * (a.x * c.y - c.x * a.y);
        }
    }
    EXPECT_NEAR(g.cells[0].volume, volume, 1e-12);
    EXPECT_EQ(m.nInternalFaces, 0);
}

INSTANTIATE_TEST_SUITE_P(AllLinearTypes, OneCell,
                         testing::Values(ShapeCase{VTK_TETRA, 1.0 / 6},
                                         ShapeCase{VTK_HEXAHEDRON, 1.0}, ShapeCase{VTK_VOXEL, 1.0},
                                         ShapeCase{VTK_WEDGE, 0.5}, ShapeCase{VTK_PYRAMID, 1.0 / 3},
                                         // 0: the area of the prism's polygon
                                         ShapeCase{VTK_PENTAGONAL_PRISM, 0},
                                         ShapeCase{VTK_HEXAGONAL_PRISM, 0}),
                         [](const auto& info) { return "type" + std::to_string(info.param.type); });

// --- every kind in every flavour --------------------------------------------------------------

class Flavours : public testing::TestWithParam<std::tuple<Kind, Flavour>> {};

TEST_P(Flavours, ReadBackMatchesSource) {
    const auto [kind, flavour] = GetParam();
    const BoxGrid g = boxGrid(kind);
    ScratchDir dir("tmp-vtk");
    const fs::path path = writeGrid(g.cells.build(), dir.path() / "box", flavour);
    VtkFileInfo info;
    const PolyMesh m = readVtk(path, {}, &info);
    EXPECT_EQ(info.kind, expectedKind(flavour));
    EXPECT_EQ(info.skipped2dCells, 0);
    EXPECT_EQ(info.reorientedCells, g.reoriented);
    EXPECT_GE(info.vtkReadSeconds, 0.0);
    EXPECT_GE(info.matchSeconds, 0.0);
    // Legacy ASCII keeps some 11 significant digits of a double.
    const double tol = isAscii(flavour) ? 1e-9 : 1e-12;

    ASSERT_EQ(m.nCells, g.cells.nCells());
    EXPECT_EQ(m.nPoints(), static_cast<Label>(g.cells.points.size()));
    ASSERT_EQ(m.patches.size(), 1u);
    EXPECT_EQ(m.patches[0].name, "defaultFaces");
    expectClean(m);
    const MeshGeometry geom = computeMeshGeometry(m);
    for (const CellGeometry& c : geom.cells)
        EXPECT_GT(c.volume, 0);
    EXPECT_NEAR(totalVolume(geom), 1.0, 1e-9);
    EXPECT_NEAR(totalBoundaryArea(m, geom), 6.0, 1e-9);
    std::vector<vtkIdType> identity(static_cast<std::size_t>(m.nCells));
    std::iota(identity.begin(), identity.end(), 0);
    expectFieldsFromBuilder(m, g.cells, identity, tol);

    // Hexahedra in any guise are the box's cells, face for face.
    if (kind != Kind::Tetra && kind != Kind::Wedge && kind != Kind::Pyramid) {
        EXPECT_EQ(m.nFaces(), g.box.nFaces());
        EXPECT_EQ(m.nInternalFaces, g.box.nInternalFaces);
        expectSameCells(m, g.box, 10 * tol);
    }
}

INSTANTIATE_TEST_SUITE_P(
    AllKinds, Flavours,
    testing::Combine(testing::Values(Kind::Hexahedron, Kind::Voxel, Kind::Tetra, Kind::Wedge,
                                     Kind::Pyramid, Kind::Polyhedron, Kind::MixedPolyhedron),
                     testing::Values(Flavour::Legacy42Ascii, Flavour::Legacy42Binary,
                                     Flavour::Legacy51Ascii, Flavour::Legacy51Binary,
                                     Flavour::XmlAscii, Flavour::XmlBinary, Flavour::XmlAppended,
                                     Flavour::XmlCompressed)),
    [](const auto& info) {
        return kindName(std::get<0>(info.param)) + "_" + flavourName(std::get<1>(info.param));
    });

// Float32 points, as foamToVTK writes them: read as the doubles they are.
TEST(VtkReader, FloatPoints) {
    const BoxGrid g = boxGrid(Kind::Hexahedron);
    ScratchDir dir("tmp-vtk");
    const fs::path path = writeGrid(g.cells.build(true), dir.path() / "box", Flavour::XmlAppended);
    const PolyMesh m = readVtk(path);
    ASSERT_EQ(m.nPoints(), g.box.nPoints());
    for (Label i = 0; i < m.nPoints(); ++i)
        EXPECT_EQ(
            m.points[static_cast<std::size_t>(i)].x,
            static_cast<double>(static_cast<float>(g.box.points[static_cast<std::size_t>(i)].x)));
    expectSameCells(m, g.box, 1e-6);
}

// --- fields -----------------------------------------------------------------------------------

TEST(VtkReader, RequestedFieldsOnlyInTheOrderAsked) {
    const BoxGrid g = boxGrid(Kind::Hexahedron);
    ScratchDir dir("tmp-vtk");
    const fs::path path = writeGrid(g.cells.build(), dir.path() / "box", Flavour::XmlAppended);
    VtkReadOptions o;
    o.fields = {"position", "cellId"};
    const PolyMesh m = readVtk(path, o);
    ASSERT_EQ(m.fields.size(), 2u);
    EXPECT_EQ(m.fields[0].name, "position");
    EXPECT_EQ(m.fields[1].name, "cellId");
    o.fields = {"position"};
    EXPECT_EQ(readVtk(path, o).fields.size(), 1u);
    o.fields = {"nope"};
    expectRefused(path, {"requested field 'nope' not found", "cellId", "position"}, o);
    o.fields = {"tensor"};
    expectRefused(path, {"'tensor'", "components"}, o);
}

// --- 2D cells ----------------------------------------------------------------------------------

// Boundary quads (and polygons) with a patch-id array label the boundary faces.
class PatchIdArray : public testing::TestWithParam<std::string> {};

TEST_P(PatchIdArray, TwoDCellsLabelBoundaryFaces) {
    const BoxGrid g = boxGrid(Kind::Hexahedron);
    GridBuilder b;
    b.points = g.cells.points;
    std::vector<int> patchIds;
    std::vector<vtkIdType> fileCellOf3d;
    // 2D cells first, interleaved with the 3D ones: the cell fields must be compacted.
    std::size_t next3d = 0;
    for (std::size_t p = 0; p < g.box.patches.size(); ++p) {
        const Patch& patch = g.box.patches[p];
        for (Label f = patch.start; f < patch.start + patch.size; ++f) {
            const auto v = g.box.face(f);
            std::vector<vtkIdType> ids(v.begin(), v.end());
            b.add(f % 2 ? VTK_QUAD : VTK_POLYGON, ids);
            patchIds.push_back(10 + static_cast<int>(p));
            if (f % 5 == 0 && next3d < g.cells.cells.size()) {
                fileCellOf3d.push_back(b.nCells());
                b.add(VTK_HEXAHEDRON, g.cells.cells[next3d++]);
                patchIds.push_back(-1);
            }
        }
    }
    while (next3d < g.cells.cells.size()) {
        fileCellOf3d.push_back(b.nCells());
        b.add(VTK_HEXAHEDRON, g.cells.cells[next3d++]);
        patchIds.push_back(-1);
    }
    b.intCellArrays[GetParam()] = patchIds;
    ScratchDir dir("tmp-vtk");
    const fs::path path = writeGrid(b.build(), dir.path() / "labelled", Flavour::XmlBinary);
    VtkFileInfo info;
    const PolyMesh m = readVtk(path, {}, &info);
    EXPECT_EQ(info.skipped2dCells, 0);
    expectClean(m);
    expectSameCells(m, g.box, 1e-12);
    ASSERT_EQ(m.patches.size(), g.box.patches.size()) << "no defaultFaces: every face labelled";
    const MeshGeometry gm = computeMeshGeometry(m);
    const MeshGeometry gb = computeMeshGeometry(g.box);
    for (std::size_t p = 0; p < m.patches.size(); ++p) {
        EXPECT_EQ(m.patches[p].name, "patch" + std::to_string(10 + p));
        EXPECT_EQ(m.patches[p].type, "patch");
        EXPECT_EQ(m.patches[p].size, g.box.patches[p].size);
        EXPECT_NEAR(boundaryArea(m, gm, m.patches[p]), boundaryArea(g.box, gb, g.box.patches[p]),
                    1e-12);
    }
    // The patch-id array is no field; cellId holds the file's cell numbers of the 3D cells.
    EXPECT_EQ(m.findField(GetParam()), nullptr);
    expectFieldsFromBuilder(m, b, fileCellOf3d, 0);
}

INSTANTIATE_TEST_SUITE_P(AcceptedNames, PatchIdArray,
                         testing::Values("patchID", "patch", "patchId", "boundary_id",
                                         "CellEntityIds", "gmsh:physical"),
                         [](const auto& info) {
                             std::string n = info.param;
                             std::replace(n.begin(), n.end(), ':', '_');
                             return n;
                         });

// Triangles label the faces of a tetrahedral mesh.
TEST(VtkReader, TrianglesLabelTetFaces) {
    BoxGrid g = boxGrid(Kind::Tetra);
    ScratchDir dir("tmp-vtk");
    const PolyMesh plain =
        readVtk(writeGrid(g.cells.build(), dir.path() / "tets", Flavour::XmlAppended));
    GridBuilder& b = g.cells;
    std::vector<int> ids(static_cast<std::size_t>(b.nCells()), 0);
    // Each boundary triangle labelled by the box side it lies on.
    const MeshGeometry geom = computeMeshGeometry(plain);
    for (Label f = plain.nInternalFaces; f < plain.nFaces(); ++f) {
        const Vec3 c = geom.faces[static_cast<std::size_t>(f)].centre;
        const int side = c.x < 1e-9       ? 1
                         : c.x > 1 - 1e-9 ? 2
                         : c.y < 1e-9     ? 3
                         : c.y > 1 - 1e-9 ? 4
                         : c.z < 1e-9     ? 5
                                          : 6;
        const auto v = plain.face(f);
        b.add(VTK_TRIANGLE, {v[2], v[0], v[1]}); // rotated: any rotation or direction matches
        ids.push_back(side);
    }
    b.intCellArrays["CellEntityIds"] = ids;
    const PolyMesh m =
        readVtk(writeGrid(b.build(), dir.path() / "labelled", Flavour::Legacy51Binary));
    ASSERT_EQ(m.patches.size(), 6u);
    const MeshGeometry gm = computeMeshGeometry(m);
    for (const Patch& p : m.patches)
        EXPECT_NEAR(boundaryArea(m, gm, p), 1.0, 1e-12) << p.name;
    EXPECT_EQ(m.nFaces(), plain.nFaces());
    expectClean(m);
}

TEST(VtkReader, TwoDCellsWithoutPatchIdsNeedSkip2d) {
    const BoxGrid g = boxGrid(Kind::Hexahedron);
    GridBuilder b = g.cells;
    b.add(VTK_TRIANGLE, {0, 1, 4});
    b.add(VTK_TRIANGLE, {1, 2, 5});
    b.add(VTK_QUAD, {0, 1, 5, 4});
    b.add(VTK_LINE, {0, 1});
    b.add(VTK_VERTEX, {3});
    ScratchDir dir("tmp-vtk");
    const fs::path path = writeGrid(b.build(), dir.path() / "mixed", Flavour::XmlAppended);
    expectRefused(path, {"VTK_TRIANGLE (5): 2 cells", "VTK_QUAD (9): 1 cells", "VTK_LINE (3)",
                         "VTK_VERTEX (1)", "patch-id", "patchID", "VtkReadOptions::skip2d"});
    VtkReadOptions o;
    o.skip2d = true;
    VtkFileInfo info;
    const PolyMesh m = readVtk(path, o, &info);
    EXPECT_EQ(info.skipped2dCells, 5);
    EXPECT_EQ(m.nCells, g.box.nCells);
    expectClean(m);
    std::vector<vtkIdType> first(static_cast<std::size_t>(m.nCells));
    std::iota(first.begin(), first.end(), 0);
    expectFieldsFromBuilder(m, b, first, 0);
}

TEST(VtkReader, OnlyTwoDCellsIsNoVolumeMesh) {
    GridBuilder b;
    b.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
    b.add(VTK_TRIANGLE, {0, 1, 2});
    ScratchDir dir("tmp-vtk");
    const fs::path path = writeGrid(b.build(), dir.path() / "surface", Flavour::XmlAscii);
    VtkReadOptions o;
    o.skip2d = true;
    expectRefused(path, {"no volume cells", "VTK_TRIANGLE (5): 1 cells"}, o);
}

// --- unsupported cells ----------------------------------------------------------------------

TEST(VtkReader, QuadraticCellsAreRefusedByNameAndCount) {
    GridBuilder b;
    for (int i = 0; i < 10; ++i)
        b.points.push_back({static_cast<double>(i % 2), static_cast<double>(i / 3 % 2),
                            static_cast<double>(i / 5)});
    b.add(VTK_QUADRATIC_TETRA, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9});
    b.add(VTK_QUADRATIC_TETRA, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9});
    b.add(VTK_TETRA, {0, 1, 2, 5});
    b.add(VTK_LAGRANGE_HEXAHEDRON, {0, 1, 2, 3, 4, 5, 6, 7});
    ScratchDir dir("tmp-vtk");
    for (Flavour f : {Flavour::Legacy51Ascii, Flavour::XmlAppended}) {
        const fs::path path = writeGrid(b.build(), dir.path() / ("quadratic" + flavourName(f)), f);
        expectRefused(path, {"unsupported cell types", "VTK_QUADRATIC_TETRA (24): 2 cells",
                             "VTK_LAGRANGE_HEXAHEDRON (72): 1 cells"});
    }
}

// --- multiblock (foamToVTK layout) --------------------------------------------------------------

// CASE.vtm -> CASE/internal.vtu + CASE/boundary/PATCH.vtp, patch points as separate float sets.
fs::path writeMultiblock(const PolyMesh& box, const GridBuilder& internal, const fs::path& dir,
                         const std::string& caseName, bool breakOnePoint = false) {
    const fs::path sub = dir / caseName;
    fs::create_directories(sub / "boundary");
    writeGrid(internal.build(true), sub / "internal", Flavour::XmlAppended);
    std::string blocks;
    for (const Patch& p : box.patches) {
        auto poly = vtkSmartPointer<vtkPolyData>::New();
        auto pts = vtkSmartPointer<vtkPoints>::New(); // float, as foamToVTK writes
        auto cells = vtkSmartPointer<vtkCellArray>::New();
        std::map<Label, vtkIdType> local;
        for (Label f = p.start; f < p.start + p.size; ++f) {
            std::vector<vtkIdType> ids;
            for (Label v : box.face(f)) {
                auto [it, isNew] = local.emplace(v, pts->GetNumberOfPoints());
                if (isNew) {
                    const Vec3& x = box.points[static_cast<std::size_t>(v)];
                    pts->InsertNextPoint(x.x, x.y, x.z);
                }
                ids.push_back(it->second);
            }
            cells->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
        }
        if (breakOnePoint && &p == &box.patches.back()) {
            double x[3];
            pts->GetPoint(0, x);
            pts->SetPoint(0, x[0] + 1e-3, x[1], x[2]);
        }
        poly->SetPoints(pts);
        poly->SetPolys(cells);
        auto w = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
        const fs::path file = sub / "boundary" / (p.name + ".vtp");
        w->SetFileName(file.c_str());
        w->SetInputData(poly);
        EXPECT_EQ(w->Write(), 1);
        blocks += "      <DataSet name='" + p.name + "' file='" + caseName + "/boundary/" + p.name +
                  ".vtp' />\n";
    }
    const fs::path vtm = dir / (caseName + ".vtm");
    writeText(vtm, "<?xml version='1.0'?>\n"
                   "<VTKFile type='vtkMultiBlockDataSet' version='1.0' byte_order='LittleEndian' "
                   "header_type='UInt64'>\n"
                   "  <vtkMultiBlockDataSet>\n"
                   "    <DataSet name='internal' file='" +
                       caseName +
                       "/internal.vtu' />\n"
                       "    <Block name='boundary'>\n" +
                       blocks +
                       "    </Block>\n"
                       "  </vtkMultiBlockDataSet>\n"
                       "</VTKFile>\n");
    return vtm;
}

TEST(VtkReader, MultiblockPatchesFromPolydataBlocks) {
    for (Kind kind : {Kind::Hexahedron, Kind::Polyhedron}) {
        const BoxGrid g = boxGrid(kind);
        ScratchDir dir("tmp-vtk");
        const fs::path vtm = writeMultiblock(g.box, g.cells, dir.path(), "box_0");
        VtkFileInfo info;
        const PolyMesh m = readVtk(vtm, {}, &info);
        EXPECT_EQ(info.kind, "xml multiblock");
        expectClean(m);
        // Points were written as float32 in both the internal mesh and the patches.
        expectSameCells(m, g.box, 1e-6);
        ASSERT_EQ(m.patches.size(), g.box.patches.size());
        const MeshGeometry gm = computeMeshGeometry(m);
        const MeshGeometry gb = computeMeshGeometry(g.box);
        for (std::size_t p = 0; p < m.patches.size(); ++p) {
            EXPECT_EQ(m.patches[p].name, g.box.patches[p].name);
            EXPECT_EQ(m.patches[p].size, g.box.patches[p].size);
            EXPECT_NEAR(boundaryArea(m, gm, m.patches[p]),
                        boundaryArea(g.box, gb, g.box.patches[p]), 1e-6);
        }
        EXPECT_NE(m.findField("cellId"), nullptr);
        EXPECT_NE(m.findField("position"), nullptr);
    }
}

TEST(VtkReader, MultiblockPatchPointNotInTheMesh) {
    const BoxGrid g = boxGrid(Kind::Hexahedron);
    ScratchDir dir("tmp-vtk");
    const fs::path vtm = writeMultiblock(g.box, g.cells, dir.path(), "box_0", true);
    expectRefused(vtm, {"patch block 'zMax'", "no point of the internal mesh"});
}

TEST(VtkReader, MultiblockWithMissingPiece) {
    const BoxGrid g = boxGrid(Kind::Hexahedron);
    ScratchDir dir("tmp-vtk");
    const fs::path vtm = writeMultiblock(g.box, g.cells, dir.path(), "box_0");
    fs::remove(dir.path() / "box_0" / "internal.vtu");
    expectRefused(vtm, {"multiblock"});
}

// --- bad input --------------------------------------------------------------------------------

const char* kCubePoints = "POINTS 8 float\n"
                          "0 0 0 1 0 0 1 1 0 0 1 0\n"
                          "0 0 1 1 0 1 1 1 1 0 1 1\n";

// A legacy 4.2 file with one polyhedron whose CELLS entry is `cell`.
std::string legacyPolyhedron(const std::string& cells) {
    return std::string("# vtk DataFile Version 2.0\ncube\nASCII\nDATASET UNSTRUCTURED_GRID\n") +
           kCubePoints + cells + "CELL_TYPES 1\n42\n";
}

TEST(VtkBadInput, PolyhedronStreamPastItsCell) {
    ScratchDir dir("tmp-vtk");
    // Fine: 6 faces in 31 values.
    writeText(dir.path() / "ok.vtk",
              legacyPolyhedron("CELLS 1 32\n31 6 4 0 3 2 1 4 4 5 6 7 4 0 1 5 4 4 1 2 6 5 "
                               "4 2 3 7 6 4 3 0 4 7\n"));
    const PolyMesh ok = readVtk(dir.path() / "ok.vtk");
    EXPECT_EQ(ok.nCells, 1);
    expectClean(ok);
    // Claims 6 faces, holds 5: VTK itself would read past its buffer.
    writeText(dir.path() / "short.vtk",
              legacyPolyhedron("CELLS 1 27\n26 6 4 0 3 2 1 4 4 5 6 7 4 0 1 5 4 4 1 2 6 5 "
                               "4 2 3 7 6\n"));
    expectRefused(dir.path() / "short.vtk", {"cell 0", "VTK_POLYHEDRON", "6 faces"});
    // A face of 400 vertices in a cell of 31 values.
    writeText(dir.path() / "huge.vtk",
              legacyPolyhedron("CELLS 1 32\n31 6 4 0 3 2 1 4 4 5 6 7 4 0 1 5 4 4 1 2 6 5 "
                               "4 2 3 7 6 400 3 0 4 7\n"));
    expectRefused(dir.path() / "huge.vtk", {"cell 0", "400 vertices"});
    // A face count of a billion.
    writeText(dir.path() / "count.vtk",
              legacyPolyhedron("CELLS 1 32\n31 1000000000 4 0 3 2 1 4 4 5 6 7 4 0 1 5 4 4 1 2 6 "
                               "5 4 2 3 7 6 4 3 0 4 7\n"));
    expectRefused(dir.path() / "count.vtk", {"cell 0", "1000000000 faces"});
    // The same in the 5.1 layout (OFFSETS / CONNECTIVITY).
    writeText(dir.path() / "short51.vtk",
              std::string("# vtk DataFile Version 5.1\ncube\nASCII\nDATASET UNSTRUCTURED_GRID\n") +
                  kCubePoints +
                  "CELLS 2 26\nOFFSETS vtktypeint64\n0 26\nCONNECTIVITY vtktypeint64\n"
                  "6 4 0 3 2 1 4 4 5 6 7 4 0 1 5 4 4 1 2 6 5 4 2 3 7 6\n"
                  "CELL_TYPES 1\n42\n");
    expectRefused(dir.path() / "short51.vtk", {"cell 0", "VTK_POLYHEDRON"});
    // CELLS entries that run past the section, and cell types that disagree in number.
    writeText(dir.path() / "cells.vtk", legacyPolyhedron("CELLS 2 10\n8 0 1 2 3 4 5 6 7 40 1\n"));
    expectRefused(dir.path() / "cells.vtk", {"CELLS", "cell 1"});
    writeText(dir.path() / "types.vtk",
              legacyPolyhedron("CELLS 2 18\n8 0 1 2 3 4 5 6 7 8 0 1 2 3 4 5 6 7\n"));
    expectRefused(dir.path() / "types.vtk", {"CELL_TYPES", "2 cells"});
}

// Counts beyond what the file can hold are refused before anything is allocated for them.
TEST(VtkBadInput, AbsurdCountsInLegacy) {
    ScratchDir dir("tmp-vtk");
    const std::string head = "# vtk DataFile Version 2.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\n";
    const std::string cube = std::string(kCubePoints);
    writeText(dir.path() / "points.vtk", head + "POINTS 99999999999 float\n0 0 0 1 0 0\n");
    expectRefused(dir.path() / "points.vtk", {"POINTS claims 99999999999 points"});
    writeText(dir.path() / "cells.vtk",
              head + cube + "CELLS 1 99999999999\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 1\n12\n");
    expectRefused(dir.path() / "cells.vtk", {"CELLS claims 99999999999 values"});
    // more cells than CELLS's values hold: the ids would run past the array (found by fuzzing)
    writeText(dir.path() / "room.vtk", head + cube +
                                           "CELLS 3 14\n8 0 1 2 3 4 5 6 7\n4 4 5 6 7\n"
                                           "CELL_TYPES 2\n12\n10\n");
    expectRefused(dir.path() / "room.vtk", {"cell 1 in CELLS claims 4 values", "leave room"});
    // points of a type that is no number: VTK decodes "variant" values past their buffer
    writeText(dir.path() / "variant.vtk", head + "POINTS 1 variant\n0 0 0\n");
    expectRefused(dir.path() / "variant.vtk", {"POINTS has type 'variant'"});
    writeText(dir.path() / "types.vtk",
              head + cube + "CELLS 1 9\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 99999999999\n12\n");
    expectRefused(dir.path() / "types.vtk", {"CELL_TYPES claims 99999999999 types"});
    writeText(dir.path() / "cells51.vtk",
              "# vtk DataFile Version 5.1\nx\nASCII\nDATASET UNSTRUCTURED_GRID\n" + cube +
                  "CELLS 99999999999 8\nOFFSETS vtktypeint64\n0 8\nCONNECTIVITY vtktypeint64\n"
                  "0 1 2 3 4 5 6 7\nCELL_TYPES 1\n12\n");
    expectRefused(dir.path() / "cells51.vtk", {"CELLS claims 99999999999 offsets"});
    // The honest version of the last one reads.
    writeText(dir.path() / "ok51.vtk",
              "# vtk DataFile Version 5.1\nx\nASCII\nDATASET UNSTRUCTURED_GRID\n" + cube +
                  "CELLS 2 8\nOFFSETS vtktypeint64\n0 8\nCONNECTIVITY vtktypeint64\n"
                  "0 1 2 3 4 5 6 7\nCELL_TYPES 1\n12\n");
    EXPECT_EQ(readVtk(dir.path() / "ok51.vtk").nCells, 1);
}

TEST(VtkBadInput, PolyhedronStreamInXml) {
    ScratchDir dir("tmp-vtk");
    const auto vtu = [&](const std::string& name, const std::string& conn, int type,
                         const std::string& faces, const std::string& faceOffsets) {
        const fs::path path = dir.path() / name;
        writeText(
            path,
            "<?xml version=\"1.0\"?>\n"
            "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
            "<UnstructuredGrid><Piece NumberOfPoints=\"8\" NumberOfCells=\"1\">\n"
            "<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">"
            "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1</DataArray></Points>\n"
            "<Cells>\n"
            "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">" +
                conn +
                "</DataArray>\n"
                "<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">8</DataArray>\n"
                "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">" +
                std::to_string(type) + "</DataArray>\n" +
                (faces.empty() ? ""
                               : "<DataArray type=\"Int32\" Name=\"faces\" "
                                 "format=\"ascii\">" +
                                     faces +
                                     "</DataArray>\n"
                                     "<DataArray type=\"Int32\" Name=\"faceoffsets\" "
                                     "format=\"ascii\">" +
                                     faceOffsets + "</DataArray>\n") +
                "</Cells></Piece></UnstructuredGrid></VTKFile>\n");
        return path;
    };
    const std::string cube = "6 4 0 3 2 1 4 4 5 6 7 4 0 1 5 4 4 1 2 6 5 4 2 3 7 6 4 3 0 4 7";
    EXPECT_EQ(readVtk(vtu("ok.vtu", "0 1 2 3 4 5 6 7", 42, cube, "31")).nCells, 1);
    EXPECT_EQ(readVtk(vtu("hex.vtu", "0 1 2 3 4 5 6 7", 12, "", "")).nCells, 1);
    // A face of 400 vertices: VTK notices the arrays disagree.
    expectRefused(vtu("huge.vtu", "0 1 2 3 4 5 6 7", 42,
                      "6 4 0 3 2 1 4 4 5 6 7 4 0 1 5 4 4 1 2 6 5 4 2 3 7 6 400 3 0 4 7", "31"),
                  {"faces"});
    // Vertex ids out of range: VTK passes them on; we do not.
    expectRefused(vtu("range.vtu", "0 1 2 3 4 5 6 7", 42,
                      "6 4 0 3 2 1 4 4 5 6 7 4 0 1 5 4 4 1 2 6 5 4 2 3 7 6 4 3 0 4 70", "31"),
                  {"cell 0", "VTK_POLYHEDRON", "vertex 70", "out of range"});
    expectRefused(vtu("hexrange.vtu", "0 1 2 3 4 5 6 99", 12, "", ""),
                  {"cell 0", "VTK_HEXAHEDRON (12)", "point 99", "out of range"});
    expectRefused(vtu("hexsize.vtu", "0 1 2 3 4 5 6 7", 10, "", ""),
                  {"cell 0", "VTK_TETRA (10)", "8 points, not 4"});
    // Streams VTK 9.1's ReadFaceArray would walk past its arrays: checked before it reads.
    expectRefused(
        vtu("count.vtu", "0 1 2 3 4 5 6 7", 42, std::string(cube).replace(0, 1, "9"), "31"),
        {"byte ", "cell 0's faces run past the cell's stream"});
    expectRefused(
        vtu("end.vtu", "0 1 2 3 4 5 6 7", 42, cube, "99"),
        {"cell 0's faces do not fill the cell's stream (they end at 31, the cell at 99)"});
    expectRefused(vtu("cut.vtu", "0 1 2 3 4 5 6 7", 42, cube.substr(0, cube.rfind(" 4 3")), "31"),
                  {"cell 0's faces end at 31, past the faces array (26 values)"});
    expectRefused(
        vtu("short.vtu", "0 1 2 3 4 5 6 7", 42, std::string(cube).replace(0, 1, "5"), "31"),
        {"cell 0's faces do not fill the cell's stream"});
}

// A String array holding more strings than it declares: VTK 9.1 writes the extra ones past the
// array's end. Checked in every encoding, compressed data unpacked by VTK's own compressor.
TEST(VtkBadInput, MoreStringsThanDeclared) {
    ScratchDir dir("tmp-vtk");
    HexBoxOptions box;
    box.nx = box.ny = box.nz = 2;
    for (const auto& [name, ascii, compress] : std::vector<std::tuple<std::string, bool, bool>>{
             {"ascii", true, false}, {"raw", false, false}, {"zlib", false, true}}) {
        SCOPED_TRACE(name);
        const fs::path f = dir.path() / (name + ".vtu");
        VtuWriteOptions o;
        o.ascii = ascii;
        o.compress = compress;
        writeVtu(makeHexBox(box), f, o); // the patches' names go in as field data: 6 strings
        std::string text = readText(f);
        const std::string from = "Name=\"PatchNames\" NumberOfTuples=\"6\"";
        ASSERT_NE(text.find(from), std::string::npos);
        text.replace(text.find(from), from.size(), "Name=\"PatchNames\" NumberOfTuples=\"2\"");
        writeText(f, text);
        expectRefused(
            f, {"the string array 'PatchNames' declares 2 strings", "its data holds more (6)"});
    }
}

TEST(VtkBadInput, VertexOutOfRangeInLegacy) {
    ScratchDir dir("tmp-vtk");
    writeText(dir.path() / "hex.vtk",
              std::string("# vtk DataFile Version 2.0\nhex\nASCII\nDATASET UNSTRUCTURED_GRID\n") +
                  kCubePoints + "CELLS 1 9\n8 0 1 2 3 4 5 6 99\nCELL_TYPES 1\n12\n");
    expectRefused(dir.path() / "hex.vtk", {"cell 0", "point 99", "out of range"});
    writeText(dir.path() / "poly.vtk",
              legacyPolyhedron("CELLS 1 32\n31 6 4 0 3 2 1 4 4 5 6 7 4 0 1 5 4 4 1 2 6 5 "
                               "4 2 3 7 6 4 3 0 4 70\n"));
    expectRefused(dir.path() / "poly.vtk", {"cell 0", "vertex 70", "out of range"});
}

TEST(VtkBadInput, TruncatedFiles) {
    const BoxGrid g = boxGrid(Kind::Polyhedron);
    ScratchDir dir("tmp-vtk");
    for (Flavour f : {Flavour::Legacy42Ascii, Flavour::Legacy42Binary, Flavour::Legacy51Ascii,
                      Flavour::Legacy51Binary, Flavour::XmlAscii, Flavour::XmlBinary,
                      Flavour::XmlAppended, Flavour::XmlCompressed}) {
        const fs::path path = writeGrid(g.cells.build(), dir.path() / flavourName(f), f);
        const std::string text = readText(path);
        for (double keep : {0.1, 0.3, 0.6, 0.9}) {
            SCOPED_TRACE(flavourName(f) + " cut at " + std::to_string(keep));
            writeText(path, text.substr(0, static_cast<std::size_t>(keep * text.size())));
            expectRefused(path, {});
        }
    }
}

TEST(VtkBadInput, GarbledXml) {
    const BoxGrid g = boxGrid(Kind::Hexahedron);
    ScratchDir dir("tmp-vtk");
    const fs::path path = writeGrid(g.cells.build(), dir.path() / "box", Flavour::XmlAppended);
    std::string text = readText(path);
    const std::size_t at = text.find("<Piece");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 6, "<Pi#e\"");
    writeText(path, text);
    expectRefused(path, {"XML"});
    writeText(path, "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\"><Un");
    expectRefused(path, {"XML"});
    writeText(path, "this is no XML at all");
    expectRefused(path, {});
}

TEST(VtkBadInput, EmptyAndMissingFiles) {
    ScratchDir dir("tmp-vtk");
    for (const char* name : {"empty.vtk", "empty.vtu", "empty.vtm"}) {
        writeText(dir.path() / name, "");
        expectRefused(dir.path() / name, {"empty file"});
    }
    expectRefused(dir.path() / "missing.vtu", {"no such file"});
    expectRefused(dir.path() / "missing.vtk", {"no such file"});
    expectRefused(dir.path(), {"directory"});
}

TEST(VtkBadInput, LegacyPolydataIsNoUnstructuredGrid) {
    ScratchDir dir("tmp-vtk");
    writeText(dir.path() / "surface.vtk",
              "# vtk DataFile Version 2.0\nsurface\nASCII\nDATASET POLYDATA\n"
              "POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 1 4\n3 0 1 2\n");
    expectRefused(dir.path() / "surface.vtk", {"POLYDATA", "UNSTRUCTURED_GRID"});
    writeText(dir.path() / "header.vtk", "# vtk DataFile Version 2.0\nno format line\n");
    expectRefused(dir.path() / "header.vtk", {});
    // A .vtu that holds polydata.
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    auto w = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
    w->SetFileName((dir.path() / "surface.vtu").c_str());
    w->SetInputData(poly);
    w->Write();
    expectRefused(dir.path() / "surface.vtu", {"unstructured grid"});
}

TEST(VtkReader, IsVtkPath) {
    EXPECT_TRUE(isVtkPath("a/b.vtk"));
    EXPECT_TRUE(isVtkPath("b.vtu"));
    EXPECT_TRUE(isVtkPath("b.VTM"));
    EXPECT_FALSE(isVtkPath("b.msh"));
    EXPECT_FALSE(isVtkPath("missing.dat"));
    ScratchDir dir("tmp-vtk");
    const BoxGrid g = boxGrid(Kind::Hexahedron);
    const fs::path vtk = writeGrid(g.cells.build(), dir.path() / "box", Flavour::Legacy51Binary);
    fs::rename(vtk, dir.path() / "box.dat");
    EXPECT_TRUE(isVtkPath(dir.path() / "box.dat"));
    EXPECT_EQ(readVtk(dir.path() / "box.dat").nCells, g.box.nCells);
    writeText(dir.path() / "other.dat", "hello");
    EXPECT_FALSE(isVtkPath(dir.path() / "other.dat"));
    expectRefused(dir.path() / "other.dat", {"not a VTK file"});
}

} // namespace
