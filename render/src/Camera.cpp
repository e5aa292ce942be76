#include "tsfsl/render/Camera.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace tsfsl::render {

namespace {

bool finite(const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

} // namespace

Ray Camera::primaryRay(int px, int py) const {
    // Pixel centres, x to the right, y up from the image's centre.
    const double x = (px + 0.5) - 0.5 * width;
    const double y = 0.5 * height - (py + 0.5);
    Ray r;
    if (projection == Projection::Orthographic) {
        r.origin = eye + right * (x * pixelWidth) + up * (y * pixelHeight);
        r.direction = direction;
    } else {
        const double h = std::tan(0.5 * viewAngle * std::numbers::pi / 180);
        const double s = 2 * h / height; // world units per pixel at distance 1
        r.origin = eye;
        r.direction = normalized(direction + right * (x * s) + up * (y * s));
    }
    return r;
}

Camera makeCamera(const ViewSpec& spec, const Vec3& lo, const Vec3& hi) {
    if (spec.width < 1 || spec.height < 1)
        throw std::invalid_argument("image size must be at least 1 x 1, got " +
                                    std::to_string(spec.width) + " x " +
                                    std::to_string(spec.height));
    if (!(spec.zoom > 0) || !std::isfinite(spec.zoom))
        throw std::invalid_argument("zoom must be > 0");
    if (spec.parallelScale && !(*spec.parallelScale > 0 && std::isfinite(*spec.parallelScale)))
        throw std::invalid_argument("the parallel scale must be finite and > 0");
    if (!(spec.viewAngle > 0 && spec.viewAngle < 180))
        throw std::invalid_argument("view angle must be in (0, 180) degrees");
    if (!finite(lo) || !finite(hi) || lo.x > hi.x || lo.y > hi.y || lo.z > hi.z)
        throw std::invalid_argument("the mesh has no finite bounds to frame");
    const Vec3 centre = (lo + hi) * 0.5;
    double radius = 0.5 * norm(hi - lo);
    if (!(radius > 0)) radius = 1;

    Camera cam;
    cam.projection = spec.projection;
    cam.width = spec.width;
    cam.height = spec.height;
    cam.viewAngle = spec.viewAngle;
    cam.target = spec.target.value_or(centre);
    const double halfAngle = 0.5 * spec.viewAngle * std::numbers::pi / 180;
    // Distance at which the bounding sphere fills the smaller image dimension (perspective);
    // orthographic views only need the eye outside the sphere.
    const double aspect = double(spec.width) / spec.height;
    const double fitHalf = std::atan(std::tan(halfAngle) * std::min(1.0, aspect));
    const double distance = spec.projection == Projection::Perspective
                                ? radius / std::sin(fitHalf) / spec.zoom
                                : 2 * radius + norm(cam.target - centre);
    Vec3 up = spec.up.value_or(Vec3{0, 1, 0});
    if (!finite(up) || norm(up) == 0) throw std::invalid_argument("the up vector must be non-zero");
    up = normalized(up);
    if (spec.eye) {
        cam.eye = *spec.eye;
        if (!finite(cam.eye) || norm(cam.target - cam.eye) == 0)
            throw std::invalid_argument("the eye must differ from the target");
        cam.direction = normalized(cam.target - cam.eye);
        if (!spec.up && std::fabs(dot(cam.direction, up)) > 0.999) up = {0, 0, 1};
    } else {
        // ParaView's default view (eye on +z looking down -z, +y up), then VTK's Azimuth (about
        // the up vector) and Elevation (about the right vector).
        const double deg = std::numbers::pi / 180;
        Vec3 toEye{0, 0, 1};
        const Vec3 right0 = normalized(cross(Vec3{0, 0, -1}, up));
        toEye = rotated(toEye, up, spec.azimuth * deg);
        const Vec3 right1 = rotated(right0, up, spec.azimuth * deg);
        toEye = rotated(toEye, right1, -spec.elevation * deg);
        up = rotated(up, right1, -spec.elevation * deg);
        cam.eye = cam.target + toEye * distance;
        cam.direction = normalized(cam.target - cam.eye);
    }
    const Vec3 r = cross(cam.direction, up);
    if (!(norm(r) > 1e-9))
        throw std::invalid_argument("the up vector is parallel to the view direction");
    cam.right = normalized(r);
    cam.up = cross(cam.right, cam.direction);
    if (cam.projection == Projection::Orthographic) {
        if (spec.eye) { // keep the requested eye's plane, but make sure the mesh is in front
            const double along = dot(centre - cam.eye, cam.direction);
            if (along < radius) cam.eye = cam.eye - cam.direction * (radius - along);
        }
        // The bounding sphere fills the smaller image dimension at zoom 1.
        const double halfHeight =
            spec.parallelScale ? *spec.parallelScale : radius / spec.zoom / std::min(1.0, aspect);
        cam.parallelScale = halfHeight;
        cam.pixelHeight = 2 * halfHeight / spec.height;
        cam.pixelWidth = cam.pixelHeight;
    }
    return cam;
}

} // namespace tsfsl::render
