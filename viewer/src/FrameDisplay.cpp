#include "tsfsl/viewer/FrameDisplay.hpp"

#include "GlCheck.hpp"
#include "tsfsl/viewer/ShaderProgram.hpp"
#include "tsfsl/viewer/Shaders.hpp"

#include <epoxy/gl.h>
#include <utility>

namespace tsfsl::viewer {

namespace {

// A program of Display.glsl's two stages named by their #defines; the GL name, released from the
// ShaderProgram (FrameDisplay owns it).
std::uint32_t displayProgram(const char* name, const char* vertexDefine,
                             const char* fragmentDefine) {
    const ShaderSource vs[] = {{"define", vertexDefine}, shaders::kDisplay};
    const ShaderSource fs[] = {{"define", fragmentDefine}, shaders::kDisplay};
    ShaderProgram p(name, {{ShaderStage::Vertex, vs}, {ShaderStage::Fragment, fs}});
    return p.release();
}

} // namespace

FrameDisplay::FrameDisplay() {
    imageProgram_ = displayProgram("display image", "#define STAGE_IMAGE_VERTEX\n",
                                   "#define STAGE_IMAGE_FRAGMENT\n");
    lineProgram_ = displayProgram("display lines", "#define STAGE_LINES_VERTEX\n",
                                  "#define STAGE_LINES_FRAGMENT\n");
    glGenTextures(1, &texture_);
    glBindTexture(GL_TEXTURE_2D, texture_);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glGenVertexArrays(1, &vao_);
    checkGl("creating the display");
}

FrameDisplay::~FrameDisplay() {
    glDeleteProgram(imageProgram_);
    glDeleteProgram(lineProgram_);
    glDeleteTextures(1, &texture_);
    glDeleteVertexArrays(1, &vao_);
}

void FrameDisplay::showImage(int windowWidth, int windowHeight, int width, int height,
                             std::span<const float> rgb) {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, windowWidth, windowHeight);
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glBindTexture(GL_TEXTURE_2D, texture_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB32F, width, height, 0, GL_RGB, GL_FLOAT, rgb.data());
    glUseProgram(imageProgram_);
    glActiveTexture(GL_TEXTURE0);
    glUniform1i(glGetUniformLocation(imageProgram_, "uImage"), 0);
    glBindVertexArray(vao_);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    checkGl("showing the frame");
}

FrameDisplay::Lines::Lines(std::span<const double> segments) : count_(segments.size() / 6) {
    glGenVertexArrays(1, &vao_);
    glGenBuffers(1, &buffer_);
    glBindVertexArray(vao_);
    glBindBuffer(GL_ARRAY_BUFFER, buffer_);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(segments.size_bytes()), segments.data(),
                 GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribLPointer(0, 3, GL_DOUBLE, 0, nullptr);
    glBindVertexArray(0);
    checkGl("uploading overlay lines");
}

FrameDisplay::Lines::~Lines() {
    glDeleteBuffers(1, &buffer_);
    glDeleteVertexArrays(1, &vao_);
}

void FrameDisplay::drawLines(const Lines& lines, const GpuView& v, std::array<float, 3> colour) {
    if (lines.count_ == 0) return;
    const GLuint p = lineProgram_;
    glUseProgram(p);
    glUniform1i(glGetUniformLocation(p, "uPerspective"), v.perspective ? 1 : 0);
    glUniform3d(glGetUniformLocation(p, "uEye"), v.eye[0], v.eye[1], v.eye[2]);
    glUniform3d(glGetUniformLocation(p, "uRight"), v.right[0], v.right[1], v.right[2]);
    glUniform3d(glGetUniformLocation(p, "uUp"), v.up[0], v.up[1], v.up[2]);
    glUniform3d(glGetUniformLocation(p, "uDirection"), v.direction[0], v.direction[1],
                v.direction[2]);
    glUniform1d(glGetUniformLocation(p, "uPixelWidth"), v.pixelWidth);
    glUniform1d(glGetUniformLocation(p, "uPixelHeight"), v.pixelHeight);
    glUniform2f(glGetUniformLocation(p, "uSize"), float(v.width), float(v.height));
    glUniform3f(glGetUniformLocation(p, "uColour"), colour[0], colour[1], colour[2]);
    glBindVertexArray(lines.vao_);
    glDrawArrays(GL_LINES, 0, GLsizei(2 * lines.count_));
    glBindVertexArray(0);
    checkGl("drawing overlay lines");
}

} // namespace tsfsl::viewer
