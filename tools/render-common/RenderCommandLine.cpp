#include "RenderCommandLine.hpp"

#include "tsfsl/render/ReadableDefaults.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fmt/core.h>
#include <limits>
#include <optional>

namespace tsfsl::tools {

using namespace tsfsl::render;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}

json vec(const Vec3& v) {
    return json::array({v.x, v.y, v.z});
}

std::optional<Vec3> toVec(const std::vector<double>& v) {
    if (v.empty()) return std::nullopt;
    return Vec3{v[0], v[1], v[2]};
}

bool allFinite(const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

std::vector<std::string> legendPlacementNames() {
    std::vector<std::string> names;
    for (LegendPlacement p : kLegendPlacements)
        names.emplace_back(placementName(p));
    return names;
}

} // namespace

std::string metadataUnits(const std::string& metadata, const std::string* field) {
    try {
        const json m = json::parse(metadata);
        if (!field) {
            if (m.contains("units") && m["units"].is_object() && m["units"].contains("length") &&
                m["units"]["length"].is_string())
                return m["units"]["length"].get<std::string>();
        } else if (m.contains("fields") && m["fields"].is_array()) {
            for (const json& f : m["fields"])
                if (f.is_object() && f.value("name", "") == *field && f.contains("units") &&
                    f["units"].is_string())
                    return f["units"].get<std::string>();
        }
    } catch (const json::exception&) {
    }
    return "";
}

