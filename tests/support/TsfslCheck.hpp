// checkTsfsl: builds a mesh's .tsfsl file and checks every brick against the mesh through the
// format's own traversal API (what a renderer sees). Shared by the builder's property tests and
// the tests on OpenFOAM-generated cases.
//  * the reader's validation passes, and write -> read gives the same file;
//  * enumerating the faces of every cell through the stored links gives exactly its faces, with
//    the stored orientation the sequences demand (a face faces toward its sequence's cell);
//  * stepping across every face from either side reaches the right neighbour (or leaves the mesh
//    or the brick exactly where it should), and f + c links are stored per brick;
//  * each face's triangles cover it with its area vector (1e-12 relative), each cell of each
//    brick is closed, each brick's submesh boundary is closed;
//  * every cell is in at least one brick; fields and ranges are the mesh's; the equivalent
//    tetrahedra are counted as paper §5.2 says.
#pragma once

#include "TestSupport.hpp"
#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/builder/TsfslBuilder.hpp"
#include "tsfsl/formats/TsfslReader.hpp"
#include "tsfsl/formats/TsfslTraversal.hpp"
#include "tsfsl/formats/TsfslWriter.hpp"
#include "tsfsl/mesh/Geometry.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace tsfsl::test {

using format::Brick;
using format::BrickWalker;
using format::FaceSide;

inline std::vector<Label> canonical(std::vector<Label> v) {
    std::sort(v.begin(), v.end());
    return v;
}

inline Vec3 polygonArea(const PolyMesh& mesh, const std::vector<Label>& verts) {
    return faceGeometry(mesh.points, verts).area;
}

// Local vertex -> global point, found by the brick's float32 positions.
inline std::vector<Label> mapVertices(const PolyMesh& mesh, const Brick& brick) {
    std::map<std::array<float, 3>, Label> byPosition;
    const PositionGrid grid = tsfslPositionGrid(mesh);
    for (Label p = 0; p < mesh.nPoints(); ++p) {
        const Vec3 x = grid.snap(mesh.points[static_cast<std::size_t>(p)]);
        byPosition[{static_cast<float>(x.x - brick.origin[0]),
                    static_cast<float>(x.y - brick.origin[1]),
                    static_cast<float>(x.z - brick.origin[2])}] = p;
    }
    std::vector<Label> global(brick.nPoints, -1);
    for (std::uint32_t v = 0; v < brick.nPoints; ++v) {
        const auto it = byPosition.find(
            {brick.positions[3 * v], brick.positions[3 * v + 1], brick.positions[3 * v + 2]});
        if (it != byPosition.end()) global[v] = it->second;
    }
    return global;
}

inline void expectSameFile(const format::TsfslFile& a, const format::TsfslFile& b) {
    EXPECT_EQ(a.metadata, b.metadata);
    ASSERT_EQ(a.fields.size(), b.fields.size());
    for (std::size_t i = 0; i < a.fields.size(); ++i) {
        EXPECT_EQ(a.fields[i].name, b.fields[i].name);
        EXPECT_EQ(a.fields[i].centring, b.fields[i].centring);
    }
    ASSERT_EQ(a.nodes.size(), b.nodes.size());
    for (std::size_t i = 0; i < a.nodes.size(); ++i) {
        EXPECT_EQ(a.nodes[i].axis, b.nodes[i].axis);
        EXPECT_EQ(a.nodes[i].split, b.nodes[i].split);
        EXPECT_EQ(a.nodes[i].low, b.nodes[i].low);
        EXPECT_EQ(a.nodes[i].high, b.nodes[i].high);
    }
    ASSERT_EQ(a.bricks.size(), b.bricks.size());
    for (std::size_t i = 0; i < a.bricks.size(); ++i) {
        const Brick &x = a.bricks[i], &y = b.bricks[i];
        EXPECT_EQ(x.lo, y.lo);
        EXPECT_EQ(x.hi, y.hi);
        EXPECT_EQ(x.origin, y.origin);
        EXPECT_EQ(x.indexBits, y.indexBits);
        EXPECT_EQ(x.kind, y.kind);
        EXPECT_EQ(x.nCells, y.nCells);
        EXPECT_EQ(x.nPoints, y.nPoints);
        EXPECT_EQ(x.nVertices, y.nVertices);
        EXPECT_EQ(x.positions, y.positions);
        EXPECT_EQ(x.words, y.words);
        EXPECT_EQ(x.boundaryFaces, y.boundaryFaces);
        EXPECT_EQ(x.cellIds, y.cellIds);
        EXPECT_EQ(x.fields, y.fields);
        ASSERT_EQ(x.fieldRanges.size(), y.fieldRanges.size());
        for (std::size_t k = 0; k < x.fieldRanges.size(); ++k) {
            EXPECT_EQ(x.fieldRanges[k].min, y.fieldRanges[k].min);
            EXPECT_EQ(x.fieldRanges[k].max, y.fieldRanges[k].max);
        }
    }
}

