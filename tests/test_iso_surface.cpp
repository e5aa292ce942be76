// Iso-surfaces (assets/IsoSurface.hpp, issue 17), on generated meshes of hexahedra (jittered:
// non-planar faces), L-shaped cells (not convex) and cells with polygon faces (some not
// star-shaped, so that TetGen splits their cells): a linear field gives the exact plane (every
// point on it to rounding, the area of the box's section), its triangles facing the way the field
// increases; a radial field gives a closed surface (every edge in two triangles, once each way)
// inside the sphere, enclosing most of its volume; a value the grid's points hold themselves
// leaves no triangle without area; carried fields are interpolated as the points are; bad requests
// are errors naming what there is.
#include "support/HardCaseMeshes.hpp"
#include "tsfsl/assets/IsoSurface.hpp"
#include "tsfsl/assets/SurfaceFields.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

using namespace tsfsl;

namespace {

// A point field of the mesh, f(p) at each point.
template <class F> Field pointField(const PolyMesh& m, const std::string& name, F f) {
    Field out;
    out.name = name;
    out.centring = FieldCentring::Point;
    for (const Vec3& p : m.points)
        out.values.push_back(f(p));
    return out;
}

double area(const SurfacePatch& s) {
    double a = 0;
    for (const auto& t : s.triangles)
        a += 0.5 * norm(cross(s.points[t[1]] - s.points[t[0]], s.points[t[2]] - s.points[t[0]]));
    return a;
}

struct NamedMesh {
    std::string name;
    PolyMesh mesh;
};
std::vector<NamedMesh> meshes() {
    return {{"jittered hexahedra", test::hard::hexBox(5, 4, 6, 0.2, 3)},
            {"L-shaped cells", test::hard::lCells(3, 0.1, 5)},
            {"polygon faces",
             test::hard::subdivideEdges(test::hard::hexBox(4, 4, 4, 0.1, 2), 0.5, 0.2, 9)}};
}

} // namespace

TEST(IsoSurface, ALinearFieldGivesTheExactPlaneFacingUp) {
    const Vec3 g{2, 3, -1};
    const double c = 0.25;
    for (NamedMesh& nm : meshes()) {
        SCOPED_TRACE(nm.name);
        nm.mesh.fields.push_back(
            pointField(nm.mesh, "f", [&](const Vec3& p) { return dot(g, p) + c; }));
        const double value = 2.1;
        const std::vector<SurfacePatch> iso =
            isoSurfaces(nm.mesh, std::vector<IsoValue>{{"f", value}});
        ASSERT_EQ(iso.size(), 1u);
        EXPECT_EQ(iso[0].name, "f=2.1");
        ASSERT_GT(iso[0].triangles.size(), 10u);
        double worst = 0;
        for (const Vec3& p : iso[0].points)
            worst = std::max(worst, std::abs(dot(g, p) + c - value) / norm(g));
        EXPECT_LT(worst, 1e-12) << "distance to the plane";
        for (const auto& t : iso[0].triangles) {
            const Vec3 n = cross(iso[0].points[t[1]] - iso[0].points[t[0]],
                                 iso[0].points[t[2]] - iso[0].points[t[0]]);
            if (norm(n) > 1e-14) {
                EXPECT_GT(dot(n, g), 0) << "a triangle faces down the field";
            }
        }
    }
}

TEST(IsoSurface, AnAxisPlaneCutsTheBoxsWholeSection) {
    // hexahedra and L cells fill the unit box with planar sides: a plane x = const cuts 1 x 1
    for (NamedMesh& nm : meshes()) {
        if (nm.name == "polygon faces") continue; // (its boundary is dented: no exact section)
        SCOPED_TRACE(nm.name);
        nm.mesh.fields.push_back(pointField(nm.mesh, "x", [](const Vec3& p) { return p.x; }));
        for (const double x : {0.137, 0.5, 0.91}) {
            const std::vector<SurfacePatch> iso =
                isoSurfaces(nm.mesh, std::vector<IsoValue>{{"x", x}});
            EXPECT_NEAR(area(iso[0]), 1.0, 1e-12) << "x = " << x;
        }
    }
}

TEST(IsoSurface, ARadialFieldGivesAClosedOutwardSurface) {
    for (NamedMesh& nm : meshes()) {
        SCOPED_TRACE(nm.name);
        const Vec3 centre{0.5, 0.5, 0.5};
        nm.mesh.fields.push_back(
            pointField(nm.mesh, "r2", [&](const Vec3& p) { return dot(p - centre, p - centre); }));
        const double r = 0.3;
        const SurfacePatch s = isoSurfaces(nm.mesh, std::vector<IsoValue>{{"r2", r * r}}).front();
        std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
        for (const auto& t : s.triangles)
            for (int k = 0; k < 3; ++k)
                ++directed[{t[k], t[(k + 1) % 3]}];
        std::size_t bad = 0;
        for (const auto& [e, n] : directed)
            bad += n != 1 || directed.count({e.second, e.first}) != 1 ||
                   directed.at({e.second, e.first}) != 1;
        EXPECT_EQ(bad, 0u) << "edges not in exactly two triangles, once each way";
        double volume = 0; // (divergence theorem: positive when the triangles face out)
        for (const auto& t : s.triangles)
            volume += dot(s.points[t[0]] - centre,
                          cross(s.points[t[1]] - centre, s.points[t[2]] - centre)) /
                      6;
        // the tets interpolate r^2 linearly, above the convex r^2: the surface lies inside the
        // sphere, less so the finer the mesh
        const double sphere = 4.0 / 3.0 * std::numbers::pi * r * r * r;
        EXPECT_GT(volume, 0.5 * sphere);
        EXPECT_LT(volume, sphere);
    }
}

