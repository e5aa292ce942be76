// FileBuffer: the whole content of one input file in memory, read in one go.
//
// Plain files are memory-mapped read-only (no copy); `NAME.gz` is stream-inflated with zlib into a
// heap buffer that grows as needed, bounded by the machine's physical memory so a corrupt or
// hostile archive fails with an ImportError instead of exhausting memory. isFile, isDir and
// fileOrGz probe for such files without throwing.
//
// A mapped file that another process truncates while it is parsed would end this process with
// SIGBUS on the first page past the new end. For the mappings of live FileBuffers a SIGBUS
// handler maps zeros there instead and notes the file, and readWhole() turns that into an
// ImportError naming it once the reader returns or fails (every parser is bounds-checked and
// fuzzed on arbitrary bytes, so parsing zeros is safe). Reading the file into memory instead
// was measured to cost a 1 GB case +1.1 s and +420 MB (docs/reliability.md).
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string_view>
#include <type_traits>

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
    // this process's resident set while the rest is parsed (mapped files only; no-op otherwise).
    void release(std::size_t offset);

    static constexpr std::size_t kAll = static_cast<std::size_t>(-1);

private:
    void reset() noexcept;

    std::filesystem::path path_;
    const char* data_ = nullptr;
    std::size_t size_ = 0;
    void* mapped_ = nullptr; // mmap base, when mapped
    std::size_t mappedLen_ = 0;
    char* heap_ = nullptr;     // malloc'd buffer, when read or inflated
    std::size_t released_ = 0; // bytes already handed back by release()
    bool compressed_ = false;
    bool truncated_ = false;
    int slot_ = -1; // its entry in the SIGBUS handler's table of mappings, when mapped
};

// Runs `read` (a reader over FileBuffers, on this thread) and returns what it returns; but when a
// file it had mapped was truncated meanwhile, throws an ImportError naming that file instead of
// whatever `read` returned or threw.
template <class Read> auto readWhole(Read&& read) -> decltype(read());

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

// The file this thread's last truncated mapping belonged to (cleared); set when a FileBuffer whose
// mapping the SIGBUS handler patched is destroyed.
std::optional<std::filesystem::path> takeTruncatedFile();
[[noreturn]] void throwTruncated(const std::filesystem::path& file);

template <class Read> auto readWhole(Read&& read) -> decltype(read()) {
    (void)takeTruncatedFile(); // (a stale note of an earlier read)
    try {
        if constexpr (std::is_void_v<decltype(read())>) {
            read();
            if (auto f = takeTruncatedFile()) throwTruncated(*f);
        } else {
            auto result = read();
            if (auto f = takeTruncatedFile()) throwTruncated(*f);
            return result;
        }
    } catch (const std::exception&) {
        if (auto f = takeTruncatedFile()) throwTruncated(*f);
        throw;
    }
}

} // namespace tsfsl::detail
