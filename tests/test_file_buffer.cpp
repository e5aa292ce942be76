// FileBuffer (converters/src): a mapped input that another process truncates while it is parsed
// ends in an error naming the file, not in SIGBUS (issue 18): the handler puts zeros where the
// pages went, and readWhole() reports the file.
#include "FileBuffer.hpp"
#include "support/ScratchDir.hpp"
#include "tsfsl/converters/ImportError.hpp"

#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <string>
#include <sys/mman.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using namespace tsfsl::detail;

// A file of `bytes` bytes, none of them zero.
fs::path writeFile(const fs::path& f, std::size_t bytes) {
    std::ofstream(f, std::ios::binary) << std::string(bytes, 'x');
    return f;
}

TEST(FileBuffer, ATruncatedMappingReadsZerosAndIsNamed) {
    tsfsl::test::ScratchDir dir("filebuffer");
    const fs::path f = writeFile(dir.path() / "points", 10 << 20); // 10 MB: many pages
    {
        FileBuffer buf = FileBuffer::require(f);
        ASSERT_EQ(buf.size(), std::size_t{10} << 20);
        fs::resize_file(f, 4096); // another process truncates it while we parse
        // Past the new end: zeros, where a mapping alone would raise SIGBUS.
        std::size_t zeros = 0;
        for (std::size_t i = 0; i < buf.size(); i += 4096)
            zeros += buf.data()[i] == '\0';
        EXPECT_EQ(buf.data()[0], 'x');
        EXPECT_EQ(zeros, buf.size() / 4096 - 1);
    }
    EXPECT_EQ(takeTruncatedFile(), f); // noted when the buffer went
    EXPECT_EQ(takeTruncatedFile(), std::nullopt);
}

TEST(FileBuffer, ReadWholeNamesATruncatedFile) {
    tsfsl::test::ScratchDir dir("filebuffer");
    const fs::path f = writeFile(dir.path() / "faces", 1 << 20);
    // untouched: what the reader returns
    EXPECT_EQ(readWhole([&] { return FileBuffer::require(f).size(); }), std::size_t{1} << 20);
    // truncated meanwhile: an ImportError naming the file, whether the reader returns ...
    const auto parse = [&](bool fail) {
        FileBuffer buf = FileBuffer::require(f);
        fs::resize_file(f, 0);
        volatile char last = buf.data()[buf.size() - 1];
        (void)last;
        if (fail) throw tsfsl::ImportError::atByte(f, 12, "expected a number, found '\\0'");
        return 1;
    };
    for (const bool fail : {false, true}) { // ... or fails on the zeros
        writeFile(f, 1 << 20);
        try {
            (void)readWhole([&] { return parse(fail); });
            ADD_FAILURE() << "no error";
        } catch (const tsfsl::ImportError& e) {
            EXPECT_NE(std::string(e.what()).find(f.string() + ": the file was truncated"),
                      std::string::npos)
                << e.what();
        }
    }
}

// A SIGBUS in a mapping that is no FileBuffer's still ends the process (the handler passes it on).
TEST(FileBufferDeathTest, OtherMappingsStillFault) {
    tsfsl::test::ScratchDir dir("filebuffer");
    const fs::path f = writeFile(dir.path() / "other", 1 << 16);
    (void)FileBuffer::require(f); // the handler is installed
    EXPECT_DEATH(
        {
            const int fd = ::open(f.c_str(), O_RDONLY);
            auto* p = static_cast<volatile char*>(
                ::mmap(nullptr, 1 << 16, PROT_READ, MAP_PRIVATE, fd, 0));
            ::ftruncate(::open(f.c_str(), O_WRONLY), 0);
            (void)p[8192];
        },
        "");
}

} // namespace
