#include "tsfsl/viewer/GlContext.hpp"

#include "tsfsl/viewer/GlError.hpp"

// GLFW must not include GL/gl.h: libepoxy's header declares GL (and refuses to follow gl.h)
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <cstdlib>
#include <epoxy/gl.h>
#include <string>

namespace tsfsl::viewer {
namespace {

// GLFW reports its errors through a callback; the last one goes into the GlError's line.
std::string& lastGlfwError() {
    static std::string message;
    return message;
}
void recordGlfwError(int, const char* description) {
    lastGlfwError() = description ? description : "unknown GLFW error";
}

// GLFW is process-global: initialised by the first context, terminated after the last.
int& glfwUsers() {
    static int users = 0;
    return users;
}
void releaseGlfw() {
    if (--glfwUsers() == 0) glfwTerminate();
}

bool hasDisplay() {
    const char* display = std::getenv("DISPLAY");
    return display != nullptr && *display != '\0';
}

std::string glString(GLenum name) {
    const auto* s = reinterpret_cast<const char*>(glGetString(name));
    return s ? s : "?";
}

// What the driver offers when 4.3 core is refused: a context with GLFW's default hints (the
// newest compatibility or legacy context the driver has), for the error's "got ...".
std::string offeredVersion() {
    glfwDefaultWindowHints();
    glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
    GLFWwindow* probe = glfwCreateWindow(16, 16, "tsfsl probe", nullptr, nullptr);
    if (!probe) return "no OpenGL context at all: " + lastGlfwError();
    glfwMakeContextCurrent(probe);
    std::string got = "got " + glString(GL_VERSION) + ", " + glString(GL_RENDERER);
    glfwMakeContextCurrent(nullptr);
    glfwDestroyWindow(probe);
    return got;
}

} // namespace

GlContext::GlContext(const GlContextOptions& options) {
    glfwSetErrorCallback(recordGlfwError);
    if (glfwUsers() == 0 && !glfwInit()) {
        if (!hasDisplay()) throw GlError("no display: set DISPLAY or run under xvfb-run -a");
        throw GlError("GLFW could not start: " + lastGlfwError());
    }
    ++glfwUsers();
    try {
        glfwDefaultWindowHints();
        glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
        glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
        glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
        glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
        glfwWindowHint(GLFW_VISIBLE, options.visible ? GLFW_TRUE : GLFW_FALSE);
        auto* window =
            glfwCreateWindow(options.width, options.height, options.title, nullptr, nullptr);
        if (!window) throw GlError("OpenGL 4.3 core is not available (" + offeredVersion() + ")");
        window_ = window;
        glfwMakeContextCurrent(window);
        version_ = glString(GL_VERSION);
        renderer_ = glString(GL_RENDERER);
        // GLFW's hints are a minimum a driver may meet loosely; epoxy reads the version back
        if (epoxy_gl_version() < 43)
            throw GlError("OpenGL 4.3 core is not available (got " + version_ + ", " + renderer_ +
                          ")");
    } catch (...) {
        if (window_) glfwDestroyWindow(static_cast<GLFWwindow*>(window_));
        releaseGlfw();
        throw;
    }
}

GlContext::~GlContext() {
    glfwMakeContextCurrent(nullptr);
    glfwDestroyWindow(static_cast<GLFWwindow*>(window_));
    releaseGlfw();
}

} // namespace tsfsl::viewer
