// versionText: what `TOOL --version` prints: tsfsl's version, the commit it was built from, and
// the versions of the libraries it was compiled against (VTK, CGAL, Embree, oneTBB, CLI11).
#pragma once

#include <string>

namespace tsfsl::tools {

std::string versionText(const std::string& tool);

} // namespace tsfsl::tools