RenderCommandLine::RenderCommandLine(CLI::App& app, RenderArgs& args) : args_(args) {
    // (the names of the code these declarations came from, bound to the arguments)
    std::string &fieldName = args.fieldName, &samplingText = args.sampling, &modeText = args.mode,
                &projectionText = args.projection, &colormap = args.colormap,
                &transferPath = args.transferPath, &pfmPath = args.pfmPath,
                &legendSide = args.legendSide;
    double &theta = args.theta, &density = args.density;
    int &mvSamples = args.mvSamples, &frames = args.frames;
    std::vector<double>&window = args.window, &view = args.view, &eye = args.eye,
    &target = args.target, &up = args.up, &background = args.background;
    ViewSpec& spec = args.spec;
    bool& legend = args.legend;
    CLI::Option *&fieldOpt = field_, *&samplingOpt = sampling_, *&thetaOpt = theta_,
                *&mvSamplesOpt = mvSamples_, *&colormapOpt = colormap_, *&windowOpt = window_,
                *&densityOpt = density_, *&transferOpt = transfer_, *&viewAngleOpt = viewAngle_,
                *&backgroundOpt = background_, *&pfmOpt = pfm_, *&legendSideOpt = legendSide_;
    fieldOpt = app.add_option("--field", fieldName,
                              "field to render (default: the first); for linear/mean-value "
                              "sampling of a cell field NAME, NAME_point is used if present");
    samplingOpt =
        app.add_option("--sampling", samplingText,
                       "cell | linear | mean-value | adaptive (default: cell for cell-centred "
                       "fields, " +
                           args.pointSampling + " for point-centred ones)")
            ->check(CLI::IsMember({"auto", "cell", "linear", "mean-value", "adaptive"}));
    thetaOpt = app.add_option(std::string(kThetaFlag.flag), theta,
                              "adaptive: a mean value sample only in segments longer than "
                              "this (world units, >= 0; default: the mean cell size)");
    mvSamplesOpt = app.add_option(std::string(kMvSamplesFlag.flag), mvSamples,
                                  "mean-value: samples per cell segment")
                       ->check(CLI::Range(1, 1024));
    colormapOpt =
        app.add_option("--colormap", colormap, "viridis | inferno | cool-warm | grayscale | jet");
    windowOpt =
        app.add_option("--window", window,
                       "LO HI (LO < HI): the field window of the colour map and opacity ramp")
            ->expected(2);
    densityOpt = app.add_option("--density", density,
                                "extinction at full opacity, per world unit (>= 0; "
                                "default: an optical depth of about one, docs/scene.md)");
    transferOpt =
        app.add_option("--transfer", transferPath, "transfer function JSON (docs/rendering.md)");
    mode_ = app.add_option("--mode", modeText, "color | thickness | cells")
                ->check(CLI::IsMember({"color", "thickness", "cells"}));
    projection_ = app.add_option("--projection", projectionText, "orthographic | perspective")
                      ->check(CLI::IsMember({"orthographic", "perspective"}));
    view_ = app.add_option("--view", view, "AZIMUTH ELEVATION ZOOM (degrees, degrees, factor)")
                ->expected(3);
    eye_ = app.add_option("--eye", eye, "X Y Z: explicit eye position")->expected(3);
    target_ = app.add_option("--target", target, "X Y Z: point looked at (default: mesh centre)")
                  ->expected(3);
    up_ = app.add_option("--up", up, "X Y Z: up direction (default: +y)")->expected(3);
    width_ = app.add_option("--width", spec.width, "image width in pixels (default 1024)")
                 ->check(CLI::Range(1, 16384));
    height_ = app.add_option("--height", spec.height, "image height in pixels (default 768)")
                  ->check(CLI::Range(1, 16384));
    scene_ = app.add_option("--scene", args.scenePath,
                            "scene JSON (docs/scene.md): camera, field, transfer function, "
                            "effects, DOI; options given here override it");
    opticalModel_ =
        app.add_option("--optical-model", args.opticalModel,
                       "dvr | shaded-cell-faces | smooth-iso | iso (default dvr; docs/scene.md)")
            ->check(CLI::IsMember({"dvr", "shaded-cell-faces", "smooth-iso", "iso"}));
    isoValues_ = app.add_option("--iso-values", args.isoValues,
                                "--optical-model iso: the field values of the iso-surfaces");
    boundary_ = app.add_option("--boundary", args.boundary,
                               "none | silhouette | shaded-backface | surface: how the mesh "
                               "boundary is drawn (default none)")
                    ->check(CLI::IsMember({"none", "silhouette", "shaded-backface", "surface"}));
    shading_ = app.add_flag("--shading", args.shading,
                            "gradient lighting of the volume (dvr, smooth-iso)");
    cameraOptions_ = {projection_, view_, eye_, target_, up_};
    quality_ = app.add_option("--quality", args.quality,
                              "interaction | static | presentation: the hybrid paper's Table 1 "
                              "settings (docs/scene.md); explicit options win")
                   ->check(CLI::IsMember({"interaction", "static", "presentation"}));
    viewAngleOpt = app.add_option("--view-angle", spec.viewAngle,
                                  "perspective: vertical view angle, degrees (0, 180)");
    cameraOptions_.push_back(viewAngle_);
    backgroundOpt =
        app.add_option("--background", background, "color mode: R G B in [0, 1] (default black)")
            ->expected(3);
    app.add_option("--frames", frames, "render this many frames; the median time is reported")
        ->check(CLI::Range(1, 1000));
    pfmOpt =
        app.add_option("--pfm", pfmPath, "color mode: also write the float RGB image to this .pfm");
    app.add_flag("--legend", legend,
                 "draw a colour bar with the field name, its window and units into the PNG");
    legendSideOpt =
        app.add_option("--legend-position", legendSide,
                       "right | left | bottom | top: where the legend goes (implies --legend)")
            ->check(CLI::IsMember(legendPlacementNames()));
}

bool RenderCommandLine::legendRequested() const {
    return args_.legend || legendSide_->count() > 0;
}

bool RenderCommandLine::pfmOutput() const {
    return lower(fs::path(args_.output).extension().string()) == ".pfm";
}

std::string RenderCommandLine::nameOf(const CLI::Option* o) const {
    if (o->count() == 0)
        for (const auto& [opt, key] : sceneKeys_)
            if (opt == o) return args_.scene->path + ": " + key;
    return o->get_name();
}

namespace {

// The same file, whether or not it exists yet.
bool sameFile(const fs::path& a, const fs::path& b) {
    std::error_code ea, eb;
    if (fs::exists(a, ea) && fs::exists(b, eb)) return fs::equivalent(a, b, ea);
    return fs::weakly_canonical(a, ea) == fs::weakly_canonical(b, eb);
}

} // namespace

