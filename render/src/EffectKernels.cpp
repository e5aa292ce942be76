// The kernels of EffectKernels.hpp. A segment's field is piecewise linear along the ray: face
// values at its ends (barycentric on the crossed triangles), mean value samples between them
// where the sampling asks (§4.3.3). Every optical model works on those pieces.
#include "EffectKernels.hpp"

#include "BoundaryIndex.hpp"
#include "tsfsl/render/BrickPlan.hpp"
#include "tsfsl/render/EmissionAbsorption.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <tbb/parallel_for.h>

namespace tsfsl::render::detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The unit normal of the triangle a crossing lies on (brick-local positions).
Vec3 hitNormal(const PreparedBrick& pb, const FaceHit& h) {
    const Vec3 a = pb.position(h.vertices[0]), b = pb.position(h.vertices[1]),
               c = pb.position(h.vertices[2]);
    const Vec3 n = cross(b - a, c - a);
    const double l = norm(n);
    return l > 0 ? n / l : Vec3{};
}

// Two-sided Blinn-Phong under a headlight: light and eye along -direction, so the half vector is
// the light's; n need not be unit (zero: ambient only).
Rgb shade(const Rgb& c, const Vec3& n, const Vec3& direction, const Lighting& l) {
    const double len = norm(n);
    const double cosine = len > 0 ? std::fabs(dot(n, direction)) / len : 0;
    const double diffuse = l.ambient + l.diffuse * cosine;
    const double specular = l.specular > 0 ? l.specular * std::pow(cosine, l.shininess) : 0;
    auto channel = [&](float v) { return float(std::min(1.0, v * diffuse + specular)); };
    return {channel(c.r), channel(c.g), channel(c.b)};
}

Rgb mix(const Rgb& a, const Rgb& b, double wa) {
    const auto m = [&](float x, float y) { return float(wa * x + (1 - wa) * y); };
    return {m(a.r, b.r), m(a.g, b.g), m(a.b, b.b)};
}

