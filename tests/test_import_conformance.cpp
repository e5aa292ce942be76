// Import conformance: a mesh generated at test time by OpenFOAM (scripts/make-sample-case.sh) and
// exported by OpenFOAM's own exporters (scripts/export-sample-case.sh: foamToVTK XML and legacy,
// foamMeshToFluent) must import, in every format, as the same mesh as the OpenFOAM original:
// equal counts, cell types, total volume, boundary area per patch, cell centres (as a multiset:
// importers may number cells and faces their own way) and mesh-check findings. The round trip
// writes each import as an OpenFOAM case and has OpenFOAM's checkMesh judge it.
//
// Precision: foamToVTK writes points as float32 and foamMeshToFluent as "%.10e", so an import
// of those files cannot reproduce the double-precision original to 1e-9 (float32 alone moves
// cell centres by ~1e-8 of the domain). Each import is therefore compared with a REFERENCE: the
// original with its points rounded exactly as the exporter rounds them (cast to float, or
// printed with %.10e and read back with strtod). The reference and a correct import then share
// the very same points, and only the order of floating-point sums may differ, so volume agrees
// to 1e-9 relative and centres to 1e-9 of the bounding-box diagonal with a wide margin.
//
// Usage (registered by tests/CMakeLists.txt, one ctest per case and input):
//   test_import_conformance conformance CASE INPUT [--extrude]
//   test_import_conformance roundtrip CASE INPUT [--extrude]
//   test_import_conformance refused FILE       a 2D Fluent mesh must be refused without extrusion
//   test_import_conformance selftest CASE      the comparisons themselves: invariant under
//                                              renumbering, and they catch planted faults
// INPUT: openfoam (CASE itself), vtm, vtu, vtk, fluent (CASE's exports, named as OpenFOAM v1912
// names them), or a mesh file, compared with CASE unrounded; with --extrude the file is a 2D
// Fluent mesh, extruded by the z extent of CASE (fluentMeshToFoam's extrusion of it).
#include "support/CheckMeshLog.hpp"
#include "tsfsl/converters/ImportError.hpp"
#include "tsfsl/converters/MeshReader.hpp"
#include "tsfsl/converters/OpenFoamReader.hpp"
#include "tsfsl/converters/OpenFoamWriter.hpp"
#include "tsfsl/mesh/CellShape.hpp"
#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/MeshCheck.hpp"
#include "tsfsl/mesh/MeshStats.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <gtest/gtest.h>
#include <iostream>
#include <iterator>
#include <map>
#include <numeric>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <typeinfo>
#include <unordered_map>
#include <vector>

namespace fs = std::filesystem;
using tsfsl::Label;
using tsfsl::PolyMesh;
using tsfsl::Vec3;
using tsfsl::test::CheckMeshLog;
using tsfsl::test::parseCheckMeshLog;

namespace {

constexpr double kRelTol = 1e-9; // volume, areas (relative); centres (of the bbox diagonal)

// ---------------------------------------------------------------------------------------------
// Inputs

enum class Rounding { None, Float32, Fluent };
enum class PatchInfo { Named, Single }; // patch names in the file, or one patch for all
enum class TypeRule { Exact, WallEmpty, Wall, None }; // what of the patch types the file keeps

struct Input {
    std::string label; // for messages and scratch names
    fs::path path;
    Rounding rounding = Rounding::None;
    PatchInfo patches = PatchInfo::Named;
    TypeRule types = TypeRule::Exact;
    bool dropsEmptyPatches = false; // foamToVTK writes no block for an `empty` patch
    tsfsl::MeshReadOptions options;
};

struct Args {
    std::string mode;
    fs::path caseDir;
    std::string input;
    bool extrude = false;
};
Args gArgs;

double roundFloat32(double x) {
    return static_cast<double>(static_cast<float>(x));
}
double roundFluent(double x) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.10e", x);
    return std::strtod(buf, nullptr);
}

PolyMesh rounded(PolyMesh mesh, Rounding r) {
    if (r == Rounding::None) return mesh;
    const auto f = r == Rounding::Float32 ? roundFloat32 : roundFluent;
    for (Vec3& p : mesh.points)
        p = {f(p.x), f(p.y), f(p.z)};
    return mesh;
}

// The case directory's name ("a/b/" -> "b"): the exporters name their files after it.
std::string caseName(const fs::path& caseDir) {
    fs::path p = fs::absolute(caseDir).lexically_normal();
    if (p.filename().empty()) p = p.parent_path();
    return p.filename().string();
}

PolyMesh readOriginal(const fs::path& caseDir) {
    return tsfsl::readOpenFoam(caseDir, {.time = "none", .fields = {}});
}

