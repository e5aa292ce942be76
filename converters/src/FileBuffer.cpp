#include "FileBuffer.hpp"

#include "tsfsl/converters/ImportError.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <mutex>
#include <new>
#include <optional>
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

// --- mappings truncated while they are read (FileBuffer.hpp) -------------------------------------

// The live mappings, for the SIGBUS handler: lock-free, as a handler may take no lock.
struct MappedRange {
    std::atomic<std::uintptr_t> begin{0}, end{0};
    std::atomic<bool> truncated{false};
};
constexpr int kMaxMappings = 256; // more live at once are read without the guard's help
constexpr std::uintptr_t kClaimed = ~std::uintptr_t{0}; // a slot being filled
MappedRange gMappings[kMaxMappings];
struct sigaction gPreviousSigbus {};

void onSigbus(int sig, siginfo_t* info, void* context) {
    const auto at = reinterpret_cast<std::uintptr_t>(info->si_addr);
    for (MappedRange& m : gMappings) {
        const std::uintptr_t begin = m.begin.load(std::memory_order_acquire);
        if (begin == 0 || at < begin || at >= m.end.load(std::memory_order_acquire)) continue;
        // Past the file's new end: zeros in place of the page, and the file noted.
        const std::uintptr_t page = at / pageSize() * pageSize();
        if (::mmap(reinterpret_cast<void*>(page), pageSize(), PROT_READ,
                   MAP_PRIVATE | MAP_ANONYMOUS | MAP_FIXED, -1, 0) != MAP_FAILED) {
            m.truncated.store(true, std::memory_order_release);
            return; // the read is retried, and finds zeros
        }
        break;
    }
    // Not ours: whatever was there before (a sanitizer's report, or the default: the end).
    if ((gPreviousSigbus.sa_flags & SA_SIGINFO) && gPreviousSigbus.sa_sigaction) {
        gPreviousSigbus.sa_sigaction(sig, info, context);
        return;
    }
    ::sigaction(SIGBUS, &gPreviousSigbus, nullptr);
    // returning retries the read, which faults again under the previous disposition
}

// Enters [p, p + len) in the handler's table; the slot, or -1 when the table is full.
int guardMapping(const void* p, std::size_t len) {
    static std::once_flag installed;
    std::call_once(installed, [] {
        struct sigaction sa {};
        sa.sa_sigaction = onSigbus;
        sa.sa_flags = SA_SIGINFO | SA_NODEFER;
        sigemptyset(&sa.sa_mask);
        ::sigaction(SIGBUS, &sa, &gPreviousSigbus);
    });
    // A slot is claimed (its begin kClaimed, above every address, so the handler passes it by),
    // filled, then opened by its begin.
    const auto begin = reinterpret_cast<std::uintptr_t>(p);
    for (int i = 0; i < kMaxMappings; ++i) {
        std::uintptr_t expected = 0;
        if (!gMappings[i].begin.compare_exchange_strong(expected, kClaimed,
                                                        std::memory_order_acquire))
            continue;
        gMappings[i].end.store(begin + len, std::memory_order_relaxed);
        gMappings[i].truncated.store(false, std::memory_order_relaxed);
        gMappings[i].begin.store(begin, std::memory_order_release);
        return i;
    }
    return -1;
}

thread_local std::optional<std::filesystem::path> tTruncated;

// Leaves the table; notes the file for readWhole() when the handler patched its mapping.
void unguardMapping(int slot, const std::filesystem::path& path) {
    if (slot < 0) return;
    if (gMappings[slot].truncated.load(std::memory_order_acquire)) {
        try {
            tTruncated = path;
        } catch (...) { // (out of memory for a path: the truncation goes unnamed)
        }
    }
    gMappings[slot].begin.store(0, std::memory_order_release);
}

std::string gib(std::size_t bytes) {
    return std::to_string((bytes + (std::size_t{1} << 29)) >> 30) + " GiB";
}

// Reads [0, len) of `fd` into a fresh malloc'd buffer (for files that cannot be mapped and for
// header sniffing).
char* readAll(int fd, std::size_t len, const std::filesystem::path& path) {
    char* buf = static_cast<char*>(std::malloc(std::max<std::size_t>(len, 1)));
    if (!buf) throw ImportError::inFile(path, "cannot allocate " + std::to_string(len) + " bytes");
    std::size_t got = 0;
    while (got < len) {
        const ssize_t n = ::pread(fd, buf + got, std::min<std::size_t>(len - got, 1 << 30),
                                  static_cast<off_t>(got));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            const int err = errno;
            std::free(buf);
            throw ImportError::inFile(path, n == 0 ? "file shrank while being read"
                                                   : "read failed: " + errnoText(err));
        }
        got += static_cast<std::size_t>(n);
    }
    return buf;
}

} // namespace

