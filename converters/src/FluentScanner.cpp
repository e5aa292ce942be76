// The lexical level of Fluent mesh files (see FluentScanner.hpp).
#include "FluentScanner.hpp"

#include "NumberText.hpp"
#include "tsfsl/converters/ImportError.hpp"

#include <cstdio>
#include <cstring>

namespace tsfsl::detail::fluent {

std::string idx(std::int64_t v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "0x%llx (%lld)", static_cast<unsigned long long>(v),
                  static_cast<long long>(v));
    return buf;
}

const char* binaryTrailer(const char* p, const char* e, int index) {
    p = skipBlanks(p, e);
    if (p == e || *p != ')') return nullptr;
    p = skipBlanks(p + 1, e);
    if (static_cast<std::size_t>(e - p) < kBinaryEnd.size() ||
        std::string_view(p, kBinaryEnd.size()) != kBinaryEnd)
        return nullptr;
    p = skipBlanks(p + kBinaryEnd.size(), e);
    std::uint64_t v = 0;
    const char* q = scanDecimal(p, e, v);
    if (!q || v != static_cast<std::uint64_t>(index)) return nullptr;
    p = skipBlanks(q, e);
    if (p == e || *p != ')') return nullptr;
    return p + 1;
}

const char* findBinaryEnd(const char* p, const char* e) {
    if (p >= e) return nullptr;
    const void* r =
        ::memmem(p, static_cast<std::size_t>(e - p), kBinaryEnd.data(), kBinaryEnd.size());
    return static_cast<const char*>(r);
}

std::string Src::where(const char* p) const {
    if (firstBinary && p > firstBinary) return "byte " + str(offset(p));
    return "line " + str(lineOf(p));
}
void Src::fail(const char* p, const std::string& what) const {
    if (firstBinary && p > firstBinary) throw ImportError::atByte(file, offset(p), what);
    throw ImportError::atLine(file, lineOf(p), what);
}
void Src::failByte(const char* p, const std::string& what) const {
    throw ImportError::atByte(file, offset(p), what);
}
std::string Src::describe(const char* p) const {
    if (p >= e) return "the end of the file";
    const auto c = static_cast<unsigned char>(*p);
    if (c == '(' || c == ')') return std::string("'") + *p + "'";
    if (c < 0x20 || c >= 0x7f) {
        char buf[16];
        std::snprintf(buf, sizeof buf, "byte 0x%02x", c);
        return buf;
    }
    const char* q = p;
    while (q != e && q - p < 24 && !isDelim(*q) && static_cast<unsigned char>(*q) >= 0x20 &&
           static_cast<unsigned char>(*q) < 0x7f)
        ++q;
    // (appended piecewise: "'" + std::string(p, q) trips GCC 12's false -Wrestrict, PR 105329)
    std::string out = "'";
    out.append(p, q).append("'");
    return out;
}

std::string sectionName(const Src& s, const Section& sec) {
    return "section (" + str(sec.index) + " ...) starting at " + s.where(sec.at);
}

std::uint64_t readHex(const Src& s, const char*& p, const std::string& what) {
    p = skipBlanks(p, s.e);
    std::uint64_t v = 0;
    const char* q = scanHex(p, s.e, v);
    if (!q) {
        if (p != s.e && hexDigit(*p) >= 0)
            s.fail(p, "bad hexadecimal number " + s.describe(p) + " where " + what +
                          " was expected (Fluent writes indices and counts in hex)");
        s.fail(p, "expected " + what + " (a hexadecimal number), found " + s.describe(p));
    }
    p = q;
    return v;
}

std::uint64_t readDecimal(const Src& s, const char*& p, const std::string& what) {
    p = skipBlanks(p, s.e);
    std::uint64_t v = 0;
    const char* q = scanDecimal(p, s.e, v);
    if (!q) s.fail(p, "expected " + what + " (a decimal number), found " + s.describe(p));
    p = q;
    return v;
}

void expectChar(const Src& s, const char*& p, char c, std::string_view what, const Section* sec) {
    p = skipBlanks(p, s.e);
    if (p == s.e || *p != c) [[unlikely]]
        s.fail(p, "expected " + std::string(what) +
                      (sec ? " of the " + sectionName(s, *sec) : std::string()) + ", found " +
                      s.describe(p));
    ++p;
}

std::string_view readString(const Src& s, const char*& p) {
    p = skipBlanks(p, s.e);
    const char* start = p;
    if (p == s.e || *p != '"') s.fail(p, "expected a string in quotes, found " + s.describe(p));
    ++p;
    while (p != s.e && *p != '"')
        p += (*p == '\\' && p + 1 != s.e) ? 2 : 1;
    if (p >= s.e) s.fail(start, "unterminated string: no closing '\"' before the end of the file");
    ++p;
    return {start + 1, static_cast<std::size_t>(p - start - 2)};
}

const char* skipBalanced(const Src& s, const char* p, int depth, const Section& sec) {
    const char* e = s.e;
    while (p != e) {
        const char c = *p;
        if (c == '(') {
            ++depth, ++p;
        } else if (c == ')') {
            ++p;
            if (--depth == 0) return p;
        } else if (c == '"') {
            const char* start = p++;
            while (p != e && *p != '"')
                p += (*p == '\\' && p + 1 != e) ? 2 : 1;
            if (p >= e)
                s.fail(start, "unterminated string in the " + sectionName(s, sec) +
                                  ": no closing '\"' before the end of the file");
            ++p;
        } else if (c == '#' && p + 1 != e && p[1] == '\\') {
            p = std::min(p + 3, e);
        } else {
            ++p;
        }
    }
    s.fail(sec.at, "the " + sectionName(s, sec) + " is not closed: " + str(depth) +
                       " ')' missing before the end of the file (unbalanced parentheses or a "
                       "truncated file)");
}

const char* skipBinarySection(const Src& s, const char* p, const Section& sec) {
    const char* m = findBinaryEnd(p, s.e);
    if (!m)
        s.fail(sec.at, "binary " + sectionName(s, sec) + " has no '" + std::string(kBinaryEnd) +
                           " " + str(sec.index) + ")' before the end of the file");
    const char* q = skipBlanks(m + kBinaryEnd.size(), s.e);
    std::uint64_t v = 0;
    const char* r = scanDecimal(q, s.e, v);
    if (!r) s.failByte(q, "expected the section index after '" + std::string(kBinaryEnd) + "'");
    r = skipBlanks(r, s.e);
    if (r == s.e || *r != ')')
        s.failByte(r, "expected ')' after '" + std::string(kBinaryEnd) + " " + str(v) + "'");
    return r + 1;
}

} // namespace tsfsl::detail::fluent
