// Emission-absorption compositing, front to back (paper §4.3; Max, "Optical models for direct
// volume rendering", 1995). The rule, per piece of a ray segment between two samples a and b of
// length l:
//     sigma = (sigma_a + sigma_b) / 2,  c = (c_a + c_b) / 2,   alpha = 1 - exp(-sigma * l)
//     C += (1 - A) * alpha * c,  A += (1 - A) * alpha
// With a constant value (cell sampling) the piece is integrated exactly, so a ray through a
// constant field gives A = 1 - exp(-sigma * thickness) whatever the cells.
#pragma once

#include "tsfsl/render/TransferFunction.hpp"

#include <cmath>
#include <limits>

namespace tsfsl::render {

struct Radiance {
    double r = 0, g = 0, b = 0; // premultiplied
    double a = 0;               // opacity so far
    // The ray parameter of the first surface composited (compositeSurface), +inf while none.
    double depth = std::numeric_limits<double>::infinity();
};

inline void compositePiece(Radiance& acc, const TransferSample& sa, const TransferSample& sb,
                           double length) {
    const double sigma = 0.5 * (sa.sigma + sb.sigma);
    const double alpha = -std::expm1(-sigma * length);
    const double w = (1 - acc.a) * alpha * 0.5;
    acc.r += w * (double(sa.color.r) + double(sb.color.r));
    acc.g += w * (double(sa.color.g) + double(sb.color.g));
    acc.b += w * (double(sa.color.b) + double(sb.color.b));
    acc.a += (1 - acc.a) * alpha;
}

inline void compositeConstant(Radiance& acc, const TransferSample& s, double length) {
    const double alpha = -std::expm1(-s.sigma * length);
    const double w = (1 - acc.a) * alpha;
    acc.r += w * double(s.color.r);
    acc.g += w * double(s.color.g);
    acc.b += w * double(s.color.b);
    acc.a += (1 - acc.a) * alpha;
}

// A surface (an iso-surface or the mesh boundary) of colour c and opacity alpha at ray parameter t.
inline void compositeSurface(Radiance& acc, const Rgb& c, double alpha, double t) {
    const double w = (1 - acc.a) * alpha;
    acc.r += w * double(c.r);
    acc.g += w * double(c.g);
    acc.b += w * double(c.b);
    acc.a += w;
    if (alpha > 0 && t < acc.depth) acc.depth = t;
}

} // namespace tsfsl::render