// One ray's state and the work per segment and per boundary crossing.
template <OpticalModel Model, bool Doi, bool Shading> class Kernel {
public:
    Kernel(const EffectsFrame& f, const Ray& ray, Radiance& acc, RenderStats& stats)
        : f_(f), o_(*f.options), e_(o_.effects), tf_(*o_.transfer), ray_(ray), acc_(acc),
          stats_(stats), cells_(f.cells->local()) {
        const format::FieldInfo& info = f.scene->file().fields[o_.field];
        cellField_ = info.centring == format::Centring::Cell;
        for (std::size_t fi : f.doi.fields)
            doiCellField_.push_back(f.scene->file().fields[fi].centring == format::Centring::Cell);
        doiEntry_.resize(f.doi.fields.size());
        doiExit_.resize(f.doi.fields.size());
        segment_ = [this](const Segment& s) { return segment(s); };
        boundary_ = [this](const BoundaryCrossing& c) { return boundary(c); };
        structured_ = [this](std::uint32_t brick, double tb0, double tb1) {
            return structured(brick, tb0, tb1);
        };
    }

    TracedRay trace() {
        beginRay();
        TraceExtras extras;
        extras.onBoundary = e_.boundary == BoundaryStyle::None ? nullptr : &boundary_;
        extras.skipVolume = f_.skipVolume;
        if (f_.plan) extras.onStructured = &structured_;
        RayStats rs;
        if (tc0_ < tc1_) rs = traceRay(*f_.scene, ray_, segment_, f_.view, extras);
        // (a structured brick's marched intervals count as the cells and length it crossed; a
        // ray that met the mesh only in empty bricks entered it all the same)
        const std::uint32_t cells = rs.cells + marched_;
        return {rs.lost, rs.steps, cells > 0 ? cells : std::min(crossings_, 1u),
                rs.length + marchedLength_};
    }

private:
    // The clip planes as an interval of the ray; no boundary crossing merged yet.
    void beginRay() {
        tc0_ = -kInf, tc1_ = kInf;
        for (const ClipPlane& p : e_.clip) {
            const double dn = dot(ray_.direction, p.normal);
            const double s = dot(ray_.origin - p.origin, p.normal); // kept where s + t dn >= 0
            if (dn == 0) {
                if (s < 0) tc0_ = kInf;
                continue;
            }
            const double t = -s / dn;
            if (dn > 0)
                tc0_ = std::max(tc0_, t);
            else
                tc1_ = std::min(tc1_, t);
        }
        lastBoundaryT_ = -kInf;
        marched_ = 0, marchedLength_ = 0, crossings_ = 0;
    }

    // The DOI (or lambda) at ray parameter t of the current segment.
    [[nodiscard]] double lambdaAt(double t) const {
        if (e_.focus.lambda >= 0) return e_.focus.lambda;
        if constexpr (!Doi) return 1;
        return evaluateDoi(f_.doi.expr, [&](std::size_t k) {
            if (doiCellField_[k]) return doiEntry_[k];
            return span_ > 0 ? doiEntry_[k] + (doiExit_[k] - doiEntry_[k]) * ((t - tEntry_) / span_)
                             : doiEntry_[k];
        });
    }

    // The transfer function's sample with focus+context (§4) for the volume models; lambda from
    // the DOI (lambdaAt, or a structured brick's DOI grid).
    [[nodiscard]] TransferSample volumeSample(double v, double lambda) const {
        TransferSample ts = tf_(v);
        if constexpr (Model == OpticalModel::SmoothIso) {
            const double w = std::clamp((v - tf_.lo()) / (tf_.hi() - tf_.lo()), 0.0, 1.0);
            lambda *= 1 - 2 * std::fabs(w - 0.5);
            ts.sigma = tf_.density();
        }
        if (lambda < 1) ts.color = mix(ts.color, e_.focus.contextLuminance, lambda);
        ts.sigma *= lambda * e_.focus.focusAlpha;
        if constexpr (Shading || Model == OpticalModel::ShadedCellFaces)
            ts.color = shade(ts.color, normal_, ray_.direction, e_.light);
        return ts;
    }

    bool segment(const Segment& s) {
        ++stats_.segments;
        if (s.t0 >= tc1_) return false; // beyond the clip: the ray is done
        const double t0 = std::max(s.t0, tc0_), t1 = std::min(s.t1, tc1_);
        if (!(t1 > t0)) return true;
        const PreparedBrick& pb = f_.scene->brick(s.brick);
        const std::vector<float>& field = pb.brick->fields[o_.field];
        tEntry_ = s.entry.t;
        span_ = s.exit.t - s.entry.t;
        if constexpr (Doi)
            for (std::size_t k = 0; k < f_.doi.fields.size(); ++k) {
                const std::vector<float>& df = pb.brick->fields[f_.doi.fields[k]];
                if (doiCellField_[k])
                    doiEntry_[k] = df[s.cellIndex];
                else
                    doiEntry_[k] = faceValue(df, s.entry), doiExit_[k] = faceValue(df, s.exit);
            }
        const bool tetrahedral = pb.brick->kind == format::GeometryKind::Triangles;
        if (!cellField_ && !tetrahedral && detail::samplesInside(o_, t1 - t0) > 0)
            cell_ = &cells_.get(s.brick, s.cellIndex, pb.walker, pb.positions);
        if constexpr (Shading || Model == OpticalModel::Iso ||
                      Model == OpticalModel::ShadedCellFaces) {
            // The shading normal: the field's gradient in the cell where it has one (a point
            // field), else the entry face's (shaded cell faces always, by the model's rule).
            normal_ = {};
            if (Model != OpticalModel::ShadedCellFaces && !cellField_) {
                const float* g = &f_.gradients[s.brick][3 * std::size_t(s.cellIndex)];
                normal_ = {g[0], g[1], g[2]};
            }
            if (!(norm(normal_) > 0)) normal_ = hitNormal(pb, s.entry);
        }
        if constexpr (Model == OpticalModel::ShadedCellFaces) {
            // One sample per cell (Fig. 4 d): the cell's value, or the field at the middle, by
            // mean value interpolation where the sampling takes samples inside cells.
            const double tm = 0.5 * (t0 + t1);
            double v = cellField_ ? double(field[s.cellIndex]) : linearAt(field, s, tm);
            if (!cellField_ && !tetrahedral && detail::samplesInside(o_, t1 - t0) > 0) {
                sampleMeanValue(*cell_, field, pb.local(ray_.origin) + ray_.direction * tm, v);
                ++stats_.meanValueSamples;
            }
            const TransferSample ts = volumeSample(v, lambdaAt(tm));
            compositeConstant(acc_, ts, t1 - t0);
            return acc_.a < o_.terminationOpacity;
        }
        samples(pb, s, field, t0, t1);
        if constexpr (Model == OpticalModel::Iso) {
            isoCrossings([this](double t) { return lambdaAt(t); });
        } else {
            TransferSample prev = volumeSample(vs_[0], lambdaAt(ts_[0]));
            for (std::size_t k = 1; k < ts_.size(); ++k) {
                const TransferSample cur = volumeSample(vs_[k], lambdaAt(ts_[k]));
                compositePiece(acc_, prev, cur, ts_[k] - ts_[k - 1]);
                prev = cur;
                if (acc_.a >= o_.terminationOpacity) return false;
            }
        }
        return acc_.a < o_.terminationOpacity;
    }

    // A structured brick (BrickPlan.hpp): the mesh boundary crossings in the box from the ray
    // setup's BVH, in ray order, and between a crossing into the mesh and the next one out a ray
    // march of the grid, half a grid spacing per step.
    bool structured(std::uint32_t brick, double tb0, double tb1) {
        const PreparedBrick& pb = f_.scene->brick(brick);
        const StructuredGrid& g = f_.plan->grids[brick];
        double t = tb0;
        bool inside = false, first = true;
        const BoundaryVisitor each = [&](const BoundaryCrossing& c) {
            if (first) inside = !c.entering, first = false; // inside at tb0: it leaves first
            if (inside && !march(g, t, c.hit.t)) return false;
            t = c.hit.t;
            inside = c.entering;
            return e_.boundary == BoundaryStyle::None || boundary(c);
        };
        const detail::RayFrame frame(pb.local(ray_.origin), ray_.direction);
        if (!detail::boundaryCrossings(pb, brick, frame, tb0, tb1, each)) return false;
        // no crossing at all: inside if the grid has a value in the middle of the interval
        if (first) inside = gridSample(g, 0.5 * (tb0 + tb1)).valid;
        return !inside || march(g, t, tb1);
    }

    struct GridSample {
        bool valid = false;
        double value = 0, doi = 1;
    };
    [[nodiscard]] GridSample gridSample(const StructuredGrid& g, double t) const {
        return lookup(g, ray_.origin + ray_.direction * t);
    }

    // The grid's gradient at t (central differences of the interpolation), for shading.
    [[nodiscard]] Vec3 gridGradient(const StructuredGrid& g, double t) const {
        const Vec3 x = ray_.origin + ray_.direction * t;
        const Vec3 h = (g.hi - g.lo) / double(g.n);
        double out[3] = {0, 0, 0};
        for (int a = 0; a < 3; ++a) {
            Vec3 off;
            (a == 0 ? off.x : a == 1 ? off.y : off.z) = 0.5 * h[a];
            const GridSample p = lookup(g, x + off), m = lookup(g, x - off);
            if (p.valid && m.valid) out[a] = (p.value - m.value) / h[a];
        }
        return {out[0], out[1], out[2]};
    }
    // Trilinear interpolation at p over the grid points that hold a value (their weights
    // renormalised): a point beside the mesh boundary keeps the values inside.
    static GridSample lookup(const StructuredGrid& g, const Vec3& p) {
        const int n = g.n;
        double u[3];
        int i0[3];
        for (int a = 0; a < 3; ++a) {
            const double x = (p[a] - g.lo[a]) / (g.hi[a] - g.lo[a]) * n - 0.5;
            const double c = std::clamp(x, 0.0, double(n - 1));
            i0[a] = std::min(int(c), n - 2);
            u[a] = c - i0[a];
        }
        GridSample out;
        double wsum = 0, v = 0, d = 0;
        for (int corner = 0; corner < 8; ++corner) {
            const int di = corner & 1, dj = (corner >> 1) & 1, dk = (corner >> 2) & 1;
            const std::size_t at = g.at(i0[0] + di, i0[1] + dj, i0[2] + dk);
            const float value = g.values[at];
            if (std::isnan(value)) continue;
            const double w =
                (di ? u[0] : 1 - u[0]) * (dj ? u[1] : 1 - u[1]) * (dk ? u[2] : 1 - u[2]);
            wsum += w, v += w * value;
            if (!g.doi.empty()) d += w * g.doi[at];
        }
        if (!(wsum > 1e-12)) return out;
        out.valid = true;
        out.value = v / wsum;
        out.doi = g.doi.empty() ? 1 : d / wsum;
        return out;
    }

    // Ray march of a structured brick's grid over [a, b] (clipped), composited as the segments are.
    bool march(const StructuredGrid& g, double a, double b) {
        a = std::max(a, tc0_), b = std::min(b, tc1_);
        if (!(b > a)) return a < tc1_;
        const Vec3 h = (g.hi - g.lo) / double(g.n);
        const double step = 0.5 * std::min({h.x, h.y, h.z});
        const int steps = std::max(1, int(std::ceil((b - a) / step)));
        ts_.clear(), vs_.clear(), lambdas_.clear();
        for (int k = 0; k <= steps; ++k) {
            const double t = a + (b - a) * (double(k) / steps);
            const GridSample gs = gridSample(g, t);
            if (!gs.valid) continue;
            ts_.push_back(t), vs_.push_back(gs.value);
            lambdas_.push_back(e_.focus.lambda >= 0 ? e_.focus.lambda : Doi ? gs.doi : 1.0);
        }
        if (ts_.size() < 2) return true;
        ++marched_, marchedLength_ += ts_.back() - ts_.front();
        if constexpr (Shading || Model == OpticalModel::Iso ||
                      Model == OpticalModel::ShadedCellFaces)
            normal_ = gridGradient(g, 0.5 * (a + b));
        if constexpr (Model == OpticalModel::Iso) {
            isoCrossings([&](double t) {
                const auto k =
                    std::size_t(std::lower_bound(ts_.begin(), ts_.end(), t) - ts_.begin());
                return lambdas_[std::min(k, lambdas_.size() - 1)];
            });
            return acc_.a < o_.terminationOpacity;
        }
        TransferSample prev = volumeSample(vs_[0], lambdas_[0]);
        for (std::size_t k = 1; k < ts_.size(); ++k) {
            const TransferSample cur = volumeSample(vs_[k], lambdas_[k]);
            compositePiece(acc_, prev, cur, ts_[k] - ts_[k - 1]);
            prev = cur;
            if (acc_.a >= o_.terminationOpacity) return false;
        }
        return true;
    }

    [[nodiscard]] double linearAt(std::span<const float> field, const Segment& s, double t) const {
        const double fe = faceValue(field, s.entry), fx = faceValue(field, s.exit);
        return span_ > 0 ? fe + (fx - fe) * ((t - s.entry.t) / span_) : fe;
    }

    // The segment's samples (ts_, vs_) from t0 to t1: its ends and the mean value samples inside.
    void samples(const PreparedBrick& pb, const Segment& s, std::span<const float> field, double t0,
                 double t1) {
        ts_.clear(), vs_.clear();
        if (cellField_) {
            const double v = field[s.cellIndex];
            ts_ = {t0, t1}, vs_ = {v, v};
            return;
        }
        ts_.push_back(t0), vs_.push_back(linearAt(field, s, t0));
        const int inside = detail::samplesInside(o_, t1 - t0);
        const bool tetrahedral = pb.brick->kind == format::GeometryKind::Triangles;
        const Vec3 localOrigin = pb.local(ray_.origin);
        for (int k = 1; k <= inside; ++k) {
            const double t = t0 + (t1 - t0) * (double(k) / (inside + 1));
            double v = linearAt(field, s, t);
            if (!tetrahedral) {
                sampleMeanValue(*cell_, field, localOrigin + ray_.direction * t, v);
                ++stats_.meanValueSamples;
            }
            ts_.push_back(t), vs_.push_back(v);
        }
        ts_.push_back(t1), vs_.push_back(linearAt(field, s, t1));
    }

    // Iso-surfaces (Fig. 4 f): where the piecewise-linear field crosses an iso value, exactly on
    // each piece; composited nearest first.
    template <class Lambda> void isoCrossings(Lambda&& lambdaAtT) {
        hits_.clear();
        for (std::size_t k = 1; k < ts_.size(); ++k) {
            const double va = vs_[k - 1], vb = vs_[k];
            if (va == vb) continue;
            for (std::size_t i = 0; i < e_.isoValues.size(); ++i) {
                const double w = e_.isoValues[i];
                // crossed within the piece: the start excluded, so that a crossing at a sample
                // shared by two pieces (or two segments) counts once
                if ((va < w && vb >= w) || (va > w && vb <= w)) {
                    const double t = ts_[k - 1] + (w - va) / (vb - va) * (ts_[k] - ts_[k - 1]);
                    hits_.push_back({t, i});
                }
            }
        }
        std::sort(hits_.begin(), hits_.end(),
                  [](const IsoHit& a, const IsoHit& b) { return a.t < b.t; });
        for (const IsoHit& h : hits_) {
            const double w = e_.isoValues[h.iso];
            const double lambda = Doi || e_.focus.lambda >= 0 ? lambdaAtT(h.t) : 1;
            const Rgb c = shade(mix(tf_(w).color, e_.focus.contextLuminance, lambda), normal_,
                                ray_.direction, e_.light);
            compositeSurface(acc_, c, e_.isoOpacity * lambda * e_.focus.focusAlpha, h.t);
            if (acc_.a >= o_.terminationOpacity) return;
        }
    }

    // The boundary techniques (Fig. 4 a-c) at a crossing of the mesh boundary.
    bool boundary(const BoundaryCrossing& c) {
        const double t = c.hit.t;
        if (t < tc0_) return true;
        if (t > tc1_) return false;
        const PreparedBrick& pb = f_.scene->brick(c.brick);
        // one crossing at a plane between bricks may come from both
        const double tol = 1e-9 * pb.scale + 1e-12 * std::fabs(t);
        if (std::fabs(t - lastBoundaryT_) <= tol && c.entering == lastEntering_) return true;
        lastBoundaryT_ = t, lastEntering_ = c.entering;
        crossings_ += c.entering;
        const Vec3 n = hitNormal(pb, c.hit);
        switch (e_.boundary) {
        case BoundaryStyle::Silhouette: {
            const double alpha = std::pow(1 - std::min(1.0, std::fabs(dot(n, ray_.direction))),
                                          e_.silhouetteExponent);
            compositeSurface(acc_, e_.boundaryColor, alpha, t);
            break;
        }
        case BoundaryStyle::Surface:
            if (c.entering)
                compositeSurface(acc_, shade(e_.boundaryColor, n, ray_.direction, e_.light),
                                 e_.surfaceOpacity, t);
            break;
        case BoundaryStyle::ShadedBackface:
            if (!c.entering)
                compositeSurface(acc_, shade(e_.boundaryColor, n, ray_.direction, e_.light), 1, t);
            break;
        case BoundaryStyle::None:
            break;
        }
        return acc_.a < o_.terminationOpacity;
    }

    struct IsoHit {
        double t;
        std::size_t iso;
    };

    const EffectsFrame& f_;
    const RenderOptions& o_;
    const Effects& e_;
    const TransferFunction& tf_;
    const Ray& ray_;
    Radiance& acc_;
    RenderStats& stats_;
    CellBoundaryCache& cells_;
    CellBoundary* cell_ = nullptr; // the segment's cell, where it is sampled inside
    bool cellField_ = false;
    std::vector<bool> doiCellField_;
    SegmentVisitor segment_;
    BoundaryVisitor boundary_;
    BrickVisitor structured_;
    // per ray
    double tc0_ = -kInf, tc1_ = kInf;
    double lastBoundaryT_ = -kInf;
    bool lastEntering_ = false;
    std::uint32_t marched_ = 0;   // structured intervals marched
    std::uint32_t crossings_ = 0; // boundary crossings into the mesh drawn
    double marchedLength_ = 0;
    // per segment
    double tEntry_ = 0, span_ = 0;
    std::vector<double> doiEntry_, doiExit_;
    Vec3 normal_;
    std::vector<double> ts_, vs_, lambdas_;
    std::vector<IsoHit> hits_;
};

