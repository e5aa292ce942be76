// ImportError: the one exception every importer throws for bad input. Its message names the file,
// where in it (a 1-based line for text, a 0-based byte offset for binary data) and what was
// expected, e.g.
//   case/constant/polyMesh/faces:1234: expected ')' closing the list of 567 faces, found 'x'
//   case/constant/polyMesh/points: byte 1048: binary list of 100 vectors needs 2400 bytes, 512 left
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace tsfsl {

class ImportError : public std::runtime_error {
public:
    enum class Where : std::uint8_t { File, Line, Byte };

    ImportError(std::filesystem::path file, Where where, std::int64_t position, std::string what);

    static ImportError atLine(const std::filesystem::path& file, std::int64_t line,
                              std::string what) {
        return {file, Where::Line, line, std::move(what)};
    }
    static ImportError atByte(const std::filesystem::path& file, std::int64_t offset,
                              std::string what) {
        return {file, Where::Byte, offset, std::move(what)};
    }
    static ImportError inFile(const std::filesystem::path& file, std::string what) {
        return {file, Where::File, 0, std::move(what)};
    }

    [[nodiscard]] const std::filesystem::path& file() const { return file_; }
    [[nodiscard]] Where where() const { return where_; }
    [[nodiscard]] std::int64_t position() const { return position_; }
    [[nodiscard]] const std::string& what_expected() const { return detail_; }

private:
    std::filesystem::path file_;
    Where where_;
    std::int64_t position_;
    std::string detail_;
};

} // namespace tsfsl
