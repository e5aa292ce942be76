// PNG through libpng's simplified API (no setjmp/longjmp across C++ frames), PFM by hand (a text
// header and raw floats). Both are encoded in memory and written by AtomicFileSet.
#include "tsfsl/render/ImageIO.hpp"

#include "tsfsl/render/AtomicFileSet.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fmt/core.h>
#include <limits>
#include <memory>
#include <png.h>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

namespace tsfsl::render {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const fs::path& file, const std::string& why) {
    throw std::runtime_error(file.string() + ": " + why);
}

void checkShape(const fs::path& file, int width, int height, int channels, std::size_t values) {
    if (width < 1 || height < 1 || (channels != 1 && channels != 3))
        throw std::invalid_argument(
            fmt::format("{}: cannot write a {}x{} image of {} channels (1 or 3)", file.string(),
                        width, height, channels));
    const auto expected = static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height) *
                          static_cast<std::uint64_t>(channels);
    if (values != expected)
        throw std::invalid_argument(fmt::format("{}: {} values for a {}x{}x{} image", file.string(),
                                                values, width, height, channels));
}

void writeAlone(const fs::path& file, std::vector<unsigned char> bytes) {
    AtomicFileSet files;
    files.add(file, std::move(bytes));
    files.write();
}

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

std::uint64_t fileSize(const fs::path& file) {
    std::error_code ec;
    const std::uintmax_t size = fs::file_size(file, ec);
    if (ec) fail(file, "cannot read: " + ec.message());
    return size;
}

unsigned char toByte(float v) {
    // fmax/fmin: NaN becomes 0 instead of an undefined conversion
    return static_cast<unsigned char>(std::fmin(std::fmax(v, 0.0f), 1.0f) * 255.0f + 0.5f);
}

std::uint32_t byteSwap(std::uint32_t v) {
    return __builtin_bswap32(v);
}

// Swaps the byte order of every float when the data's order differs from the host's.
void toHostOrder(std::span<float> values, bool dataLittleEndian) {
    if (dataLittleEndian == (std::endian::native == std::endian::little)) return;
    for (float& v : values)
        v = std::bit_cast<float>(byteSwap(std::bit_cast<std::uint32_t>(v)));
}

// Reverses the row order in place (PFM stores rows bottom to top).
void flipRows(std::vector<float>& pixels, std::size_t rowValues, std::size_t rows) {
    for (std::size_t top = 0, bottom = rows - 1; top < bottom; ++top, --bottom)
        std::swap_ranges(pixels.begin() + static_cast<std::ptrdiff_t>(top * rowValues),
                         pixels.begin() + static_cast<std::ptrdiff_t>((top + 1) * rowValues),
                         pixels.begin() + static_cast<std::ptrdiff_t>(bottom * rowValues));
}

bool isSpace(char c) {
    return c == ' ' || c == '\n' || c == '\r' || c == '\t';
}

// The PFM header: "PF" or "Pf", whitespace, width, whitespace, height, whitespace, scale, and
// one whitespace character before the pixels. Errors give the byte offset.
struct PfmHeader {
    int channels = 0;
    int width = 0, height = 0;
    bool littleEndian = false;
    std::size_t dataOffset = 0;
};