// Where export-sample-case.sh put each export (the names foamToVTK and foamMeshToFluent of
// OpenFOAM v1912 choose: CASE = the case directory's name, _0 = the time index).
Input resolveInput(const fs::path& caseDir, const std::string& which, bool extrude,
                   const PolyMesh& original) {
    const std::string name = caseName(caseDir);
    Input in;
    in.label = which;
    if (which == "openfoam") {
        in.path = caseDir;
    } else if (which == "vtm") {
        in = {.label = which,
              .path = caseDir / "VTK" / (name + "_0.vtm"),
              .rounding = Rounding::Float32,
              .types = TypeRule::None,
              .dropsEmptyPatches = true,
              .options = {}};
    } else if (which == "vtu") {
        in = {.label = which,
              .path = caseDir / "VTK" / (name + "_0") / "internal.vtu",
              .rounding = Rounding::Float32,
              .patches = PatchInfo::Single,
              .types = TypeRule::None,
              .options = {}};
    } else if (which == "vtk") {
        in = {.label = which,
              .path = caseDir / "VTK-legacy" / (name + "_0.vtk"),
              .rounding = Rounding::Float32,
              .patches = PatchInfo::Single,
              .types = TypeRule::None,
              .options = {}};
    } else if (which == "fluent") {
        // foamMeshToFluent keeps walls (bc type 3) and calls every other patch pressure-outlet
        in = {.label = which,
              .path = caseDir / "fluentInterface" / (name + ".msh"),
              .rounding = Rounding::Fluent,
              .types = TypeRule::Wall,
              .options = {}};
    } else {
        in.path = which;
        in.label = fs::path(which).filename().string();
        const auto ext = in.path.extension();
        if (ext == ".vtu" || ext == ".vtk")
            in.patches = PatchInfo::Single, in.types = TypeRule::None;
    }
    if (extrude) {
        // fluentMeshToFoam extrudes symmetrically about z = 0; its points give the depth
        const tsfsl::BoundingBox bb = tsfsl::boundingBox(original.points);
        in.options.extrudeDepth = bb.hi.z - bb.lo.z;
        in.types = TypeRule::WallEmpty; // the reader makes the empty front-and-back patch itself
        in.label += "-extruded";
    }
    return in;
}

// ---------------------------------------------------------------------------------------------
// The figures compared

struct PatchFigures {
    std::string type;
    std::int64_t faces = 0;
    double area = NAN; // NaN: not known (checkMesh logs)
};
using PatchMap = std::map<std::string, PatchFigures>;

struct Figures {
    PolyMesh mesh;
    tsfsl::MeshCheckReport report;
    bool geometryOk = false; // false after a fatal finding: no geometry, no stats
    tsfsl::MeshGeometry geom;
    tsfsl::MeshStats stats;
    PatchMap patches; // by name: type, faces, sum of |face area vector|
};

Figures figuresOf(PolyMesh mesh) {
    Figures f;
    f.mesh = std::move(mesh);
    tsfsl::MeshCheckOptions opts;
    opts.allChecks = true;
    f.report = tsfsl::checkMesh(f.mesh, opts, &f.geom);
    if (f.report.fatal()) return f;
    if (f.geom.cells.size() != static_cast<std::size_t>(f.mesh.nCells))
        f.geom = tsfsl::computeMeshGeometry(f.mesh);
    f.geometryOk = true;
    f.stats = tsfsl::computeMeshStats(f.mesh, f.geom.cellFaces, f.geom.cells);
    for (const tsfsl::Patch& p : f.mesh.patches) {
        PatchFigures& pf = f.patches[p.name];
        pf.type = p.type;
        pf.faces += p.size;
        pf.area = std::isnan(pf.area) ? 0 : pf.area;
        for (Label i = p.start; i < p.start + p.size; ++i)
            pf.area += norm(f.geom.faces[static_cast<std::size_t>(i)].area);
    }
    return f;
}

std::string fatalFindings(const tsfsl::MeshCheckReport& report) {
    std::string s;
    for (const tsfsl::CheckFinding& f : report.findings)
        if (f.severity == tsfsl::CheckSeverity::Fatal && f.count > 0)
            s += "\n  " + f.name + ": " + std::to_string(f.count) + " (" + f.description + ")";
    return s;
}

std::string fmtVec(const Vec3& v) {
    std::ostringstream s;
    s.precision(17);
    s << '(' << v.x << ' ' << v.y << ' ' << v.z << ')';
    return s.str();
}

template <class T> std::string str(const T& v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
}

// ---------------------------------------------------------------------------------------------
// Comparisons: each returns what differs, one line per problem, empty when all agree

using Problems = std::vector<std::string>;

std::string show(const Problems& p, std::size_t max = 20) {
    std::string s;
    for (std::size_t i = 0; i < p.size() && i < max; ++i)
        s += "\n  " + p[i];
    if (p.size() > max) s += "\n  ... and " + std::to_string(p.size() - max) + " more";
    return s;
}

bool relClose(double a, double b, double scale) {
    return std::abs(a - b) <= kRelTol * std::abs(scale);
}

Problems compareCounts(const PolyMesh& ref, const PolyMesh& imp) {
    Problems p;
    auto eq = [&](const char* what, std::int64_t r, std::int64_t i) {
        if (r != i)
            p.push_back(std::string(what) + ": " + std::to_string(i) + ", expected " +
                        std::to_string(r));
    };
    eq("points", ref.nPoints(), imp.nPoints());
    eq("faces", ref.nFaces(), imp.nFaces());
    eq("internal faces", ref.nInternalFaces, imp.nInternalFaces);
    eq("cells", ref.nCells, imp.nCells);
    return p;
}

