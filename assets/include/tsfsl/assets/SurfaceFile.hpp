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
//    their precision), vertex normals, uint32 indices; asset.generator and asset.extras (source,
//    patches). By default each mesh is compressed by Draco (KHR_draco_mesh_compression), its
//    positions quantised to `positionBits` over the mesh's extent, its normals to `normalBits`.
// The file is written beside its target and renamed over it: a reader never sees half a file,
// and a failed write leaves nothing behind.
#pragma once

#include "tsfsl/assets/BoundarySurface.hpp"

#include <filesystem>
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
};

// Whether `file`'s extension names a surface format writeSurfaceFile writes (.obj, .ply, .stl,
// .off, .glb, .gltf; case-sensitive, as the tools' other outputs).
[[nodiscard]] bool isSurfaceFile(const std::filesystem::path& file);

// Throws std::invalid_argument for an extension that is no surface format or quantisation bits
// out of range, std::system_error "FILE: cannot write it ..." when the file cannot be written.
void writeSurfaceFile(std::span<const SurfacePatch> patches, const std::filesystem::path& file,
                      const SurfaceFileOptions& options = {});

} // namespace tsfsl
