#include "EmbreeDevice.hpp"

#include <stdexcept>
#include <string>

namespace tsfsl::render::detail {

RTCDevice embreeDevice() {
    struct Holder {
        RTCDevice device = rtcNewDevice(nullptr);
        ~Holder() {
            if (device) rtcReleaseDevice(device);
        }
    };
    static Holder holder;
    if (!holder.device)
        throw std::runtime_error("Embree: rtcNewDevice failed (error " +
                                 std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
    return holder.device;
}

RTCScene userPrimitiveScene(unsigned count, void* userData, RTCBoundsFunction bounds,
                            RTCIntersectFunctionN intersect, const char* what) {
    RTCDevice device = embreeDevice();
    RTCScene scene = rtcNewScene(device);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(geometry, count);
    rtcSetGeometryUserData(geometry, userData);
    rtcSetGeometryBoundsFunction(geometry, bounds, nullptr);
    rtcSetGeometryIntersectFunction(geometry, intersect);
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene, geometry);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(scene);
    if (rtcGetDeviceError(device) != RTC_ERROR_NONE) {
        rtcReleaseScene(scene);
        throw std::runtime_error(std::string("Embree: building ") + what + " failed");
    }
    return scene;
}

} // namespace tsfsl::render::detail