Problems compareCellTypes(const tsfsl::MeshStats& ref, const tsfsl::MeshStats& imp) {
    Problems p;
    for (int i = 0; i < tsfsl::kCellShapeCount; ++i) {
        const auto k = static_cast<std::size_t>(i);
        if (ref.cellShapes[k] != imp.cellShapes[k])
            p.push_back(std::string(tsfsl::cellShapeName(static_cast<tsfsl::CellShape>(i))) + ": " +
                        std::to_string(imp.cellShapes[k]) + ", expected " +
                        std::to_string(ref.cellShapes[k]));
    }
    std::map<int, std::pair<std::int64_t, std::int64_t>> byFaces; // faces -> (ref, imp)
    for (const auto& [n, c] : ref.polyhedraByFaceCount)
        byFaces[n].first = c;
    for (const auto& [n, c] : imp.polyhedraByFaceCount)
        byFaces[n].second = c;
    for (const auto& [n, c] : byFaces)
        if (c.first != c.second)
            p.push_back("polyhedra with " + std::to_string(n) + " faces: " +
                        std::to_string(c.second) + ", expected " + std::to_string(c.first));
    return p;
}

Problems compareVolume(double ref, double imp) {
    if (relClose(ref, imp, ref)) return {};
    return {"total volume " + str(imp) + ", expected " + str(ref) + " (relative difference " +
            str(std::abs(imp - ref) / std::abs(ref)) + ")"};
}

bool isWall(const std::string& t) {
    return t == "wall";
}

// Patches by name. `Single`: the file has no patches, so all boundary faces must be in one patch
// of any name. Reference patches of type empty may be missing where the file drops them; their
// faces must then be in patches the reference does not have (the reader's leftover patch).
Problems comparePatches(const PatchMap& ref, const PatchMap& imp, const Input& in) {
    Problems p;
    auto total = [](const PatchMap& m) {
        PatchFigures t;
        t.area = 0;
        for (const auto& [name, f] : m)
            t.faces += f.faces, t.area += f.area;
        return t;
    };
    // NaN: an area not known (checkMesh logs print face counts only)
    auto sameArea = [](double r, double i, double scale) {
        return r == i || std::isnan(r) || std::isnan(i) || std::isnan(scale) ||
               relClose(r, i, scale);
    };
    const PatchFigures all = total(ref);
    if (in.patches == PatchInfo::Single) {
        const PatchFigures got = total(imp);
        if (imp.size() != 1)
            p.push_back(std::to_string(imp.size()) + " patches, expected one (" + in.label +
                        " carries no patches)");
        if (got.faces != all.faces)
            p.push_back("boundary faces: " + std::to_string(got.faces) + ", expected " +
                        std::to_string(all.faces));
        if (!sameArea(all.area, got.area, all.area))
            p.push_back("boundary area " + str(got.area) + ", expected " + str(all.area));
        return p;
    }
    PatchFigures dropped, extra;
    dropped.area = extra.area = 0;
    for (const auto& [name, r] : ref) {
        const auto it = imp.find(name);
        if (it == imp.end()) {
            if (in.dropsEmptyPatches && r.type == "empty")
                dropped.faces += r.faces, dropped.area += r.area;
            else
                p.push_back("patch " + name + " is missing");
            continue;
        }
        const PatchFigures& i = it->second;
        if (i.faces != r.faces)
            p.push_back("patch " + name + ": " + std::to_string(i.faces) + " faces, expected " +
                        std::to_string(r.faces));
        if (!sameArea(r.area, i.area, r.area))
            p.push_back("patch " + name + ": area " + str(i.area) + ", expected " + str(r.area));
        const bool typeOk =
            in.types == TypeRule::None || (in.types == TypeRule::Exact && i.type == r.type) ||
            (in.types != TypeRule::Exact && isWall(i.type) == isWall(r.type) &&
             (in.types != TypeRule::WallEmpty || (i.type == "empty") == (r.type == "empty")));
        if (!typeOk) p.push_back("patch " + name + ": type " + i.type + ", expected " + r.type);
    }
    for (const auto& [name, i] : imp)
        if (!ref.contains(name)) extra.faces += i.faces, extra.area += i.area;
    if (extra.faces != dropped.faces || !sameArea(dropped.area, extra.area, all.area)) {
        std::string names;
        for (const auto& [name, i] : imp)
            if (!ref.contains(name)) names += " " + name;
        p.push_back("patches not in the original (" + (names.empty() ? " none" : names) +
                    " ): " + std::to_string(extra.faces) + " faces, area " + str(extra.area) +
                    "; expected " + std::to_string(dropped.faces) + " faces, area " +
                    str(dropped.area) +
                    (dropped.faces ? " (of the empty patches foamToVTK drops)" : ""));
    }
    return p;
}

// Pairs each imported cell with the reference cell whose centre lies within `tol` (nearest
// first): a hash grid of bins 2*tol wide, so a partner is always in one of the 27 bins around.
// Centres of distinct cells lie far further apart than tol, so greedy matching is exact.
struct CentreMatch {
    std::vector<Label> refOfImp; // kNoCell where unmatched
    std::vector<Label> unmatchedImp, unmatchedRef;
};

