// The lexical level of a Fluent mesh file: Scheme-like S-expressions "(index (header) (data))"
// with hex numbers, strings and binary sections that end in "End of Binary Section N)". Where a
// position is and how it is named in errors (a line in text, a byte offset once binary data have
// started) lives here too, so that FluentSections.cpp and FluentReader.cpp are about the sections
// only.
// Internal to converters/.
#pragma once

#include "TextScanner.hpp"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace tsfsl::detail::fluent {

// What ends a number or word in Fluent's S-expressions; a decimal (a section index, a zone id)
// may also run into a string, as in (1"header").
inline constexpr CharClass kDelim = charClass("()", kBlank);
inline constexpr CharClass kDecimalEnd = charClass("\"", kDelim);

inline bool isDelim(char c) {
    return isIn(kDelim, c);
}
inline const char* scanHex(const char* p, const char* e, std::uint64_t& v) {
    return detail::scanHex(p, e, v, kDelim);
}
inline const char* scanDecimal(const char* p, const char* e, std::uint64_t& v) {
    return scanUnsigned(p, e, v, kDecimalEnd);
}
inline const char* scanDouble(const char* p, const char* e, double& v) {
    return detail::scanDouble(p, e, v, kDelim);
}

inline constexpr std::string_view kBinaryEnd = "End of Binary Section";

// The trailer of a binary section at p: [blanks] ')' [blanks] "End of Binary Section" [blanks]
// index [blanks] ')'. Returns the position after the final ')', or nullptr.
const char* binaryTrailer(const char* p, const char* e, int index);
// The next "End of Binary Section" at or after p, or nullptr.
const char* findBinaryEnd(const char* p, const char* e);

// A Fluent index as the file spells it (hex) and as people count (decimal): "0x1f4 (500)".
std::string idx(std::int64_t v);

// The file being read.
struct Src {
    const char* b = nullptr;
    const char* e = nullptr;
    std::filesystem::path file;
    const char* firstBinary = nullptr; // start of the first binary data, if any

    [[nodiscard]] std::int64_t offset(const char* p) const { return p - b; }
    [[nodiscard]] std::int64_t lineOf(const char* p) const {
        return 1 + std::count(b, std::min(p, e), '\n');
    }
    // Where p is, for people: a line in text, a byte offset after binary data started (lines
    // mean little there).
    [[nodiscard]] std::string where(const char* p) const;
    [[noreturn]] void fail(const char* p, const std::string& what) const;
    [[noreturn]] void failByte(const char* p, const std::string& what) const;
    // What stands at p, for "expected X, found Y".
    [[nodiscard]] std::string describe(const char* p) const;
};

// The section a parser is in, for messages: "(13 ...) section at line 12".
struct Section {
    int index = 0;
    const char* at = nullptr; // its '('
};

std::string sectionName(const Src& s, const Section& sec);

// A hex (or decimal) number after blanks; on failure explains that `what` was expected.
std::uint64_t readHex(const Src& s, const char*& p, const std::string& what);
std::uint64_t readDecimal(const Src& s, const char*& p, const std::string& what);

// Expects c after blanks; the message (built only on failure: finding a line is a scan) names
// what c does, in `sec` if given.
void expectChar(const Src& s, const char*& p, char c, std::string_view what,
                const Section* sec = nullptr);

// A "..." string at p (after blanks), backslash escapes kept as written.
std::string_view readString(const Src& s, const char*& p);

// Skips to the ')' that closes `depth` open lists, over nested lists and strings (which may hold
// parentheses) and Scheme character literals such as #\( . Returns the position after it.
const char* skipBalanced(const Src& s, const char* p, int depth, const Section& sec);

// A binary section this reader does not use: its data may hold any byte, so it is skipped to its
// "End of Binary Section" trailer rather than by parentheses.
const char* skipBinarySection(const Src& s, const char* p, const Section& sec);

} // namespace tsfsl::detail::fluent
