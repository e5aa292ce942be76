// The camera of tsfsl-render: orthographic or perspective, framed on the mesh's bounds by default.
// Conventions follow VTK/ParaView, so a user can reproduce a view there: with azimuth 0 and
// elevation 0 the eye looks along -z with +y up; azimuth turns the eye about the up axis,
// elevation tilts it toward the up axis (degrees); zoom > 1 magnifies. The vertical view angle is
// VTK's default of 30 degrees. Pixel (0, 0) is the top-left pixel.
#pragma once

#include "tsfsl/math/Vec3.hpp"

#include <cstdint>
#include <limits>
#include <optional>

namespace tsfsl::render {

enum class Projection : std::uint8_t { Orthographic, Perspective };

// A ray o + t d with |d| = 1, so that t is a world-space length; [tMin, tMax] is the part wanted.
struct Ray {
    Vec3 origin;
    Vec3 direction;
    double tMin = 0;
    double tMax = std::numeric_limits<double>::infinity();
};

struct ViewSpec {
    Projection projection = Projection::Orthographic;
    double azimuth = 30, elevation = 20, zoom = 1;
    // Explicit camera: when eye is set, azimuth/elevation are ignored; target defaults to the
    // centre of the bounds, up to +y (or +z when the view is along y).
    std::optional<Vec3> eye, target, up;
    int width = 1024, height = 768;
    double viewAngle = 30; // perspective: vertical view angle, degrees
    // Orthographic: half the image's world height (VTK's ParallelScale), replacing the framing
    // by zoom; for replaying a camera (a render's OUT.json).
    std::optional<double> parallelScale;
};

struct Camera {
    Projection projection = Projection::Orthographic;
    Vec3 eye, target;
    Vec3 direction, up, right; // orthonormal, direction from the eye to the target
    int width = 0, height = 0;
    // Orthographic: the world-space width and height of one pixel (equal), and half the world
    // height of the image (VTK's ParallelScale). Perspective: 0.
    double pixelWidth = 0, pixelHeight = 0, parallelScale = 0;
    double viewAngle = 30; // perspective: vertical view angle, degrees

    // The ray through the centre of pixel (px, py). Orthographic rays start on the plane through
    // the eye normal to the view direction (the eye is placed outside the bounds), perspective
    // rays at the eye.
    [[nodiscard]] Ray primaryRay(int px, int py) const;
};

// Throws std::invalid_argument for a size < 1, a zoom <= 0, a parallel scale <= 0, a view angle
// outside (0, 180), an eye at the target, an up vector parallel to the view direction, or
// empty/non-finite bounds.
[[nodiscard]] Camera makeCamera(const ViewSpec& spec, const Vec3& lo, const Vec3& hi);

} // namespace tsfsl::render
