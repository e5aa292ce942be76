#include "FileBuffer.hpp"

#include "tsfsl/converters/ImportError.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <new>
#include <string>
#include <sys/mman.h>
#include <sys/stat.h>
#include <system_error>
#include <unistd.h>
#include <utility>
#include <zlib.h>

namespace tsfsl::detail {

namespace {

std::string errnoText(int err) {
    return std::strerror(err);
}

// Closes a file descriptor on every exit path.
struct Fd {
    int fd = -1;
    ~Fd() {
        if (fd >= 0) ::close(fd);
    }
};

std::size_t pageSize() {
    static const auto size = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
    return size;
}

std::string gib(std::size_t bytes) {
    return std::to_string((bytes + (std::size_t{1} << 29)) >> 30) + " GiB";
}

// Reads [0, len) of `fd` into `dst`. A file that shrinks meanwhile is an error naming it.
void readInto(int fd, char* dst, std::size_t len, const std::filesystem::path& path) {
    std::size_t got = 0;
    while (got < len) {
        const ssize_t n = ::pread(fd, dst + got, std::min<std::size_t>(len - got, 1 << 30),
                                  static_cast<off_t>(got));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0)
            throw ImportError::atByte(path, static_cast<std::int64_t>(got),
                                      n == 0 ? "the file shrank while being read (it had " +
                                                   std::to_string(len) + " bytes)"
                                             : "read failed: " + errnoText(errno));
        got += static_cast<std::size_t>(n);
    }
}

// Reads [0, len) of `fd` into a fresh malloc'd buffer (header sniffing).
char* readAll(int fd, std::size_t len, const std::filesystem::path& path) {
    char* buf = static_cast<char*>(std::malloc(std::max<std::size_t>(len, 1)));
    if (!buf) throw ImportError::inFile(path, "cannot allocate " + std::to_string(len) + " bytes");
    try {
        readInto(fd, buf, len, path);
    } catch (...) {
        std::free(buf);
        throw;
    }
    return buf;
}

// Reads [0, len) of `fd` into fresh anonymous memory in huge pages where possible (the whole
// file: faulting it in 4 KiB pages costs more than the copy). Not a mapping of the file: one
// that another process truncates while it is parsed ends this process with SIGBUS.
void* readAnonymous(int fd, std::size_t len, const std::filesystem::path& path) {
    void* p = ::mmap(nullptr, len, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED)
        throw ImportError::inFile(path, "cannot allocate " + std::to_string(len) + " bytes");
    ::madvise(p, len, MADV_HUGEPAGE);
    ::posix_fadvise(fd, 0, static_cast<off_t>(len), POSIX_FADV_SEQUENTIAL);
    try {
        readInto(fd, static_cast<char*>(p), len, path);
    } catch (...) {
        ::munmap(p, len);
        throw;
    }
    return p;
}

} // namespace

std::size_t physicalMemoryBytes() {
    const long pages = ::sysconf(_SC_PHYS_PAGES);
    if (pages <= 0) return std::size_t{64} << 30;
    return static_cast<std::size_t>(pages) * pageSize();
}

FileBuffer::FileBuffer(FileBuffer&& o) noexcept
    : path_(std::move(o.path_)), data_(o.data_), size_(o.size_), pages_(o.pages_),
      pagesLen_(o.pagesLen_), heap_(o.heap_), released_(o.released_),
      releasedLines_(o.releasedLines_), compressed_(o.compressed_), truncated_(o.truncated_) {
    o.data_ = nullptr, o.size_ = 0, o.pages_ = nullptr, o.pagesLen_ = 0, o.heap_ = nullptr;
}

FileBuffer& FileBuffer::operator=(FileBuffer&& o) noexcept {
    if (this != &o) {
        reset();
        path_ = std::move(o.path_);
        data_ = o.data_, size_ = o.size_, pages_ = o.pages_, pagesLen_ = o.pagesLen_;
        heap_ = o.heap_, released_ = o.released_, releasedLines_ = o.releasedLines_;
        compressed_ = o.compressed_;
        truncated_ = o.truncated_;
        o.data_ = nullptr, o.size_ = 0, o.pages_ = nullptr, o.pagesLen_ = 0, o.heap_ = nullptr;
    }
    return *this;
}

FileBuffer::~FileBuffer() {
    reset();
}

