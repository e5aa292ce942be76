// Cell -> point averaging: constants stay constant, a linear field on a regular grid gives its
// value at interior points (the mean of the 8 cells around), each cell counts once however many
// of its faces hold a point, unused points get 0, polyhedral meshes match a plain serial
// reference exactly, and bad input is refused.
#include "support/MeshGenerators.hpp"
#include "support/TestSupport.hpp"
#include "tsfsl/mesh/FieldInterpolation.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <set>
#include <stdexcept>
#include <vector>

using namespace tsfsl;

namespace {

HexBoxOptions box(int nx, int ny, int nz, double jitter = 0) {
    HexBoxOptions o;
    o.nx = nx, o.ny = ny, o.nz = nz, o.jitter = jitter;
    return o;
}

Field cellField(const PolyMesh& m, int components, auto value) {
    Field f{"f", FieldCentring::Cell, components, {}};
    for (Label c = 0; c < m.nCells; ++c)
        for (int k = 0; k < components; ++k)
            f.values.push_back(value(c, k));
    return f;
}

// A serial reference: each cell's distinct points through std::set, summed from the last cell to
// the first (VTK 9.1's order, which cellToPointAverage follows to match VTK bit for bit).
std::vector<double> reference(const PolyMesh& m, const Field& f) {
    const CellFaces cf = buildCellFaces(m);
    const auto nc = static_cast<std::size_t>(f.components);
    std::vector<double> sum(m.points.size() * nc, 0.0);
    std::vector<int> count(m.points.size(), 0);
    for (Label c = m.nCells - 1; c >= 0; --c) {
        std::set<Label> pts;
        for (Label face : cf.of(c))
            for (Label p : m.face(face))
                pts.insert(p);
        for (Label p : pts) {
            ++count[static_cast<std::size_t>(p)];
            for (std::size_t k = 0; k < nc; ++k)
                sum[static_cast<std::size_t>(p) * nc + k] +=
                    f.values[static_cast<std::size_t>(c) * nc + k];
        }
    }
    for (std::size_t p = 0; p < count.size(); ++p)
        for (std::size_t k = 0; k < nc; ++k)
            if (count[p] > 0) sum[p * nc + k] /= count[p];
    return sum;
}

TEST(CellToPoint, ConstantFieldStaysConstant) {
    const PolyMesh hex = makeHexBox(box(5, 4, 3, 0.2));
    const Label fanFaces[] = {0, 7, 30, hex.nFaces() - 1};
    const PolyMesh poly = splitFacesIntoFans(hex, fanFaces);
    for (const PolyMesh* m : {&hex, &poly}) {
        const Field f = cellField(*m, 1, [](Label, int) { return 3.75; });
        const Field p = cellToPointAverage(*m, f);
        EXPECT_EQ(p.name, "f");
        EXPECT_EQ(p.centring, FieldCentring::Point);
        EXPECT_EQ(p.components, 1);
        ASSERT_EQ(p.values.size(), m->points.size());
        for (double v : p.values)
            EXPECT_DOUBLE_EQ(v, 3.75);
    }
}

// On a regular grid the 8 cells around an interior point are symmetric about it, so their mean
// of a linear function is its value at the point; a corner point has its one cell's value.
TEST(CellToPoint, LinearFieldOnRegularGrid) {
    const int nx = 4, ny = 3, nz = 5;
    HexBoxOptions o = box(nx, ny, nz);
    o.lo = {-1, 0, 2};
    o.hi = {1, 3, 7};
    const PolyMesh m = makeHexBox(o);
    const Vec3 h{2.0 / nx, 3.0 / ny, 5.0 / nz};
    auto centre = [&](Label c) {
        const int i = c % nx, j = (c / nx) % ny, k = c / (nx * ny);
        return Vec3{-1 + (i + 0.5) * h.x, (j + 0.5) * h.y, 2 + (k + 0.5) * h.z};
    };
    auto linear = [](const Vec3& x, int k) {
        return k == 0 ? 1.5 + 2 * x.x - 3 * x.y + 0.5 * x.z : (k == 1 ? -x.x + x.z : 4 * x.y - 2.0);
    };
    const Field scalar = cellField(m, 1, [&](Label c, int) { return linear(centre(c), 0); });
    const Field vector = cellField(m, 3, [&](Label c, int k) { return linear(centre(c), k); });
    const Field* both[] = {&scalar, &vector};
    const std::vector<Field> p = cellToPointAverage(m, both);
    ASSERT_EQ(p.size(), 2u);
    ASSERT_EQ(p[1].components, 3);
    int interior = 0;
    for (int k = 1; k < nz; ++k)
        for (int j = 1; j < ny; ++j)
            for (int i = 1; i < nx; ++i) {
                const auto pt = static_cast<std::size_t>(i + (nx + 1) * (j + (ny + 1) * k));
                const Vec3& x = m.points[pt];
                EXPECT_NEAR(p[0].values[pt], linear(x, 0), 1e-12) << pt;
                for (int c = 0; c < 3; ++c)
                    EXPECT_NEAR(p[1].values[pt * 3 + static_cast<std::size_t>(c)], linear(x, c),
                                1e-12)
                        << pt << " component " << c;
                ++interior;
            }
    EXPECT_EQ(interior, (nx - 1) * (ny - 1) * (nz - 1));
    EXPECT_DOUBLE_EQ(p[0].values[0], scalar.values[0]);         // corner: cell 0
    EXPECT_DOUBLE_EQ(p[0].values.back(), scalar.values.back()); // corner: last cell
    EXPECT_DOUBLE_EQ(p[1].values[1], vector.values[1]);         // corner, component 1
    EXPECT_DOUBLE_EQ(p[0].values[1], (scalar.values[0] + scalar.values[1]) / 2); // edge: 2 cells
    // the one-field form gives the same as the batch; an empty batch gives nothing
    EXPECT_EQ(cellToPointAverage(m, vector).values, p[1].values);
    EXPECT_TRUE(cellToPointAverage(m, std::span<const Field* const>{}).empty());
}

// Agglomerated cells share several faces with a neighbour and hold a point on many of their
// faces: each cell still counts once, so an average of two cells is their plain mean.
TEST(CellToPoint, EachCellCountsOnce) {
    const PolyMesh hex = makeHexBox(box(2, 2, 1));
    const Label map[] = {0, 0, 0, 1}; // an L of three hexahedra, and the fourth
    const PolyMesh m = agglomerateCells(hex, map, 2);
    ASSERT_EQ(m.nCells, 2);
    const Field f = cellField(m, 1, [](Label c, int) { return c == 0 ? 0.0 : 1.0; });
    const Field p = cellToPointAverage(m, f);
    // the points at the centre column (x = y = 0.5) belong to both cells
    int shared = 0;
    for (std::size_t i = 0; i < m.points.size(); ++i) {
        const Vec3& x = m.points[i];
        if (std::abs(x.x - 0.5) < 1e-12 && std::abs(x.y - 0.5) < 1e-12) {
            EXPECT_EQ(p.values[i], 0.5) << i;
            ++shared;
        }
    }
    EXPECT_EQ(shared, 2);
    EXPECT_EQ(p.values, reference(m, f));
}

TEST(CellToPoint, MatchesSerialReferenceOnPolyhedra) {
    const PolyMesh hex = makeHexBox(box(14, 12, 10, 0.2));
    std::vector<Label> fan;
    for (Label f = 0; f < hex.nFaces(); f += 3)
        fan.push_back(f);
    const PolyMesh m = splitFacesIntoFans(hex, fan);
    const Field f = cellField(m, 3, [](Label c, int k) { return std::sin(0.37 * c + k) * 1e3; });
    const Field p = cellToPointAverage(m, f);
    EXPECT_EQ(p.values, reference(m, f)); // same sums in the same order: bit for bit
}

TEST(CellToPoint, UnusedPointGetsZero) {
    PolyMesh m = makeHexBox(box(2, 1, 1));
    m.points.push_back({5, 5, 5});
    const Field f = cellField(m, 1, [](Label c, int) { return 2.0 + c; });
    const Field p = cellToPointAverage(m, f);
    ASSERT_EQ(p.values.size(), m.points.size());
    EXPECT_EQ(p.values.back(), 0.0);
    EXPECT_EQ(p.values[0], 2.0);
}

TEST(CellToPoint, RefusesBadInput) {
    PolyMesh m = makeHexBox(box(2, 2, 2));
    const Field good = cellField(m, 1, [](Label, int) { return 1.0; });
    Field pointField = good;
    pointField.centring = FieldCentring::Point;
    EXPECT_THROW((void)cellToPointAverage(m, pointField), std::invalid_argument);
    EXPECT_THROW((void)cellToPointAverage(m, *m.findField("position")), std::invalid_argument);
    Field noComponents = good;
    noComponents.components = 0;
    EXPECT_THROW((void)cellToPointAverage(m, noComponents), std::invalid_argument);
    Field short_ = good;
    short_.values.pop_back();
    EXPECT_THROW((void)cellToPointAverage(m, short_), std::invalid_argument);
    Field vector3 = good; // 8 values: not 3 per cell
    vector3.components = 3;
    EXPECT_THROW((void)cellToPointAverage(m, vector3), std::invalid_argument);
    try {
        (void)cellToPointAverage(m, short_);
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("f"), std::string::npos) << e.what();
    }
    m.faceVertices[3] = m.nPoints(); // out of range
    EXPECT_THROW((void)cellToPointAverage(m, good), std::invalid_argument);
    m.faceVertices[3] = -1;
    EXPECT_THROW((void)cellToPointAverage(m, good), std::invalid_argument);
}

} // namespace
