#include "ViewerWindow.hpp"

#include "ExitCodes.hpp"
#include "GpuFrameInputs.hpp"
#include "tsfsl/formats/FaceRecord.hpp"
#include "tsfsl/formats/TsfslTraversal.hpp"
#include "tsfsl/render/AtomicFileSet.hpp"
#include "tsfsl/render/BitmapFont.hpp"
#include "tsfsl/render/TransferFunction.hpp"
#include "tsfsl/viewer/FrameDisplay.hpp"

#include <GLFW/glfw3.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/core.h>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace tsfsl::tools {

namespace {

using Clock = std::chrono::steady_clock;

// The camera the mouse moves: an eye orbiting a target.
struct Orbit {
    Vec3 eye, target, up;
    double zoom = 1;
};

// What the callbacks collect between frames.
struct Input {
    bool orbiting = false, panning = false;
    double x = 0, y = 0; // the cursor when the drag last moved
    // Orbit and pan drags and scroll since the last frame, each kept apart as it comes (a slow
    // frame may see a whole drag, press to release, in one poll).
    double orbitX = 0, orbitY = 0, panX = 0, panY = 0, scroll = 0;
    std::vector<int> keys;
    bool changed = true;
};

void onMouseButton(GLFWwindow* w, int button, int action, int mods) {
    auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
    const bool down = action == GLFW_PRESS;
    if (button == GLFW_MOUSE_BUTTON_LEFT && !(mods & GLFW_MOD_SHIFT)) in->orbiting = down;
    if (button == GLFW_MOUSE_BUTTON_RIGHT || button == GLFW_MOUSE_BUTTON_MIDDLE ||
        (button == GLFW_MOUSE_BUTTON_LEFT && (mods & GLFW_MOD_SHIFT)))
        in->panning = down;
    if (!down) in->orbiting = in->panning = false;
    // (the cursor stays as the motion events left it: asking GLFW for it here would give where
    // it is now, not where it was at this event, when a slow frame leaves events queued)
}
void onCursor(GLFWwindow* w, double x, double y) {
    auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
    if (in->orbiting) in->orbitX += x - in->x, in->orbitY += y - in->y;
    if (in->panning) in->panX += x - in->x, in->panY += y - in->y;
    if (in->orbiting || in->panning) in->changed = true;
    in->x = x, in->y = y;
}
void onScroll(GLFWwindow* w, double, double y) {
    auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
    in->scroll += y;
    in->changed = true;
}
void onKey(GLFWwindow* w, int key, int, int action, int) {
    if (action != GLFW_PRESS) return;
    auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
    in->keys.push_back(key);
}
void onResize(GLFWwindow* w, int, int) {
    static_cast<Input*>(glfwGetWindowUserPointer(w))->changed = true;
}

// The boundary of the mesh (faces whose back link is outside the mesh) as polygon edges, and the
// bricks' boxes, as world-space segments for the overlays.
std::vector<double> boundaryEdges(const format::TsfslFile& file) {
    std::vector<double> out;
    std::vector<std::uint32_t> vs;
    for (const format::Brick& b : file.bricks) {
        const format::BrickWalker walker(b);
        for (const std::uint32_t face : b.boundaryFaces) {
            if (format::linkOf(b.words[face]) != format::kLinkOutsideMesh) continue;
            walker.faceVertices(face, vs);
            for (std::size_t k = 0; k < vs.size(); ++k)
                for (const std::uint32_t v : {vs[k], vs[(k + 1) % vs.size()]})
                    for (std::size_t a = 0; a < 3; ++a)
                        out.push_back(b.origin[a] + double(b.positions[3 * std::size_t(v) + a]));
        }
    }
    return out;
}
std::vector<double> brickBoxes(const format::TsfslFile& file) {
    std::vector<double> out;
    for (const format::Brick& b : file.bricks)
        for (int a = 0; a < 3; ++a) // the 4 edges along axis a
            for (int k = 0; k < 4; ++k) {
                const int u = (a + 1) % 3, v = (a + 2) % 3;
                std::array<double, 3> p{};
                p[std::size_t(u)] = k & 1 ? b.hi[std::size_t(u)] : b.lo[std::size_t(u)];
                p[std::size_t(v)] = k & 2 ? b.hi[std::size_t(v)] : b.lo[std::size_t(v)];
                p[std::size_t(a)] = b.lo[std::size_t(a)];
                out.insert(out.end(), p.begin(), p.end());
                p[std::size_t(a)] = b.hi[std::size_t(a)];
                out.insert(out.end(), p.begin(), p.end());
            }
    return out;
}

// `text` in white on a dark band along the top of an RGB image, `scale` image pixels per font
// pixel.
void drawHud(std::vector<float>& rgb, int width, int height, const std::string& text, int scale) {
    const std::string s = render::BitmapFont::printable(text);
    const int band = std::min(height, (render::BitmapFont::kGlyphHeight + 4) * scale);
    for (int y = 0; y < band; ++y)
        for (int x = 0; x < width; ++x)
            for (int c = 0; c < 3; ++c) {
                float& p = rgb[3 * (std::size_t(y) * std::size_t(width) + std::size_t(x)) +
                               std::size_t(c)];
                p *= 0.35f;
            }
    for (std::size_t i = 0; i < s.size(); ++i)
        for (int gy = 0; gy < render::BitmapFont::kGlyphHeight; ++gy)
            for (int gx = 0; gx < render::BitmapFont::kGlyphWidth; ++gx) {
                if (!render::BitmapFont::ink(s[i], gx, gy)) continue;
                for (int sy = 0; sy < scale; ++sy)
                    for (int sx = 0; sx < scale; ++sx) {
                        const int x = (2 + int(i) * render::BitmapFont::kAdvance + gx) * scale + sx;
                        const int y = (2 + gy) * scale + sy;
                        if (x >= width || y >= height) continue;
                        float* p = &rgb[3 * (std::size_t(y) * std::size_t(width) + std::size_t(x))];
                        p[0] = p[1] = p[2] = 1.0f;
                    }
            }
}

// The cell field whose point-centred copy (pointFieldName) is field `pointField`, if any.
std::optional<std::size_t> cellFieldOf(const format::TsfslFile& file, std::size_t pointField) {
    for (std::size_t i = 0; i < file.fields.size(); ++i)
        if (file.fields[i].centring == format::Centring::Cell &&
            pointFieldName(file.fields[i].name) == file.fields[pointField].name)
            return i;
    return std::nullopt;
}

// A frame's values as what the window shows: colours as they are, thickness and cell counts as
// gray over their maximum.
std::vector<float> displayRgb(const viewer::GpuFrame& f) {
    if (f.channels == 3) return f.pixels;
    const float mx = f.pixels.empty() ? 0 : *std::max_element(f.pixels.begin(), f.pixels.end());
    std::vector<float> rgb(3 * f.pixels.size());
    for (std::size_t i = 0; i < f.pixels.size(); ++i)
        rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = mx > 0 ? f.pixels[i] / mx : 0.0f;
    return rgb;
}

} // namespace

