#include "Version.hpp"

#include "BuildInfo.hpp" // generated at build time: kCommit, kCommitDirty (BuildInfo.cmake)

#include <CGAL/version.h>
#include <CLI/Version.hpp>
#include <embree3/rtcore_config.h>
#include <fmt/core.h>
#include <oneapi/tbb/version.h>
#include <vtkVersionMacros.h>

#define TSFSL_STR2(x) #x
#define TSFSL_STR(x) TSFSL_STR2(x)

namespace tsfsl::tools {

std::string versionText(const std::string& tool) {
    return fmt::format("{} {} (commit {}{})\nbuilt with VTK {}, CGAL {}, Embree {}, oneTBB {}, "
                       "CLI11 {}, {} {}",
                       tool, TSFSL_VERSION, build::kCommit, build::kCommitDirty ? ", modified" : "",
                       VTK_VERSION, TSFSL_STR(CGAL_VERSION), RTC_VERSION_STRING, TBB_VERSION_STRING,
                       CLI11_VERSION,
#if defined(__clang__)
                       "clang", __clang_version__
#else
                       "GCC", __VERSION__
#endif
    );
}

} // namespace tsfsl::tools