CentreMatch matchCentres(std::span<const tsfsl::CellGeometry> ref,
                         std::span<const tsfsl::CellGeometry> imp, double tol) {
    struct Key {
        std::int64_t i, j, k;
        bool operator==(const Key&) const = default;
    };
    struct KeyHash {
        std::size_t operator()(const Key& k) const {
            return std::hash<std::int64_t>{}(k.i * 73856093 ^ k.j * 19349663 ^ k.k * 83492791);
        }
    };
    const double h = 2 * tol;
    auto keyOf = [h](const Vec3& c) {
        return Key{static_cast<std::int64_t>(std::floor(c.x / h)),
                   static_cast<std::int64_t>(std::floor(c.y / h)),
                   static_cast<std::int64_t>(std::floor(c.z / h))};
    };
    std::unordered_map<Key, std::vector<Label>, KeyHash> grid;
    grid.reserve(ref.size());
    auto finite = [](const Vec3& c) {
        return std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z);
    };
    for (std::size_t c = 0; c < ref.size(); ++c)
        if (finite(ref[c].centre)) grid[keyOf(ref[c].centre)].push_back(static_cast<Label>(c));
    std::vector<char> used(ref.size(), 0);
    CentreMatch m;
    m.refOfImp.assign(imp.size(), tsfsl::kNoCell);
    for (std::size_t c = 0; c < imp.size(); ++c) {
        const Vec3& x = imp[c].centre;
        if (!finite(x)) {
            m.unmatchedImp.push_back(static_cast<Label>(c));
            continue;
        }
        const Key k = keyOf(x);
        Label best = tsfsl::kNoCell;
        double bestD = tol;
        for (std::int64_t di = -1; di <= 1; ++di)
            for (std::int64_t dj = -1; dj <= 1; ++dj)
                for (std::int64_t dk = -1; dk <= 1; ++dk) {
                    const auto it = grid.find({k.i + di, k.j + dj, k.k + dk});
                    if (it == grid.end()) continue;
                    for (const Label r : it->second) {
                        const double d = norm(ref[static_cast<std::size_t>(r)].centre - x);
                        if (!used[static_cast<std::size_t>(r)] && d <= bestD) best = r, bestD = d;
                    }
                }
        if (best == tsfsl::kNoCell) {
            m.unmatchedImp.push_back(static_cast<Label>(c));
        } else {
            used[static_cast<std::size_t>(best)] = 1;
            m.refOfImp[c] = best;
        }
    }
    for (std::size_t r = 0; r < ref.size(); ++r)
        if (!used[r]) m.unmatchedRef.push_back(static_cast<Label>(r));
    return m;
}

// The multiset of cell centres, and each matched cell's volume (positive where the reference's
// is, and equal to 1e-9 relative).
Problems compareCells(const Figures& ref, const Figures& imp) {
    Problems p;
    const double tol = kRelTol * ref.stats.bounds.diagonal();
    const CentreMatch m = matchCentres(ref.geom.cells, imp.geom.cells, tol);
    if (!m.unmatchedImp.empty() || !m.unmatchedRef.empty())
        p.push_back(std::to_string(m.unmatchedImp.size()) +
                    " imported cell centres have no reference centre within " + str(tol) + ", " +
                    std::to_string(m.unmatchedRef.size()) + " reference centres no imported one");
    for (std::size_t i = 0; i < m.unmatchedImp.size() && i < 5; ++i) {
        const Label c = m.unmatchedImp[i];
        p.push_back("imported cell " + std::to_string(c) + " centre " +
                    fmtVec(imp.geom.cells[static_cast<std::size_t>(c)].centre));
    }
    for (std::size_t i = 0; i < m.unmatchedRef.size() && i < 5; ++i) {
        const Label c = m.unmatchedRef[i];
        p.push_back("reference cell " + std::to_string(c) + " centre " +
                    fmtVec(ref.geom.cells[static_cast<std::size_t>(c)].centre));
    }
    const double meanVolume = ref.stats.totalVolume / std::max<Label>(ref.mesh.nCells, 1);
    std::size_t bad = 0;
    for (std::size_t c = 0; c < m.refOfImp.size(); ++c) {
        const Label r = m.refOfImp[c];
        if (r == tsfsl::kNoCell) continue;
        const double vr = ref.geom.cells[static_cast<std::size_t>(r)].volume;
        const double vi = imp.geom.cells[c].volume;
        const bool signOk = !(vr > 0) || vi > 0;
        if ((!signOk || !relClose(vr, vi, std::max(std::abs(vr), 1e-6 * meanVolume))) &&
            ++bad <= 10)
            p.push_back("imported cell " + std::to_string(c) + " (reference cell " +
                        std::to_string(r) + ", centre " +
                        fmtVec(ref.geom.cells[static_cast<std::size_t>(r)].centre) + "): volume " +
                        str(vi) + ", expected " + str(vr));
    }
    if (bad > 10) p.push_back("... " + std::to_string(bad) + " cells with a wrong volume");
    return p;
}

// Every mesh-check finding (checkMesh -allGeometry's set) must count the same as for the
// reference: the same points and cells give the same warped faces, concave cells, pyramids.
Problems compareChecks(const tsfsl::MeshCheckReport& ref, const tsfsl::MeshCheckReport& imp) {
    Problems p;
    for (const tsfsl::CheckFinding& r : ref.findings) {
        const tsfsl::CheckFinding* i = imp.find(r.name);
        if (!i) {
            p.push_back(r.name + ": not reported");
        } else if (i->skipped != r.skipped || i->count != r.count) {
            auto what = [](const tsfsl::CheckFinding& f) {
                return f.skipped ? std::string("skipped") : std::to_string(f.count);
            };
            p.push_back(r.name + " (" + r.description + "): " + what(*i) + ", expected " + what(r));
        }
    }
    return p;
}

