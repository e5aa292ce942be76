// The scene file in RenderCommandLine (docs/scene.md): merged under the command line, its camera
// replayed, its effects turned into render::Effects with the field names resolved.
#include "RenderCommandLine.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/core.h>

namespace tsfsl::tools {

using namespace tsfsl::render;

namespace {

render::OpticalModel opticalModelFrom(const std::string& name) {
    return name == "shaded-cell-faces" ? OpticalModel::ShadedCellFaces
           : name == "smooth-iso"      ? OpticalModel::SmoothIso
           : name == "iso"             ? OpticalModel::Iso
                                       : OpticalModel::Dvr;
}

render::BoundaryStyle boundaryFrom(const std::string& name) {
    return name == "silhouette"        ? BoundaryStyle::Silhouette
           : name == "shaded-backface" ? BoundaryStyle::ShadedBackface
           : name == "surface"         ? BoundaryStyle::Surface
                                       : BoundaryStyle::None;
}

Rgb rgb(const std::array<double, 3>& c) {
    return {float(c[0]), float(c[1]), float(c[2])};
}

std::string fieldNames(const format::TsfslFile& file) {
    std::string names;
    for (const auto& f : file.fields)
        names += (names.empty() ? "" : ", ") + f.name;
    return names;
}

void resolveDoi(const SceneDoi& in, const format::TsfslFile& file, const std::string& scenePath,
                DegreeOfInterest& out) {
    if (in.op == SceneDoi::Op::Brush) {
        out.op = DegreeOfInterest::Op::Brush;
        const auto it =
            std::find_if(file.fields.begin(), file.fields.end(),
                         [&](const format::FieldInfo& f) { return f.name == in.field; });
        if (it == file.fields.end())
            throw std::invalid_argument(fmt::format("{}: {}.field: no field '{}' (the file has {})",
                                                    scenePath, in.path, in.field,
                                                    fieldNames(file)));
        out.brush = {std::size_t(it - file.fields.begin()), in.lo, in.hi, in.smooth};
        return;
    }
    out.op = in.op == SceneDoi::Op::And ? DegreeOfInterest::Op::And : DegreeOfInterest::Op::Or;
    out.operands.resize(in.operands.size());
    for (std::size_t i = 0; i < in.operands.size(); ++i)
        resolveDoi(in.operands[i], file, scenePath, out.operands[i]);
}

} // namespace

void RenderCommandLine::mergeScene() const {
    if (merged_) return;
    merged_ = true;
    RenderArgs& a = args_;
    if (!a.scenePath.empty()) {
        try {
            a.scene = readSceneFile(a.scenePath);
        } catch (const std::exception& e) {
            throw BadInput(e.what());
        }
        const SceneFile& sc = *a.scene;
        // A value of the scene where the command line gives none.
        auto take = [&](CLI::Option* o, const char* key, auto& target, const auto& value) {
            if (o->count()) return;
            target = value;
            fromScene_.insert(o);
            sceneKeys_.emplace_back(o, key);
        };
        if (sc.camera) {
            const SceneCamera& c = *sc.camera;
            for (const auto& [cam, top, name] : {std::tuple{c.width, sc.width, "width"},
                                                 std::tuple{c.height, sc.height, "height"}})
                if (cam && top && *cam != *top)
                    throw BadInput(fmt::format("{}: camera.{} ({}) and {} ({}) disagree", sc.path,
                                               name, *cam, name, *top));
            if (c.width && !sc.width) take(width_, "camera.width", a.spec.width, *c.width);
            if (c.height && !sc.height) take(height_, "camera.height", a.spec.height, *c.height);
        }
        if (sc.width) take(width_, "width", a.spec.width, *sc.width);
        if (sc.height) take(height_, "height", a.spec.height, *sc.height);
        if (sc.background)
            take(background_, "background", a.background,
                 std::vector<double>(sc.background->begin(), sc.background->end()));
        if (sc.field) take(field_, "field", a.fieldName, *sc.field);
        if (sc.sampling) take(sampling_, "sampling", a.sampling, *sc.sampling);
        if (sc.mvSamples) take(mvSamples_, "mv_samples", a.mvSamples, *sc.mvSamples);
        if (sc.theta) take(theta_, "theta", a.theta, *sc.theta);
        if (sc.transferFunctionJson && !transfer_->count()) { // (used by setUp: given(transfer_))
            fromScene_.insert(transfer_);
            sceneKeys_.emplace_back(transfer_, "transfer_function");
        }
        if (sc.opticalModel) take(opticalModel_, "optical_model", a.opticalModel, *sc.opticalModel);
        if (!sc.isoValues.empty()) take(isoValues_, "iso_values", a.isoValues, sc.isoValues);
        if (sc.boundary) take(boundary_, "boundary", a.boundary, *sc.boundary);
        if (sc.shading) take(shading_, "shading", a.shading, *sc.shading);
        if (sc.quality) take(quality_, "quality", a.quality, *sc.quality);
    }
    // The rules between effects, whichever of the two gave them.
    const bool iso = a.opticalModel == "iso";
    if (given(isoValues_) && !iso)
        throw BadInput(nameOf(isoValues_) +
                       " applies to the iso optical model only (this render: " + a.opticalModel +
                       ")");
    if (iso && a.isoValues.empty())
        throw BadInput(nameOf(opticalModel_) +
                       " iso needs iso values: --iso-values V... or iso_values in the scene");
    for (double v : a.isoValues)
        if (!std::isfinite(v)) throw BadInput(nameOf(isoValues_) + ": iso values must be finite");
    if (a.scene) {
        const SceneFile& sc = *a.scene;
        auto only = [&](bool present, const char* key, bool applies, const std::string& what) {
            if (present && !applies)
                throw BadInput(fmt::format("{}: {} applies to {} only", sc.path, key, what));
        };
        only(sc.isoOpacity.has_value(), "iso_opacity", iso, "optical_model iso");
        only(sc.surfaceOpacity.has_value(), "surface_opacity", a.boundary == "surface",
             "boundary surface");
        only(sc.silhouetteExponent.has_value(), "silhouette_exponent", a.boundary == "silhouette",
             "boundary silhouette");
        only(sc.boundaryColor.has_value(), "boundary_color", a.boundary != "none",
             "a boundary technique (boundary silhouette, shaded-backface or surface)");
        const bool lit = a.shading || a.opticalModel == "iso" ||
                         a.opticalModel == "shaded-cell-faces" || a.boundary == "surface" ||
                         a.boundary == "shaded-backface";
        only(sc.lighting.has_value(), "lighting", lit,
             "what is shaded (shading, optical_model iso or shaded-cell-faces, boundary surface or "
             "shaded-backface)");
        if (sc.bricks && (sc.bricks->unstructuredMemoryMiB || sc.bricks->structuredResolution) &&
            a.quality == "presentation")
            throw BadInput(sc.path + ": bricks.structured_*: quality presentation renders every "
                                     "brick unstructured");
    }
    // interaction: half the image (the hybrid paper's 256^2 for 512^2)
    if (a.quality == "interaction") {
        if (!given(width_)) a.spec.width = std::max(1, a.spec.width / 2);
        if (!given(height_)) a.spec.height = std::max(1, a.spec.height / 2);
    }
}

void RenderCommandLine::setUpSceneCamera(const Vec3& meshLo, const Vec3& meshHi,
                                         RenderSetup& out) const {
    const SceneFile& sc = *args_.scene;
    const SceneCamera& c = *sc.camera;
    ViewSpec spec = args_.spec;
    spec.projection =
        c.projection == "perspective" ? Projection::Perspective : Projection::Orthographic;
    spec.eye = c.eye, spec.target = c.target, spec.up = c.up;
    if (c.viewAngle) spec.viewAngle = *c.viewAngle;
    if (spec.projection == Projection::Orthographic && c.parallelScale && *c.parallelScale > 0)
        spec.parallelScale = *c.parallelScale;
    auto fail = [&](const std::string& what) {
        return std::invalid_argument(fmt::format("{}: camera.{}", sc.path, what));
    };
    try {
        out.camera = makeCamera(spec, meshLo, meshHi);
    } catch (const std::invalid_argument& e) {
        throw fail(std::string("eye, target, up: ") + e.what());
    }
    const Camera& cam = out.camera;
    // the derived values, where given, must be the ones the camera has (a replayed OUT.json)
    auto agree = [&](const std::optional<Vec3>& v, const Vec3& actual, const char* key) {
        if (v && norm(*v - actual) > 1e-6 * std::max(1.0, norm(actual)))
            throw fail(fmt::format("{} [{}, {}, {}] does not agree with eye, target and up "
                                   "([{}, {}, {}])",
                                   key, v->x, v->y, v->z, actual.x, actual.y, actual.z));
    };
    agree(c.direction, cam.direction, "direction");
    agree(c.right, cam.right, "right");
    const bool sameSize =
        (!c.width || *c.width == cam.width) && (!c.height || *c.height == cam.height);
    if (spec.projection == Projection::Orthographic && sameSize)
        for (const auto& [v, actual, key] :
             {std::tuple{c.pixelWidth, cam.pixelWidth, "pixel_width"},
              std::tuple{c.pixelHeight, cam.pixelHeight, "pixel_height"}})
            if (v && std::fabs(*v - actual) > 1e-9 * std::max(std::fabs(actual), 1e-300))
                throw fail(fmt::format("{} {} does not agree with parallel_scale and the height "
                                       "({})",
                                       key, *v, actual));
}

void RenderCommandLine::setUpEffects(const format::TsfslFile& file, RenderSetup& out) const {
    Effects& e = out.options.effects;
    e.model = opticalModelFrom(args_.opticalModel);
    e.isoValues = args_.isoValues;
    e.boundary = boundaryFrom(args_.boundary);
    e.shading = args_.shading;
    if (!args_.scene) return;
    const SceneFile& sc = *args_.scene;
    if (sc.isoOpacity) e.isoOpacity = *sc.isoOpacity;
    if (sc.boundaryColor) e.boundaryColor = rgb(*sc.boundaryColor);
    if (sc.surfaceOpacity) e.surfaceOpacity = *sc.surfaceOpacity;
    if (sc.silhouetteExponent) e.silhouetteExponent = *sc.silhouetteExponent;
    if (sc.lighting) {
        const SceneLighting& l = *sc.lighting;
        e.light.ambient = l.ambient.value_or(e.light.ambient);
        e.light.diffuse = l.diffuse.value_or(e.light.diffuse);
        e.light.specular = l.specular.value_or(e.light.specular);
        e.light.shininess = l.shininess.value_or(e.light.shininess);
    }
    if (sc.doi) {
        e.hasDoi = true;
        resolveDoi(*sc.doi, file, sc.path, e.doi);
    }
    if (sc.focusContext) {
        const SceneFocusContext& f = *sc.focusContext;
        if (f.lambda) e.focus.lambda = *f.lambda;
        if (f.luminance) e.focus.contextLuminance = rgb(*f.luminance);
        if (f.focusAlpha) e.focus.focusAlpha = *f.focusAlpha;
    }
    for (const SceneClipPlane& p : sc.clip)
        e.clip.push_back({p.origin, p.normal});
    if (sc.bricks && sc.bricks->skipEmpty) e.skipEmptyBricks = *sc.bricks->skipEmpty;
    if (sc.bricks && (sc.bricks->unstructuredMemoryMiB || sc.bricks->structuredResolution)) {
        BrickPlanOptions p;
        if (sc.bricks->unstructuredMemoryMiB)
            p.unstructuredBytes = *sc.bricks->unstructuredMemoryMiB * 1024 * 1024;
        if (sc.bricks->structuredResolution) p.resolution = *sc.bricks->structuredResolution;
        out.brickPlan = p;
    }
}

nlohmann::json effectsJson(const render::Effects& e) {
    nlohmann::json j = {{"optical_model", opticalModelName(e.model)},
                        {"boundary", boundaryStyleName(e.boundary)},
                        {"shading", e.shading},
                        {"doi", e.hasDoi},
                        {"clip_planes", e.clip.size()},
                        {"skip_empty_bricks", e.skipEmptyBricks}};
    if (e.model == OpticalModel::Iso) j["iso_values"] = e.isoValues;
    return j;
}

} // namespace tsfsl::tools
