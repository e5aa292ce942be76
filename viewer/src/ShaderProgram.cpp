#include "tsfsl/viewer/ShaderProgram.hpp"

#include "GlCheck.hpp"
#include "tsfsl/viewer/GlError.hpp"

#include <algorithm>
#include <epoxy/gl.h>
#include <utility>
#include <vector>

namespace tsfsl::viewer {
namespace {

const char* stageName(ShaderStage stage) {
    switch (stage) {
    case ShaderStage::Vertex:
        return "vertex";
    case ShaderStage::Fragment:
        return "fragment";
    case ShaderStage::Compute:
        return "compute";
    }
    return "?";
}
GLenum stageEnum(ShaderStage stage) {
    switch (stage) {
    case ShaderStage::Vertex:
        return GL_VERTEX_SHADER;
    case ShaderStage::Fragment:
        return GL_FRAGMENT_SHADER;
    case ShaderStage::Compute:
        return GL_COMPUTE_SHADER;
    }
    return GL_NONE;
}

// Where each part starts in the stage's source (1-based lines; line 1 is the #version line).
// Each part is followed by a newline if it lacks one, so that parts never share a line.
struct PartLines {
    std::string_view name;
    std::size_t first = 0, count = 0;
};

// The driver's log with each message that starts with a location ("0:LINE(COL): ..." from Mesa,
// "0(LINE) : ..." from NVIDIA's driver; LINE counts through the whole source) prefixed with the
// part and its own line: "FaceRecord.glsl:42: 0:57(3): error: ...". (`#line 1 N` would say the
// same in GLSL's own words, but Mesa drops the source number N from its messages.)
std::string annotate(const std::string& log, const std::vector<PartLines>& parts) {
    std::string out;
    std::size_t begin = 0;
    while (begin < log.size()) {
        std::size_t end = log.find('\n', begin);
        if (end == std::string::npos) end = log.size();
        const std::string line = log.substr(begin, end - begin);
        std::size_t i = 0;
        while (i < line.size() && line[i] >= '0' && line[i] <= '9')
            ++i;
        if (i > 0 && i < line.size() && (line[i] == ':' || line[i] == '(')) {
            std::size_t number = 0, j = i + 1;
            for (; j < line.size() && line[j] >= '0' && line[j] <= '9'; ++j)
                number = number * 10 + static_cast<std::size_t>(line[j] - '0');
            for (const PartLines& p : parts)
                if (j > i + 1 && number >= p.first && number < p.first + p.count)
                    out += std::string(p.name) + ":" + std::to_string(number - p.first + 1) + ": ";
        }
        out += line + "\n";
        begin = end + 1;
    }
    if (!out.empty()) out.pop_back();
    return out;
}

std::string infoLog(GLuint object, bool program) {
    GLint length = 0;
    program ? glGetProgramiv(object, GL_INFO_LOG_LENGTH, &length)
            : glGetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
    std::string log(static_cast<std::size_t>(length > 0 ? length : 0), '\0');
    if (length > 0) {
        program ? glGetProgramInfoLog(object, length, nullptr, log.data())
                : glGetShaderInfoLog(object, length, nullptr, log.data());
    }
    while (!log.empty() && (log.back() == '\0' || log.back() == '\n'))
        log.pop_back();
    return log;
}

// Compiles one stage: "#version 430 core", then the parts, each ending in a newline.
GLuint compileStage(const std::string& program, const ShaderStageSources& stage) {
    std::vector<std::string_view> texts{"#version 430 core\n"};
    std::vector<PartLines> lines;
    std::size_t line = 2;
    for (const ShaderSource& part : stage.parts) {
        texts.push_back(part.text);
        std::size_t count =
            static_cast<std::size_t>(std::count(part.text.begin(), part.text.end(), '\n'));
        if (part.text.empty() || part.text.back() != '\n') {
            texts.emplace_back("\n");
            ++count;
        }
        lines.push_back({part.name, line, count});
        line += count;
    }
    std::vector<const GLchar*> strings;
    std::vector<GLint> lengths;
    for (std::string_view t : texts) {
        strings.push_back(t.data());
        lengths.push_back(static_cast<GLint>(t.size()));
    }
    const GLuint shader = glCreateShader(stageEnum(stage.stage));
    glShaderSource(shader, static_cast<GLsizei>(strings.size()), strings.data(), lengths.data());
    glCompileShader(shader);
    GLint ok = GL_FALSE;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        const std::string log = annotate(infoLog(shader, false), lines);
        glDeleteShader(shader);
        throw GlError("shader program " + program + ": the " + stageName(stage.stage) +
                      " shader does not compile:\n" + log);
    }
    return shader;
}

} // namespace

ShaderProgram::ShaderProgram(std::string_view name,
                             std::initializer_list<ShaderStageSources> stages)
    : name_(name) {
    std::vector<GLuint> shaders;
    try {
        for (const ShaderStageSources& stage : stages)
            shaders.push_back(compileStage(name_, stage));
    } catch (...) {
        for (GLuint s : shaders)
            glDeleteShader(s);
        throw;
    }
    id_ = glCreateProgram();
    for (GLuint s : shaders)
        glAttachShader(id_, s);
    glLinkProgram(id_);
    for (GLuint s : shaders) {
        glDetachShader(id_, s);
        glDeleteShader(s);
    }
    GLint ok = GL_FALSE;
    glGetProgramiv(id_, GL_LINK_STATUS, &ok);
    if (!ok) {
        const std::string log = infoLog(id_, true);
        glDeleteProgram(id_);
        throw GlError("shader program " + name_ + " does not link:\n" + log);
    }
}

ShaderProgram ShaderProgram::compute(std::string_view name, std::span<const ShaderSource> parts) {
    return ShaderProgram(name, {ShaderStageSources{ShaderStage::Compute, parts}});
}

ShaderProgram::~ShaderProgram() {
    if (id_) glDeleteProgram(id_);
}
ShaderProgram::ShaderProgram(ShaderProgram&& other) noexcept
    : name_(std::move(other.name_)), id_(std::exchange(other.id_, 0)) {}
ShaderProgram& ShaderProgram::operator=(ShaderProgram&& other) noexcept {
    std::swap(name_, other.name_);
    std::swap(id_, other.id_);
    return *this;
}

void ShaderProgram::use() const {
    glUseProgram(id_);
}

int ShaderProgram::uniform(const char* name) const {
    return glGetUniformLocation(id_, name);
}

void ShaderProgram::dispatch(std::uint32_t groups, std::uint32_t groupsY) const {
    glUseProgram(id_);
    glDispatchCompute(groups, groupsY, 1);
    // the host reads the results with glGetBufferSubData (GL_BUFFER_UPDATE_BARRIER_BIT); a later
    // pass may read them as storage buffers
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
    checkGl(("dispatching " + name_).c_str());
}

} // namespace tsfsl::viewer