// All aspects at once (for the self-test).
std::map<std::string, Problems> compareAll(const Figures& ref, const Figures& imp,
                                           const Input& in) {
    std::map<std::string, Problems> all;
    all["counts"] = compareCounts(ref.mesh, imp.mesh);
    all["checks"] = compareChecks(ref.report, imp.report);
    if (!ref.geometryOk || !imp.geometryOk) {
        all["geometry"] = {"fatal mesh-check findings:" + fatalFindings(imp.report)};
        return all;
    }
    all["cellTypes"] = compareCellTypes(ref.stats, imp.stats);
    all["volume"] = compareVolume(ref.stats.totalVolume, imp.stats.totalVolume);
    all["patches"] = comparePatches(ref.patches, imp.patches, in);
    all["cells"] = compareCells(ref, imp);
    return all;
}

// ---------------------------------------------------------------------------------------------
// conformance CASE INPUT

struct Loaded {
    Input input;
    std::optional<Figures> ref, imp;
    std::string error; // why the import failed
};

const Loaded& loaded() {
    static const Loaded l = [] {
        Loaded l;
        PolyMesh original = readOriginal(gArgs.caseDir);
        l.input = resolveInput(gArgs.caseDir, gArgs.input, gArgs.extrude, original);
        l.ref = figuresOf(rounded(std::move(original), l.input.rounding));
        try {
            l.imp = figuresOf(tsfsl::readMesh(l.input.path, l.input.options));
        } catch (const std::exception& e) {
            l.error = e.what();
        }
        return l;
    }();
    return l;
}

class ImportConformance : public ::testing::Test {
protected:
    void SetUp() override {
        if (!l_.imp) GTEST_SKIP() << "not imported (see ImportConformanceRead.Imports)";
    }
    void needGeometry() const {
        ASSERT_TRUE(l_.ref->geometryOk)
            << "the reference has fatal findings:" << fatalFindings(l_.ref->report);
        ASSERT_TRUE(l_.imp->geometryOk)
            << l_.input.path << ": the import has fatal findings:" << fatalFindings(l_.imp->report);
    }
    const Loaded& l_ = loaded();
};

// Not in the fixture, so that it runs (and fails) when the import threw.
TEST(ImportConformanceRead, Imports) {
    const Loaded& l = loaded();
    EXPECT_TRUE(l.error.empty()) << l.input.path << " (" << l.input.label
                                 << ") did not import: " << l.error;
}

TEST_F(ImportConformance, CountsEqual) {
    const Problems p = compareCounts(l_.ref->mesh, l_.imp->mesh);
    EXPECT_TRUE(p.empty()) << l_.input.path << show(p);
}

TEST_F(ImportConformance, CellTypesEqual) {
    ASSERT_NO_FATAL_FAILURE(needGeometry());
    const Problems p = compareCellTypes(l_.ref->stats, l_.imp->stats);
    EXPECT_TRUE(p.empty()) << l_.input.path << show(p);
}

TEST_F(ImportConformance, TotalVolumeAgreesTo1e9) {
    ASSERT_NO_FATAL_FAILURE(needGeometry());
    const Problems p = compareVolume(l_.ref->stats.totalVolume, l_.imp->stats.totalVolume);
    EXPECT_TRUE(p.empty()) << l_.input.path << show(p);
}

TEST_F(ImportConformance, PatchAreasEqual) {
    ASSERT_NO_FATAL_FAILURE(needGeometry());
    const Problems p = comparePatches(l_.ref->patches, l_.imp->patches, l_.input);
    EXPECT_TRUE(p.empty()) << l_.input.path << show(p);
}

TEST_F(ImportConformance, CellCentresAndVolumesEqual) {
    ASSERT_NO_FATAL_FAILURE(needGeometry());
    const Problems p = compareCells(*l_.ref, *l_.imp);
    EXPECT_TRUE(p.empty()) << l_.input.path << show(p);
}

TEST_F(ImportConformance, MeshCheckFindingsEqual) {
    EXPECT_FALSE(l_.imp->report.fatal()) << l_.input.path << fatalFindings(l_.imp->report);
    const Problems p = compareChecks(l_.ref->report, l_.imp->report);
    EXPECT_TRUE(p.empty()) << l_.input.path << show(p);
}

// ---------------------------------------------------------------------------------------------
// roundtrip CASE INPUT: our OpenFOAM export of the import, judged by OpenFOAM's checkMesh

