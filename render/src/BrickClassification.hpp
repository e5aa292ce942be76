// Brick classification per scene (hybrid paper §3.2): a brick is "empty" when the scene provably
// shows nothing of its volume, from the per-brick field ranges the .tsfsl stores: the DOI is 0
// throughout (its upper bound over the brushes' ranges), or the optical model is transparent over
// the rendered field's range (the transfer function's extinction is 0 there; no iso value in it;
// the smooth iso shell outside it). An empty brick is not walked; its boundary is still drawn.
// The bounds hold for face values and linear sampling (convex combinations of the stored values);
// mean value samples in a non-convex cell can leave the range, and are then not drawn.
#pragma once

#include "tsfsl/render/Renderer.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace tsfsl::render::detail {

// Per brick, 1 = empty.
[[nodiscard]] std::vector<std::uint8_t> emptyBricks(const Scene& scene,
                                                    const RenderOptions& options);

// The largest DOI `e` takes where each brush's field lies in `range(field)` ([min, max]): a
// brush's largest value there is at the point of the range nearest its interval.
template <class Range> double doiUpperBound(const DegreeOfInterest& e, Range&& range) {
    return foldDoi(e, [&](const Brush& b) {
        const auto [lo, hi] = range(b.field);
        if (!(lo <= hi)) return 1.0; // (no range: nothing to bound)
        return brushValue(b, std::clamp(b.lo, lo, hi));
    });
}

} // namespace tsfsl::render::detail
