// Image I/O: PNG and PFM round trips, PFM orientation and byte order, malformed and truncated
// files refused with offsets, huge declared sizes refused without allocating, atomic writes.
#include "support/ScratchDir.hpp"
#include "tsfsl/render/ImageIO.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <gtest/gtest.h>
#include <limits>
#include <new>
#include <png.h>
#include <string>
#include <sys/stat.h>
#include <vector>
#include <zlib.h> // crc32 for a hand-patched PNG header (zlib comes with libpng)

// The largest single allocation since the last reset, to show that a huge declared image size
// is refused before anything of that size is allocated. Under AddressSanitizer its malloc hook
// sees every allocation; otherwise global operator new is replaced (and refuses more than 1 GiB,
// so a regression fails fast instead of paging).
namespace {
std::atomic<std::size_t> gLargest{0};
void noteAllocation(std::size_t n) {
    std::size_t cur = gLargest.load(std::memory_order_relaxed);
    while (n > cur && !gLargest.compare_exchange_weak(cur, n, std::memory_order_relaxed)) {
    }
}
} // namespace

#if defined(__SANITIZE_ADDRESS__)
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void mallocHook(const volatile void*, std::size_t n) {
    noteAllocation(n);
}
void freeHook(const volatile void*) {}
[[maybe_unused]] const int kHooksInstalled =
    __sanitizer_install_malloc_and_free_hooks(mallocHook, freeHook);
} // namespace
#else
void* operator new(std::size_t n) {
    noteAllocation(n);
    if (n > (std::size_t{1} << 30)) throw std::bad_alloc();
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
// noinline: inlined, GCC would see free() of operator new's memory (-Wmismatched-new-delete)
__attribute__((noinline)) void operator delete(void* p) noexcept {
    std::free(p);
}
__attribute__((noinline)) void operator delete(void* p, std::size_t) noexcept {
    std::free(p);
}
#endif

namespace {

namespace fs = std::filesystem;
using tsfsl::render::FloatImage;
using tsfsl::render::readPfm;
using tsfsl::render::readPng;
using tsfsl::render::writePfm;
using tsfsl::render::writePng;

std::vector<unsigned char> readBytes(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void writeBytes(const fs::path& file, const std::string& bytes) {
    std::ofstream(file, std::ios::binary) << bytes;
}
std::string bytesOf(const std::vector<float>& values, bool bigEndian) {
    std::string out;
    for (float v : values) {
        std::uint32_t u = std::bit_cast<std::uint32_t>(v);
        for (int k = 0; k < 4; ++k) {
            const int shift = bigEndian ? 24 - 8 * k : 8 * k;
            out.push_back(static_cast<char>((u >> shift) & 0xff));
        }
    }
    return out;
}

// The error `f` throws; fails the test when it throws none.
template <class F> std::string errorOf(F&& f) {
    try {
        f();
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    ADD_FAILURE() << "no error";
    return {};
}
bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

FloatImage gradient(int w, int h, int c) {
    FloatImage img{w, h, c, {}};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < c; ++k)
                img.pixels.push_back(static_cast<float>((x * 7 + y * 13 + k * 5) % 256) / 255.0f +
                                     0.0013f * static_cast<float>(k));
    return img;
}

TEST(ImageIO, PngRoundTripWithinHalfAStep) {
    tsfsl::test::ScratchDir dir("img");
    for (int c : {1, 3}) {
        FloatImage img = gradient(17, 9, c);
        img.pixels[0] = -0.5f;                                   // clamped to 0
        img.pixels[1] = 1.5f;                                    // clamped to 1
        img.pixels[2] = std::numeric_limits<float>::quiet_NaN(); // 0
        const fs::path file = dir.path() / ("g" + std::to_string(c) + ".png");
        writePng(file, img.width, img.height, c, img.pixels);
        const FloatImage back = readPng(file);
        ASSERT_EQ(back.width, 17);
        ASSERT_EQ(back.height, 9);
        ASSERT_EQ(back.channels, c);
        ASSERT_EQ(back.pixels.size(), img.pixels.size());
        EXPECT_EQ(back.pixels[0], 0.0f);
        EXPECT_EQ(back.pixels[1], 1.0f);
        EXPECT_EQ(back.pixels[2], 0.0f);
        for (std::size_t i = 3; i < img.pixels.size(); ++i)
            EXPECT_NEAR(back.pixels[i], img.pixels[i], 0.5 / 255 + 1e-6) << i;
    }
}

TEST(ImageIO, PngReadsRgbaAndGrayAlphaDroppingAlpha) {
    tsfsl::test::ScratchDir dir("img");
    for (bool color : {true, false}) {
        const int c = color ? 4 : 2;
        std::vector<unsigned char> px;
        for (int i = 0; i < 6; ++i)
            for (int k = 0; k < c; ++k)
                px.push_back(static_cast<unsigned char>(k == c - 1 ? 100 : 40 * i + 10 * k));
        png_image image{};
        image.version = PNG_IMAGE_VERSION;
        image.width = 3;
        image.height = 2;
        image.format = color ? PNG_FORMAT_RGBA : PNG_FORMAT_GA;
        const fs::path file = dir.path() / (color ? "rgba.png" : "ga.png");
        ASSERT_TRUE(png_image_write_to_file(&image, file.c_str(), 0, px.data(), 0, nullptr))
            << image.message;
        const FloatImage back = readPng(file);
        ASSERT_EQ(back.channels, color ? 3 : 1);
        ASSERT_EQ(back.pixels.size(), 6u * static_cast<std::size_t>(back.channels));
        // the colours as stored: not composited onto anything, not premultiplied
        for (int i = 0; i < 6; ++i)
            for (int k = 0; k < back.channels; ++k)
                EXPECT_EQ(back.pixels[static_cast<std::size_t>(i * back.channels + k)],
                          static_cast<float>(40 * i + 10 * k) / 255.0f);
    }
}

TEST(ImageIO, PngReadsPaletteImagesAsRgb) {
    tsfsl::test::ScratchDir dir("img");
    const unsigned char colormap[] = {255, 0, 0, 10, 20, 30};
    const unsigned char indices[] = {0, 1, 1, 0};
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    image.width = 2;
    image.height = 2;
    image.format = PNG_FORMAT_RGB_COLORMAP;
    image.colormap_entries = 2;
    const fs::path file = dir.path() / "palette.png";
    ASSERT_TRUE(png_image_write_to_file(&image, file.c_str(), 0, indices, 0, colormap))
        << image.message;
    const FloatImage back = readPng(file);
    ASSERT_EQ(back.channels, 3);
    const std::vector<float> expected{1,           0,           0,           10 / 255.0f,
                                      20 / 255.0f, 30 / 255.0f, 10 / 255.0f, 20 / 255.0f,
                                      30 / 255.0f, 1,           0,           0};
    EXPECT_EQ(back.pixels, expected);
}

TEST(ImageIO, PngRefusesSixteenBitGarbageAndTruncation) {
    tsfsl::test::ScratchDir dir("img");
    std::vector<std::uint16_t> px(12, 30000);
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    image.width = 2;
    image.height = 2;
    image.format = PNG_FORMAT_LINEAR_RGB;
    const fs::path deep = dir.path() / "deep.png";
    ASSERT_TRUE(png_image_write_to_file(&image, deep.c_str(), 0, px.data(), 0, nullptr));
    std::string m = errorOf([&] { (void)readPng(deep); });
    EXPECT_TRUE(contains(m, deep.string()) && contains(m, "16-bit")) << m;

    const fs::path garbage = dir.path() / "garbage.png";
    writeBytes(garbage, "this is not a PNG file at all");
    m = errorOf([&] { (void)readPng(garbage); });
    EXPECT_TRUE(contains(m, garbage.string())) << m;

    const fs::path good = dir.path() / "good.png";
    const FloatImage g = gradient(64, 64, 3);
    writePng(good, 64, 64, 3, g.pixels);
    const auto bytes = readBytes(good);
    for (std::size_t keep :
         {std::size_t{20}, std::size_t{60}, bytes.size() / 2, bytes.size() - 13}) {
        const fs::path cut = dir.path() / ("cut" + std::to_string(keep) + ".png");
        writeBytes(cut, std::string(bytes.begin(), bytes.begin() + static_cast<long>(keep)));
        m = errorOf([&] { (void)readPng(cut); });
        EXPECT_TRUE(contains(m, cut.string())) << m;
    }
    const fs::path none = dir.path() / "none.png";
    m = errorOf([&] { (void)readPng(none); });
    EXPECT_TRUE(contains(m, none.string())) << m;
}

// A valid 1x1 PNG whose IHDR (CRC fixed) claims 100000 x 100000 pixels.
TEST(ImageIO, PngHugeDeclaredSizeIsRefusedBeforeAllocating) {
    tsfsl::test::ScratchDir dir("img");
    const fs::path file = dir.path() / "huge.png";
    const float one[3] = {1, 0, 0};
    writePng(file, 1, 1, 3, one);
    auto bytes = readBytes(file);
    ASSERT_EQ(std::string(bytes.begin() + 12, bytes.begin() + 16), "IHDR");
    auto put32 = [&](std::size_t at, std::uint32_t v) {
        for (int k = 0; k < 4; ++k)
            bytes[at + static_cast<std::size_t>(k)] = static_cast<unsigned char>(v >> (24 - 8 * k));
    };
    put32(16, 100000);
    put32(20, 100000);
    put32(29, static_cast<std::uint32_t>(crc32(0, bytes.data() + 12, 17)));
    writeBytes(file, std::string(bytes.begin(), bytes.end()));
    gLargest = 0;
    const std::string m = errorOf([&] { (void)readPng(file); });
    EXPECT_TRUE(contains(m, file.string()) && contains(m, "100000x100000")) << m;
    EXPECT_LT(gLargest.load(), std::size_t{1} << 20);
}

TEST(ImageIO, PfmRoundTripIsExact) {
    tsfsl::test::ScratchDir dir("img");
    for (int c : {1, 3}) {
        FloatImage img = gradient(5, 4, c);
        img.pixels[0] = -3.25e-30f;
        img.pixels[1] = std::numeric_limits<float>::infinity();
        img.pixels[2] = std::numeric_limits<float>::denorm_min();
        img.pixels[3] = std::numeric_limits<float>::quiet_NaN();
        img.pixels[4] = -1e38f;
        const fs::path file = dir.path() / ("x" + std::to_string(c) + ".pfm");
        writePfm(file, img);
        const FloatImage back = readPfm(file);
        ASSERT_EQ(back.width, img.width);
        ASSERT_EQ(back.height, img.height);
        ASSERT_EQ(back.channels, c);
        ASSERT_EQ(back.pixels.size(), img.pixels.size());
        EXPECT_EQ(std::memcmp(back.pixels.data(), img.pixels.data(), img.pixels.size() * 4), 0);
    }
}

// Row 0 is the top in memory; the file holds the bottom row first, little endian, scale -1.
TEST(ImageIO, PfmStoresRowsBottomToTopLittleEndian) {
    tsfsl::test::ScratchDir dir("img");
    FloatImage img{2, 3, 1, {1, 2, 3, 4, 5, 6}}; // rows (1 2) (3 4) (5 6), top to bottom
    const fs::path file = dir.path() / "o.pfm";
    writePfm(file, img);
    const auto bytes = readBytes(file);
    const std::string header = "Pf\n2 3\n-1.0\n";
    ASSERT_EQ(bytes.size(), header.size() + 6 * 4);
    EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + static_cast<long>(header.size())), header);
    EXPECT_EQ(std::string(bytes.begin() + static_cast<long>(header.size()), bytes.end()),
              bytesOf({5, 6, 3, 4, 1, 2}, false));
}

TEST(ImageIO, PfmReadsBigEndian) {
    tsfsl::test::ScratchDir dir("img");
    const fs::path file = dir.path() / "be.pfm";
    // 2 x 2 RGB, bottom row first in the file; spaces instead of newlines are whitespace too
    writeBytes(file, "PF 2 2 1.0\n" + bytesOf({7, 8, 9, 10, 11, 12, 1, 2, 3, 4, 5, 6}, true));
    const FloatImage img = readPfm(file);
    ASSERT_EQ(img.width, 2);
    ASSERT_EQ(img.height, 2);
    ASSERT_EQ(img.channels, 3);
    EXPECT_EQ(img.pixels, (std::vector<float>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}));
    // the same values little endian
    writeBytes(file, "PF\n2 2\n-0.5\n" + bytesOf({7, 8, 9, 10, 11, 12, 1, 2, 3, 4, 5, 6}, false));
    EXPECT_EQ(readPfm(file).pixels, img.pixels);
}

