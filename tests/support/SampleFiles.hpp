// Test support: small sample bricks and files shared by the format tests. Header-only.
#pragma once

#include "ReferenceBrickEncoder.hpp"

#include <cmath>
#include <numbers>
#include <string>

namespace tsfsl::format::testing {

// The specification's worked example (formats/tsfsl-format.md): tetrahedra A = (0,1,2,3) and
// B = (1,2,3,4) sharing face (1,2,3), which is in B's sequence (A lies behind it).
inline std::vector<Point> twoTetrahedraPoints() {
    return {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
}
inline std::vector<CellSpec> twoTetrahedraCells() {
    return {
        {{{0, 1, 2}, kOutsideMesh, Record::Auto, {}},
         {{0, 3, 1}, kOutsideMesh, Record::Auto, {}},
         {{0, 2, 3}, kOutsideMesh, Record::Auto, {}}},
        {{{1, 2, 3}, 0, Record::Auto, {}},
         {{1, 4, 2}, kOutsideMesh, Record::Auto, {}},
         {{1, 3, 4}, kOutsideMesh, Record::Auto, {}},
         {{2, 4, 3}, kOutsideMesh, Record::Auto, {}}},
    };
}

// A column of `levels` prisms over a regular `sides`-gon (fans for sides >= 5, long fans for
// sides > 62), stacked along z, sharing their polygons. Faces oriented outward.
inline void prismColumn(int levels, int sides, std::vector<Point>& pts,
                        std::vector<std::vector<std::vector<std::uint32_t>>>& cells) {
    pts.clear();
    cells.clear();
    for (int l = 0; l <= levels; ++l)
        for (int s = 0; s < sides; ++s) {
            const double a = 2 * std::numbers::pi * s / sides;
            pts.push_back({std::cos(a), std::sin(a), static_cast<double>(l)});
        }
    auto id = [&](int l, int s) { return static_cast<std::uint32_t>(l * sides + (s % sides)); };
    for (int l = 0; l < levels; ++l) {
        std::vector<std::vector<std::uint32_t>> cell;
        std::vector<std::uint32_t> bottom, top;
        for (int s = 0; s < sides; ++s) {
            bottom.push_back(id(l, s));
            top.push_back(id(l + 1, s));
            cell.push_back({id(l, s), id(l, s + 1), id(l + 1, s + 1), id(l + 1, s)});
        }
        cell.push_back(bottom);
        cell.push_back(top);
        cells.push_back(cell);
    }
    orientOutward(pts, cells);
}

inline std::vector<FieldInfo> sampleFields() {
    return {{"p", Centring::Cell}, {"T", Centring::Point}};
}

// A small valid file: brick 0 the worked example (16-bit indices, kind Triangles), brick 1 two
// stacked pentagonal prisms (32-bit indices, kind General: fans, quads, one triangulated quad,
// one face outside the brick); a cell and a point field; a kD tree splitting x at 0.5.
inline TsfslFile smallFile() {
    TsfslFile f;
    f.fields = sampleFields();
    BuildOptions o;
    o.fields = f.fields;
    o.indexBits = 16;
    Brick b0 = buildBrick(twoTetrahedraPoints(), twoTetrahedraCells(), o).brick;
    std::vector<Point> pts;
    std::vector<std::vector<std::vector<std::uint32_t>>> cells;
    prismColumn(2, 5, pts, cells);
    std::mt19937_64 rng(7);
    std::vector<CellSpec> seq = assignSequences(cells, rng);
    bool triangulated = false, outsideBrick = false;
    for (auto& cell : seq)
        for (auto& face : cell) {
            if (!triangulated && face.vertices.size() == 4) {
                face.record = Record::Triangulated;
                triangulated = true;
            } else if (!outsideBrick && face.behind == kOutsideMesh && face.vertices.size() == 4) {
                face.behind = kOutsideBrick;
                outsideBrick = true;
            }
        }
    o.indexBits = 32;
    o.firstCellId = 500;
    o.backOrderSeed = 3;
    Brick b1 = buildBrick(pts, seq, o).brick;
    b0.lo = {-1, -1, -1};
    b0.hi = {0.5, 2, 2};
    b1.lo = {0.5, -1, -1};
    b1.hi = {3, 2, 3};
    f.bricks = {b0, b1};
    KdNode root;
    root.axis = 0;
    root.split = 0.5;
    root.low = 1;
    root.high = 2;
    KdNode leaf0, leaf1;
    leaf0.low = 0;
    leaf1.low = 1;
    f.nodes = {root, leaf0, leaf1};
    f.metadata = R"({"format": "tsfsl", "formatVersion": "1.0", "toolVersion": "test",)"
                 R"( "source": {"path": "µ-mesh", "format": "test"}, "units": {"length": "m"}})";
    return f;
}

} // namespace tsfsl::format::testing
