// Sort-last parallel rendering (tsfsl-render --parallel, issue 19): each rank ray casts the bricks
// of one kD subtree (RenderOptions::bricks) into a partial image, premultiplied colour and
// opacity (RenderOptions::partial), and the partial images are composited front to back in the
// order the kD tree gives for the camera (paper §4.1): the subtrees' boxes are convex and
// separated by the planes above them, so along every ray one rank's part lies wholly in front of
// another's. Compositing is direct send: rank r composites rows [H r / N, H (r + 1) / N) of every
// rank's image, and rank 0 gathers the composited rows.
#pragma once

#include "tsfsl/formats/TsfslFormat.hpp"
#include "tsfsl/render/Camera.hpp"
#include "tsfsl/render/ImageIO.hpp"
#include "tsfsl/render/Renderer.hpp"
#include "tsfsl/render/Scene.hpp"

#include <span>
#include <vector>

namespace tsfsl::parallel {

// Per brick, the rank that renders it: the tree is split top down, each node's ranks shared
// between its children in proportion to their cost (at least one each); a leaf or a node left
// with one rank goes wholly to its first rank. `cost`: per brick (e.g. its cells).
[[nodiscard]] std::vector<int> shareBricks(std::span<const format::KdNode> nodes,
                                           std::span<const double> cost, int nRanks);

// The ranks front to back for `camera` (ranks without bricks last).
[[nodiscard]] std::vector<int> ranksFrontToBack(std::span<const format::KdNode> nodes,
                                                std::span<const int> rankOfBrick,
                                                const render::Camera& camera, int nRanks);

// Composites (from front to back in `order`: every rank's partial images of one size) and
// returns the frame on rank 0 (elsewhere: an empty image). Color: 4-channel partials composited
// "over", then over `background`, 3 channels; Thickness and Cells: the sum. A collective.
[[nodiscard]] render::FloatImage compositeSortLast(const render::FloatImage& partial,
                                                   std::span<const int> order,
                                                   render::RenderMode mode,
                                                   const render::Rgb& background);

// One frame on every rank (a collective): each renders the bricks `rankOfBrick` gives it, the
// partial images are composited, and rank 0 gets the frame with the ranks' stats: lost rays,
// steps, segments and samples summed, rays entered the most of any rank (a ray entering two
// ranks' bricks counts once there), seconds the slowest rank's render plus the compositing.
// Elsewhere: that rank's own stats and no image.
[[nodiscard]] render::RenderResult renderSortLast(const render::Scene& scene,
                                                  const render::Camera& camera,
                                                  render::RenderOptions options,
                                                  std::span<const int> rankOfBrick,
                                                  render::FrameStorage& storage);

} // namespace tsfsl::parallel