TEST(ImageIO, PfmMalformedHeadersGiveOffsets) {
    tsfsl::test::ScratchDir dir("img");
    const std::string px = bytesOf({1}, false);
    struct Case {
        std::string bytes, mention;
    };
    const Case cases[] = {
        {"", "byte 0"},
        {"P", "byte 1"},
        {"QF\n1 1\n-1\n" + px, "byte 0"},
        {"PX\n1 1\n-1\n" + px, "byte 1"},
        {"Pf1 1\n-1\n" + px, "byte 2"},
        {"Pf\n0 1\n-1\n" + px, "byte 3"},
        {"Pf\n-1 1\n-1\n" + px, "byte 3"},
        {"Pf\n99999999999 1\n-1\n" + px, "byte 3"},
        {"Pf\n1 x\n-1\n" + px, "byte 5"},
        {"Pf\n1 1.5\n-1\n" + px, "byte 5"},
        {"Pf\n1 1\nfoo\n" + px, "byte 7"},
        {"Pf\n1 1\n0\n" + px, "byte 7"},
        {"Pf\n1 1\nnan\n" + px, "byte 7"},
        {"Pf\n1 1\n-1", "byte 9"},
        {"Pf\n1 1", "byte 6"},
        {"Pf" + std::string(300, ' '), "longer than 256"},
    };
    int i = 0;
    for (const Case& c : cases) {
        // (not "h" + to_string: GCC 12 -O3 warns falsely on literal + temporary, -Wrestrict)
        const fs::path file = dir.path() / (std::to_string(i++) + ".pfm");
        writeBytes(file, c.bytes);
        const std::string m = errorOf([&] { (void)readPfm(file); });
        EXPECT_TRUE(contains(m, file.string()) && contains(m, c.mention))
            << "'" << c.mention << "' expected in: " << m;
    }
}

