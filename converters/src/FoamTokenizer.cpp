#include "FoamTokenizer.hpp"

#include "ByteOrder.hpp"

#include <algorithm>
#include <charconv>
#include <vector>

namespace tsfsl::detail {

namespace {

bool isWordChar(char c) {
    switch (c) {
    case ' ':
    case '\t':
    case '\n':
    case '\r':
    case '\f':
    case '\v':
    case '"':
    case '\'':
    case ';':
    case '{':
    case '}':
    case '[':
    case ']':
        return false;
    default:
        return static_cast<unsigned char>(c) >= 0x20 && c != 0x7f;
    }
}

// Parses "LSB;label=32;scalar=64" (any order, parts optional).
void parseArch(FoamHeader& h, const FoamTokenizer& tok, std::size_t archPos) {
    std::string_view rest = h.arch;
    bool msb = false;
    while (!rest.empty()) {
        const std::size_t semi = rest.find(';');
        std::string_view part = rest.substr(0, semi);
        rest = semi == std::string_view::npos ? std::string_view{} : rest.substr(semi + 1);
        while (!part.empty() && part.front() == ' ')
            part.remove_prefix(1);
        while (!part.empty() && part.back() == ' ')
            part.remove_suffix(1);
        if (part.empty()) continue;
        if (part == "LSB")
            msb = false;
        else if (part == "MSB")
            msb = true;
        else if (part.starts_with("label=") || part.starts_with("scalar=")) {
            const bool isLabel = part.starts_with("label=");
            const std::string_view num = part.substr(isLabel ? 6 : 7);
            int bits = 0;
            const auto r = std::from_chars(num.data(), num.data() + num.size(), bits);
            if (r.ec != std::errc() || r.ptr != num.data() + num.size() ||
                (bits != 32 && bits != 64))
                tok.fail(archPos,
                         "unsupported arch \"" + h.arch + "\": expected " +
                             (isLabel ? "label=32 or label=64" : "scalar=32 or scalar=64"));
            (isLabel ? h.labelBits : h.scalarBits) = bits;
        } else {
            tok.fail(archPos, "unsupported arch \"" + h.arch + "\": unknown part '" +
                                  std::string(part) + "' (expected LSB|MSB, label=N, scalar=N)");
        }
    }
    h.swapBytes = msb != kBigEndianHost;
}

} // namespace

void FoamTokenizer::skipComment() {
    const std::size_t start = pos();
    if (p_[1] == '/') {
        p_ += 2;
        while (p_ != end_ && *p_ != '\n')
            ++p_;
        return;
    }
    p_ += 2;
    for (;;) {
        const char* star = std::find(p_, end_, '*');
        if (star == end_ || star + 1 == end_) fail(start, "unterminated /* comment");
        p_ = star + 1;
        if (*p_ == '/') {
            ++p_;
            return;
        }
    }
}

std::int64_t FoamTokenizer::lineAt(std::size_t offset) const {
    offset = std::min(offset, size());
    return 1 + std::count(begin_, begin_ + offset, '\n');
}

std::string FoamTokenizer::describeAt(std::size_t offset) const {
    if (offset >= size()) return "end of file";
    const char* s = begin_ + offset;
    const auto c = static_cast<unsigned char>(*s);
    if (c < 0x20 || c >= 0x7f) {
        static constexpr char kHex[] = "0123456789abcdef";
        std::string out = "byte 0x";
        out += kHex[c >> 4];
        out += kHex[c & 15];
        return out;
    }
    const char* e = s;
    if (kFoamDelim[c] && c != '"') {
        e = s + 1;
    } else {
        while (e != end_ && e - s < 32 && !isIn(kFoamDelim, *e) &&
               static_cast<unsigned char>(*e) >= 0x20 && static_cast<unsigned char>(*e) < 0x7f)
            ++e;
        if (e == s) e = s + 1;
    }
    std::string out = "'";
    out.append(s, e);
    if (e != end_ && e - s == 32 && !isIn(kFoamDelim, *e)) out += "...";
    out += "'";
    return out;
}

void FoamTokenizer::fail(std::size_t offset, const std::string& what) const {
    if (binaryPositions_) throw ImportError::atByte(file_, static_cast<std::int64_t>(offset), what);
    throw ImportError::atLine(file_, lineAt(offset), what);
}

void FoamTokenizer::failExpected(std::string_view what) {
    skipSpace();
    fail(pos(), "expected " + std::string(what) + ", found " + describeAt(pos()));
}

std::string_view FoamTokenizer::tryWord() {
    skipSpace();
    const char* s = p_;
    if (s == end_ || !isWordChar(*s) || *s == '(' || *s == ')') return {};
    // Like OpenFOAM, something that starts like a number is a word only if it is not one
    // ("1stWall" is a word, "1e5" is not).
    if (static_cast<unsigned>(*s - '0') < 10u || *s == '-' || *s == '+' || *s == '.') {
        std::int64_t l;
        double d;
        if (tryLabel(l) || tryScalar(d)) {
            p_ = s;
            return {};
        }
    }
    int depth = 0;
    while (s != end_ && isWordChar(*s)) {
        if (*s == '(')
            ++depth;
        else if (*s == ')' && --depth < 0)
            break;
        else if (*s == '/' && s + 1 != end_ && (s[1] == '/' || s[1] == '*'))
            break;
        ++s;
    }
    std::string_view w(p_, static_cast<std::size_t>(s - p_));
    p_ = s;
    return w;
}

std::string_view FoamTokenizer::readWord(std::string_view what) {
    const std::string_view w = tryWord();
    if (w.empty()) failExpected(what);
    return w;
}

std::string_view FoamTokenizer::readString(std::string_view what) {
    skipSpace();
    if (p_ == end_ || *p_ != '"') failExpected(what);
    const std::size_t start = pos();
    const char* s = p_ + 1;
    while (s != end_ && *s != '"') {
        if (*s == '\\' && s + 1 != end_) ++s;
        ++s;
    }
    if (s == end_) fail(start, "unterminated string (expected a closing '\"')");
    std::string_view content(p_ + 1, static_cast<std::size_t>(s - p_ - 1));
    p_ = s + 1;
    return content;
}

FoamHeader FoamTokenizer::readHeader() {
    FoamHeader h;
    const std::string_view kw = tryWord();
    if (kw != "FoamFile") {
        if (!kw.empty()) p_ -= kw.size();
        failExpected("the 'FoamFile' header dictionary");
    }
    expectChar('{', "'{' opening the FoamFile header");
    bool haveFormat = false, haveClass = false;
    std::size_t archPos = 0;
    for (;;) {
        if (tryChar('}')) break;
        const std::string_view key = tryWord();
        if (key.empty()) failExpected("a FoamFile header keyword or '}'");
        skipSpace();
        const std::size_t valuePos = pos();
        std::string value;
        if (peek() == '"') {
            value = readString("a string");
        } else {
            // Header values are single tokens: numbers such as `version 2.0` or words, which
            // may hold brackets (`object mag(U);`, as postProcess writes).
            const char* s = p_;
            while (s != end_ && isWordChar(*s))
                ++s;
            if (s == p_) failExpected("a value for FoamFile entry '" + std::string(key) + "'");
            value.assign(p_, s);
            p_ = s;
        }
        expectChar(';', "';' after FoamFile entry '" + std::string(key) + "'");
        if (key == "format") {
            if (value == "ascii")
                h.binary = false;
            else if (value == "binary")
                h.binary = true;
            else
                fail(valuePos, "expected format ascii or binary, found '" + value + "'");
            haveFormat = true;
        } else if (key == "class") {
            h.foamClass = value;
            haveClass = true;
        } else if (key == "arch") {
            h.arch = value;
            archPos = valuePos;
        } else if (key == "note") {
            h.note = value;
            h.notePos = valuePos;
        } else if (key == "object") {
            h.object = value;
        }
    }
    if (!haveFormat)
        fail(pos(), "FoamFile header has no 'format' entry (expected ascii or binary)");
    if (!haveClass) fail(pos(), "FoamFile header has no 'class' entry");
    if (!h.arch.empty()) parseArch(h, *this, archPos);
    binaryPositions_ = h.binary;
    return h;
}

void FoamTokenizer::checkCountFits(std::int64_t count, std::size_t minBytes, std::string_view noun,
                                   std::size_t countPos) {
    if (count < 0) fail(countPos, "negative list size " + std::to_string(count));
    const std::size_t left = remaining();
    if (static_cast<std::uint64_t>(count) > left / std::max<std::size_t>(minBytes, 1))
        fail(countPos, "list of " + std::to_string(count) + " " + std::string(noun) +
                           " needs at least " + std::to_string(minBytes) +
                           " bytes each, but only " + std::to_string(left) +
                           " bytes are left in the file");
}

const char* FoamTokenizer::readBinaryBlock(std::int64_t count, std::size_t itemBytes,
                                           std::string_view noun, std::string_view archWhat,
                                           std::size_t altItemBytes, std::string_view altArchWhat) {
    const std::string what = "binary list of " + std::to_string(count) + " " + std::string(noun);
    skipSpace();
    if (count == 0) {
        // OpenFOAM writes an empty binary list as just its size; "()" is accepted too.
        if (p_ != end_ && *p_ == '(') {
            ++p_;
            if (p_ == end_ || *p_ != ')')
                fail(pos(),
                     "expected ')' closing the empty " + what + ", found " + describeAt(pos()));
            ++p_;
        }
        return p_;
    }
    if (p_ == end_ || *p_ != '(')
        fail(pos(), "expected '(' opening the " + what + ", found " + describeAt(pos()));
    const std::size_t open = pos();
    ++p_;
    const std::size_t left = remaining();
    const auto n = static_cast<std::uint64_t>(count);
    const bool fits = n <= (left - std::min<std::size_t>(left, 1)) / itemBytes;
    const std::size_t bytes = fits ? n * itemBytes : 0;
    if (fits && p_[bytes] == ')') {
        const char* data = p_;
        p_ += bytes + 1;
        return data;
    }
    // The block does not end where the header says: tell a lying arch apart from a cut file.
    checkArchMismatch(open, n, itemBytes, noun, archWhat, altItemBytes, altArchWhat);
    if (!fits)
        fail(open, what + " (" + std::string(archWhat) + ") needs " +
                       (n > UINT64_MAX / itemBytes ? std::string("more than 2^64")
                                                   : std::to_string(n * itemBytes)) +
                       " bytes plus ')', only " + std::to_string(left) + " bytes are left");
    fail(open + 1 + bytes, "expected ')' closing the " + what + " (" + std::string(archWhat) +
                               ", " + std::to_string(bytes) + " bytes), found " +
                               describeAt(open + 1 + bytes));
}

void FoamTokenizer::checkArchMismatch(std::size_t open, std::uint64_t n, std::size_t itemBytes,
                                      std::string_view noun, std::string_view archWhat,
                                      std::size_t altItemBytes,
                                      std::string_view altArchWhat) const {
    if (altItemBytes == 0 || open >= size() || begin_[open] != '(') return;
    const std::size_t left = size() - open - 1; // bytes after '('
    if (n == 0 || n > (left - std::min<std::size_t>(left, 1)) / altItemBytes) return;
    const std::size_t altBytes = n * altItemBytes;
    const char* data = begin_ + open + 1;
    if (data[altBytes] != ')') return;
    // Raw data may hold a ')' byte by chance; a real end is followed by text.
    const bool endsThere =
        altBytes + 1 == left || isIn(kBlank, data[altBytes + 1]) || data[altBytes + 1] == ';';
    if (!endsThere) return;
    fail(open, "binary list of " + std::to_string(n) + " " + std::string(noun) +
                   ": the header's arch says " + std::string(archWhat) + " (" +
                   std::to_string(itemBytes) + " bytes each, " +
                   (n > UINT64_MAX / itemBytes ? std::string("too many")
                                               : std::to_string(n * itemBytes)) +
                   " bytes) but the block is " + std::to_string(altBytes) + " bytes long, as for " +
                   std::string(altArchWhat));
}

void FoamTokenizer::checkBinaryFits(std::int64_t count, std::size_t itemBytes,
                                    std::string_view noun, std::string_view archWhat,
                                    std::size_t altItemBytes, std::string_view altArchWhat,
                                    std::size_t countPos) {
    if (count >= 0 && static_cast<std::uint64_t>(count) <= remaining() / itemBytes) return;
    if (count > 0) {
        const char* save = p_;
        skipSpace();
        const std::size_t open = pos();
        p_ = save;
        checkArchMismatch(open, static_cast<std::uint64_t>(count), itemBytes, noun, archWhat,
                          altItemBytes, altArchWhat);
    }
    checkCountFits(count, itemBytes, noun, countPos);
}

void FoamTokenizer::expectEnd(std::string_view after) {
    if (!atEnd())
        fail(pos(),
             "expected end of file after " + std::string(after) + ", found " + describeAt(pos()));
}

bool FoamTokenizer::skipBinaryListValue(std::string_view listType, std::int64_t count,
                                        const FoamHeader& header) {
    std::size_t components = 0;
    bool isLabel = false;
    const std::string_view inner =
        listType.size() > 6 ? listType.substr(5, listType.size() - 6) : std::string_view{};
    if (inner == "scalar")
        components = 1;
    else if (inner == "vector")
        components = 3;
    else if (inner == "sphericalTensor")
        components = 1;
    else if (inner == "symmTensor")
        components = 6;
    else if (inner == "tensor")
        components = 9;
    else if (inner == "label")
        components = 1, isLabel = true;
    else
        return false; // not raw in binary files (List<word>, ...): written as text
    const std::size_t item = components * (isLabel ? header.labelBytes() : header.scalarBytes());
    readBinaryBlock(count, item, std::string(inner) + " values",
                    isLabel ? "label=" + std::to_string(header.labelBits)
                            : "scalar=" + std::to_string(header.scalarBits),
                    0, {});
    return true;
}

void FoamTokenizer::skipBlock(const FoamHeader& header) {
    const std::size_t open = pos();
    expectChar('{', "'{'");
    for (;;) {
        if (tryChar('}')) return;
        if (atEnd()) fail(open, "unbalanced '{': no matching '}' before the end of the file");
        // Entries inside: a keyword (word or string) then its value.
        if (peek() == '"')
            readString("a keyword");
        else if (tryWord().empty())
            failExpected("a keyword or '}'");
        skipEntryValue(header);
    }
}

void FoamTokenizer::skipEntryValue(const FoamHeader& header) {
    if (peek() == '{') {
        skipBlock(header);
        return;
    }
    // Bracket stack, to report which opening bracket is unmatched.
    std::vector<std::pair<char, std::size_t>> open;
    std::string_view lastWord;
    for (;;) {
        skipSpace();
        if (p_ == end_) {
            if (!open.empty())
                fail(open.back().second, std::string("unbalanced '") + open.back().first +
                                             "': no matching bracket before the end of the file");
            failExpected("';' ending the entry");
        }
        const char c = *p_;
        const std::size_t at = pos();
        if (c == ';') {
            if (open.empty()) {
                ++p_;
                return;
            }
            const char close =
                open.back().first == '(' ? ')' : (open.back().first == '[' ? ']' : '}');
            fail(at, std::string("unbalanced '") + open.back().first + "': expected '" + close +
                         "' before the ';' ending the entry");
        }
        if (c == '(' || c == '[' || c == '{') {
            open.emplace_back(c, at);
            ++p_;
            continue;
        }
        if (c == ')' || c == ']' || c == '}') {
            const char want = c == ')' ? '(' : (c == ']' ? '[' : '{');
            if (open.empty())
                fail(at,
                     std::string("unbalanced '") + c + "': no matching '" + want + "' before it");
            if (open.back().first != want)
                fail(at, std::string("unbalanced '") + c + "': the innermost open bracket is '" +
                             open.back().first + "'");
            open.pop_back();
            ++p_;
            continue;
        }
        if (c == '"') {
            readString("a string");
            continue;
        }
        std::int64_t n = 0;
        if (tryLabel(n)) {
            // `List<T> N(<raw>)` in a binary file: the raw block may contain any byte.
            if (header.binary && lastWord.starts_with("List<") && peek() == '(') {
                if (n < 0) fail(at, "negative list size " + std::to_string(n));
                if (!skipBinaryListValue(lastWord, n, header)) {
                    lastWord = {};
                    continue; // its '(' opens a text list
                }
            }
            lastWord = {};
            continue;
        }
        double d = 0;
        if (tryScalar(d)) {
            lastWord = {};
            continue;
        }
        const std::string_view w = tryWord();
        if (w.empty()) failExpected("a value or ';'");
        lastWord = w;
    }
}

} // namespace tsfsl::detail
