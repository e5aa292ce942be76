// Writing and reading the images tsfsl-render produces. Every write is atomic (a temporary file
// in the target's directory, then rename), so a failed or interrupted write leaves no partial
// image and no temporary file; failures throw std::runtime_error naming the file and the cause.
// A shape that does not fit the pixels (size, channels not 1 or 3, width or height < 1) throws
// std::invalid_argument before anything is written.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

namespace tsfsl::render {

// Row 0 is the top row everywhere in memory, whatever the file format stores.
struct FloatImage {
    int width = 0, height = 0, channels = 0; // 1 or 3 (4: a partial render, RenderOptions::partial)
    std::vector<float> pixels;               // width * height * channels, row-major
};

// 8-bit PNG, RGB (channels 3) or gray (1), through libpng: values clamped to [0, 1] (NaN as 0),
// scaled by 255 and rounded, with no transfer curve applied (libpng tags the file sRGB).
void writePng(const std::filesystem::path& file, int width, int height, int channels,
              std::span<const float> pixels);

// Portable float map: "Pf" (1 channel) or "PF" (3), little-endian (scale -1), rows bottom to top
// as the format requires.
void writePfm(const std::filesystem::path& file, const FloatImage& image);

// The bytes writePng and writePfm write, for callers that write several files together
// (tsfsl-render: the image and its JSON, both or neither). The same shape checks, naming "PNG"
// or "PFM" instead of a file.
[[nodiscard]] std::vector<unsigned char> encodePng(int width, int height, int channels,
                                                   std::span<const float> pixels);
[[nodiscard]] std::vector<unsigned char> encodePfm(const FloatImage& image);

// Reads a PFM of either endianness (the sign of the scale; its magnitude is ignored); throws
// std::runtime_error with the file and byte offset for malformed input, and for pixel data that
// does not fill the rest of the file exactly (checked before allocating, so a huge declared size
// costs nothing).
[[nodiscard]] FloatImage readPfm(const std::filesystem::path& file);

// Reads an 8-bit PNG (tests, the benchmark's image comparison) as floats in [0, 1]: RGB, RGBA
// and palette images as 3 channels, gray and gray + alpha as 1; alpha is dropped (colours as
// stored, not composited). 16-bit files are refused, and so is a header declaring more pixels
// than the file's bytes can hold (before allocating).
[[nodiscard]] FloatImage readPng(const std::filesystem::path& file);

// readPfm for a .pfm file (by its extension, in any case), else readPng.
[[nodiscard]] FloatImage readImage(const std::filesystem::path& file);

} // namespace tsfsl::render
