// parseCommandLine: CLI11 parsing with the tools' exit convention (ExitCodes.hpp) and the
// --version flag every tool has. CLI11's own exit codes (105, 106, ...) never reach the shell.
#pragma once

#include "ExitCodes.hpp"
#include "Version.hpp"

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

namespace tsfsl::tools {

// Adds --version (the text of versionText(tool)) to `app`. Call before adding other options so
// that it is listed first after --help.
inline void addVersionFlag(CLI::App& app, const std::string& tool) {
    app.set_version_flag("--version", versionText(tool),
                         "print the version, the commit and the "
                         "libraries it was built with, and exit");
}

// Parses the command line. Returns std::nullopt to go on, or the code to exit with: 0 after
// --help or --version (printed on stdout), kExitBadInput for a bad option (CLI11's message on
// stderr, with a pointer to --help).
inline std::optional<int> parseCommandLine(CLI::App& app, int argc, char** argv) {
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int rc = app.exit(e);
        return rc == 0 ? kExitOk : kExitBadInput;
    }
    return std::nullopt;
}

} // namespace tsfsl::tools
