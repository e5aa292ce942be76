// OutputFiles: the files of one render (the image, its JSON, the optional PFM), written together
// or not at all. Each is first written in full to a temporary file beside it; only when all of
// them are written are they renamed into place. If anything fails, every temporary and every
// file already renamed is removed, and the error names the file the user asked for with the
// operating system's reason (errno read where it is set, never a stale "Success").
#pragma once

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <utility>
#include <vector>

namespace tsfsl::tools {

class OutputFiles {
public:
    void add(std::filesystem::path path, std::vector<unsigned char> bytes) {
        files_.push_back({std::move(path), std::move(bytes), {}});
    }

    // Before the (long) render: that a file can be created next to `path`, by creating and
    // removing a temporary one, and that `path` is not a directory. Throws as write() does.
    static void probe(const std::filesystem::path& path) {
        std::error_code ec;
        if (std::filesystem::is_directory(path, ec)) fail(path, EISDIR);
        const std::string tmp = temporaryName(path, 0);
        const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd < 0) fail(path, errno);
        ::close(fd);
        ::unlink(tmp.c_str());
    }

    // Writes every file added, all or none. Throws std::runtime_error "cannot write PATH: REASON".
    void write() {
        for (std::size_t i = 0; i < files_.size(); ++i) {
            File& f = files_[i];
            f.temporary = temporaryName(f.path, i + 1);
            if (const int err = writeAll(f.temporary, f.bytes)) {
                removeTemporaries();
                fail(f.path, err);
            }
        }
        for (std::size_t i = 0; i < files_.size(); ++i) {
            if (::rename(files_[i].temporary.c_str(), files_[i].path.c_str()) != 0) {
                const int err = errno;
                // what was renamed already goes too: the set is complete or absent
                for (std::size_t k = 0; k < i; ++k)
                    ::unlink(files_[k].path.c_str());
                for (std::size_t k = i; k < files_.size(); ++k)
                    ::unlink(files_[k].temporary.c_str());
                fail(files_[i].path, err);
            }
        }
    }

private:
    struct File {
        std::filesystem::path path;
        std::vector<unsigned char> bytes;
        std::string temporary;
    };
    std::vector<File> files_;

    static std::string temporaryName(const std::filesystem::path& path, std::size_t k) {
        return path.string() + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(k);
    }

    [[noreturn]] static void fail(const std::filesystem::path& path, int err) {
        throw std::runtime_error("cannot write " + path.string() + ": " +
                                 (err ? std::strerror(err) : "unknown error"));
    }

    // 0 when `bytes` are all in `tmp`, else the errno (and `tmp` is removed). Exclusive create:
    // a temporary that exists is not ours to overwrite.
    static int writeAll(const std::string& tmp, const std::vector<unsigned char>& bytes) {
        const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd < 0) return errno;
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
        if (err) ::unlink(tmp.c_str());
        return err;
    }

    void removeTemporaries() {
        for (const File& f : files_)
            if (!f.temporary.empty()) ::unlink(f.temporary.c_str());
    }
};

} // namespace tsfsl::tools
