// TsfslFileReport: tsfsl-stats on a .tsfsl file. The file is read and validated completely, then
// reported as the paper's Fig. 7 and Table 1 do: cells / vertices / faces, cell types, equivalent
// tetrahedra, bricks / cell overhead, TSFSL creation time, bytes per equivalent tetrahedron, and
// the bytes of the standard cell-face / face-cell representation (Fig. 2a) of the same mesh.
#pragma once

#include <filesystem>
#include <string>

namespace tsfsl {

// True if `path` is a .tsfsl file (by its magic bytes).
bool isTsfslFile(const std::filesystem::path& path);

// The report (a table, or JSON with --json). Throws format::FormatError for a bad file.
std::string tsfslFileReport(const std::filesystem::path& path, bool json);

} // namespace tsfsl
