#include "BrickClassification.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace tsfsl::render::detail {

namespace {

// The transfer function's largest opacity over field values [lo, hi] (the table entries the
// lookup interpolates between there).
double maxOpacity(const TransferFunction& tf, double lo, double hi) {
    const auto& table = tf.table();
    const double last = double(table.size() - 1);
    auto index = [&](double v) {
        return std::clamp((std::clamp(v, tf.lo(), tf.hi()) - tf.lo()) * tf.tableScale(), 0.0, last);
    };
    const auto i0 = std::size_t(std::floor(index(lo))), i1 = std::size_t(std::ceil(index(hi)));
    double m = 0;
    for (std::size_t i = i0; i <= i1 && i < table.size(); ++i)
        m = std::max(m, double(table[i][3]));
    return m;
}

} // namespace

std::vector<std::uint8_t> emptyBricks(const Scene& scene, const RenderOptions& o) {
    const format::TsfslFile& file = scene.file();
    std::vector<std::uint8_t> empty(file.bricks.size(), 0);
    if (o.mode != RenderMode::Color || !o.transfer || !o.effects.skipEmptyBricks) return empty;
    const Effects& e = o.effects;
    const TransferFunction& tf = *o.transfer;
    for (std::size_t i = 0; i < file.bricks.size(); ++i) {
        const format::Brick& b = file.bricks[i];
        auto range = [&](std::size_t field) {
            return std::pair<double, double>(b.fieldRanges[field].min, b.fieldRanges[field].max);
        };
        const auto [lo, hi] = range(o.field);
        if (!(lo <= hi)) continue; // (no values: leave it to the walk)
        double lambda = e.focus.lambda >= 0 ? e.focus.lambda
                        : e.hasDoi          ? doiUpperBound(e.doi, range)
                                            : 1;
        lambda *= e.focus.focusAlpha;
        bool transparent = false;
        switch (e.model) {
        case OpticalModel::Dvr:
        case OpticalModel::ShadedCellFaces:
            transparent = tf.density() == 0 || maxOpacity(tf, lo, hi) == 0;
            break;
        case OpticalModel::SmoothIso:
            transparent = tf.density() == 0 || hi <= tf.lo() || lo >= tf.hi();
            break;
        case OpticalModel::Iso:
            transparent = std::none_of(e.isoValues.begin(), e.isoValues.end(),
                                       [lo = lo, hi = hi](double w) { return w >= lo && w <= hi; });
            break;
        }
        empty[i] = transparent || lambda == 0;
    }
    return empty;
}

} // namespace tsfsl::render::detail
