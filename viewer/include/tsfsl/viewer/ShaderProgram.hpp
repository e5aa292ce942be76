// A linked GL program: compute now (the decode kernel, later the ray caster's passes), vertex and
// fragment later (the viewer's full-screen pass). Each stage is compiled from parts, e.g.
// FaceRecordConstants.glsl + FaceRecord.glsl + a kernel (Shaders.hpp), after a "#version 430
// core" line this class adds; a compile error's log names the part and the line in it
// ("FaceRecord.glsl:42: ..."). Needs a current GlContext. Move-only (it owns the GL name).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <utility>

namespace tsfsl::viewer {

// One part of a stage's source: a name for messages (the file it came from) and its text.
struct ShaderSource {
    std::string_view name;
    std::string_view text;
};

enum class ShaderStage { Vertex, Fragment, Compute };

struct ShaderStageSources {
    ShaderStage stage;
    std::span<const ShaderSource> parts;
};

class ShaderProgram {
public:
    // Compiles and links; throws GlError naming `name` and the stage, with the driver's log (each
    // message prefixed with "PART:LINE: ").
    ShaderProgram(std::string_view name, std::initializer_list<ShaderStageSources> stages);
    static ShaderProgram compute(std::string_view name, std::span<const ShaderSource> parts);

    ~ShaderProgram();
    ShaderProgram(ShaderProgram&& other) noexcept;
    ShaderProgram& operator=(ShaderProgram&& other) noexcept;
    ShaderProgram(const ShaderProgram&) = delete;
    ShaderProgram& operator=(const ShaderProgram&) = delete;

    void use() const;
    // Runs a compute program over groups x groupsY x 1 work groups and waits until its buffer
    // writes are visible to buffer reads (glMemoryBarrier); throws GlError if GL reports an error.
    void dispatch(std::uint32_t groups, std::uint32_t groupsY = 1) const;
    // The location of a uniform (-1 where the program does not use it: setting it does nothing).
    [[nodiscard]] int uniform(const char* name) const;
    [[nodiscard]] std::uint32_t id() const { return id_; }
    // Gives up the GL name (the caller deletes it) and leaves this program empty.
    [[nodiscard]] std::uint32_t release() { return std::exchange(id_, 0); }
    [[nodiscard]] const std::string& name() const { return name_; }

private:
    std::string name_;
    std::uint32_t id_ = 0;
};

} // namespace tsfsl::viewer