std::size_t physicalMemoryBytes() {
    const long pages = ::sysconf(_SC_PHYS_PAGES);
    if (pages <= 0) return std::size_t{64} << 30;
    return static_cast<std::size_t>(pages) * pageSize();
}

std::optional<std::filesystem::path> takeTruncatedFile() {
    std::optional<std::filesystem::path> f = std::move(tTruncated);
    tTruncated.reset();
    return f;
}

void throwTruncated(const std::filesystem::path& file) {
    throw ImportError::inFile(file, "the file was truncated while being read (another process "
                                    "changed it?); read it again once it is complete");
}

FileBuffer::FileBuffer(FileBuffer&& o) noexcept
    : path_(std::move(o.path_)), data_(o.data_), size_(o.size_), mapped_(o.mapped_),
      mappedLen_(o.mappedLen_), heap_(o.heap_), released_(o.released_), compressed_(o.compressed_),
      truncated_(o.truncated_), slot_(o.slot_) {
    o.data_ = nullptr, o.size_ = 0, o.mapped_ = nullptr, o.mappedLen_ = 0, o.heap_ = nullptr;
    o.slot_ = -1;
}

FileBuffer& FileBuffer::operator=(FileBuffer&& o) noexcept {
    if (this != &o) {
        reset();
        path_ = std::move(o.path_);
        data_ = o.data_, size_ = o.size_, mapped_ = o.mapped_, mappedLen_ = o.mappedLen_;
        heap_ = o.heap_, released_ = o.released_, compressed_ = o.compressed_;
        truncated_ = o.truncated_, slot_ = o.slot_;
        o.data_ = nullptr, o.size_ = 0, o.mapped_ = nullptr, o.mappedLen_ = 0, o.heap_ = nullptr;
        o.slot_ = -1;
    }
    return *this;
}

FileBuffer::~FileBuffer() {
    reset();
}

void FileBuffer::reset() noexcept {
    unguardMapping(slot_, path_);
    slot_ = -1;
    if (mapped_) ::munmap(mapped_, mappedLen_);
    std::free(heap_);
    mapped_ = nullptr, heap_ = nullptr, data_ = nullptr, size_ = 0, mappedLen_ = 0;
}

void FileBuffer::release(std::size_t offset) {
    if (!mapped_) return;
    const std::size_t end = std::min(offset, mappedLen_) / pageSize() * pageSize();
    if (end <= released_) return;
    // Dropping pages of a private read-only file mapping is always safe: touching them again
    // would just fault them back in from the file.
    ::madvise(static_cast<char*>(mapped_) + released_, end - released_, MADV_DONTNEED);
    released_ = end;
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
        void* p = ::mmap(nullptr, fileSize, PROT_READ, MAP_PRIVATE, fd.fd, 0);
        if (p != MAP_FAILED) {
            // Sequential access: aggressive read-ahead, and pages behind the parser may go.
            ::madvise(p, fileSize, MADV_SEQUENTIAL);
            ::madvise(p, fileSize, MADV_WILLNEED);
            buf.mapped_ = p, buf.mappedLen_ = fileSize;
            buf.slot_ = guardMapping(p, fileSize);
            buf.data_ = static_cast<const char*>(p), buf.size_ = fileSize;
        } else {
            buf.heap_ = readAll(fd.fd, fileSize, buf.path_);
            buf.data_ = buf.heap_, buf.size_ = fileSize;
        }
        return buf;
    }

    // Compressed: map the archive, inflate into a growing heap buffer.
    FileBuffer packed;
    packed.path_ = buf.path_;
    if (fileSize > 0) {
        void* p = ::mmap(nullptr, fileSize, PROT_READ, MAP_PRIVATE, fd.fd, 0);
        if (p != MAP_FAILED) {
            ::madvise(p, fileSize, MADV_SEQUENTIAL);
            packed.mapped_ = p, packed.mappedLen_ = fileSize;
            packed.slot_ = guardMapping(p, fileSize);
            packed.data_ = static_cast<const char*>(p);
        } else {
            packed.heap_ = readAll(fd.fd, fileSize, buf.path_);
            packed.data_ = packed.heap_;
        }
        packed.size_ = fileSize;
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
