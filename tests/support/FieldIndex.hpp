// The index of a field of a .tsfsl file by name, for the render tests (throws for a name the file
// does not have, so a test asking for a missing field fails where it asks).
#pragma once

#include "tsfsl/formats/TsfslFormat.hpp"

#include <cstddef>
#include <stdexcept>
#include <string>

namespace tsfsl::test {

inline std::size_t fieldIndex(const format::TsfslFile& f, const std::string& name) {
    for (std::size_t i = 0; i < f.fields.size(); ++i)
        if (f.fields[i].name == name) return i;
    throw std::runtime_error("no field " + name);
}

} // namespace tsfsl::test
