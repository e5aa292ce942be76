#include "tsfsl/formats/OutputTemporary.hpp"

#include <atomic>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <string>
#include <string_view>
#include <system_error>
#include <unistd.h>

namespace tsfsl::format {

namespace fs = std::filesystem;

namespace {

// This host's name up to its first dot, in letters, digits and '-' only: the temporaries of
// other hosts (a shared file system) are never taken for stale, whatever their process ids.
const std::string& hostTag() {
    static const std::string tag = [] {
        char name[256] = {};
        std::string t;
        if (::gethostname(name, sizeof name - 1) == 0)
            for (const char* c = name; *c && *c != '.'; ++c)
                t += std::isalnum(static_cast<unsigned char>(*c)) || *c == '-' ? *c : '-';
        return t.empty() ? std::string("host") : t;
    }();
    return tag;
}

bool processAlive(long pid) {
    return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
}

std::string prefixOf(const fs::path& target) {
    std::string p = "."; // (piecewise: GCC 12 warns falsely on "." + string)
    p += target.filename().string();
    p += ".tsfsl-tmp.";
    return p;
}

// Removes the temporaries of `target` whose writer, on this host, is gone.
void removeStale(const fs::path& target) {
    const std::string prefix = prefixOf(target);
    const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (!name.starts_with(prefix)) continue;
        // HOST.PID.N[EXT]
        const std::string_view rest = std::string_view(name).substr(prefix.size());
        const std::size_t dot = rest.find('.');
        if (dot == std::string_view::npos || rest.substr(0, dot) != hostTag()) continue;
        long pid = 0;
        std::size_t i = dot + 1;
        for (; i < rest.size() && std::isdigit(static_cast<unsigned char>(rest[i])); ++i)
            pid = pid * 10 + (rest[i] - '0');
        if (i == dot + 1 || i >= rest.size() || rest[i] != '.' || processAlive(pid)) continue;
        std::error_code ignored;
        fs::remove_all(it->path(), ignored);
    }
}

} // namespace

fs::path outputTemporary(const fs::path& target) {
    static std::atomic<unsigned long> counter{0};
    removeStale(target);
    std::string name = prefixOf(target);
    name += hostTag();
    name += '.';
    name += std::to_string(::getpid());
    name += '.';
    name += std::to_string(counter++);
    name += target.extension().string();
    return target.parent_path() / name;
}

} // namespace tsfsl::format