std::string shellQuote(const std::string& s) {
    std::string q = "'";
    for (const char c : s)
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

// Writes `mesh` as an OpenFOAM case in `dir`, runs checkMesh on it, parses its output.
CheckMeshLog writeAndCheck(const PolyMesh& mesh, const fs::path& dir, std::string& problem) {
    fs::remove_all(dir);
    tsfsl::OpenFoamWriteOptions o;
    o.time = "none"; // no fields: checkMesh judges the mesh only
    try {
        tsfsl::writeOpenFoam(mesh, dir, o);
    } catch (const std::exception& e) {
        problem = "writeOpenFoam failed: " + std::string(e.what());
        return {};
    }
    const fs::path logFile = dir / "log.checkMesh";
    const std::string cmd = "checkMesh -case " + shellQuote(dir.string()) + " > " +
                            shellQuote(logFile.string()) + " 2>&1";
    const int rc = std::system(cmd.c_str());
    CheckMeshLog log = parseCheckMeshLog(logFile);
    if (log.failedChecks < 0) {
        std::ifstream in(logFile);
        std::string text((std::istreambuf_iterator<char>(in)), {});
        problem = "checkMesh (exit status " + std::to_string(rc) + ") gave no verdict on " +
                  dir.string() + ":\n" + text.substr(text.size() > 3000 ? text.size() - 3000 : 0);
    }
    return log;
}

Problems compareLogCounts(const CheckMeshLog& want, const CheckMeshLog& got) {
    Problems p;
    for (const char* key : {"points", "faces", "internal faces", "cells"}) {
        const auto w = want.meshStats.find(key), g = got.meshStats.find(key);
        if (w == want.meshStats.end() || g == got.meshStats.end() || w->second != g->second)
            p.push_back(std::string(key) + ": " +
                        (g == got.meshStats.end() ? "missing" : std::to_string(g->second)) +
                        ", expected " +
                        (w == want.meshStats.end() ? "missing" : std::to_string(w->second)));
    }
    if (want.cellTypes != got.cellTypes)
        for (const auto& [name, n] : want.cellTypes)
            if (!got.cellTypes.contains(name) || got.cellTypes.at(name) != n)
                p.push_back(name + ": " +
                            (got.cellTypes.contains(name) ? std::to_string(got.cellTypes.at(name))
                                                          : std::string("missing")) +
                            ", expected " + std::to_string(n));
    if (want.polyhedraByFaces != got.polyhedraByFaces)
        p.push_back("the breakdown of polyhedra by number of faces differs");
    return p;
}

Problems compareVerdicts(const CheckMeshLog& want, const CheckMeshLog& got) {
    Problems p;
    auto verdict = [](const CheckMeshLog& l) {
        return l.meshOk ? std::string("Mesh OK.")
                        : "Failed " + std::to_string(l.failedChecks) + " mesh checks.";
    };
    if (want.meshOk != got.meshOk || want.failedChecks != got.failedChecks)
        p.push_back("checkMesh says \"" + verdict(got) + "\", expected \"" + verdict(want) + "\"");
    auto we = want.errors, ge = got.errors;
    std::sort(we.begin(), we.end());
    std::sort(ge.begin(), ge.end());
    if (we != ge) {
        std::string w, g;
        for (const auto& e : we)
            w += "\n    " + e;
        for (const auto& e : ge)
            g += "\n    " + e;
        p.push_back("checkMesh errors:" + (g.empty() ? std::string(" none") : g) +
                    "\n  expected:" + (w.empty() ? std::string(" none") : w));
    }
    if (want.incorrectlyOrientedFaces != got.incorrectlyOrientedFaces)
        p.push_back("incorrectly oriented faces (face pyramids): " +
                    std::to_string(got.incorrectlyOrientedFaces) + ", expected " +
                    std::to_string(want.incorrectlyOrientedFaces));
    return p;
}

PatchMap patchMapOf(const CheckMeshLog& log, const PolyMesh& typesFrom) {
    PatchMap m;
    for (const auto& [name, n] : log.patchFaces)
        m[name].faces = n;
    for (const tsfsl::Patch& p : typesFrom.patches)
        if (m.contains(p.name)) m[p.name].type = p.type;
    return m;
}

struct RoundTripData {
    Input input;
    CheckMeshLog original, ref, imp;
    std::string refProblem, impProblem, importError;
    PolyMesh refMesh;
    double refVolume = NAN;
    fs::path dir;
};

class RoundTrip : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        RoundTripData& d = d_;
        d.original = parseCheckMeshLog(gArgs.caseDir / "log.checkMesh");
        PolyMesh original = readOriginal(gArgs.caseDir);
        d.input = resolveInput(gArgs.caseDir, gArgs.input, gArgs.extrude, original);
        d.refMesh = rounded(std::move(original), d.input.rounding);
        d.refVolume = figuresOf(d.refMesh).stats.totalVolume;
        // one directory per case and input (ctest runs each once), replaced on every run
        d.dir = fs::current_path() /
                ("import-roundtrip-" + caseName(gArgs.caseDir) + "-" + d.input.label);
        // checkMesh of the rounded reference: what a faithful import must get (float32 points
        // could in principle flip a nearly flat face pyramid; the original's log is compared too)
        d.ref = writeAndCheck(d.refMesh, d.dir / "reference", d.refProblem);
        try {
            const PolyMesh imp = tsfsl::readMesh(d.input.path, d.input.options);
            d.imp = writeAndCheck(imp, d.dir / "import", d.impProblem);
        } catch (const std::exception& e) {
            d.importError = e.what();
        }
    }
    static void TearDownTestSuite() {
        // keep the written cases for a look when something failed
        if (::testing::UnitTest::GetInstance()->failed_test_count() == 0) {
            std::error_code ec;
            fs::remove_all(d_.dir, ec);
        } else {
            std::cerr << "round-trip cases kept in " << d_.dir << '\n';
        }
    }
    static void requireImport() {
        ASSERT_TRUE(d_.importError.empty())
            << d_.input.path << " did not import: " << d_.importError;
        ASSERT_TRUE(d_.impProblem.empty()) << d_.impProblem;
    }
    static inline RoundTripData d_;
};

TEST_F(RoundTrip, RoundedReferenceKeepsTheOriginalsCheckMeshFigures) {
    ASSERT_TRUE(d_.refProblem.empty()) << d_.refProblem;
    const Problems c = compareLogCounts(d_.original, d_.ref);
    EXPECT_TRUE(c.empty()) << "checkMesh on our export of the original (rounded as "
                           << d_.input.label
                           << " rounds) disagrees with checkMesh on the original:" << show(c);
    const Problems v = compareVerdicts(d_.original, d_.ref);
    EXPECT_TRUE(v.empty()) << "checkMesh on our export of the original (rounded as "
                           << d_.input.label
                           << " rounds) disagrees with checkMesh on the original:" << show(v);
}

