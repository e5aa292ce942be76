// A file written beside its target and renamed over it: a reader never sees half a file, and a
// failed write leaves nothing behind. The temporary (OutputTemporary.hpp) keeps the target's
// extension (OpenMesh picks its writer by it).
#pragma once

#include "tsfsl/formats/OutputTemporary.hpp"

#include <filesystem>
#include <functional>
#include <string>
#include <system_error>

namespace tsfsl::detail {

// write(temporary) returns false when its writer failed; `writer` names it in the error. Throws
// std::system_error "FILE: cannot write it ...".
inline void writeBeside(const std::filesystem::path& file,
                        const std::function<bool(const std::filesystem::path&)>& write,
                        const std::string& writer) {
    namespace fs = std::filesystem;
    const fs::path tmp = format::outputTemporary(file);
    std::error_code ec;
    if (!write(tmp)) {
        fs::remove(tmp, ec);
        throw std::system_error(std::make_error_code(std::errc::io_error),
                                file.string() + ": cannot write it (" + writer + " failed)");
    }
    fs::rename(tmp, file, ec);
    if (ec) {
        std::error_code ignored;
        fs::remove(tmp, ignored);
        throw std::system_error(ec, file.string() + ": cannot write it");
    }
}

} // namespace tsfsl::detail