template <OpticalModel Model, bool Doi, bool Shading>
MakeTileTracer tracerFor(const EffectsFrame& f) {
    return [&f](const Ray& ray, Radiance& acc, RenderStats& stats) -> TileTracer {
        auto kernel = std::make_shared<Kernel<Model, Doi, Shading>>(f, ray, acc, stats);
        return [kernel](int, int) { return kernel->trace(); };
    };
}

template <OpticalModel Model>
MakeTileTracer tracerFor(const EffectsFrame& f, bool doi, bool shading) {
    if (doi) return shading ? tracerFor<Model, true, true>(f) : tracerFor<Model, true, false>(f);
    return shading ? tracerFor<Model, false, true>(f) : tracerFor<Model, false, false>(f);
}

} // namespace

MakeTileTracer effectsTracer(const EffectsFrame& f) {
    const Effects& e = f.options->effects;
    // (shading is the iso and cell-face models' own: their kernels shade regardless)
    const bool shading =
        e.shading && (e.model == OpticalModel::Dvr || e.model == OpticalModel::SmoothIso);
    switch (e.model) {
    case OpticalModel::Dvr:
        return tracerFor<OpticalModel::Dvr>(f, e.hasDoi, shading);
    case OpticalModel::ShadedCellFaces:
        return tracerFor<OpticalModel::ShadedCellFaces>(f, e.hasDoi, false);
    case OpticalModel::SmoothIso:
        return tracerFor<OpticalModel::SmoothIso>(f, e.hasDoi, shading);
    case OpticalModel::Iso:
        return tracerFor<OpticalModel::Iso>(f, e.hasDoi, false);
    }
    return {};
}

