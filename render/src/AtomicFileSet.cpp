// POSIX open/write/rename rather than streams: errno is read right after the call that failed,
// so a message never ends in a stale "Success".
#include "tsfsl/render/AtomicFileSet.hpp"

#include "tsfsl/formats/OutputTemporary.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <fmt/core.h>
#include <stdexcept>
#include <tuple>
#include <unistd.h>
#include <utility>

namespace tsfsl::render {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const fs::path& file, const char* what, int err) {
    throw std::runtime_error(
        fmt::format("{}: {}: {}", file.string(), what, err ? std::strerror(err) : "unknown error"));
}

// Creates a temporary file beside `file` (OutputTemporary.hpp), exclusively: a file that exists
// is not ours to overwrite. Returns its descriptor and name.
std::pair<int, std::string> createTemporary(const fs::path& file) {
    for (int attempt = 0;; ++attempt) {
        std::string name = format::outputTemporary(file).string();
        const int fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd >= 0) return {fd, std::move(name)};
        const int err = errno;
        if (err != EEXIST || attempt == 15)
            fail(file, "cannot create a temporary file next to it", err);
    }
}

// 0 when all of `bytes` went to `fd` and it closed cleanly, else the errno.
int writeAndClose(int fd, const std::vector<unsigned char>& bytes) {
    std::size_t done = 0;
    int err = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            err = n < 0 ? errno : EIO;
            break;
        }
        done += static_cast<std::size_t>(n);
    }
    if (::close(fd) != 0 && err == 0) err = errno; // a full disk may only show here
    return err;
}

} // namespace

void AtomicFileSet::add(fs::path path, std::vector<unsigned char> bytes) {
    files_.push_back({std::move(path), std::move(bytes), {}});
}

void AtomicFileSet::write() {
    auto removeTemporaries = [&](std::size_t from) {
        for (std::size_t k = from; k < files_.size(); ++k)
            if (!files_[k].temporary.empty()) ::unlink(files_[k].temporary.c_str());
    };
    for (File& f : files_) {
        int fd = -1;
        try {
            std::tie(fd, f.temporary) = createTemporary(f.path);
        } catch (...) {
            removeTemporaries(0);
            throw;
        }
        if (const int err = writeAndClose(fd, f.bytes)) {
            removeTemporaries(0);
            fail(f.path, "cannot write", err);
        }
    }
    for (std::size_t i = 0; i < files_.size(); ++i) {
        if (::rename(files_[i].temporary.c_str(), files_[i].path.c_str()) != 0) {
            const int err = errno;
            for (std::size_t k = 0; k < i; ++k) // those renamed already go too
                ::unlink(files_[k].path.c_str());
            removeTemporaries(i);
            fail(files_[i].path, "cannot rename the temporary file over it", err);
        }
    }
}

void AtomicFileSet::checkWritable(const fs::path& path) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) fail(path, "cannot write", EISDIR);
    const auto [fd, name] = createTemporary(path);
    ::close(fd);
    ::unlink(name.c_str());
}

} // namespace tsfsl::render
