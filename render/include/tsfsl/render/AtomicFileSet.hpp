// AtomicFileSet: files written together or not at all (tsfsl-render's image, its JSON and the
// optional PFM; one image for writePng and writePfm). Each file is first written in full to a
// temporary file beside it (rename cannot cross file systems); only when every one is written
// are they renamed into place, so a reader never sees half a file. If anything fails, every
// temporary is removed and so is every file of the set already renamed: the set is complete or
// absent. No fsync: atomic, not durable across a power failure.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace tsfsl::render {

class AtomicFileSet {
public:
    void add(std::filesystem::path path, std::vector<unsigned char> bytes);

    // Writes every file added. Throws std::runtime_error "PATH: cannot ...: REASON", naming the
    // file asked for (not its temporary) and the operating system's reason.
    void write();

    // Before a long computation whose result goes to `path`: that `path` is not a directory and
    // that a file can be created beside it (a temporary, created and removed). Throws as write().
    static void checkWritable(const std::filesystem::path& path);

private:
    struct File {
        std::filesystem::path path;
        std::vector<unsigned char> bytes;
        std::string temporary; // set once created
    };
    std::vector<File> files_;
};

} // namespace tsfsl::render
