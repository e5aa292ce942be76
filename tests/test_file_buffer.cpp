// FileBuffer (converters/src): an input file is read, not mapped, so that another process
// truncating it while it is parsed cannot end the import with SIGBUS (issue 18); the lines of
// released bytes still count in error positions.
#include "FileBuffer.hpp"
#include "support/ScratchDir.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <string>

namespace {

namespace fs = std::filesystem;
using tsfsl::detail::FileBuffer;

std::string lines(int n) {
    std::string s;
    for (int i = 0; i < n; ++i)
        s += "line " + std::to_string(i + 1) + " of the file, padded to some length\n";
    return s;
}

TEST(FileBuffer, TruncatedAfterOpeningStillReadsWhole) {
    tsfsl::test::ScratchDir dir("filebuffer");
    const fs::path f = dir.path() / "points";
    const std::string text = lines(200000); // ~10 MB: many pages
    std::ofstream(f, std::ios::binary) << text;
    FileBuffer buf = FileBuffer::require(f);
    fs::resize_file(f, 0); // another process truncates it while we parse
    ASSERT_EQ(buf.size(), text.size());
    // A mapping of the file would fault (SIGBUS) on the first page touched from here.
    EXPECT_TRUE(buf.view() == text);
}

TEST(FileBuffer, LinesOfReleasedBytesStillCount) {
    tsfsl::test::ScratchDir dir("filebuffer");
    const fs::path f = dir.path() / "faces";
    const std::string text = lines(100000);
    std::ofstream(f, std::ios::binary) << text;
    FileBuffer buf = FileBuffer::require(f);
    const std::size_t at = text.find("line 90000 ");
    const std::size_t half = text.size() / 2;
    buf.release(half);                // its pages go (they read as zeros now) ...
    buf.release(half / 2);            // (an earlier offset releases nothing more)
    EXPECT_EQ(buf.lineAt(at), 90000); // ... but their lines are counted
    EXPECT_EQ(buf.lineAt(text.size()), 100001);
    EXPECT_TRUE(buf.view().substr(at, 11) == "line 90000 ");
}

} // namespace
