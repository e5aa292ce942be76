// Running a command-line tool from a test: its exit code, stdout and stderr, for the end-to-end
// tests of tsfsl-stats, tsfsl-convert and tsfsl-render.
#pragma once

#include <array>
#include <csignal>
#include <cstdio>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace tsfsl::test {

struct RunResult {
    int exitCode = -1; // -1: the tool did not exit normally (a signal) or could not be started
    std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// `p` quoted for the shell (test paths hold no single quote).
inline std::string quoted(const std::filesystem::path& p) {
    // (appended rather than "'" + p.string() + "'", which GCC 12 takes for an overlapping copy)
    std::string q(1, '\'');
    q += p.string();
    q += '\'';
    return q;
}

// Runs `exe args` through the shell; `shellPrefix` goes before the command (e.g. "ulimit -f 1; ").
// stderr is captured through a file, stdout through a pipe.
inline RunResult runTool(const std::string& exe, const std::string& args,
                         const std::string& shellPrefix = "") {
    const auto errFile =
        std::filesystem::temp_directory_path() / ("tsfsl-tool-err-" + std::to_string(::getpid()));
    const std::string cmd =
        shellPrefix + test::quoted(exe) + " " + args + " 2>" + test::quoted(errFile);
    RunResult r;
    FILE* pipe = ::popen(cmd.c_str(), "r");
    if (!pipe) return r;
    std::array<char, 4096> buf{};
    std::size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0)
        r.out.append(buf.data(), n);
    const int status = ::pclose(pipe);
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.err = slurp(errFile);
    std::filesystem::remove(errFile);
    return r;
}

// Starts `exe` with `args` (no shell; stdout and stderr to /dev/null) and kills it with SIGKILL
// as soon as `now()` is true, polling without a pause. True when it was killed so, false when it
// exited first.
inline bool killWhen(const std::string& exe, const std::vector<std::string>& args,
                     const std::function<bool()>& now) {
    std::vector<char*> argv{const_cast<char*>(exe.c_str())};
    for (const std::string& a : args)
        argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid == 0) {
        const int null = ::open("/dev/null", O_WRONLY);
        ::dup2(null, 1);
        ::dup2(null, 2);
        ::execv(exe.c_str(), argv.data());
        ::_exit(127);
    }
    if (pid < 0) return false;
    int status = 0;
    for (;;) {
        if (now()) {
            ::kill(pid, SIGKILL);
            ::waitpid(pid, &status, 0);
            return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
        }
        if (::waitpid(pid, &status, WNOHANG) == pid) return false;
    }
}

} // namespace tsfsl::test
