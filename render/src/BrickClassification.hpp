// Brick classification per scene (hybrid paper §3.2): a brick is "empty" when the scene provably
// shows nothing of its volume, from the per-brick field ranges the .tsfsl stores: the DOI is 0
// throughout (its upper bound over the brushes' ranges), or the optical model is transparent over
// the rendered field's range (the transfer function's extinction is 0 there; no iso value in it;
// the smooth iso shell outside it). An empty brick is not walked; its boundary is still drawn.
// The bounds hold for face values and linear sampling (convex combinations of the stored values);
// mean value samples in a non-convex cell can leave the range, and are then not drawn.
#pragma once

#include "tsfsl/render/Renderer.hpp"

#include <cstdint>
#include <vector>

namespace tsfsl::render::detail {

// Per brick, 1 = empty.
[[nodiscard]] std::vector<std::uint8_t> emptyBricks(const Scene& scene,
                                                    const RenderOptions& options);

// The largest DOI `e` takes where each brush's field lies in `range(field)` ([min, max]).
template <class Range> double doiUpperBound(const DegreeOfInterest& e, Range&& range) {
    switch (e.op) {
    case DegreeOfInterest::Op::Brush: {
        const Brush& b = e.brush;
        const auto [lo, hi] = range(b.field);
        if (hi >= b.lo && lo <= b.hi) return 1;
        const double d = hi < b.lo ? b.lo - hi : lo - b.hi;
        return b.smooth > 0 && d < b.smooth ? 1 - d / b.smooth : 0;
    }
    case DegreeOfInterest::Op::And: {
        double m = 1;
        for (const DegreeOfInterest& o : e.operands)
            m = std::min(m, doiUpperBound(o, range));
        return m;
    }
    case DegreeOfInterest::Op::Or: {
        double m = 0;
        for (const DegreeOfInterest& o : e.operands)
            m = std::max(m, doiUpperBound(o, range));
        return m;
    }
    }
    return 1;
}

} // namespace tsfsl::render::detail