struct Expect {
    std::int64_t maxBrickCells = 65536;
    int indexBits = 16;
    bool magnitudes = false;
};

// Builds the file and checks everything listed at the top, leaving the report in `rep` (a void
// function, so that gtest's ASSERTs can end it).
inline void checkTsfslInto(const PolyMesh& mesh, const Expect& e, TsfslBuildReport& rep) {
    TsfslBuildOptions options;
    options.maxBrickCells = e.maxBrickCells;
    options.indexBits = e.indexBits;
    options.magnitudes = e.magnitudes;
    const format::TsfslFile file = buildTsfslFile(mesh, options, &rep, R"({"test": true})");
    const CellFaces cellFaces = buildCellFaces(mesh);
    const std::vector<TsfslFieldSource> fields = selectTsfslFields(mesh, options);

    // faces by vertex set
    std::map<std::vector<Label>, Label> faceByKey;
    for (Label f = 0; f < mesh.nFaces(); ++f) {
        const auto face = mesh.face(f);
        faceByKey[canonical({face.begin(), face.end()})] = f;
    }

    std::vector<int> bricksOfCell(static_cast<std::size_t>(mesh.nCells), 0);
    std::int64_t links = 0, brickCells = 0;
    for (std::size_t b = 0; b < file.bricks.size(); ++b) {
        SCOPED_TRACE("brick " + std::to_string(b));
        const Brick& brick = file.bricks[b];
        EXPECT_EQ(brick.indexBits, e.indexBits);
        EXPECT_LE(brick.nCells, static_cast<std::uint64_t>(e.maxBrickCells));
        if (e.indexBits == 16) {
            EXPECT_LE(brick.nVertices, 65536u);
        }
        EXPECT_NO_THROW(format::validateBrick(brick, file.fields.size(), file.fields, "brick"));
        brickCells += brick.nCells;
        const std::vector<Label> global = mapVertices(mesh, brick);
        ASSERT_TRUE(std::find(global.begin(), global.end(), -1) == global.end())
            << "a brick vertex is not a mesh point";
        std::map<Label, std::uint32_t> localOf;
        for (std::uint32_t c = 0; c < brick.nCells; ++c) {
            localOf[static_cast<Label>(brick.cellIds[c])] = c;
            ++bricksOfCell[brick.cellIds[c]];
        }

        const BrickWalker walker(brick);
        std::vector<FaceSide> sides;
        std::vector<std::uint32_t> polygon;
        std::vector<std::array<std::uint32_t, 3>> tris;
        auto globalPolygon = [&](std::uint32_t face) {
            walker.faceVertices(face, polygon);
            std::vector<Label> g;
            for (const std::uint32_t v : polygon)
                g.push_back(global[v]);
            return g;
        };

        // every face: triangles cover it; links counted
        std::vector<std::uint32_t> outside;
        walker.forEachFace([&](std::uint32_t face) {
            const std::vector<Label> poly = globalPolygon(face);
            const Vec3 area = polygonArea(mesh, poly);
            Vec3 centre{};
            for (const Label p : poly)
                centre += mesh.points[static_cast<std::size_t>(p)];
            centre /= static_cast<double>(poly.size());
            walker.triangles(face, tris);
            Vec3 sum{};
            double mag = 0;
            const auto c = walker.centroid(face);
            for (const auto& t : tris) {
                Vec3 x[3];
                for (int k = 0; k < 3; ++k)
                    x[k] = c && t[static_cast<std::size_t>(k)] == *c
                               ? centre
                               : mesh.points[static_cast<std::size_t>(
                                     global[t[static_cast<std::size_t>(k)]])];
                const Vec3 a = 0.5 * cross(x[1] - x[0], x[2] - x[0]);
                sum += a;
                mag += norm(a);
            }
            EXPECT_LE(norm(sum - area), 1e-12 * std::max(mag, 1e-300)) << "face at word " << face;
            const std::uint32_t back = walker.backLinkRaw(face);
            if (back == format::kLinkOutsideMesh || back == format::kLinkOutsideBrick)
                outside.push_back(face);
            else
                ++links;
        });
        links += brick.nCells;
        std::sort(outside.begin(), outside.end());
        EXPECT_EQ(outside, brick.boundaryFaces);

        // every cell: its faces, orientations, neighbours, closure
        Vec3 boundarySum{};
        double boundaryMag = 0;
        for (const std::uint32_t face : brick.boundaryFaces) {
            const Vec3 a = polygonArea(mesh, globalPolygon(face));
            boundarySum += a;
            boundaryMag += norm(a);
        }
        EXPECT_LE(norm(boundarySum), 1e-9 * boundaryMag) << "the submesh boundary is not closed";

        for (std::uint32_t c = 0; c < brick.nCells; ++c) {
            const Label gc = static_cast<Label>(brick.cellIds[c]);
            walker.facesOfCell(walker.firstFace(c), sides);
            std::set<Label> got;
            Vec3 outward{};
            double mag = 0;
            for (const FaceSide& s : sides) {
                EXPECT_EQ(walker.cellOf(s), c);
                const std::vector<Label> poly = globalPolygon(s.face);
                const auto it = faceByKey.find(canonical(poly));
                ASSERT_NE(it, faceByKey.end())
                    << "cell " << gc << ": a stored face is no mesh face";
                const Label f = it->second;
                EXPECT_TRUE(got.insert(f).second) << "cell " << gc << ": face " << f << " twice";
                // orientation: a face faces toward the cell in front of it; the mesh's normal
                // points out of the owner
                const Label own = mesh.owner[static_cast<std::size_t>(f)];
                const Label nei = mesh.neighbour[static_cast<std::size_t>(f)];
                const Label front = s.cellInFront ? gc : (gc == own ? nei : own);
                const Vec3 a = polygonArea(mesh, poly);
                const Vec3 meshArea = faceGeometry(mesh.points, mesh.face(f)).area;
                EXPECT_GT(dot(a, meshArea) * (front == nei ? 1 : -1), 0)
                    << "face " << f << " orientation";
                outward += s.cellInFront ? -1.0 * a : a;
                mag += norm(a);
                // across
                const Label other = gc == own ? nei : own;
                const auto across = walker.across(s);
                const bool otherInBrick = other != kNoCell && localOf.count(other);
                EXPECT_EQ(across.has_value(), otherInBrick) << "face " << f;
                if (across && otherInBrick) {
                    EXPECT_EQ(across->face, s.face);
                    EXPECT_EQ(walker.cellOf(*across), localOf[other]);
                }
                if (!otherInBrick && s.cellInFront) {
                    EXPECT_EQ(walker.backLinkRaw(s.face), other == kNoCell
                                                              ? format::kLinkOutsideMesh
                                                              : format::kLinkOutsideBrick);
                }
            }
            std::set<Label> want(cellFaces.of(gc).begin(), cellFaces.of(gc).end());
            EXPECT_EQ(got, want) << "cell " << gc;
            EXPECT_LE(norm(outward), 1e-9 * mag) << "cell " << gc << " is not closed";
        }

        // fields
        ASSERT_EQ(brick.fields.size(), fields.size());
        for (std::size_t k = 0; k < fields.size(); ++k) {
            const Field& fl = mesh.fields[fields[k].meshField];
            auto value = [&](std::size_t i) {
                if (!fields[k].magnitude)
                    return fl.values[i * static_cast<std::size_t>(fl.components)];
                double s = 0;
                for (int m = 0; m < fl.components; ++m)
                    s += std::pow(fl.values[i * static_cast<std::size_t>(fl.components) +
                                            static_cast<std::size_t>(m)],
                                  2);
                return std::sqrt(s);
            };
            if (fields[k].info.centring == format::Centring::Cell) {
                for (std::uint32_t c = 0; c < brick.nCells; ++c)
                    EXPECT_EQ(brick.fields[k][c], static_cast<float>(value(brick.cellIds[c])));
            } else {
                for (std::uint32_t v = 0; v < brick.nPoints; ++v)
                    EXPECT_EQ(brick.fields[k][v],
                              static_cast<float>(value(static_cast<std::size_t>(global[v]))));
            }
            const auto [mn, mx] =
                std::minmax_element(brick.fields[k].begin(), brick.fields[k].end());
            EXPECT_EQ(brick.fieldRanges[k].min, *mn);
            EXPECT_EQ(brick.fieldRanges[k].max, *mx);
        }
    }
    for (Label c = 0; c < mesh.nCells; ++c)
        EXPECT_GE(bricksOfCell[static_cast<std::size_t>(c)], 1)
            << "cell " << c << " is in no brick";
    EXPECT_EQ(links, rep.links);
    EXPECT_EQ(brickCells, rep.brickCells);
    EXPECT_EQ(static_cast<std::int64_t>(file.bricks.size()), rep.bricks);
    EXPECT_NEAR(rep.cellOverhead, double(brickCells - mesh.nCells) / mesh.nCells, 1e-12);

    // the equivalent tetrahedra (§5.2), counted independently
    const FaceTriangulation tri = triangulateFaces(mesh);
    std::int64_t tets = 0;
    std::vector<std::array<Label, 3>> t3;
    for (Label f = 0; f < mesh.nFaces(); ++f) {
        t3.clear();
        appendFaceTriangles(mesh, tri, f, -1, t3);
        tets += static_cast<std::int64_t>(t3.size()) * (mesh.isInternal(f) ? 2 : 1);
    }
    EXPECT_EQ(rep.equivalentTetrahedra, tets);

    // write -> read -> the same file
    test::ScratchDir dir("tsfsl-builder");
    const std::string path = (dir.path() / "mesh.tsfsl").string();
    format::writeTsfsl(path, file);
    const format::TsfslFile back = format::readTsfsl(path);
    expectSameFile(file, back);
}

inline TsfslBuildReport checkTsfsl(const PolyMesh& mesh, const Expect& e = {}) {
    TsfslBuildReport rep;
    checkTsfslInto(mesh, e, rep);
    return rep;
}

} // namespace tsfsl::test