PfmHeader parsePfmHeader(const fs::path& file, std::string_view h, bool complete) {
    auto bad = [&](std::size_t at, const std::string& what) {
        fail(file, fmt::format("not a PFM file: byte {}: {}", at, what));
    };
    // `complete`: h is the whole file; otherwise its first bytes, and running out of them means
    // the header is too long
    auto end = [&](std::size_t at, const std::string& expected) {
        if (complete) bad(at, fmt::format("the file ends where {} was expected", expected));
        bad(at, fmt::format("header longer than {} bytes", h.size()));
    };
    PfmHeader out;
    if (h.size() < 2) end(h.size(), "the magic \"PF\" or \"Pf\"");
    if (h[0] != 'P' || (h[1] != 'F' && h[1] != 'f'))
        bad(h[0] != 'P' ? 0 : 1, "expected the magic \"PF\" (colour) or \"Pf\" (gray)");
    out.channels = h[1] == 'F' ? 3 : 1;
    std::size_t at = 2;
    // one or more whitespace characters, then a token of non-whitespace characters
    auto token = [&](const char* what) {
        if (at >= h.size()) end(at, what);
        if (!isSpace(h[at])) bad(at, fmt::format("expected whitespace before {}", what));
        while (at < h.size() && isSpace(h[at]))
            ++at;
        const std::size_t begin = at;
        while (at < h.size() && !isSpace(h[at]))
            ++at;
        if (at == h.size()) end(at, fmt::format("whitespace after the {}", what));
        return std::pair{begin, h.substr(begin, at - begin)};
    };
    auto dimension = [&](const char* what) {
        const auto [begin, text] = token(what);
        int v = 0;
        const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
        if (r.ec == std::errc::result_out_of_range)
            bad(begin, fmt::format("the {} {} is too large", what, text));
        if (r.ec != std::errc() || r.ptr != text.data() + text.size() || v < 1)
            bad(begin, fmt::format("expected the {} (a positive integer), not \"{}\"", what, text));
        return v;
    };
    out.width = dimension("width");
    out.height = dimension("height");
    const auto [begin, text] = token("scale");
    double scale = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), scale);
    if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(scale) ||
        scale == 0)
        bad(begin, fmt::format("expected the scale (a nonzero number, negative for little "
                               "endian), not \"{}\"",
                               text));
    out.littleEndian = scale < 0;
    out.dataOffset = at + 1; // the single whitespace character token() stopped at
    return out;
}

} // namespace

std::vector<unsigned char> encodePng(int width, int height, int channels,
                                     std::span<const float> pixels) {
    const fs::path file("PNG");
    checkShape(file, width, height, channels, pixels.size());
    std::vector<unsigned char> bytes(pixels.size());
    std::transform(pixels.begin(), pixels.end(), bytes.begin(), toByte);
    auto setup = [&](png_image& image) {
        image = {};
        image.version = PNG_IMAGE_VERSION;
        image.width = static_cast<png_uint_32>(width);
        image.height = static_cast<png_uint_32>(height);
        image.format = channels == 3 ? PNG_FORMAT_RGB : PNG_FORMAT_GRAY;
    };
    // first the size, then the encoding (each call frees what it allocated)
    png_image image;
    setup(image);
    png_alloc_size_t size = 0;
    png_image_write_to_memory(&image, nullptr, &size, 0, bytes.data(), 0, nullptr);
    if (size == 0) fail(file, std::string("cannot encode the PNG: ") + image.message);
    std::vector<unsigned char> png(size);
    setup(image);
    if (!png_image_write_to_memory(&image, png.data(), &size, 0, bytes.data(), 0, nullptr))
        fail(file, std::string("cannot encode the PNG: ") + image.message);
    png.resize(size);
    return png;
}

void writePng(const fs::path& file, int width, int height, int channels,
              std::span<const float> pixels) {
    checkShape(file, width, height, channels, pixels.size());
    writeAlone(file, encodePng(width, height, channels, pixels));
}

FloatImage readPng(const fs::path& file) {
    const std::uint64_t bytesOnDisk = fileSize(file);
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&image, file.c_str()))
        fail(file, std::string("not a readable PNG: ") + image.message);
    // png_image_free is a no-op once finish_read has freed the image
    const std::unique_ptr<png_image, decltype(&png_image_free)> guard(&image, png_image_free);
    if (image.format & PNG_FORMAT_FLAG_LINEAR)
        fail(file, "a 16-bit PNG: only 8-bit PNGs are read (their values are not converted)");
    // Deflate expands at most 1032:1 and a pixel takes at least one bit, so a file of N bytes
    // holds at most 8256 N pixels: anything more is a corrupt header, refused before allocating.
    const std::uint64_t pixels = std::uint64_t{image.width} * image.height;
    if (pixels > 8256 * bytesOnDisk)
        fail(file, fmt::format("the header declares {}x{} pixels, more than its {} bytes can hold",
                               image.width, image.height, bytesOnDisk));
    const bool color = image.format & PNG_FORMAT_FLAG_COLOR;
    const bool alpha = image.format & PNG_FORMAT_FLAG_ALPHA;
    // alpha is read (not composited) and dropped below, so colours stay as stored
    image.format = (color ? PNG_FORMAT_RGB : PNG_FORMAT_GRAY) | (alpha ? PNG_FORMAT_FLAG_ALPHA : 0);
    const unsigned stored = PNG_IMAGE_SAMPLE_CHANNELS(image.format);
    std::vector<unsigned char> buffer(PNG_IMAGE_SIZE(image));
    if (!png_image_finish_read(&image, nullptr, buffer.data(), 0, nullptr))
        fail(file, std::string("cannot decode the PNG: ") + image.message);
    FloatImage out;
    out.width = static_cast<int>(image.width);
    out.height = static_cast<int>(image.height);
    out.channels = color ? 3 : 1;
    out.pixels.resize(pixels * static_cast<std::uint64_t>(out.channels));
    const auto keep = static_cast<std::size_t>(out.channels);
    for (std::size_t p = 0; p < pixels; ++p)
        for (std::size_t c = 0; c < keep; ++c)
            out.pixels[p * keep + c] = static_cast<float>(buffer[p * stored + c]) / 255.0f;
    return out;
}