void RenderCommandLine::check() const {
    mergeScene();
    // A render never writes over what it reads: the image, OUT.json and the PFM copy against the
    // input, the scene and the transfer function.
    if (!args_.output.empty()) {
        const fs::path out(args_.output);
        std::vector<std::pair<fs::path, std::string>> outputs = {
            {out, args_.outputFlag}, {fs::path(out).replace_extension(".json"), "OUT.json"}};
        if (!args_.pfmPath.empty()) outputs.emplace_back(args_.pfmPath, "--pfm");
        for (const auto& [in, what] :
             {std::pair{args_.input, "the input"}, std::pair{args_.scenePath, "the --scene file"},
              std::pair{args_.transferPath, "the --transfer file"}})
            if (!in.empty())
                for (const auto& [o, flag] : outputs)
                    if (sameFile(in, o))
                        throw BadInput(fmt::format("{} would be written to {}, {} ({}): choose "
                                                   "another output name",
                                                   flag, o.string(), what, in));
    }
    const std::string &output = args_.output, &modeText = args_.mode,
                      &projectionText = args_.projection, &pfmPath = args_.pfmPath;
    const double theta = args_.theta, density = args_.density;
    const std::vector<double>&window = args_.window, &view = args_.view, &eye = args_.eye,
          &target = args_.target, &up = args_.up, &background = args_.background;
    const CLI::Option *fieldOpt = field_, *samplingOpt = sampling_, *thetaOpt = theta_,
                      *mvSamplesOpt = mvSamples_, *colormapOpt = colormap_, *windowOpt = window_,
                      *densityOpt = density_, *transferOpt = transfer_, *viewAngleOpt = viewAngle_,
                      *backgroundOpt = background_, *pfmOpt = pfm_;
    const fs::path outPath(output);
    const bool pfmOutput = this->pfmOutput();
    const bool legend = legendRequested();
    const std::string ext = lower(outPath.extension().string());
    if ((!output.empty() || !args_.outputOptional) && ext != ".png" && ext != ".pfm")
        throw BadInput(
            args_.outputFlag + " " + output + ": the image format is chosen by the extension, " +
            ".png (8-bit) or .pfm (float); '" + outPath.extension().string() + "' is neither");
    const bool color = modeText == "color";
    if (!color)
        for (const CLI::Option* o : {fieldOpt, samplingOpt, thetaOpt, mvSamplesOpt, colormapOpt,
                                     windowOpt, densityOpt, transferOpt, pfmOpt, backgroundOpt})
            if (given(o))
                throw BadInput(nameOf(o) + " applies to --mode color only (not --mode " + modeText +
                               ")");
    if (!color)
        for (const CLI::Option* o : {opticalModel_, isoValues_, boundary_, shading_})
            if (given(o))
                throw BadInput(nameOf(o) + ": effects apply to --mode color only (not --mode " +
                               modeText + ")");
    if (densityOpt->count() && !(std::isfinite(density) && density >= 0))
        throw BadInput(fmt::format("--density {}: the density must be a finite number >= 0 "
                                   "(0: transparent); leave it out for the readable default",
                                   density));
    if (thetaOpt->count() && !(std::isfinite(theta) && theta >= 0))
        throw BadInput(fmt::format("--theta {}: the threshold must be a finite length >= 0; "
                                   "leave it out for the mean cell size",
                                   theta));
    if (!window.empty() && !(allFinite(window) && window[0] < window[1]))
        throw BadInput(fmt::format("--window {} {}: LO and HI must be finite with LO < HI",
                                   window[0], window[1]));
    if (transferOpt->count())
        for (const CLI::Option* o : {windowOpt, colormapOpt})
            if (o->count())
                throw BadInput(o->get_name() + " and --transfer: give the " +
                               (o == windowOpt ? "window" : "colour map") +
                               " in the transfer function's JSON (docs/rendering.md)");
    if (background.size() == 3 && !std::all_of(background.begin(), background.end(),
                                               [](double c) { return c >= 0 && c <= 1; }))
        throw BadInput(fmt::format("--background {} {} {}: each channel must be in [0, 1]",
                                   background[0], background[1], background[2]));
    for (const auto* v : {&view, &eye, &target, &up})
        if (!allFinite(*v)) throw BadInput("--view, --eye, --target and --up take finite numbers");
    if (viewAngleOpt->count() && projectionText != "perspective")
        throw BadInput("--view-angle applies to --projection perspective only");
    if (pfmOpt->count()) {
        if (lower(fs::path(pfmPath).extension().string()) != ".pfm")
            throw BadInput("--pfm " + pfmPath + ": the name must end in .pfm");
        if (fs::path(pfmPath).lexically_normal() == outPath.lexically_normal())
            throw BadInput("--pfm " + pfmPath + " is the image of -o as well");
    }
    if (legend && pfmOutput)
        throw BadInput("--legend draws into a PNG; -o " + output +
                       " is a PFM (values, kept as rendered): write a .png for a legend");
}

