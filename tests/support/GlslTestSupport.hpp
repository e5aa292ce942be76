// Helpers of the GL tests that run a GLSL copy against its C++ original (test_glsl_*.cpp): buffer
// packing, the mutants' text replacement and the `precise` text check.
#pragma once

#include "tsfsl/viewer/ShaderProgram.hpp"

#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

namespace tsfsl::test::glsl {

// A vector's bytes as 32-bit words, for a StorageBuffer (doubles: two words each).
template <class T> std::vector<std::uint32_t> asWords(const std::vector<T>& v) {
    std::vector<std::uint32_t> w(v.size() * sizeof(T) / 4);
    std::memcpy(w.data(), v.data(), w.size() * 4);
    return w;
}

// `text` with `from` replaced by `to` (every occurrence if `all`); false if `from` is not there,
// so that a renamed line does not leave a mutant silently unmutated.
inline bool replaceText(std::string& text, const std::string& from, const std::string& to,
                        bool all) {
    std::size_t at = text.find(from);
    if (at == std::string::npos) return false;
    while (at != std::string::npos) {
        text.replace(at, from.size(), to);
        at = all ? text.find(from, at + to.size()) : std::string::npos;
    }
    return true;
}

// The lines of `glsl` that declare a double or dvec3 local with an initialiser without
// `precise`, or call fma(): what would let a compiler that fuses break the C++'s rounding (see
// RayFaceIntersection.glsl).
inline std::vector<std::string> impreciseLines(const std::string& glsl) {
    std::vector<std::string> bad;
    std::istringstream in(glsl);
    for (std::string line; std::getline(in, line);) {
        const std::string code = line.substr(0, line.find("//"));
        const std::size_t first = code.find_first_not_of(' ');
        if (first == std::string::npos) continue;
        const std::string s = code.substr(first);
        const bool declares = s.starts_with("double ") || s.starts_with("dvec3 ");
        if ((declares && s.find(" = ") != std::string::npos) || s.find("fma(") != std::string::npos)
            bad.push_back(line);
    }
    return bad;
}

} // namespace tsfsl::test::glsl
