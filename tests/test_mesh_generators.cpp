#include "support/MeshGenerators.hpp"
#include "tsfsl/mesh/CellShape.hpp"
#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/MeshCheck.hpp"

#include <cmath>
#include <cstdint>
#include <gtest/gtest.h>
#include <stdexcept>
#include <string>
#include <vector>

using namespace tsfsl;

namespace {

// The libmesh tests run every check, -allGeometry ones included.
const tsfsl::MeshCheckOptions kAllChecks{.allChecks = true};

HexBoxOptions opts(int nx, int ny, int nz, double jitter = 0, std::uint64_t seed = 1) {
    HexBoxOptions o;
    o.nx = nx, o.ny = ny, o.nz = nz, o.jitter = jitter, o.seed = seed;
    return o;
}

} // namespace

TEST(HexBox, Counts) {
    const PolyMesh m = makeHexBox(opts(3, 4, 5));
    EXPECT_EQ(m.nCells, 60);
    EXPECT_EQ(m.nPoints(), 4 * 5 * 6);
    EXPECT_EQ(m.nInternalFaces, 2 * 4 * 5 + 3 * 3 * 5 + 3 * 4 * 4);
    EXPECT_EQ(m.nBoundaryFaces(), 2 * (4 * 5 + 3 * 5 + 3 * 4));
    EXPECT_EQ(m.faceOffsets.size(), static_cast<std::size_t>(m.nFaces()) + 1);
    EXPECT_EQ(m.faceVertices.size(), 4u * static_cast<std::size_t>(m.nFaces()));
    EXPECT_EQ(m.neighbour.size(), m.owner.size());
    for (Label f = 0; f < m.nFaces(); ++f)
        EXPECT_EQ(m.faceSize(f), 4);

    const PolyMesh one = makeHexBox(opts(1, 1, 1));
    EXPECT_EQ(one.nCells, 1);
    EXPECT_EQ(one.nInternalFaces, 0);
    EXPECT_EQ(one.nFaces(), 6);
}

TEST(HexBox, UpperTriangularInternalFaces) {
    const PolyMesh m = makeHexBox(opts(4, 3, 2));
    for (Label f = 0; f < m.nInternalFaces; ++f) {
        const auto i = static_cast<std::size_t>(f);
        EXPECT_LT(m.owner[i], m.neighbour[i]);
        if (f == 0) continue;
        // Sorted by owner, then by neighbour.
        EXPECT_TRUE(m.owner[i - 1] < m.owner[i] ||
                    (m.owner[i - 1] == m.owner[i] && m.neighbour[i - 1] < m.neighbour[i]))
            << "face " << f;
    }
    // Every cell pair sharing a face appears once: 4*3*2 cells with up to 3 upper neighbours.
    EXPECT_EQ(m.owner[0], 0);
    EXPECT_EQ(m.neighbour[0], 1);  // +x
    EXPECT_EQ(m.neighbour[1], 4);  // +y
    EXPECT_EQ(m.neighbour[2], 12); // +z
}

TEST(HexBox, PatchesCoverTheBoundaryInOrder) {
    const PolyMesh m = makeHexBox(opts(4, 3, 2));
    const std::vector<std::string> names{"xMin", "xMax", "yMin", "yMax", "zMin", "zMax"};
    const std::vector<Label> sizes{6, 6, 8, 8, 12, 12};
    ASSERT_EQ(m.patches.size(), 6u);
    Label start = m.nInternalFaces;
    const std::vector<FaceGeometry> fg = computeFaceGeometry(m);
    const Vec3 normals[6] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
    for (std::size_t p = 0; p < 6; ++p) {
        const Patch& patch = m.patches[p];
        EXPECT_EQ(patch.name, names[p]);
        EXPECT_EQ(patch.type, "patch");
        EXPECT_EQ(patch.start, start);
        EXPECT_EQ(patch.size, sizes[p]);
        for (Label f = patch.start; f < patch.start + patch.size; ++f) {
            const auto i = static_cast<std::size_t>(f);
            EXPECT_EQ(m.neighbour[i], kNoCell);
            if (f > patch.start) {
                EXPECT_LT(m.owner[i - 1], m.owner[i]);
            }
            // Outward: the area vector is the patch normal times the face area.
            const Vec3 n = fg[i].area / norm(fg[i].area);
            EXPECT_NEAR(dot(n, normals[p]), 1.0, 1e-14) << patch.name;
        }
        start += patch.size;
    }
    EXPECT_EQ(start, m.nFaces());
}