TEST_F(RoundTrip, CheckMeshVerdictAsForTheOriginal) {
    ASSERT_NO_FATAL_FAILURE(requireImport());
    EXPECT_TRUE(d_.imp.meshOk || !d_.original.meshOk) << d_.dir / "import/log.checkMesh"
                                                      << ": not \"Mesh OK.\" as for the original";
    ASSERT_TRUE(d_.refProblem.empty()) << d_.refProblem;
    const Problems p = compareVerdicts(d_.ref, d_.imp);
    EXPECT_TRUE(p.empty()) << d_.dir / "import/log.checkMesh" << show(p);
}

TEST_F(RoundTrip, CountsAndCellTypesAsForTheOriginal) {
    ASSERT_NO_FATAL_FAILURE(requireImport());
    const Problems p = compareLogCounts(d_.original, d_.imp);
    EXPECT_TRUE(p.empty()) << d_.dir / "import/log.checkMesh" << show(p);
}

TEST_F(RoundTrip, PatchFacesAsForTheOriginal) {
    ASSERT_NO_FATAL_FAILURE(requireImport());
    Input in = d_.input;
    in.types = TypeRule::None; // checkMesh prints no types
    const Problems p =
        comparePatches(patchMapOf(d_.original, d_.refMesh), patchMapOf(d_.imp, {}), in);
    EXPECT_TRUE(p.empty()) << d_.dir / "import/log.checkMesh" << show(p);
}

TEST_F(RoundTrip, TotalVolumeAgreesTo1e9) {
    ASSERT_NO_FATAL_FAILURE(requireImport());
    const Problems p = compareVolume(d_.refVolume, d_.imp.totalVolume);
    EXPECT_TRUE(p.empty()) << d_.dir / "import/log.checkMesh" << show(p);
}

// ---------------------------------------------------------------------------------------------
// refused FILE: a 2D mesh without an extrusion depth

TEST(Refused2D, WithoutExtrusionWithAClearMessage) {
    const fs::path file = gArgs.input;
    ASSERT_TRUE(fs::exists(file)) << file;
    try {
        const PolyMesh m = tsfsl::readMesh(file);
        ADD_FAILURE() << file << ": a 2D mesh was read without an extrusion depth (" << m.nCells
                      << " cells)";
    } catch (const tsfsl::ImportError& e) {
        const std::string msg = e.what();
        const bool says2d = msg.find("2D") != std::string::npos ||
                            msg.find("2-D") != std::string::npos ||
                            msg.find("dimension 2") != std::string::npos;
        EXPECT_TRUE(says2d) << "the message does not say the mesh is 2D: " << msg;
        EXPECT_NE(msg.find("extrude"), std::string::npos)
            << "the message does not tell how to read it (extrude): " << msg;
        EXPECT_NE(msg.find(file.filename().string()), std::string::npos)
            << "the message does not name the file: " << msg;
    } catch (const std::exception& e) {
        ADD_FAILURE() << file << ": refused with a " << typeid(e).name()
                      << " instead of tsfsl::ImportError: " << e.what();
    }
}

// ---------------------------------------------------------------------------------------------
// selftest CASE: the comparisons must accept the reference renumbered every way an importer may
// renumber it, and must catch planted faults (so a passing conformance test means something).

// Cells and points permuted, internal faces flipped where the new owner is the larger cell,
// faces shuffled within the internal block and within each patch, each face's loop rotated.
PolyMesh renumbered(const PolyMesh& m, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<Label> cellMap(static_cast<std::size_t>(m.nCells)), pointMap(m.points.size());
    std::iota(cellMap.begin(), cellMap.end(), 0);
    std::iota(pointMap.begin(), pointMap.end(), 0);
    std::shuffle(cellMap.begin(), cellMap.end(), rng);
    std::shuffle(pointMap.begin(), pointMap.end(), rng);
    PolyMesh r;
    r.nCells = m.nCells;
    r.nInternalFaces = m.nInternalFaces;
    r.points.resize(m.points.size());
    for (std::size_t p = 0; p < m.points.size(); ++p)
        r.points[static_cast<std::size_t>(pointMap[p])] = m.points[p];
    std::vector<Label> order(static_cast<std::size_t>(m.nFaces()));
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.begin() + m.nInternalFaces, rng);
    for (const tsfsl::Patch& p : m.patches)
        std::shuffle(order.begin() + p.start, order.begin() + p.start + p.size, rng);
    for (const Label f : order) {
        std::vector<Label> verts;
        for (const Label v : m.face(f))
            verts.push_back(pointMap[static_cast<std::size_t>(v)]);
        std::rotate(verts.begin(), verts.begin() + static_cast<long>(rng() % verts.size()),
                    verts.end());
        Label own = cellMap[static_cast<std::size_t>(m.owner[static_cast<std::size_t>(f)])];
        Label nei =
            m.isInternal(f)
                ? cellMap[static_cast<std::size_t>(m.neighbour[static_cast<std::size_t>(f)])]
                : tsfsl::kNoCell;
        if (nei != tsfsl::kNoCell && nei < own)
            std::reverse(verts.begin(), verts.end()), std::swap(own, nei);
        r.faceVertices.insert(r.faceVertices.end(), verts.begin(), verts.end());
        r.faceOffsets.push_back(static_cast<tsfsl::Offset>(r.faceVertices.size()));
        r.owner.push_back(own);
        r.neighbour.push_back(nei);
    }
    r.patches = m.patches;
    return r;
}