std::vector<std::vector<float>> cellGradients(const Scene& scene, std::size_t field) {
    std::vector<std::vector<float>> out(scene.brickCount());
    tbb::parallel_for(std::size_t(0), scene.brickCount(), [&](std::size_t b) {
        const PreparedBrick& pb = scene.brick(b);
        const std::vector<float>& values = pb.brick->fields[field];
        std::vector<float>& g = out[b];
        g.resize(3 * std::size_t(pb.brick->nCells));
        CellBoundary cell;
        for (std::uint32_t c = 0; c < pb.brick->nCells; ++c) {
            gatherCellBoundary(pb.walker, pb.positions, pb.walker.firstFace(c), cell);
            const Vec3 v = cellGradient(cell, values);
            g[3 * c] = float(v.x), g[3 * c + 1] = float(v.y), g[3 * c + 2] = float(v.z);
        }
    });
    return out;
}

bool needsGradients(const Scene& scene, const RenderOptions& o) {
    const Effects& e = o.effects;
    const bool point = scene.file().fields[o.field].centring == format::Centring::Point;
    return o.mode == RenderMode::Color && point &&
           (e.model == OpticalModel::Iso ||
            (e.shading && (e.model == OpticalModel::Dvr || e.model == OpticalModel::SmoothIso)));
}

namespace {

void renumber(const DegreeOfInterest& in, DegreeOfInterest& out, std::vector<std::size_t>& fields) {
    out.op = in.op;
    out.brush = in.brush;
    out.operands.clear();
    if (in.op == DegreeOfInterest::Op::Brush) {
        auto it = std::find(fields.begin(), fields.end(), in.brush.field);
        if (it == fields.end()) it = fields.insert(fields.end(), in.brush.field);
        out.brush.field = std::size_t(it - fields.begin());
        return;
    }
    out.operands.resize(in.operands.size());
    for (std::size_t i = 0; i < in.operands.size(); ++i)
        renumber(in.operands[i], out.operands[i], fields);
}

} // namespace

PlannedDoi planDoi(const DegreeOfInterest& doi) {
    PlannedDoi p;
    renumber(doi, p.expr, p.fields);
    return p;
}

} // namespace tsfsl::render::detail
