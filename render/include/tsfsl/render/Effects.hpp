// The effects a scene may ask of a render (hybrid paper §4, Fig. 4; docs/scene.md): an optical
// model for the volume, a boundary technique for the mesh surface, gradient shading, a degree of
// interest (DOI) with focus+context, and clip planes. Plain data: the renderer specialises its
// per-segment work to what is set here, so an effect left off costs nothing.
#pragma once

#include "tsfsl/math/Vec3.hpp"
#include "tsfsl/render/TransferFunction.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

namespace tsfsl::render {

// Fig. 4 (a), (d), (e), (f): how the volume between the faces of a cell is shown.
//  Dvr             emission-absorption over the transfer function (the default)
//  ShadedCellFaces one sample per cell (the cell value, or the field at the segment's midpoint),
//                  shaded by the face the ray enters the cell by
//  SmoothIso       DVR with lambda = (1 - 2 |s_win - 1/2|) DOI: a soft shell around the middle of
//                  the window, colour from the transfer function, extinction density * lambda
//  Iso             surfaces at isoValues: the exact crossing of the piecewise-linear field along
//                  each segment, composited with isoOpacity and shaded by the field's gradient
enum class OpticalModel : std::uint8_t { Dvr, ShadedCellFaces, SmoothIso, Iso };
// Fig. 4 (a), (b), (c): how the mesh boundary (where a ray enters or leaves the mesh) is shown.
//  Silhouette     the boundary with opacity (1 - |n.v|)^silhouetteExponent: opaque edge-on
//  ShadedBackface the faces where rays leave the mesh, opaque and shaded, behind the volume
//  Surface        the faces where rays enter the mesh, shaded, with opacity surfaceOpacity
enum class BoundaryStyle : std::uint8_t { None, Silhouette, ShadedBackface, Surface };

[[nodiscard]] std::string_view opticalModelName(OpticalModel m);
[[nodiscard]] std::string_view boundaryStyleName(BoundaryStyle b);

// A smooth brush (Doleisch et al., SimVis): DOI 1 over [lo, hi] of the field, falling linearly
// to 0 at lo - smooth and hi + smooth (smooth = 0: a hard brush).
struct Brush {
    std::size_t field = 0; // index into the file's fields
    double lo = 0, hi = 0, smooth = 0;
};
// A DOI expression: one brush, or the fuzzy AND (minimum) / OR (maximum) of its operands, as
// SimVis combines brushes (hybrid paper §2).
struct DegreeOfInterest {
    enum class Op : std::uint8_t { Brush, And, Or };
    Op op = Op::Brush;
    render::Brush brush;                    // Op::Brush
    std::vector<DegreeOfInterest> operands; // And, Or: at least one
};

// §4's focus+context: colour = lambda tf(s_win) + (1 - lambda) contextLuminance, extinction =
// lambda focusAlpha sigma_tf(s). lambda = DOI (dvr, shaded cell faces), (1 - 2|s_win - 1/2|) DOI
// (smooth iso), or the constant `lambda` where it is >= 0.
struct FocusContext {
    double lambda = -1; // < 0: from the DOI (the paper's rule)
    Rgb contextLuminance{0.5f, 0.5f, 0.5f};
    double focusAlpha = 1;
};

// A headlight (the light at the eye) with Blinn-Phong terms, two-sided.
struct Lighting {
    double ambient = 0.3, diffuse = 0.7, specular = 0.2, shininess = 20;
};

// Keeps the points x with dot(x - origin, normal) >= 0 (VTK's volume clipping planes).
struct ClipPlane {
    Vec3 origin, normal;
};

struct Effects {
    OpticalModel model = OpticalModel::Dvr;
    std::vector<double> isoValues; // Iso: at least one, inside the field's range to be seen
    double isoOpacity = 0.6;       // Iso: each surface's opacity, (0, 1]
    BoundaryStyle boundary = BoundaryStyle::None;
    Rgb boundaryColor{0.85f, 0.85f, 0.85f};
    double surfaceOpacity = 0.25;  // Surface: (0, 1]
    double silhouetteExponent = 4; // Silhouette: > 0
    bool shading = false;          // gradient lighting of the volume samples (Dvr, SmoothIso)
    bool hasDoi = false;           // doi and focus apply
    DegreeOfInterest doi;
    FocusContext focus;
    Lighting light;
    std::vector<ClipPlane> clip;
    // Brick classification (§3.2, docs/scene.md): bricks a scene provably shows nothing of
    // (DOI 0 throughout, or transparent over the brick's field range) are skipped, their
    // boundary still drawn.
    bool skipEmptyBricks = true;

    // Nothing beyond plain DVR: renderFrame runs the kernel it ran before scenes existed.
    [[nodiscard]] bool plain() const {
        return model == OpticalModel::Dvr && boundary == BoundaryStyle::None && !shading &&
               !hasDoi && clip.empty();
    }
};

// A brush's DOI at field value v: 1 inside [lo, hi], the linear ramp within `smooth` of it, 0
// beyond (and for NaN).
inline double brushValue(const Brush& b, double v) {
    if (v >= b.lo && v <= b.hi) return 1;
    if (!(b.smooth > 0)) return 0;
    const double d = v < b.lo ? b.lo - v : v - b.hi;
    return d >= b.smooth ? 0 : 1 - d / b.smooth;
}

// The fuzzy combination of `e` (SimVis): AND the minimum, OR the maximum of the operands, a
// brush `leaf(brush)`. The DOI at a point and its bound over a brick are this with two leaves.
template <class Leaf> double foldDoi(const DegreeOfInterest& e, Leaf&& leaf) {
    switch (e.op) {
    case DegreeOfInterest::Op::Brush:
        return leaf(e.brush);
    case DegreeOfInterest::Op::And: {
        double m = 1;
        for (const DegreeOfInterest& o : e.operands)
            m = std::min(m, foldDoi(o, leaf));
        return m;
    }
    case DegreeOfInterest::Op::Or: {
        double m = 0;
        for (const DegreeOfInterest& o : e.operands)
            m = std::max(m, foldDoi(o, leaf));
        return m;
    }
    }
    return 0;
}

// The DOI of `e` for field values `value(fieldIndex)`; in [0, 1].
template <class FieldValue> double evaluateDoi(const DegreeOfInterest& e, FieldValue&& value) {
    return foldDoi(e, [&](const Brush& b) { return brushValue(b, value(b.field)); });
}

} // namespace tsfsl::render
