#include "tsfsl/viewer/StorageBuffer.hpp"

#include "GlCheck.hpp"

#include <algorithm>
#include <epoxy/gl.h>
#include <utility>

namespace tsfsl::viewer {
namespace {

// GL 4.3 calls only (no 4.5 direct state access): the context promises no more.
std::uint32_t createBuffer(const std::uint32_t* words, std::size_t n) {
    GLuint id = 0;
    glGenBuffers(1, &id);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, id);
    // at least one word: a binding of size 0 is an error
    const std::uint32_t zero = 0;
    glBufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(std::max<std::size_t>(n, 1) * 4),
                 n ? words : &zero, GL_STATIC_DRAW);
    checkGl("glBufferData");
    return id;
}

} // namespace

StorageBuffer::StorageBuffer(std::span<const std::uint32_t> words)
    : id_(createBuffer(words.data(), words.size())), size_(words.size()) {}

StorageBuffer::StorageBuffer(std::size_t n) : size_(n) {
    const std::vector<std::uint32_t> zeros(n);
    id_ = createBuffer(zeros.data(), n);
}

StorageBuffer::~StorageBuffer() {
    if (id_) glDeleteBuffers(1, &id_);
}
StorageBuffer::StorageBuffer(StorageBuffer&& other) noexcept
    : id_(std::exchange(other.id_, 0)), size_(std::exchange(other.size_, 0)) {}
StorageBuffer& StorageBuffer::operator=(StorageBuffer&& other) noexcept {
    std::swap(id_, other.id_);
    std::swap(size_, other.size_);
    return *this;
}

void StorageBuffer::bind(std::uint32_t binding) const {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, binding, id_);
}

void StorageBuffer::bindRange(std::uint32_t binding, std::size_t first, std::size_t n) const {
    glBindBufferRange(GL_SHADER_STORAGE_BUFFER, binding, id_, static_cast<GLintptr>(first * 4),
                      static_cast<GLsizeiptr>(std::max<std::size_t>(n, 1) * 4));
    checkGl("glBindBufferRange");
}

void StorageBuffer::write(std::size_t first, std::span<const std::uint32_t> words) const {
    if (words.empty()) return;
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, id_);
    glBufferSubData(GL_SHADER_STORAGE_BUFFER, static_cast<GLintptr>(first * 4),
                    static_cast<GLsizeiptr>(words.size() * 4), words.data());
    checkGl("glBufferSubData");
}

std::vector<std::uint32_t> StorageBuffer::read() const {
    return read(0, size_);
}

std::vector<std::uint32_t> StorageBuffer::read(std::size_t first, std::size_t n) const {
    std::vector<std::uint32_t> words(n);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, id_);
    if (n)
        glGetBufferSubData(GL_SHADER_STORAGE_BUFFER, static_cast<GLintptr>(first * 4),
                           static_cast<GLsizeiptr>(n * 4), words.data());
    checkGl("glGetBufferSubData");
    return words;
}

std::size_t StorageBuffer::offsetAlignmentWords() {
    GLint bytes = 0;
    glGetIntegerv(GL_SHADER_STORAGE_BUFFER_OFFSET_ALIGNMENT, &bytes);
    return std::max<std::size_t>(4, (static_cast<std::size_t>(std::max(bytes, 1)) + 3) / 4);
}

std::size_t StorageBuffer::maxBindingWords() {
    GLint64 bytes = 0;
    glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &bytes);
    return static_cast<std::size_t>(std::max<GLint64>(bytes, 4)) / 4;
}

} // namespace tsfsl::viewer
