// What the fuzz targets share (fuzz/README.md): the input as a file where a reader wants a path
// (written into this process's scratch directory, replaced on every call), and the first byte of
// an input as the choice of what the rest is, so one target can reach several files of a format.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <unistd.h>

namespace tsfsl::fuzz {

// This process's scratch directory (under $TMPDIR, or /dev/shm where it exists: a fuzzer writes
// a file per input), made on first use.
inline const std::filesystem::path& scratchDir() {
    static const std::filesystem::path dir = [] {
        namespace fs = std::filesystem;
        const char* tmp = std::getenv("TMPDIR");
        fs::path base = tmp != nullptr                 ? fs::path(tmp)
                        : fs::is_directory("/dev/shm") ? fs::path("/dev/shm")
                                                       : fs::temp_directory_path();
        std::string name = "tsfsl-fuzz-"; // (piecewise: GCC 12 warns falsely on "..." + string)
        name += std::to_string(::getpid());
        fs::path d = base / name;
        fs::create_directories(d);
        return d;
    }();
    return dir;
}

// `bytes` written to `file` (replacing it); returns `file`.
inline std::filesystem::path writeFile(const std::filesystem::path& file,
                                       std::span<const std::uint8_t> bytes) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    return file;
}

// An input split into its first byte (the choice) and the rest.
struct Choice {
    std::uint8_t which = 0;
    std::span<const std::uint8_t> rest;
};
inline Choice choose(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return {};
    return {data[0], {data + 1, size - 1}};
}

} // namespace tsfsl::fuzz
