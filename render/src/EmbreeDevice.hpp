// What both ray casters' Embree BVHs (Scene.cpp, TetScene.cpp) share: one device for the process
// (it owns Embree's thread pool and allocators), the scene of user primitives they build, and the
// query ray of the ray setup.
#pragma once

#include <cmath>
#include <embree3/rtcore.h>

namespace tsfsl::render::detail {

// Throws std::runtime_error when Embree cannot make a device.
RTCDevice embreeDevice();

// A committed scene (robust, medium build quality) of `count` user primitives, `userData` given to
// `bounds` and `intersect`. Throws std::runtime_error naming `what` where Embree fails.
RTCScene userPrimitiveScene(unsigned count, void* userData, RTCBoundsFunction bounds,
                            RTCIntersectFunctionN intersect, const char* what);

// The Embree ray for the part [t0, t1] of the line o + t d: from o + t0 d, in float, its far end
// padded by a relative 1e-6 and one float step, so that the float BVH culls nothing the double
// test after it would take (the padded boxes do the rest).
inline RTCRayHit segmentQuery(const double (&o)[3], const double (&d)[3], double t0, double t1) {
    RTCRayHit rh{};
    rh.ray.org_x = float(o[0] + t0 * d[0]);
    rh.ray.org_y = float(o[1] + t0 * d[1]);
    rh.ray.org_z = float(o[2] + t0 * d[2]);
    rh.ray.dir_x = float(d[0]);
    rh.ray.dir_y = float(d[1]);
    rh.ray.dir_z = float(d[2]);
    rh.ray.tnear = 0;
    rh.ray.tfar = std::nextafter(float(t1 - t0) * (1 + 1e-6f), HUGE_VALF);
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.flags = 0;
    rh.ray.time = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    return rh;
}

} // namespace tsfsl::render::detail
