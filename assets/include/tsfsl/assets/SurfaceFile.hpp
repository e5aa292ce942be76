// Triangle surfaces to the files other renderers and mesh tools read, the format from the file's
// extension:
//  * OBJ, PLY, STL, OFF, through OpenMesh's writers: the patches as one triangle mesh, sharing
//    the points they share in the mesh (so a closed boundary stays closed), with per-vertex
//    normals where the format holds them (OBJ, PLY, OFF; STL has facet normals). ASCII with 17
//    significant digits: OBJ and OFF read back to the bit; OpenMesh's PLY header declares
//    float32 (as STL is), so those readers round to float.
//  * glTF 2.0 (.glb binary, .gltf with its buffer embedded), through tinygltf: one named mesh and
//    node per patch (an empty patch: a node alone), float32 positions relative to the surfaces'
//    lowest corner (the node's translation holds it, in double: CFD meshes far from the origin keep
//    their precision), vertex normals, uint32 indices, one material (not metallic, rough,
//    double-sided: iso-surfaces are seen from both sides). The patches' fields: each as the custom
//    attribute "_NAME" (float32, SCALAR or VEC3, the values themselves), `colorField` also as
//    COLOR_0 through the colour map over the window (vectors by magnitude; the map's sRGB
//    colours converted to the linear RGB glTF's COLOR_0 holds, as unsigned 16-bit normalised
//    RGBA). asset.generator, and asset.extras: source, patches, each field's attribute, units,
//    centring and range over the file's surfaces (per component, and of the magnitude for
//    vectors), the colour map and window. By default each mesh is compressed by Draco
//    (KHR_draco_mesh_compression): positions quantised to `positionBits` over the mesh's extent,
//    normals to `normalBits`, fields kept exact or quantised to `fieldBits`, colours exact.
// The other formats hold geometry only (an error where fields are asked for: the tool's).
// The file is written beside its target and renamed over it: a reader never sees half a file,
// and a failed write leaves nothing behind.
#pragma once

#include "tsfsl/assets/BoundarySurface.hpp"

#include <array>
#include <filesystem>
#include <optional>
#include <span>
#include <string>

namespace tsfsl {

struct SurfaceFileOptions {
    // what a file says about itself where its format has room (glTF's asset)
    std::string generator = "tsfsl"; // e.g. "tsfsl-convert 0.1.0"
    std::string source;              // the mesh it was made from
    // glTF: Draco compression and its quantisation (bits, 1..kMaxQuantizationBits)
    static constexpr int kMaxQuantizationBits = 30; // Draco's own bound
    bool draco = true;
    int positionBits = 14;
    int normalBits = 10;
    int fieldBits = 0; // 0: the fields' values exact
    // glTF: the field of the patches shown as vertex colours ("" none), its colour map
    // (ColorMaps.hpp) and window (default: the field's range over the patches written).
    std::string colorField;
    std::string colormap = "viridis";
    std::optional<std::array<double, 2>> window;
};

// Whether `file`'s extension names a surface format writeSurfaceFile writes (.obj, .ply, .stl,
// .off, .glb, .gltf; case-sensitive, as the tools' other outputs).
[[nodiscard]] bool isSurfaceFile(const std::filesystem::path& file);

// Throws std::invalid_argument for an extension that is no surface format, quantisation bits
// out of range, a colour field the patches do not carry, an unknown colour map or a window
// that is not lo < hi, std::system_error "FILE: cannot write it ..." when the file cannot be
// written.
void writeSurfaceFile(std::span<const SurfacePatch> patches, const std::filesystem::path& file,
                      const SurfaceFileOptions& options = {});

} // namespace tsfsl
