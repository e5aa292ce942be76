#include "tsfsl/render/ReadableDefaults.hpp"

#include "tsfsl/formats/FaceRecord.hpp"
#include "tsfsl/formats/MeshBounds.hpp"
#include "tsfsl/formats/TsfslTraversal.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace tsfsl::render {

double meanThickness(const format::TsfslFile& file, const Vec3& direction) {
    const auto [blo, bhi] = format::meshBounds(file);
    const Vec3 centre{0.5 * (blo[0] + bhi[0]), 0.5 * (blo[1] + bhi[1]), 0.5 * (blo[2] + bhi[2])};
    double sixVolume = 0, projected = 0;
    std::vector<std::array<std::uint32_t, 3>> tris;
    std::vector<format::FaceSide> faces;
    // A cell straddling a split is in several bricks, each with all its faces: its boundary
    // faces count in the first brick holding it, so the sums do not depend on the bricking (a
    // rule by position missed the faces lying on a split plane).
    std::vector<std::uint8_t> counted;
    for (const format::Brick& b : file.bricks) {
        const format::BrickWalker walker(b);
        // relative to the mesh centre, to keep the volume sums free of cancellation
        const Vec3 shift = Vec3{b.origin[0], b.origin[1], b.origin[2]} - centre;
        auto at = [&](std::uint32_t v) {
            return Vec3{b.positions[3 * v], b.positions[3 * v + 1], b.positions[3 * v + 2]} + shift;
        };
        for (std::uint32_t cell = 0; cell < b.nCells; ++cell) {
            const std::uint32_t id = b.cellIds[cell];
            if (counted.size() <= id) counted.resize(std::size_t(id) + 1, 0);
            if (counted[id]) continue;
            counted[id] = 1;
            walker.facesOfCell(walker.firstFace(cell), faces);
            for (const format::FaceSide& side : faces) {
                if (!side.cellInFront || walker.backLinkRaw(side.face) != format::kLinkOutsideMesh)
                    continue;
                walker.triangles(side.face, tris);
                for (const auto& t : tris) {
                    const Vec3 p = at(t[0]), q = at(t[1]), r = at(t[2]);
                    const Vec3 n = cross(q - p, r - p); // twice the area, into the mesh
                    sixVolume += dot(p, cross(q, r));
                    projected += 0.5 * std::max(0.0, dot(n, direction)); // faces rays enter by
                }
            }
        }
    }
    const double volume = std::fabs(sixVolume) / 6;
    return projected > 0 ? volume / projected : 0;
}

double meanOpacity(const TransferFunction& tf, const format::TsfslFile& file, std::size_t field) {
    // a cell field's value once per cell (cells in several bricks are stored in each)
    const bool perCell = file.fields.at(field).centring == format::Centring::Cell;
    std::vector<std::uint8_t> counted;
    double sum = 0;
    std::size_t n = 0;
    for (const format::Brick& b : file.bricks) {
        const std::vector<float>& values = b.fields[field];
        for (std::size_t i = 0; i < values.size(); ++i) {
            if (perCell) {
                const std::uint32_t id = b.cellIds[i];
                if (counted.size() <= id) counted.resize(std::size_t(id) + 1, 0);
                if (counted[id]) continue;
                counted[id] = 1;
            }
            const double x =
                std::clamp((double(values[i]) - tf.lo()) / (tf.hi() - tf.lo()), 0.0, 1.0);
            sum += tf.table()[std::size_t(std::lround(x * (tf.table().size() - 1)))][3];
            ++n;
        }
    }
    return n ? sum / double(n) : 0;
}

double readableDensity(const TransferFunction& tf, const format::TsfslFile& file, std::size_t field,
                       const Vec3& direction, double fallback) {
    const double thickness = meanThickness(file, direction);
    if (!(thickness > 0) || !std::isfinite(thickness)) return fallback;
    return 1 / (std::max(meanOpacity(tf, file, field), 0.05) * thickness);
}

} // namespace tsfsl::render