void FileBuffer::reset() noexcept {
    if (pages_) ::munmap(pages_, pagesLen_);
    std::free(heap_);
    pages_ = nullptr, heap_ = nullptr, data_ = nullptr, size_ = 0, pagesLen_ = 0;
}

void FileBuffer::release(std::size_t offset) {
    if (!pages_) return;
    const std::size_t end = std::min(offset, pagesLen_) / pageSize() * pageSize();
    if (end <= released_) return;
    // The parser does not come back to these bytes, so their pages can go (anonymous memory:
    // touched again, they would read as zeros).
    releasedLines_ += std::count(data_ + released_, data_ + end, '\n');
    ::madvise(static_cast<char*>(pages_) + released_, end - released_, MADV_DONTNEED);
    released_ = end;
}

std::int64_t FileBuffer::lineAt(std::size_t offset) const {
    offset = std::min(offset, size_);
    return 1 + releasedLines_ +
           std::count(data_ + std::min(released_, offset), data_ + offset, '\n');
}

std::optional<FileBuffer> FileBuffer::open(const std::filesystem::path& path,
                                           std::size_t maxBytes) {
    FileBuffer buf;
    Fd fd;
    struct stat st {};
    fd.fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd.fd >= 0) {
        buf.path_ = path;
        buf.compressed_ = path.extension() == ".gz"; // named explicitly: inflate it
    } else {
        const int err = errno;
        if (err != ENOENT && err != ENOTDIR)
            throw ImportError::inFile(path, "cannot open: " + errnoText(err));
        std::filesystem::path gz = path;
        gz += ".gz";
        fd.fd = ::open(gz.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd.fd < 0) {
            const int gzErr = errno;
            if (gzErr == ENOENT || gzErr == ENOTDIR) return std::nullopt;
            throw ImportError::inFile(gz, "cannot open: " + errnoText(gzErr));
        }
        buf.path_ = std::move(gz);
        buf.compressed_ = true;
    }
    if (::fstat(fd.fd, &st) != 0)
        throw ImportError::inFile(buf.path_, "cannot stat: " + errnoText(errno));
    if (S_ISDIR(st.st_mode))
        throw ImportError::inFile(buf.path_, "is a directory, expected a file");
    const auto fileSize = static_cast<std::size_t>(st.st_size);

    if (!buf.compressed_) {
        if (maxBytes < fileSize) {
            buf.heap_ = readAll(fd.fd, maxBytes, buf.path_);
            buf.data_ = buf.heap_, buf.size_ = maxBytes, buf.truncated_ = true;
            return buf;
        }
        if (fileSize == 0) return buf;
        void* p = readAnonymous(fd.fd, fileSize, buf.path_);
        buf.pages_ = p, buf.pagesLen_ = fileSize;
        buf.data_ = static_cast<const char*>(p), buf.size_ = fileSize;
        return buf;
    }

    // Compressed: read the archive, inflate into a growing heap buffer.
    FileBuffer packed;
    packed.path_ = buf.path_;
    if (fileSize > 0) {
        void* p = readAnonymous(fd.fd, fileSize, buf.path_);
        packed.pages_ = p, packed.pagesLen_ = fileSize;
        packed.data_ = static_cast<const char*>(p), packed.size_ = fileSize;
    }
    if (fileSize < 18) // gzip header (10) + trailer (8)
        throw ImportError::atByte(buf.path_, static_cast<std::int64_t>(fileSize),
                                  "truncated gzip file (" + std::to_string(fileSize) + " bytes)");

    const std::size_t hardLimit = physicalMemoryBytes();
    const std::size_t limit = std::min(maxBytes, hardLimit);
    // The gzip trailer holds the uncompressed size modulo 2^32: exact for all but huge files,
    // so it usually sizes the buffer in one allocation. A damaged file's trailer is garbage,
    // so trust it only up to a ratio that mesh text does not exceed; beyond, grow as needed.
    std::uint32_t isize = 0;
    std::memcpy(&isize, packed.data_ + fileSize - 4, 4);
    const std::size_t plausible = std::max<std::size_t>(fileSize * 32, std::size_t{1} << 20);
    std::size_t cap = isize != 0 && isize <= plausible ? isize : std::min(plausible, fileSize * 4);
    cap = std::max<std::size_t>(std::min(std::max(cap, std::size_t{1} << 16), limit), 1);
    char* out = static_cast<char*>(std::malloc(cap));
    if (!out)
        throw ImportError::inFile(buf.path_, "cannot allocate " + std::to_string(cap) + " bytes");
    buf.heap_ = out;

    z_stream zs{};
    if (inflateInit2(&zs, 16 + MAX_WBITS) != Z_OK)
        throw ImportError::inFile(buf.path_, "cannot initialise zlib");
    struct ZEnd {
        z_stream* zs;
        ~ZEnd() { inflateEnd(zs); }
    } zend{&zs};

    const auto* in = reinterpret_cast<const Bytef*>(packed.data_);
    std::size_t inPos = 0, outPos = 0;
    bool streamEnd = false;
    for (;;) {
        if (outPos == cap) {
            if (cap >= limit) {
                if (maxBytes <= hardLimit && cap >= maxBytes) {
                    buf.truncated_ = true;
                    break;
                }
                throw ImportError::inFile(buf.path_, "decompresses to more than " + gib(hardLimit) +
                                                         ", this machine's memory");
            }
            const std::size_t newCap = std::min(limit, cap + cap / 2 + (std::size_t{1} << 20));
            char* grown = static_cast<char*>(std::realloc(buf.heap_, newCap));
            if (!grown)
                throw ImportError::inFile(buf.path_,
                                          "cannot allocate " + std::to_string(newCap) + " bytes");
            buf.heap_ = grown, cap = newCap;
        }
        const std::size_t inChunk = std::min<std::size_t>(fileSize - inPos, 1u << 30);
        const std::size_t outChunk = std::min<std::size_t>(cap - outPos, 1u << 30);
        zs.next_in = const_cast<Bytef*>(in + inPos);
        zs.avail_in = static_cast<uInt>(inChunk);
        zs.next_out = reinterpret_cast<Bytef*>(buf.heap_ + outPos);
        zs.avail_out = static_cast<uInt>(outChunk);
        const int rc = inflate(&zs, Z_NO_FLUSH);
        inPos += inChunk - zs.avail_in;
        outPos += outChunk - zs.avail_out;
        if (rc == Z_STREAM_END) {
            streamEnd = true;
            // Concatenated gzip members are one file (as gzip -d treats them).
            if (inPos == fileSize) break;
            if (inflateReset(&zs) != Z_OK)
                throw ImportError::inFile(buf.path_, "zlib reset failed");
            continue;
        }
        streamEnd = false;
        if (rc == Z_OK) continue;
        if (rc == Z_BUF_ERROR && zs.avail_out == 0) continue; // output full: grow and go on
        if (rc == Z_BUF_ERROR) // no progress possible: the input ran out mid-stream
            throw ImportError::atByte(buf.path_, static_cast<std::int64_t>(inPos),
                                      "gzip stream ends early (truncated file)");
        throw ImportError::atByte(buf.path_, static_cast<std::int64_t>(inPos),
                                  std::string("corrupt gzip data: ") +
                                      (zs.msg ? zs.msg : "inflate error " + std::to_string(rc)));
    }
    if (!streamEnd && !buf.truncated_)
        throw ImportError::atByte(buf.path_, static_cast<std::int64_t>(inPos),
                                  "gzip stream ends early (truncated file)");
    if (cap > outPos + (std::size_t{1} << 20)) {
        if (char* shrunk =
                static_cast<char*>(std::realloc(buf.heap_, std::max<std::size_t>(outPos, 1))))
            buf.heap_ = shrunk;
    }
    buf.data_ = buf.heap_, buf.size_ = outPos;
    return buf;
}

bool isFile(const std::filesystem::path& p) {
    std::error_code ec;
    return std::filesystem::is_regular_file(p, ec);
}
bool isDir(const std::filesystem::path& p) {
    std::error_code ec;
    return std::filesystem::is_directory(p, ec);
}
bool fileOrGz(const std::filesystem::path& p) {
    std::filesystem::path gz = p;
    gz += ".gz";
    return isFile(p) || isFile(gz);
}

FileBuffer FileBuffer::require(const std::filesystem::path& path) {
    std::optional<FileBuffer> buf = open(path);
    if (!buf)
        throw ImportError::inFile(path, "file not found (nor " + path.filename().string() + ".gz)");
    return std::move(*buf);
}

} // namespace tsfsl::detail