RenderSetup RenderCommandLine::setUp(const format::TsfslFile& file, const Vec3& meshLo,
                                     const Vec3& meshHi) const {
    const std::string &fieldName = args_.fieldName, &samplingText = args_.sampling,
                      &modeText = args_.mode, &projectionText = args_.projection,
                      &colormap = args_.colormap, &transferPath = args_.transferPath;
    double theta = args_.theta;
    const double density = args_.density;
    const std::vector<double>&window = args_.window, &view = args_.view, &eye = args_.eye,
          &target = args_.target, &up = args_.up, &background = args_.background;
    ViewSpec spec = args_.spec;
    const bool legend = legendRequested();
    const CLI::Option *thetaOpt = theta_, *mvSamplesOpt = mvSamples_, *densityOpt = density_;
    RenderSetup out;
    RenderOptions& options = out.options;
    std::unique_ptr<TransferFunction>& transfer = out.transfer;
    json& fieldJson = out.field;
    std::vector<std::string>& warnings = out.warnings;
    LegendSpec& legendSpec = out.legend;
    legendSpec.placement = *placementFromName(args_.legendSide); // (checked by CLI11)
    Camera& camera = out.camera;
    options.mode = modeText == "color"       ? RenderMode::Color
                   : modeText == "thickness" ? RenderMode::Thickness
                                             : RenderMode::Cells;
    spec.projection =
        projectionText == "perspective" ? Projection::Perspective : Projection::Orthographic;
    if (!view.empty()) spec.azimuth = view[0], spec.elevation = view[1], spec.zoom = view[2];
    spec.eye = toVec(eye), spec.target = toVec(target), spec.up = toVec(up);
    // the scene's camera where the command line names none of the camera's options
    const bool cliCamera = std::any_of(cameraOptions_.begin(), cameraOptions_.end(),
                                       [](const CLI::Option* o) { return o->count() > 0; });
    if (args_.scene && args_.scene->camera && !cliCamera)
        setUpSceneCamera(meshLo, meshHi, out);
    else
        camera = makeCamera(spec, meshLo, meshHi);
    if (background.size() == 3)
        options.background = {float(background[0]), float(background[1]), float(background[2])};
    const double diagonal = norm(meshHi - meshLo);

    if (options.mode == RenderMode::Color) {
        const auto& fields = file.fields;
        if (fields.empty())
            throw std::invalid_argument(
                "the file has no fields: render --mode thickness or --mode cells, or convert "
                "with fields (tsfsl-convert --field NAME)");
        auto find = [&](const std::string& name) -> std::optional<std::size_t> {
            for (std::size_t i = 0; i < fields.size(); ++i)
                if (fields[i].name == name) return i;
            return std::nullopt;
        };
        std::size_t fi = 0;
        if (!fieldName.empty()) {
            const auto f = find(fieldName);
            if (!f) {
                std::string names;
                for (const auto& f2 : fields)
                    names += (names.empty() ? "" : ", ") + f2.name;
                throw std::invalid_argument("no field '" + fieldName + "' (the file has " + names +
                                            ")");
            }
            fi = *f;
        }
        const bool cellField = fields[fi].centring == format::Centring::Cell;
        Sampling s;
        int mvSamples = args_.mvSamples;
        if (samplingText == "auto" && (!cellField || args_.opticalModel == "iso")) {
            // (iso-surfaces lie inside cells: a cell field's point copy, NAME_point, below)
            s = args_.pointSampling == "linear" ? Sampling::Linear : Sampling::MeanValue;
            // the hybrid paper's Table 1 settings (docs/scene.md)
            if (args_.quality == "interaction") s = Sampling::Linear;
            if ((args_.quality == "static" || args_.quality == "presentation") &&
                s == Sampling::MeanValue && !given(mvSamplesOpt))
                mvSamples = 4;
        } else if (samplingText == "auto")
            s = Sampling::Cell;
        else if (samplingText == "cell")
            s = Sampling::Cell;
        else if (samplingText == "linear")
            s = Sampling::Linear;
        else if (samplingText == "mean-value")
            s = Sampling::MeanValue;
        else
            s = Sampling::Adaptive;
        if (given(mvSamplesOpt) && s != Sampling::MeanValue)
            throw std::invalid_argument(
                nameOf(mvSamplesOpt) +
                " applies to mean-value sampling only (this render samples " +
                std::string(samplingName(s)) + ")");
        if (given(thetaOpt) && s != Sampling::Adaptive)
            throw std::invalid_argument(nameOf(thetaOpt) +
                                        " applies to adaptive sampling only (this render samples " +
                                        std::string(samplingName(s)) + ")");
        if (s != Sampling::Cell && cellField) {
            const std::string& n = fields[fi].name;
            const std::string pointName = pointFieldName(n);
            const auto p = find(pointName);
            if (!p)
                throw std::invalid_argument(
                    std::string(samplingName(s)) + " sampling needs a point-centred field; '" + n +
                    "' is cell-centred (tsfsl-convert --cell-to-point adds '" + pointName + "')");
            fi = *p;
        }
        options.sampling = s;
        options.field = fi;
        options.mvSamples = mvSamples;
        // The field's range over all bricks.
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        std::uint64_t cells = 0;
        for (const auto& b : file.bricks) {
            lo = std::min(lo, double(b.fieldRanges[fi].min));
            hi = std::max(hi, double(b.fieldRanges[fi].max));
            cells += b.nCells;
        }
        double defaultLo = lo, defaultHi = hi;
        if (!(hi > lo)) {
            // A constant field: the default window is centred on its value, so that it shows
            // in the middle of the colour map at half opacity (at a window's low end it
            // would be transparent with the default ramp).
            const double half = 0.5 * std::max(1.0, std::fabs(lo));
            defaultLo = lo - half, defaultHi = lo + half;
            if (window.empty() && transferPath.empty())
                warnings.push_back(
                    fmt::format("field '{}' is constant ({}) over the mesh: the image has one "
                                "colour; the window is [{}, {}] (give --window to place the value)",
                                fields[fi].name, lo, defaultLo, defaultHi));
            else
                warnings.push_back(
                    fmt::format("field '{}' is constant ({}) over the mesh: the image has one "
                                "colour",
                                fields[fi].name, lo));
        }
        if (!given(thetaOpt)) {
            // The mean cell size: the edge of a cube of the mean cell volume (bounding box
            // volume over cells is an upper bound; good enough for a default).
            const Vec3 e = meshHi - meshLo;
            theta = std::cbrt(e.x * e.y * e.z / double(std::max<std::uint64_t>(1, cells)));
        }
        options.theta = theta;
        // The transfer function: --transfer, else the scene's (with --window and --colormap
        // over it), else the colour map over the window; read once. Without a density (given
        // by --density or the JSON) the readable default (ReadableDefaults.hpp), which needs the
        // curve first: the function is then made again from its curves.
        const double d = densityOpt->count() ? density : 1;
        bool jsonDensity = false;
        TransferFunction tf = [&] {
            if (!transferPath.empty())
                return TransferFunction::fromJsonFile(transferPath, defaultLo, defaultHi, d,
                                                      &jsonDensity);
            const double wlo = window.empty() ? defaultLo : window[0];
            const double whi = window.empty() ? defaultHi : window[1];
            if (!given(transfer_)) return TransferFunction::fromColormap(colormap, wlo, whi, d);
            const TransferFunction t = TransferFunction::fromJsonText(
                *args_.scene->transferFunctionJson, args_.scene->path + ": transfer_function",
                defaultLo, defaultHi, d, &jsonDensity);
            std::vector<ColorPoint> colors =
                colormap_->count() ? TransferFunction::fromColormap(colormap, 0, 1, 0).colors()
                                   : t.colors();
            return TransferFunction(std::move(colors), t.opacity(),
                                    window.empty() ? t.lo() : window[0],
                                    window.empty() ? t.hi() : window[1], t.density());
        }();
        if (!densityOpt->count() && !jsonDensity)
            tf = TransferFunction(
                tf.colors(), tf.opacity(), tf.lo(), tf.hi(),
                readableDensity(tf, file, fi, camera.direction, 4 / std::max(diagonal, 1e-300)));
        transfer = std::make_unique<TransferFunction>(std::move(tf));
        if (hi >= lo && (hi < transfer->lo() || lo > transfer->hi()))
            warnings.push_back(fmt::format(
                "the window [{}, {}] does not overlap the range [{}, {}] of field '{}': the "
                "image holds only the colour map's end colours",
                transfer->lo(), transfer->hi(), lo, hi, fields[fi].name));
        options.transfer = &*transfer;
        fieldJson = {{"name", fields[fi].name},
                     {"centring", fields[fi].centring == format::Centring::Cell ? "cell" : "point"},
                     {"range", json::array({lo, hi})}};
        legendSpec.units = metadataUnits(file.metadata, &fields[fi].name);
        fieldJson["units"] = legendSpec.units.empty() ? json(nullptr) : json(legendSpec.units);
        legendSpec.title = fields[fi].name;
        legendSpec.lo = transfer->lo(), legendSpec.hi = transfer->hi();
        setUpEffects(file, out);
    } else {
        legendSpec.title = options.mode == RenderMode::Thickness ? "thickness" : "cells";
        legendSpec.units =
            options.mode == RenderMode::Thickness ? metadataUnits(file.metadata) : "";
        // (the scale is known after the render; a wide stand-in label checks the fit now)
        legendSpec.lo = 0, legendSpec.hi = -8.888e88;
    }
    if (legend) (void)layoutLegend(camera.width, camera.height, legendSpec);
    return out;
}

std::string pointFieldName(const std::string& n) {
    const bool magnitude = n.size() > 2 && n.front() == '|' && n.back() == '|';
    return magnitude ? "|" + n.substr(1, n.size() - 2) + "_point|" : n + "_point";
}

json cameraJson(const Camera& camera) {
    return {{"projection",
             camera.projection == Projection::Orthographic ? "orthographic" : "perspective"},
            {"eye", vec(camera.eye)},
            {"target", vec(camera.target)},
            {"direction", vec(camera.direction)},
            {"up", vec(camera.up)},
            {"right", vec(camera.right)},
            {"width", camera.width},
            {"height", camera.height},
            {"pixel_width", camera.pixelWidth},
            {"pixel_height", camera.pixelHeight},
            {"parallel_scale", camera.parallelScale},
            {"view_angle", camera.viewAngle}};
}

json optionsJson(const RenderOptions& options, int threads, int frames) {
    return {{"mode", modeName(options.mode)},
            {"sampling", samplingName(options.sampling)},
            {"theta", options.theta},
            {"mv_samples", options.mvSamples},
            {"early_termination", options.terminationOpacity},
            {"threads", threads},
            {"frames", frames}};
}

} // namespace tsfsl::tools
