// The OpenFOAM target's base case (fuzz_openfoam.cpp) and its seeds (make_seeds.cpp) share this:
// the mesh, and which file of it an input's first byte picks.
#pragma once

#include "support/MeshGenerators.hpp"

#include <array>

namespace tsfsl::fuzz {

// A 2x2x2 box of hexahedra with its cell field cellId, as a case holds it (cell fields only).
inline PolyMesh baseCaseMesh() {
    HexBoxOptions o;
    o.nx = o.ny = o.nz = 2;
    PolyMesh mesh = makeHexBox(o);
    std::erase_if(mesh.fields, [](const Field& f) { return f.centring != FieldCentring::Cell; });
    mesh.time.assign(1, '0'); // (not = "0": GCC 12 warns falsely on it, -Wrestrict)
    return mesh;
}

// The file an input replaces: kOpenFoamFiles[first byte % size].
inline constexpr std::array<const char*, 6> kOpenFoamFiles{
    "constant/polyMesh/points",    "constant/polyMesh/faces",    "constant/polyMesh/owner",
    "constant/polyMesh/neighbour", "constant/polyMesh/boundary", "0/cellId"};

} // namespace tsfsl::fuzz
