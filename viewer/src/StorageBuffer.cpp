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

std::vector<std::uint32_t> StorageBuffer::read() const {
    std::vector<std::uint32_t> words(size_);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, id_);
    if (size_)
        glGetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, static_cast<GLsizeiptr>(size_ * 4),
                           words.data());
    checkGl("glGetBufferSubData");
    return words;
}

} // namespace tsfsl::viewer