TEST(ImageIO, PfmTruncatedOrOverlongDataIsRefused) {
    tsfsl::test::ScratchDir dir("img");
    const std::string header = "PF\n4 4\n-1.0\n"; // 12 bytes, then 4 * 4 * 3 floats = 192 bytes
    const std::string data = bytesOf(std::vector<float>(48, 0.5f), false);
    const fs::path file = dir.path() / "t.pfm";
    for (std::size_t keep : {std::size_t{0}, std::size_t{100}, std::size_t{191}}) {
        writeBytes(file, header + data.substr(0, keep));
        const std::string m = errorOf([&] { (void)readPfm(file); });
        EXPECT_TRUE(contains(m, file.string()) && contains(m, "byte 12") && contains(m, "192"))
            << m;
    }
    writeBytes(file, header + data + "x");
    const std::string m = errorOf([&] { (void)readPfm(file); });
    EXPECT_TRUE(contains(m, "byte 12") && contains(m, "193")) << m;
    writeBytes(file, header + data);
    EXPECT_EQ(readPfm(file).pixels.size(), 48u);
}

TEST(ImageIO, PfmHugeDeclaredSizeIsRefusedBeforeAllocating) {
    tsfsl::test::ScratchDir dir("img");
    const fs::path file = dir.path() / "huge.pfm";
    // 120 GB, and one whose byte count overflows 64 bits (2e9 * 2e9 * 12)
    for (const char* header : {"PF\n100000 100000\n-1\n", "PF\n2000000000 2000000000\n-1\n"}) {
        writeBytes(file, header + bytesOf(std::vector<float>(30, 1.0f), false));
        gLargest = 0;
        const std::string m = errorOf([&] { (void)readPfm(file); });
        EXPECT_TRUE(contains(m, file.string()) && contains(m, "declares")) << m;
        EXPECT_LT(gLargest.load(), std::size_t{1} << 20) << header;
    }
}

