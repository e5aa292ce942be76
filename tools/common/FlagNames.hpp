// withFlagNames: a library's message as a tool prints it, with the option fields the message
// names (the libraries know no command line) replaced by the flags that set them. Each tool keeps
// a table of OptionFlag for the options it offers and adds its flags from that table, so that a
// flag is spelled once.
#pragma once

#include <span>
#include <string>
#include <string_view>

namespace tsfsl::tools {

// An option a library's message may tell a user to set, and the flag that sets it.
struct OptionFlag {
    std::string_view field; // as the message names it, e.g. "RenderOptions::mvSamples"
    std::string_view flag;  // as the tool's user types it
    std::string_view value; // what follows the flag, if anything
};

inline std::string withFlagNames(std::string message, std::span<const OptionFlag> flags) {
    for (const OptionFlag& o : flags) {
        std::string typed(o.flag);
        if (!o.value.empty()) typed.append(" ").append(o.value);
        for (std::size_t at = message.find(o.field); at != std::string::npos;
             at = message.find(o.field, at + typed.size()))
            message.replace(at, o.field.size(), typed);
    }
    return message;
}

} // namespace tsfsl::tools
