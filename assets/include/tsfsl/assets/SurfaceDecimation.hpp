// Fewer triangles for the same surfaces (tsfsl-convert --decimate): OpenMesh's Decimater, edges
// collapsed in the order of the quadric error (Garland and Heckbert 1997, ModQuadricT), no
// collapse that flips a triangle's normal (ModNormalFlippingT) or makes a triangle longer than 5
// times its height unless the collapse improves it (ModAspectRatioT, its default: without it, flat
// regions decimate into triangles of zero area, which have no normal), until `keep` of the
// surfaces' triangles remain or no collapse is allowed. The surfaces are decimated as one mesh,
// sharing the points they share, with the points where patches meet and the mesh's borders locked:
// the patches keep their borders, and a closed boundary stays closed and manifold (the decimater's
// topology checks). The points that remain keep their positions, mesh points and field values.
#pragma once

#include "tsfsl/assets/BoundarySurface.hpp"

#include <span>

namespace tsfsl {

// `keep` in (0, 1]: the fraction of the triangles to keep (1 keeps the surfaces as they are).
// Throws std::invalid_argument for a `keep` outside (0, 1].
void decimateSurfaces(std::span<SurfacePatch> patches, double keep);

} // namespace tsfsl