TEST(IsoSurface, AValueAtTheVerticesLeavesNoTriangleWithoutArea) {
    // the plane x = 0.5 through a layer of the grid's points: the surface passes through them,
    // one point each, the faces in the plane once, nothing of zero area, no point unused
    for (PolyMesh m : {test::hard::hexBox(4, 4, 4), test::hard::lCells(3, 0, 5)}) {
        m.fields.push_back(pointField(m, "x", [](const Vec3& p) { return p.x; }));
        const SurfacePatch s = isoSurfaces(m, std::vector<IsoValue>{{"x", 0.5}}).front();
        EXPECT_NEAR(area(s), 1.0, 1e-12);
        std::vector<int> uses(s.points.size(), 0);
        std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
        for (const auto& t : s.triangles) {
            EXPECT_GT(norm(cross(s.points[t[1]] - s.points[t[0]], s.points[t[2]] - s.points[t[0]])),
                      0);
            for (int k = 0; k < 3; ++k) {
                ++uses[t[k]];
                ++edges[std::minmax(t[k], t[(k + 1) % 3])];
            }
        }
        EXPECT_EQ(std::count(uses.begin(), uses.end(), 0), 0) << "points no triangle uses";
        for (const auto& [e, n] : edges)
            EXPECT_LE(n, 2) << "an edge in " << n << " triangles";
        for (const Vec3& p : s.points)
            EXPECT_NEAR(p.x, 0.5, 1e-15);
    }
}

TEST(IsoSurface, CarriedFieldsAreInterpolatedAsThePoints) {
    PolyMesh m = test::hard::hexBox(4, 5, 3, 0.2, 11); // its "position" field: the points
    m.fields.push_back(pointField(m, "s", [](const Vec3& p) { return p.x + 2 * p.y; }));
    const std::vector<Field> carried =
        fieldsAtPoints(m, std::vector<std::string>{"position", "cellId"});
    const std::vector<SurfacePatch> iso =
        isoSurfaces(m, std::vector<IsoValue>{{"s", 1.2}, {"s", 0.4}}, carried);
    ASSERT_EQ(iso.size(), 2u);
    for (const SurfacePatch& s : iso) {
        ASSERT_EQ(s.fields.size(), 2u);
        EXPECT_EQ(s.fields[0].name, "position");
        EXPECT_EQ(s.fields[0].components, 3);
        EXPECT_EQ(s.fields[1].centring, FieldCentring::Cell) << "cellId is a cell field";
        ASSERT_EQ(s.fields[0].values.size(), 3 * s.points.size());
        ASSERT_EQ(s.fields[1].values.size(), s.points.size());
        for (std::size_t i = 0; i < s.points.size(); ++i) {
            EXPECT_NEAR(s.fields[0].values[3 * i], s.points[i].x, 1e-12);
            EXPECT_NEAR(s.fields[0].values[3 * i + 1], s.points[i].y, 1e-12);
            EXPECT_NEAR(s.fields[0].values[3 * i + 2], s.points[i].z, 1e-12);
            EXPECT_EQ(s.meshPoints[i], SurfacePatch::kNoPoint);
        }
    }
}

TEST(IsoSurface, BadRequestsAreErrorsNamingWhatThereIs) {
    PolyMesh m = test::hard::hexBox(2, 2, 2);
    try {
        (void)isoSurfaces(m, std::vector<IsoValue>{{"T", 1}});
        ADD_FAILURE() << "an unknown field was taken";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("no field 'T'; the mesh has: cellId, position"),
                  std::string::npos)
            << e.what();
    }
    try {
        (void)isoSurfaces(m, std::vector<IsoValue>{{"position", 1}});
        ADD_FAILURE() << "a vector field was taken";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("3 components"), std::string::npos) << e.what();
    }
    EXPECT_THROW((void)isoSurfaces(m, std::vector<IsoValue>{{"cellId", std::nan("")}}),
                 std::invalid_argument);
    // a cell field is averaged to the points: a surface between the cells' ids
    EXPECT_FALSE(isoSurfaces(m, std::vector<IsoValue>{{"cellId", 3.5}}).front().triangles.empty());
    // a value the field never takes: an empty surface, still named
    const SurfacePatch none = isoSurfaces(m, std::vector<IsoValue>{{"cellId", 100}}).front();
    EXPECT_TRUE(none.triangles.empty() && none.points.empty());
    EXPECT_EQ(none.name, "cellId=100");
}

TEST(IsoSurface, ParsesFieldEqualsValue) {
    const auto ok = parseIsoValue("p_rgh=-1.5e3");
    ASSERT_TRUE(ok);
    EXPECT_EQ(ok->field, "p_rgh");
    EXPECT_EQ(ok->value, -1500);
    EXPECT_EQ(isoSurfaceName(*ok), "p_rgh=-1500");
    const auto last = parseIsoValue("a=b=0.1");
    ASSERT_TRUE(last);
    EXPECT_EQ(last->field, "a=b");
    EXPECT_EQ(isoSurfaceName(*last), "a=b=0.1");
    for (const char* bad : {"T", "T=", "=1", "T=abc", "T=1x", "T=inf", "T=nan", "T= 1"})
        EXPECT_FALSE(parseIsoValue(bad)) << bad;
}