TEST(HexBox, InternalFacesPointFromOwnerToNeighbour) {
    const PolyMesh m = makeHexBox(opts(3, 3, 3, 0.3, 8));
    const CellFaces cf = buildCellFaces(m);
    const std::vector<FaceGeometry> fg = computeFaceGeometry(m);
    const std::vector<CellGeometry> cg = computeCellGeometry(m, cf, fg);
    for (Label f = 0; f < m.nInternalFaces; ++f) {
        const auto i = static_cast<std::size_t>(f);
        const Vec3 d = cg[static_cast<std::size_t>(m.neighbour[i])].centre -
                       cg[static_cast<std::size_t>(m.owner[i])].centre;
        EXPECT_GT(dot(fg[i].area, d), 0) << "face " << f;
    }
}

TEST(HexBox, RegularPointsAndBounds) {
    HexBoxOptions o = opts(2, 4, 5);
    o.lo = {-1, 2, 0.5};
    o.hi = {3, 2.5, 1.0};
    const PolyMesh m = makeHexBox(o);
    // x fastest: point (i,j,k) = i + 3 (j + 5 k).
    const auto at = [&](int i, int j, int k) {
        return m.points[static_cast<std::size_t>(i + 3 * (j + 5 * k))];
    };
    EXPECT_EQ(at(0, 0, 0), (Vec3{-1, 2, 0.5}));
    EXPECT_EQ(at(2, 4, 5), (Vec3{3, 2.5, 1.0}));
    EXPECT_NEAR(at(1, 2, 3).x, 1.0, 1e-15);
    EXPECT_NEAR(at(1, 2, 3).y, 2.25, 1e-15);
    EXPECT_NEAR(at(1, 2, 3).z, 0.8, 1e-15);
    const BoundingBox b = boundingBox(m.points);
    EXPECT_EQ(b.lo, o.lo);
    EXPECT_EQ(b.hi, o.hi);
}

TEST(HexBox, JitterKeepsTheBoundaryAndIsSeeded) {
    HexBoxOptions o = opts(5, 4, 3, 0.3, 77);
    o.lo = {0, 0, 0};
    o.hi = {5, 8, 3}; // cell size 1 x 2 x 1
    const PolyMesh m = makeHexBox(o);
    const PolyMesh regular = makeHexBox(opts(5, 4, 3));
    bool moved = false;
    for (int k = 0; k <= 3; ++k)
        for (int j = 0; j <= 4; ++j)
            for (int i = 0; i <= 5; ++i) {
                const auto idx = static_cast<std::size_t>(i + 6 * (j + 5 * k));
                const Vec3 p = m.points[idx];
                const Vec3 grid{static_cast<double>(i), 2.0 * j, static_cast<double>(k)};
                // Boundary coordinates are exact; interior ones move by at most jitter times the
                // smallest cell edge (1), in every direction.
                if (i == 0 || i == 5) {
                    EXPECT_EQ(p.x, grid.x);
                }
                if (j == 0 || j == 4) {
                    EXPECT_EQ(p.y, grid.y);
                }
                if (k == 0 || k == 3) {
                    EXPECT_EQ(p.z, grid.z);
                }
                EXPECT_LE(std::abs(p.x - grid.x), 0.3);
                EXPECT_LE(std::abs(p.y - grid.y), 0.3);
                EXPECT_LE(std::abs(p.z - grid.z), 0.3);
                if (i > 0 && i < 5 && std::abs(p.x - grid.x) > 1e-3) moved = true;
            }
    EXPECT_TRUE(moved);
    // Same seed, same mesh; another seed, other points; topology does not depend on either.
    EXPECT_EQ(makeHexBox(o).points, m.points);
    HexBoxOptions other = o;
    other.seed = 78;
    const PolyMesh m2 = makeHexBox(other);
    EXPECT_NE(m2.points, m.points);
    EXPECT_EQ(m2.faceVertices, regular.faceVertices);
    EXPECT_EQ(m2.owner, regular.owner);
    EXPECT_EQ(m2.neighbour, regular.neighbour);
}

