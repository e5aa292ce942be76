// Fuzz target: the Fluent mesh reader (converters/FluentReader: ASCII and binary sections).
#include "FuzzInput.hpp"
#include "tsfsl/converters/FluentReader.hpp"

#include <cstdint>
#include <exception>
#include <span>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::filesystem::path file =
        tsfsl::fuzz::writeFile(tsfsl::fuzz::scratchDir() / "in.msh", std::span(data, size));
    try {
        (void)tsfsl::readFluent(file);
    } catch (const std::exception&) {
    }
    return 0;
}
