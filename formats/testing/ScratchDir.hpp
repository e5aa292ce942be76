// Test support: a scratch directory under the working directory (the build tree under ctest),
// named after the running test, removed at its end. Like tests/TestSupport.hpp's, but without
// libmesh (the format tests link tsfsl::format alone). Header-only.
#pragma once

#include <filesystem>
#include <gtest/gtest.h>
#include <random>
#include <string>
#include <system_error>

namespace tsfsl::format::testing {

class ScratchDir {
public:
    explicit ScratchDir(const std::string& prefix) {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "x";
        for (char& c : name)
            if (c == '/') c = '_';
        path_ = std::filesystem::current_path() /
                (prefix + "-" + name + "-" + std::to_string(std::random_device{}()));
        std::filesystem::remove_all(path_);
        std::filesystem::create_directories(path_);
    }
    ~ScratchDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;
    [[nodiscard]] const std::filesystem::path& path() const { return path_; }

private:
    std::filesystem::path path_;
};

} // namespace tsfsl::format::testing
