// glTF 2.0 output of writeSurfaceFile (SurfaceFile.hpp says what the file holds).
#pragma once

#include "tsfsl/assets/SurfaceFile.hpp"

namespace tsfsl::detail {

void writeGltf(std::span<const SurfacePatch> patches, const std::filesystem::path& file,
               const SurfaceFileOptions& options);

} // namespace tsfsl::detail
