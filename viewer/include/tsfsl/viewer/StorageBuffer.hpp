// A shader storage buffer of 32-bit words: the bricks' TSFSL arrays for the decoders
// (FaceRecord.glsl reads them at binding kWordsBinding, all bricks back to back), and a kernel's
// inputs and outputs. Needs a current GlContext. Move-only (it owns the GL name).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace tsfsl::viewer {

class StorageBuffer {
public:
    // A buffer holding these words (at least one word: GL has no empty buffer storage).
    explicit StorageBuffer(std::span<const std::uint32_t> words);
    // A buffer of n zero words (an output).
    explicit StorageBuffer(std::size_t n);

    ~StorageBuffer();
    StorageBuffer(StorageBuffer&& other) noexcept;
    StorageBuffer& operator=(StorageBuffer&& other) noexcept;
    StorageBuffer(const StorageBuffer&) = delete;
    StorageBuffer& operator=(const StorageBuffer&) = delete;

    // Binds the buffer to the GL_SHADER_STORAGE_BUFFER index `binding`.
    void bind(std::uint32_t binding) const;
    // The words, read back (after ShaderProgram::dispatch's barrier).
    [[nodiscard]] std::vector<std::uint32_t> read() const;
    [[nodiscard]] std::size_t size() const { return size_; }

private:
    std::uint32_t id_ = 0;
    std::size_t size_ = 0;
};

} // namespace tsfsl::viewer
