// Fuzz target: the image readers (render/ImageIO: PFM of either byte order; 8-bit PNG through
// libpng), the first byte picking which: even PFM, odd PNG.
#include "FuzzInput.hpp"
#include "tsfsl/render/ImageIO.hpp"

#include <cstdint>
#include <exception>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto [which, rest] = tsfsl::fuzz::choose(data, size);
    const std::filesystem::path file =
        tsfsl::fuzz::writeFile(tsfsl::fuzz::scratchDir() / (which % 2 ? "in.png" : "in.pfm"), rest);
    try {
        (void)tsfsl::render::readImage(file);
    } catch (const std::exception&) {
    }
    return 0;
}