TEST(HexBox, Fields) {
    const PolyMesh m = makeHexBox(opts(3, 2, 2, 0.2, 3));
    ASSERT_EQ(m.fields.size(), 2u);
    const Field* id = m.findField("cellId");
    ASSERT_NE(id, nullptr);
    EXPECT_EQ(id->centring, FieldCentring::Cell);
    EXPECT_EQ(id->components, 1);
    ASSERT_EQ(id->count(), 12u);
    for (std::size_t c = 0; c < 12; ++c)
        EXPECT_EQ(id->values[c], static_cast<double>(c));
    const Field* pos = m.findField("position");
    ASSERT_NE(pos, nullptr);
    EXPECT_EQ(pos->centring, FieldCentring::Point);
    EXPECT_EQ(pos->components, 3);
    ASSERT_EQ(pos->count(), m.points.size());
    for (std::size_t p = 0; p < m.points.size(); ++p) {
        EXPECT_EQ(pos->values[3 * p], m.points[p].x);
        EXPECT_EQ(pos->values[3 * p + 1], m.points[p].y);
        EXPECT_EQ(pos->values[3 * p + 2], m.points[p].z);
    }
}

TEST(HexBox, RejectsBadOptions) {
    EXPECT_THROW(makeHexBox(opts(0, 1, 1)), std::invalid_argument);
    EXPECT_THROW(makeHexBox(opts(1, -2, 1)), std::invalid_argument);
    EXPECT_THROW(makeHexBox(opts(1, 1, 1, -0.1)), std::invalid_argument);
    EXPECT_THROW(makeHexBox(opts(1, 1, 1, 0.5)), std::invalid_argument);
    EXPECT_THROW(makeHexBox(opts(1, 1, 1, std::nan(""))), std::invalid_argument);
    HexBoxOptions flat = opts(1, 1, 1);
    flat.hi.z = flat.lo.z;
    EXPECT_THROW(makeHexBox(flat), std::invalid_argument);
    EXPECT_THROW(makeHexBox(opts(2000, 2000, 2000)), std::length_error);
}

class HexBoxProperty
    : public ::testing::TestWithParam<std::tuple<int, int, int, double, std::uint64_t>> {};

TEST_P(HexBoxProperty, ValidHexMesh) {
    const auto [nx, ny, nz, jitter, seed] = GetParam();
    const PolyMesh m = makeHexBox(opts(nx, ny, nz, jitter, seed));
    const CellFaces cf = buildCellFaces(m);
    const auto shapes = countCellShapes(m, cf);
    EXPECT_EQ(shapes[static_cast<std::size_t>(CellShape::Hexahedron)], m.nCells);
    for (Label c = 0; c < m.nCells; ++c)
        EXPECT_EQ(cf.count(c), 6);
    const MeshCheckReport r = checkMesh(m, kAllChecks);
    for (const CheckFinding& f : r.findings) {
        // Interior faces of a jittered box are warped, which makes cells non-convex by the
        // fan-triangle definition; a regular box has no concave cells at all.
        if (f.name == "concaveCells" && jitter > 0) continue;
        EXPECT_EQ(f.count, 0) << f.name;
        EXPECT_FALSE(f.skipped) << f.name;
    }
    const std::vector<FaceGeometry> fg = computeFaceGeometry(m);
    double total = 0;
    for (const CellGeometry& g : computeCellGeometry(m, cf, fg))
        total += g.volume;
    EXPECT_NEAR(total, 1.0, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(
    Boxes, HexBoxProperty,
    ::testing::Values(std::make_tuple(1, 1, 1, 0.0, 1ULL), std::make_tuple(6, 5, 4, 0.0, 1ULL),
                      std::make_tuple(6, 5, 4, 0.1, 2ULL), std::make_tuple(8, 8, 8, 0.25, 3ULL),
                      std::make_tuple(1, 9, 2, 0.4, 4ULL), std::make_tuple(16, 2, 1, 0.25, 5ULL)));