std::string nonEmpty(const std::map<std::string, Problems>& all) {
    std::string s;
    for (const auto& [aspect, p] : all)
        if (!p.empty()) s += "\n" + aspect + ":" + show(p, 5);
    return s.empty() ? " none" : s;
}

class SelfTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        original_ = readOriginal(gArgs.caseDir);
        ref_ = figuresOf(original_);
        input_.label = "selftest";
    }
    static inline PolyMesh original_;
    static inline std::optional<Figures> ref_;
    static inline Input input_;
};

TEST_F(SelfTest, RenumberedMeshPasses) {
    ASSERT_TRUE(ref_->geometryOk);
    const auto all = compareAll(*ref_, figuresOf(renumbered(original_, 1)), input_);
    for (const auto& [aspect, p] : all)
        EXPECT_TRUE(p.empty()) << aspect << show(p);
}

TEST_F(SelfTest, Float32RoundingNeedsTheRoundedReference) {
    // the reason for the rounded reference: the unrounded original would fail the centres
    // (unless every coordinate is a float already, as on a uniform grid of 2^-k steps)
    const PolyMesh m32 = rounded(original_, Rounding::Float32);
    const Figures f32 = figuresOf(renumbered(m32, 2));
    if (m32.points != original_.points) {
        EXPECT_FALSE(compareCells(*ref_, f32).empty())
            << "float32 rounding no longer moves any cell centre by 1e-9 of the domain";
    }
    const auto all = compareAll(figuresOf(m32), f32, input_);
    for (const auto& [aspect, p] : all)
        EXPECT_TRUE(p.empty()) << aspect << show(p);
}

TEST_F(SelfTest, MovedPointIsCaught) {
    PolyMesh m = original_;
    m.points[m.points.size() / 2] += Vec3{1e-6, 1e-6, 1e-6} * ref_->stats.bounds.diagonal();
    const auto all = compareAll(*ref_, figuresOf(renumbered(m, 3)), input_);
    EXPECT_FALSE(all.at("cells").empty()) << nonEmpty(all);
}

TEST_F(SelfTest, FlippedFaceIsCaught) {
    PolyMesh m = original_;
    const auto b =
        m.faceVertices.begin() + m.faceOffsets[static_cast<std::size_t>(m.nInternalFaces / 2)];
    const auto e =
        m.faceVertices.begin() + m.faceOffsets[static_cast<std::size_t>(m.nInternalFaces / 2) + 1];
    std::reverse(b, e);
    const auto all = compareAll(*ref_, figuresOf(renumbered(m, 4)), input_);
    EXPECT_FALSE(all.at("checks").empty()) << nonEmpty(all);
    EXPECT_FALSE(all.at("cells").empty()) << nonEmpty(all);
}

TEST_F(SelfTest, FaceInTheWrongPatchIsCaught) {
    ASSERT_GE(original_.patches.size(), 2u);
    PolyMesh m = original_;
    m.patches[0].size -= 1; // its last face now belongs to the next patch
    m.patches[1].start -= 1, m.patches[1].size += 1;
    const auto all = compareAll(*ref_, figuresOf(renumbered(m, 5)), input_);
    EXPECT_FALSE(all.at("patches").empty()) << nonEmpty(all);
}

TEST_F(SelfTest, ExtraPointIsCaught) {
    PolyMesh m = original_;
    m.points.push_back(m.points.front());
    const auto all = compareAll(*ref_, figuresOf(renumbered(m, 6)), input_);
    EXPECT_FALSE(all.at("counts").empty()) << nonEmpty(all);
    EXPECT_FALSE(all.at("checks").empty()) << nonEmpty(all); // unusedPoints
}

} // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    const std::string usage =
        "usage: test_import_conformance conformance|roundtrip CASE INPUT [--extrude]\n"
        "       test_import_conformance refused FILE\n"
        "       test_import_conformance selftest CASE\n";
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty()) {
        std::cerr << usage;
        return 2;
    }
    gArgs.mode = args[0];
    if (std::erase(args, "--extrude") > 0) gArgs.extrude = true;
    std::string filter;
    if ((gArgs.mode == "conformance" || gArgs.mode == "roundtrip") && args.size() == 3) {
        gArgs.caseDir = args[1], gArgs.input = args[2];
        filter = gArgs.mode == "conformance" ? "ImportConformance*" : "RoundTrip.*";
    } else if (gArgs.mode == "refused" && args.size() == 2) {
        gArgs.input = args[1];
        filter = "Refused2D.*";
    } else if (gArgs.mode == "selftest" && args.size() == 2) {
        gArgs.caseDir = args[1];
        filter = "SelfTest.*";
    } else {
        std::cerr << usage;
        return 2;
    }
    // the mode picks the tests, unless --gtest_filter narrowed them further
    if (GTEST_FLAG_GET(filter) == "*") GTEST_FLAG_SET(filter, filter);
    // checkMesh (round trip) needs these; the Debian build finds everything from WM_PROJECT_DIR
    ::setenv("WM_PROJECT_DIR", "/usr/share/openfoam", 0);
    ::setenv("LC_ALL", "C", 1);
    return RUN_ALL_TESTS();
}