std::vector<unsigned char> encodePfm(const FloatImage& image) {
    checkShape("PFM", image.width, image.height, image.channels, image.pixels.size());
    const std::string header = fmt::format("{}\n{} {}\n-1.0\n", image.channels == 3 ? "PF" : "Pf",
                                           image.width, image.height);
    const std::size_t rowValues =
        static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.channels);
    const auto rows = static_cast<std::size_t>(image.height);
    std::vector<float> data(image.pixels);
    flipRows(data, rowValues, rows);
    toHostOrder(data, true); // host -> little endian: the same swap
    std::vector<unsigned char> bytes(header.size() + data.size() * sizeof(float));
    std::memcpy(bytes.data(), header.data(), header.size());
    std::memcpy(bytes.data() + header.size(), data.data(), data.size() * sizeof(float));
    return bytes;
}

void writePfm(const fs::path& file, const FloatImage& image) {
    checkShape(file, image.width, image.height, image.channels, image.pixels.size());
    writeAlone(file, encodePfm(image));
}

FloatImage readPfm(const fs::path& file) {
    const std::uint64_t size = fileSize(file);
    errno = 0;
    const File f(std::fopen(file.c_str(), "rb"));
    if (!f) fail(file, std::string("cannot open: ") + std::strerror(errno));
    // The header is a few dozen bytes; 256 leave room for generous whitespace.
    std::string head(static_cast<std::size_t>(std::min<std::uint64_t>(size, 256)), '\0');
    if (std::fread(head.data(), 1, head.size(), f.get()) != head.size())
        fail(file, "cannot read the header");
    const PfmHeader h = parsePfmHeader(file, head, size <= head.size());

    // Checked against the file's size before anything is allocated, by division where the
    // byte count would overflow.
    const std::uint64_t available = size - h.dataOffset;
    const std::uint64_t pixels = std::uint64_t(h.width) * std::uint64_t(h.height);
    const std::uint64_t perPixel = std::uint64_t(h.channels) * sizeof(float);
    const bool overflow = pixels > std::numeric_limits<std::uint64_t>::max() / perPixel;
    if (overflow || pixels * perPixel != available)
        fail(file,
             fmt::format("the header declares {}x{}x{} floats ({} bytes) but the file has {} "
                         "bytes after the header (at byte {})",
                         h.width, h.height, h.channels,
                         overflow ? std::string("over 2^64") : std::to_string(pixels * perPixel),
                         available, h.dataOffset));
    FloatImage out;
    out.width = h.width;
    out.height = h.height;
    out.channels = h.channels;
    out.pixels.resize(pixels * static_cast<std::uint64_t>(h.channels));
    if (std::fseek(f.get(), static_cast<long>(h.dataOffset), SEEK_SET) != 0 ||
        std::fread(out.pixels.data(), sizeof(float), out.pixels.size(), f.get()) !=
            out.pixels.size())
        fail(file, fmt::format("cannot read the pixels from byte {} on (the file changed?)",
                               h.dataOffset));
    toHostOrder(out.pixels, h.littleEndian);
    flipRows(out.pixels, static_cast<std::size_t>(h.width) * static_cast<std::size_t>(h.channels),
             static_cast<std::size_t>(h.height));
    return out;
}

FloatImage readImage(const fs::path& file) {
    std::string ext = file.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext == ".pfm" ? readPfm(file) : readPng(file);
}

} // namespace tsfsl::render
