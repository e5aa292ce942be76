// Triangle surfaces to the files other renderers and mesh tools read: OBJ, PLY, STL and OFF,
// written by OpenMesh's writers (the format from the file's extension). The patches become one
// triangle mesh, sharing the points they share in the mesh (so a closed boundary stays closed),
// with per-vertex normals where the format holds them (OBJ, PLY, OFF; STL has facet normals).
// Coordinates are written in ASCII with 17 significant digits: OBJ and OFF read back to the bit;
// OpenMesh's PLY header declares float32 (as STL is), so those readers round to float.
// The file is written beside its target and renamed over it: a reader never sees half a file,
// and a failed write leaves nothing behind.
#pragma once

#include "tsfsl/assets/BoundarySurface.hpp"

#include <filesystem>
#include <span>

namespace tsfsl {

// Whether `file`'s extension names a surface format writeSurfaceFile writes (.obj, .ply, .stl,
// .off; case-sensitive, as the tools' other outputs).
[[nodiscard]] bool isSurfaceFile(const std::filesystem::path& file);

// Throws std::invalid_argument for an extension that is no surface format, std::system_error
// "FILE: cannot write it ..." when the file cannot be written.
void writeSurfaceFile(std::span<const SurfacePatch> patches, const std::filesystem::path& file);

} // namespace tsfsl
