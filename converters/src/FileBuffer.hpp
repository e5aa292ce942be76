// FileBuffer: the whole content of one input file in memory, read in one go.
//
// Plain files are read into anonymous memory, not mapped: a mapped file that another process
// truncates while it is parsed ends this process with SIGBUS, where a read gives an error naming
// the file (issue 18; the copy's cost is in docs/reliability.md). `NAME.gz` is read, then
// stream-inflated with zlib into a
// heap buffer that grows as needed, bounded by the machine's physical memory so a corrupt or
// hostile archive fails with an ImportError instead of exhausting memory. isFile, isDir and
// fileOrGz probe for such files without throwing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string_view>

namespace tsfsl::detail {

class FileBuffer {
public:
    FileBuffer() = default;
    FileBuffer(const FileBuffer&) = delete;
    FileBuffer& operator=(const FileBuffer&) = delete;
    FileBuffer(FileBuffer&& o) noexcept;
    FileBuffer& operator=(FileBuffer&& o) noexcept;
    ~FileBuffer();

    // Reads `path` if it exists (inflating it when its name ends in `.gz`), else `path.gz`, else
    // returns nullopt. `maxBytes` limits how much
    // is read (for sniffing a header); the default reads everything. Throws ImportError when the
    // file exists but cannot be read or decompressed.
    static std::optional<FileBuffer> open(const std::filesystem::path& path,
                                          std::size_t maxBytes = kAll);
    // Like open(), but a missing file is an ImportError naming `path`.
    static FileBuffer require(const std::filesystem::path& path);

    // The file actually read (`path` or `path.gz`).
    [[nodiscard]] const std::filesystem::path& path() const { return path_; }
    [[nodiscard]] bool compressed() const { return compressed_; }
    [[nodiscard]] const char* data() const { return data_; }
    [[nodiscard]] std::size_t size() const { return size_; }
    [[nodiscard]] std::string_view view() const { return {data_, size_}; }
    // True when `maxBytes` cut the content short.
    [[nodiscard]] bool truncated() const { return truncated_; }

    // Tells the kernel the bytes before `offset` will not be read again, so their pages can leave
    // this process's resident set while the rest is parsed (plain files only; no-op otherwise).
    void release(std::size_t offset);
    // The line (from 1) of byte `offset`, counting the lines of released bytes as they went
    // (released pages read as zeros).
    [[nodiscard]] std::int64_t lineAt(std::size_t offset) const;

    static constexpr std::size_t kAll = static_cast<std::size_t>(-1);

private:
    void reset() noexcept;

    std::filesystem::path path_;
    const char* data_ = nullptr;
    std::size_t size_ = 0;
    void* pages_ = nullptr; // the anonymous pages holding a plain file (or an archive)
    std::size_t pagesLen_ = 0;
    char* heap_ = nullptr;           // malloc'd buffer, when read or inflated
    std::size_t released_ = 0;       // bytes already handed back by release()
    std::int64_t releasedLines_ = 0; // the newlines among them
    bool compressed_ = false;
    bool truncated_ = false;
};

// The machine's physical memory in bytes: more than that cannot be held at once, so a file that
// claims more (a gzip stream, a count in a header) is refused before it drives the process into
// swap or the OOM killer.
std::size_t physicalMemoryBytes();

// Whether `p` is a regular file, or a directory; false on any error (a missing path, say), so
// that probing for the files of a case never throws.
bool isFile(const std::filesystem::path& p);
bool isDir(const std::filesystem::path& p);
// Whether `p` or `p.gz` is a regular file: the names FileBuffer::open(p) tries.
bool fileOrGz(const std::filesystem::path& p);

} // namespace tsfsl::detail
