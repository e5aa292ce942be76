// SceneFile: the --scene S.json of tsfsl-render and tsfsl-view (docs/scene.md, schema
// docs/scene.schema.json), read strictly: an unknown key, a duplicated key, a wrong type or a
// value out of range is an error naming the file and the key path ("doi.and[1].range"). Every
// key is optional; what is absent here is left to the command line and its defaults, and a
// command-line option given overrides the scene (RenderCommandLine merges them).
//
// This is what the file says, as given: field names are resolved against the .tsfsl file later,
// in RenderCommandLine::setUp, and the effects become render::Effects there.
#pragma once

#include "tsfsl/math/Vec3.hpp"

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace tsfsl::tools {

// "camera": the object OUT.json's "camera" holds, so a render replays. projection, eye and
// target are needed; up defaults as --up does; direction, right, pixel_width, pixel_height
// (derived values) must agree with the rest when given; parallel_scale (orthographic: half the
// image's world height) and view_angle (perspective) fix the framing; width and height, when
// given, must agree with the top-level "width" and "height" if those are given too.
struct SceneCamera {
    std::string projection; // "orthographic" | "perspective"
    Vec3 eye, target;
    std::optional<Vec3> up, direction, right;
    std::optional<int> width, height;
    std::optional<double> pixelWidth, pixelHeight, parallelScale, viewAngle;
};

// "doi": a brush {"field": NAME, "range": [LO, HI], "smooth": W} or {"and": [...]} /
// {"or": [...]} of DOI expressions (at least one operand each).
struct SceneDoi {
    enum class Op { Brush, And, Or };
    Op op = Op::Brush;
    std::string field;              // Brush
    double lo = 0, hi = 0;          // Brush: LO <= HI, finite
    double smooth = 0;              // Brush: >= 0, finite
    std::vector<SceneDoi> operands; // And, Or
    std::string path;               // its key path in the file ("doi", "doi.or[0]"), for messages
};

// "focus_context": the §4 parameters.
struct SceneFocusContext {
    std::optional<double> lambda; // number in [0, 1], or absent / "doi": from the DOI
    std::optional<std::array<double, 3>>
        luminance;                    // "context_luminance": gray in [0, 1] or [r, g, b]
    std::optional<double> focusAlpha; // "focus_alpha" in [0, 1]
};

// "lighting": the headlight's terms (render::Lighting), each finite and >= 0.
struct SceneLighting {
    std::optional<double> ambient, diffuse, specular, shininess;
};

struct SceneClipPlane {
    Vec3 origin, normal; // normal non-zero (not normalised here)
};

// "bricks": the classification of §3.2.
struct SceneBricks {
    std::optional<bool> skipEmpty;               // "skip_empty" (default true)
    std::optional<double> unstructuredMemoryMiB; // "unstructured_memory_mib" >= 0
    std::optional<int>
        structuredResolution; // "structured_resolution": grid points per axis, 2..256
};

struct SceneFile {
    std::string path; // the file, for messages

    std::optional<SceneCamera> camera;
    std::optional<int> width, height;                // 1..16384
    std::optional<std::array<double, 3>> background; // each in [0, 1]
    std::optional<std::string> field;                // a field name of the .tsfsl
    std::optional<std::string> sampling;             // auto | cell | linear | mean-value | adaptive
    std::optional<int> mvSamples;                    // "mv_samples" 1..1024
    std::optional<double> theta;                     // >= 0
    // "transfer_function": the object of a --transfer file (docs/rendering.md), checked when read
    // as far as it can be without the field (keys, types, ranges); kept as JSON text for
    // render::TransferFunction::fromJsonText, which gets "PATH: transfer_function" as its source.
    std::optional<std::string> transferFunctionJson;
    std::optional<std::string> opticalModel; // dvr | shaded-cell-faces | smooth-iso | iso
    std::vector<double> isoValues;           // "iso_values": needed by iso, refused by others
    std::optional<double> isoOpacity;        // "iso_opacity" in (0, 1]
    std::optional<std::string> boundary;     // none | silhouette | shaded-backface | surface
    std::optional<std::array<double, 3>> boundaryColor; // "boundary_color", each in [0, 1]
    std::optional<double> surfaceOpacity;               // "surface_opacity" in (0, 1]
    std::optional<double> silhouetteExponent;           // "silhouette_exponent" > 0
    std::optional<bool> shading;
    std::optional<SceneLighting> lighting;
    std::optional<SceneDoi> doi;
    std::optional<SceneFocusContext> focusContext; // "focus_context"
    std::optional<std::string> quality;            // interaction | static | presentation
    std::vector<SceneClipPlane> clip;              // "clip": [{"origin": [...], "normal": [...]}]
    std::optional<SceneBricks> bricks;
};

// Reads and checks `file`. Throws std::runtime_error("FILE: KEY.PATH: what is wrong") — or
// "FILE: not valid JSON at byte N ..." for a syntax error, "FILE: cannot open: ..." — naming the
// expected type or range and, for an unknown key, the known ones. "$schema" (a string) is
// accepted at the top level and ignored, for editors.
[[nodiscard]] SceneFile readSceneFile(const std::filesystem::path& file);

} // namespace tsfsl::tools
