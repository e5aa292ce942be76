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

} // namespace tsfsl::render::detail
