// peakRssBytes: the process's peak resident set so far (getrusage), for the tools' reports.
#pragma once

#include <sys/resource.h>

namespace tsfsl::tools {

inline double peakRssBytes() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) * 1024.0; // KiB on Linux
}

} // namespace tsfsl::tools