TEST(ImageIO, WritesAreAtomicAndLeaveNoTemporaryFiles) {
    tsfsl::test::ScratchDir dir("img");
    const FloatImage a = gradient(8, 8, 3), b = gradient(3, 2, 1);
    writePng(dir.path() / "a.png", a.width, a.height, 3, a.pixels);
    writePfm(dir.path() / "a.pfm", a);
    // overwriting replaces the old image
    writePng(dir.path() / "a.png", b.width, b.height, 1, b.pixels);
    writePfm(dir.path() / "a.pfm", b);
    EXPECT_EQ(readPng(dir.path() / "a.png").width, 3);
    EXPECT_EQ(readPfm(dir.path() / "a.pfm").pixels, b.pixels);
    EXPECT_EQ(tsfsl::test::fileNames(dir.path()), (std::vector<std::string>{"a.pfm", "a.png"}));

    // a target that is a directory: the rename fails, the temporary file is removed
    fs::create_directory(dir.path() / "taken.png");
    std::string m = errorOf([&] { writePng(dir.path() / "taken.png", 3, 2, 1, b.pixels); });
    EXPECT_TRUE(contains(m, "taken.png") && contains(m, "rename")) << m;
    m = errorOf([&] { writePfm(dir.path() / "taken.png", b); });
    EXPECT_TRUE(contains(m, "taken.png")) << m;
    EXPECT_EQ(tsfsl::test::fileNames(dir.path()),
              (std::vector<std::string>{"a.pfm", "a.png", "taken.png"}));
    EXPECT_TRUE(fs::is_empty(dir.path() / "taken.png"));

    // a directory that does not exist, and a "directory" that is a file
    const fs::path missing = dir.path() / "no-such-dir" / "x.png";
    m = errorOf([&] { writePng(missing, 3, 2, 1, b.pixels); });
    EXPECT_TRUE(contains(m, missing.string()) && contains(m, "No such file")) << m;
    const fs::path underFile = dir.path() / "a.pfm" / "x.pfm";
    m = errorOf([&] { writePfm(underFile, b); });
    EXPECT_TRUE(contains(m, underFile.string()) && contains(m, "Not a directory")) << m;

    // a directory without write permission (root writes anyway: checked only for others)
    if (::geteuid() != 0) {
        const fs::path ro = dir.path() / "ro";
        fs::create_directory(ro);
        fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
        m = errorOf([&] { writePfm(ro / "x.pfm", b); });
        EXPECT_TRUE(contains(m, (ro / "x.pfm").string()) && contains(m, "Permission denied")) << m;
        fs::permissions(ro, fs::perms::owner_all);
        EXPECT_TRUE(fs::is_empty(ro));
    }
}

TEST(ImageIO, BadShapesAreRefused) {
    const std::vector<float> px(12, 0.5f);
    EXPECT_THROW(writePng("unused.png", 2, 2, 2, px), std::invalid_argument);
    EXPECT_THROW(writePng("unused.png", 2, 2, 1, px), std::invalid_argument);
    EXPECT_THROW(writePng("unused.png", 0, 2, 3, px), std::invalid_argument);
    EXPECT_THROW(writePfm("unused.pfm", FloatImage{2, 2, 1, px}), std::invalid_argument);
    EXPECT_THROW(writePfm("unused.pfm", FloatImage{-2, -2, 3, px}), std::invalid_argument);
    EXPECT_FALSE(fs::exists("unused.png"));
    EXPECT_FALSE(fs::exists("unused.pfm"));
}

} // namespace
