// Reading and validating .tsfsl files (formats/tsfsl-format.md, "What a reader checks").
// Everything is checked before anything is handed out: a corrupt, truncated or hostile file gives
// a FormatError, never a crash, a hang, or an allocation larger than the file.
#pragma once

#include "tsfsl/formats/TsfslFormat.hpp"

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace tsfsl::format {

// A file or brick that breaks the specification. what() is "<where>: <what>", for people, e.g.
//   "m.tsfsl: byte 1234: section 17 (words of brick 3): checksum mismatch (stored 0x…, computed
//   0x…)" "m.tsfsl: byte 9408: section 9 (words of brick 3): word 812: back link 999999 does not
//   land …"
// offset(): from readTsfsl the byte offset in the file; from validateBrick the word address
// (or, for the other arrays of a brick, the element index).
class FormatError : public std::runtime_error {
public:
    FormatError(std::string where, std::uint64_t offset, std::string what);
    [[nodiscard]] std::uint64_t offset() const noexcept { return offset_; }

private:
    std::uint64_t offset_;
};

// Reads and validates a whole file. Throws FormatError for a file that breaks the specification,
// std::runtime_error (with the OS error text) when it cannot be read at all.
[[nodiscard]] TsfslFile readTsfsl(const std::string& path);

// The same from memory; `name` stands for the file in messages.
[[nodiscard]] TsfslFile readTsfsl(const void* data, std::size_t size, const std::string& name);

// Every check of one brick (its header values, array sizes, positions, TSFSL array, face cycles,
// boundary face list, cell ids, fields and their ranges), as readTsfsl does it; `where` starts
// every message (e.g. "m.tsfsl: brick 3"). nFields must equal fields.size() (else
// std::invalid_argument). Throws FormatError.
void validateBrick(const Brick& brick, std::size_t nFields, const std::vector<FieldInfo>& fields,
                   const std::string& where);

} // namespace tsfsl::format
