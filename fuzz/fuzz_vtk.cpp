// Fuzz target: our VTK import (converters/VtkReader: VTK's readers, then our checks of what they
// give), the input's first byte picking the file's kind: even a legacy .vtk, odd an XML .vtu.
#include "FuzzInput.hpp"
#include "tsfsl/converters/VtkReader.hpp"

#include <cstdint>
#include <exception>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto [which, rest] = tsfsl::fuzz::choose(data, size);
    const std::filesystem::path file =
        tsfsl::fuzz::writeFile(tsfsl::fuzz::scratchDir() / (which % 2 ? "in.vtu" : "in.vtk"), rest);
    try {
        (void)tsfsl::readVtk(file);
    } catch (const std::exception&) {
    }
    return 0;
}
