// str(v): an integer as decimal text, the short name the importers' messages (and the VTU
// writer's attributes) are built with. Internal to converters/.
#pragma once

#include <cstdint>
#include <string>

namespace tsfsl::detail {

inline std::string str(std::int64_t v) {
    return std::to_string(v);
}

} // namespace tsfsl::detail
