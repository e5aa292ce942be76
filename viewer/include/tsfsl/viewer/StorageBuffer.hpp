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
    // Binds words [first, first + n) (first a multiple of offsetAlignmentWords()).
    void bindRange(std::uint32_t binding, std::size_t first, std::size_t n) const;
    // Overwrites words [first, first + words.size()).
    void write(std::size_t first, std::span<const std::uint32_t> words) const;
    // The words, read back (after ShaderProgram::dispatch's barrier); `n` words from `first`.
    [[nodiscard]] std::vector<std::uint32_t> read() const;
    [[nodiscard]] std::vector<std::uint32_t> read(std::size_t first, std::size_t n) const;

    // GL_SHADER_STORAGE_BUFFER_OFFSET_ALIGNMENT in words (at least 4: 16 bytes, for dvec and
    // double arrays), and GL_MAX_SHADER_STORAGE_BLOCK_SIZE in words: what one binding may hold.
    [[nodiscard]] static std::size_t offsetAlignmentWords();
    [[nodiscard]] static std::size_t maxBindingWords();
    [[nodiscard]] std::size_t size() const { return size_; }

private:
    std::uint32_t id_ = 0;
    std::size_t size_ = 0;
};

} // namespace tsfsl::viewer
