// The checks of one brick, shared by validateBrick, readTsfsl and the writer. A fault names the
// array and the element at fault, so that the reader can turn it into a byte offset in the file.
// Internal to formats/.
#pragma once

#include "tsfsl/formats/TsfslFormat.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace tsfsl::format::detail {

enum class BrickPlace {
    Header,
    Positions,
    Words,
    BoundaryFaces,
    CellIds,
    FieldValues,
    FieldRanges
};

struct BrickFault {
    BrickPlace place = BrickPlace::Header;
    std::uint32_t field = 0; // FieldValues, FieldRanges
    std::uint64_t index = 0; // Header: byte in the header record; Positions: vertex; Words: word
                             // address; the other arrays: element
    std::string what;
};

// Throws BrickFault (only that) at the first violation.
void checkBrick(const Brick& brick, const std::vector<FieldInfo>& fields);

// "word 812", "vertex 5", "header", "boundary face entry 3", "cell 7", "field 'p' value 9", …
[[nodiscard]] std::string placeText(const BrickFault& fault, const std::vector<FieldInfo>& fields);

} // namespace tsfsl::format::detail