ViewerWindow::ViewerWindow(viewer::GlContext& context, FrameRenderer renderer,
                           const format::TsfslFile& file, const RenderCommandLine& commandLine,
                           RenderArgs& args, const Vec3& meshLo, const Vec3& meshHi)
    : context_(context), renderer_(std::move(renderer)), file_(file), commandLine_(commandLine),
      args_(args), lo_(meshLo), hi_(meshHi) {}

int ViewerWindow::run(int quitAfter, bool quiet, const std::string& report) {
    auto* window = static_cast<GLFWwindow*>(context_.window());
    Input input;
    glfwSetWindowUserPointer(window, &input);
    glfwSetMouseButtonCallback(window, onMouseButton);
    glfwSetCursorPosCallback(window, onCursor);
    glfwSetScrollCallback(window, onScroll);
    glfwSetKeyCallback(window, onKey);
    glfwSetFramebufferSizeCallback(window, onResize);

    // The starting view, as the options give it.
    RenderSetup setup = commandLine_.setUp(file_, lo_, hi_);
    const Orbit home{setup.camera.eye, setup.camera.target, setup.camera.up,
                     args_.view.empty() ? 1.0 : args_.view[2]};
    Orbit orbit = home;
    const bool perspective = setup.camera.projection == render::Projection::Perspective;

    viewer::FrameDisplay display;
    const std::vector<double> edges = boundaryEdges(file_), boxes = brickBoxes(file_);
    const viewer::FrameDisplay::Lines wireframe(edges), brickLines(boxes);
    bool showWireframe = false, showBricks = false, showHud = true;
    const std::vector<std::string> colormaps = render::colormapNames();
    std::string note; // the last key's complaint, shown in the HUD

    std::optional<viewer::GpuFrame> shown;
    viewer::GpuView shownView;
    bool shownHigh = false;
    Clock::time_point lastChange = Clock::now();
    int highFrames = 0;
    int exitCode = kExitOk;

    // Applies a change of the options, or undoes it with a note when the file cannot take it.
    auto tryOptions = [&](auto change, const char* what) {
        const RenderArgs before = args_;
        change();
        try {
            (void)gpuOptions(commandLine_.setUp(file_, lo_, hi_).options);
            note.clear();
        } catch (const std::exception& e) {
            args_ = before;
            note = fmt::format("{}: {}", what, e.what());
        }
        input.changed = true;
    };

    while (!glfwWindowShouldClose(window)) {
        // ---- input ----------------------------------------------------------------------------
        for (const int key : input.keys) {
            switch (key) {
            case GLFW_KEY_Q:
            case GLFW_KEY_ESCAPE:
                glfwSetWindowShouldClose(window, GLFW_TRUE);
                break;
            case GLFW_KEY_F:
                if (!file_.fields.empty())
                    tryOptions(
                        [&] {
                            std::size_t i = 0;
                            for (; i < file_.fields.size(); ++i)
                                if (file_.fields[i].name == args_.fieldName) break;
                            args_.fieldName = file_.fields[(i + 1) % file_.fields.size()].name;
                            args_.sampling = "auto";
                            args_.window.clear();
                        },
                        "field");
                break;
            case GLFW_KEY_C:
                tryOptions(
                    [&] {
                        const auto at =
                            std::find(colormaps.begin(), colormaps.end(), args_.colormap);
                        args_.colormap = at == colormaps.end() || at + 1 == colormaps.end()
                                             ? colormaps.front()
                                             : *(at + 1);
                    },
                    "colour map");
                break;
            case GLFW_KEY_S:
                tryOptions(
                    [&] {
                        args_.sampling =
                            setup.options.sampling == render::Sampling::Cell ? "linear" : "cell";
                    },
                    "sampling");
                break;
            case GLFW_KEY_M:
                tryOptions(
                    [&] {
                        args_.mode = args_.mode == "color"       ? "thickness"
                                     : args_.mode == "thickness" ? "cells"
                                                                 : "color";
                    },
                    "mode");
                break;
            case GLFW_KEY_B:
                showBricks = !showBricks;
                break;
            case GLFW_KEY_W:
                showWireframe = !showWireframe;
                break;
            case GLFW_KEY_H:
                showHud = !showHud;
                break;
            case GLFW_KEY_R:
                orbit = home;
                input.changed = true;
                break;
            default:
                break;
            }
        }
        input.keys.clear();
        if (input.orbitX != 0 || input.orbitY != 0) { // a full turn per window width
            int ww = 1, wh = 1;
            glfwGetWindowSize(window, &ww, &wh);
            const double ax = -2 * std::numbers::pi * input.orbitX / ww;
            const double ay = -std::numbers::pi * input.orbitY / wh;
            const Vec3 right = normalized(cross(orbit.target - orbit.eye, orbit.up));
            Vec3 toEye = rotated(orbit.eye - orbit.target, orbit.up, ax);
            const Vec3 r = rotated(right, orbit.up, ax);
            toEye = rotated(toEye, r, ay);
            orbit.up = rotated(orbit.up, r, ay);
            orbit.eye = orbit.target + toEye;
            input.orbitX = input.orbitY = 0;
        }
        if ((input.panX != 0 || input.panY != 0) && shown) {
            // the point under the cursor (at the target's depth) stays under it
            const double s = perspective ? norm(orbit.eye - orbit.target) * shownView.pixelWidth
                                         : shownView.pixelWidth;
            int ww = 1, wh = 1;
            glfwGetWindowSize(window, &ww, &wh);
            const double k = double(shownView.width) / ww;
            const Vec3 right = normalized(cross(orbit.target - orbit.eye, orbit.up));
            const Vec3 move = right * (-input.panX * k * s) + orbit.up * (input.panY * k * s);
            orbit.eye = orbit.eye + move, orbit.target = orbit.target + move;
            input.panX = input.panY = 0;
        }
        if (input.scroll != 0) {
            const double f = std::pow(1.15, input.scroll);
            if (perspective)
                orbit.eye = orbit.target + (orbit.eye - orbit.target) * (1 / f);
            else
                orbit.zoom *= f;
            input.scroll = 0;
        }

        // ---- a frame: low quality while the view changes, then one of high quality --------------
        const bool moving = input.changed;
        const bool wantHigh =
            !moving && !shownHigh && Clock::now() - lastChange > std::chrono::milliseconds(300);
        if (moving || wantHigh || !shown) {
            int fw = 1, fh = 1;
            glfwGetFramebufferSize(window, &fw, &fh);
            const bool high = wantHigh;
            args_.eye = {orbit.eye.x, orbit.eye.y, orbit.eye.z};
            args_.target = {orbit.target.x, orbit.target.y, orbit.target.z};
            args_.up = {orbit.up.x, orbit.up.y, orbit.up.z};
            args_.view = {0, 0, orbit.zoom};
            args_.spec.width = high ? fw : std::max(1, fw / 2);
            args_.spec.height = high ? fh : std::max(1, fh / 2);
            try {
                setup = commandLine_.setUp(file_, lo_, hi_);
                viewer::GpuFrameOptions o = gpuOptions(setup.options);
                // LQ: cell sampling where the field allows it (the paper's interaction mode):
                // linear sampling of NAME_point becomes cell sampling of the cell field NAME
                if (!high && setup.options.mode == render::RenderMode::Color &&
                    o.sampling == viewer::GpuSampling::Linear)
                    if (const auto cell = cellFieldOf(file_, o.field)) {
                        o.field = *cell;
                        o.sampling = viewer::GpuSampling::Cell;
                    }
                shownView = gpuView(setup.camera);
                shown = renderer_(setup, o);
                shownHigh = high;
                exitCode = shown->stats.raysLost > 0 ? kExitRaysLost : kExitOk;
            } catch (const std::exception& e) {
                note = e.what();
            }
            if (moving) lastChange = Clock::now();
            input.changed = false;
            if (high && ++highFrames >= quitAfter && quitAfter > 0)
                glfwSetWindowShouldClose(window, GLFW_TRUE);
            else if (high && quitAfter > 0)
                shownHigh = false; // (scripted: frame after frame)
        }

        // ---- show it ----------------------------------------------------------------------------
        int fw = 1, fh = 1;
        glfwGetFramebufferSize(window, &fw, &fh);
        if (shown) {
            std::vector<float> rgb = displayRgb(*shown);
            if (showHud) {
                const render::RenderOptions& o = setup.options;
                const double s = shown->stats.seconds;
                const std::string mode =
                    o.mode == render::RenderMode::Color
                        ? fmt::format("color {} '{}' {}", render::samplingName(o.sampling),
                                      file_.fields[o.field].name, args_.colormap)
                        : std::string(render::modeName(o.mode));
                drawHud(rgb, shown->width, shown->height,
                        fmt::format("{} {}x{}  {:.0f} ms  {:.2f} M rays/s  {}  lost {}{}{}",
                                    shownHigh ? "HQ" : "LQ", shown->width, shown->height, s * 1e3,
                                    s > 0 ? shown->stats.raysCast / s / 1e6 : 0.0, mode,
                                    shown->stats.raysLost, note.empty() ? "" : "  ! ", note),
                        std::max(1, shown->width / 640));
            }
            display.showImage(fw, fh, shown->width, shown->height, rgb);
            if (showBricks) display.drawLines(brickLines, shownView, {1.0f, 0.6f, 0.1f});
            if (showWireframe) display.drawLines(wireframe, shownView, {0.8f, 0.8f, 0.8f});
        }
        glfwSwapBuffers(window);
        if (input.changed || !shownHigh)
            glfwPollEvents();
        else
            glfwWaitEventsTimeout(0.5);
    }
    if (!quiet)
        fmt::print(stderr, "tsfsl-view: {} high-quality frames; the last {:.3f} s, {} rays lost\n",
                   highFrames, shown ? shown->stats.seconds : 0.0,
                   shown ? shown->stats.raysLost : 0);
    if (!report.empty()) {
        nlohmann::json j;
        j["camera"] = cameraJson(setup.camera);
        j["options"] = optionsJson(setup.options, 0, 1);
        j["field"] = setup.field;
        j["colormap"] = args_.colormap;
        j["overlays"] = {{"bricks", showBricks}, {"wireframe", showWireframe}, {"hud", showHud}};
        j["frames"] = {{"high_quality", highFrames}, {"last_high_quality", shownHigh}};
        if (shown)
            j["rays"] = {{"cast", shown->stats.raysCast},
                         {"entered", shown->stats.raysEntered},
                         {"lost", shown->stats.raysLost}};
        j["note"] = note;
        try {
            render::AtomicFileSet out;
            const std::string text = j.dump(2) + "\n";
            out.add(report, std::vector<unsigned char>(text.begin(), text.end()));
            out.write();
        } catch (const std::exception& e) {
            fmt::print(stderr, "tsfsl-view: {}\n", e.what());
            return kExitWriteFailed;
        }
    }
    return exitCode;
}

} // namespace tsfsl::tools
