// The OpenGL context the viewer and its tests draw and compute in: a GLFW window with an OpenGL
// 4.3 core context (4.3: compute shaders and shader storage buffers, which the decoders and the
// ray caster need), current on the calling thread. Hidden for headless use (tests, under
// xvfb-run -a), visible for the viewer. GL entry points are loaded by libepoxy on first use.
//
// Throws GlError with one line saying what is missing: no display, GLFW failing to start, no 4.3
// core context (with the version that the driver does offer). RAII: the window, and GLFW while
// a context lives, end with it. Non-copyable, non-movable: the context is current on this thread.
#pragma once

#include <string>

namespace tsfsl::viewer {

struct GlContextOptions {
    bool visible = false;
    int width = 64;
    int height = 64;
    const char* title = "tsfsl";
};

class GlContext {
public:
    explicit GlContext(const GlContextOptions& options = {});
    ~GlContext();
    GlContext(const GlContext&) = delete;
    GlContext& operator=(const GlContext&) = delete;

    // GL_VERSION, GL_RENDERER of the context, e.g. "4.5 (Core Profile) Mesa 22.3.6", "llvmpipe
    // (LLVM 15.0.6, 256 bits)".
    [[nodiscard]] const std::string& version() const { return version_; }
    [[nodiscard]] const std::string& renderer() const { return renderer_; }
    // The GLFWwindow (as void*: GLFW stays private to the library).
    [[nodiscard]] void* window() const { return window_; }

private:
    void* window_ = nullptr;
    std::string version_;
    std::string renderer_;
};

} // namespace tsfsl::viewer
