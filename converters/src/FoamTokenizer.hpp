// FoamTokenizer: a cursor over an OpenFOAM file held in memory (see FileBuffer).
//
// It reads the `FoamFile` header dictionary and then hands out tokens on demand: numbers (labels
// via a hand-rolled integer scanner, scalars via TextScanner.hpp), words, strings, punctuation and
// raw binary list blocks `N(<bytes>)`. Whitespace and C/C++ comments are skipped between tokens.
//
// The hot paths (`tryLabel`, `tryScalar`, `skipSpace`) are inline and allocate nothing; messages
// are only built when something is wrong. Positions are kept as byte offsets; an error converts
// one into a 1-based line number (ASCII files, and every header) or reports the byte offset
// itself (after the header of a binary file, where raw bytes make line numbers meaningless).
#pragma once

#include "TextScanner.hpp"
#include "tsfsl/converters/ImportError.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace tsfsl::detail {

// The parts of a `FoamFile { ... }` header the importer uses.
struct FoamHeader {
    std::string foamClass; // e.g. "faceCompactList"
    std::string object;
    std::string note;
    std::string arch;        // verbatim, e.g. "LSB;label=32;scalar=64"
    std::size_t notePos = 0; // byte offset of the note's value, for errors about it
    bool binary = false;
    int labelBits = 32;     // from arch (32 if absent)
    int scalarBits = 64;    // from arch (64 if absent)
    bool swapBytes = false; // the file's byte order (LSB/MSB in arch) differs from this machine's

    [[nodiscard]] std::size_t labelBytes() const { return static_cast<std::size_t>(labelBits) / 8; }
    [[nodiscard]] std::size_t scalarBytes() const {
        return static_cast<std::size_t>(scalarBits) / 8;
    }
};

// Characters that end a number token in OpenFOAM's syntax.
inline constexpr CharClass kFoamDelim = charClass("(){}[];,\"/", kBlank);

class FoamTokenizer {
public:
    FoamTokenizer(const char* data, std::size_t size, std::filesystem::path file)
        : begin_(data), p_(data), end_(data + size), file_(std::move(file)) {}

    // Skips leading comments and parses the FoamFile dictionary. Afterwards error positions are
    // byte offsets if the header says `format binary`.
    FoamHeader readHeader();

    [[nodiscard]] const std::filesystem::path& file() const { return file_; }
    [[nodiscard]] std::size_t pos() const { return static_cast<std::size_t>(p_ - begin_); }
    [[nodiscard]] std::size_t size() const { return static_cast<std::size_t>(end_ - begin_); }
    [[nodiscard]] std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }
    [[nodiscard]] bool binaryPositions() const { return binaryPositions_; }
    // The raw cursor, for the fast paths of TextScanner.hpp; setCursor() must stay within the data.
    [[nodiscard]] const char* cursor() const { return p_; }
    [[nodiscard]] const char* dataEnd() const { return end_; }
    void setCursor(const char* p) { p_ = p; }

    // Skips whitespace and comments. An unterminated block comment is an error.
    void skipSpace() {
        for (;;) {
            p_ = skipBlanks(p_, end_);
            if (p_ == end_ || *p_ != '/' || p_ + 1 == end_ || (p_[1] != '/' && p_[1] != '*'))
                return;
            skipComment();
        }
    }
    // The next significant character ('\0' at the end of the data), not consumed.
    char peek() {
        skipSpace();
        return p_ == end_ ? '\0' : *p_;
    }
    [[nodiscard]] bool atEnd() {
        skipSpace();
        return p_ == end_;
    }
    // Consumes `c` if it is the next significant character.
    bool tryChar(char c) {
        skipSpace();
        if (p_ != end_ && *p_ == c) {
            ++p_;
            return true;
        }
        return false;
    }
    // Consumes `c` or fails with "expected <what>, found ...".
    void expectChar(char c, std::string_view what) {
        if (!tryChar(c)) failExpected(what);
    }

    // Reads an integer token. Values beyond int64 saturate to INT64_MAX / INT64_MIN so that the
    // caller's range check reports them. Returns false (consuming nothing) if the next token is
    // not an integer.
    bool tryLabel(std::int64_t& value) {
        skipSpace();
        const char* s = p_;
        bool neg = false;
        if (s != end_ && (*s == '-' || *s == '+')) neg = *s++ == '-';
        const char* digits = s;
        std::uint64_t acc = 0;
        while (s != end_ && static_cast<unsigned>(*s - '0') < 10u) {
            if (s - digits < 18)
                acc = acc * 10 + static_cast<unsigned>(*s - '0');
            else
                acc = accumulateWide(acc, *s);
            ++s;
        }
        if (s == digits || !endsToken(s)) return false;
        constexpr auto kMax = static_cast<std::uint64_t>(INT64_MAX);
        if (acc > kMax)
            value = neg ? INT64_MIN : INT64_MAX;
        else
            value = neg ? -static_cast<std::int64_t>(acc) : static_cast<std::int64_t>(acc);
        p_ = s;
        return true;
    }

    // Reads a floating-point token (also "nan", "inf"). Returns false if there is none.
    bool tryScalar(double& value) {
        skipSpace();
        const char* r = scanDouble(p_, end_, value, kFoamDelim);
        if (!r) return false;
        p_ = r;
        return true;
    }

    // Strict variants: fail with "expected <what>, found ...".
    std::int64_t readLabel(std::string_view what) {
        std::int64_t v = 0;
        if (!tryLabel(v)) failExpected(what);
        return v;
    }
    double readScalar(std::string_view what) {
        double v = 0;
        if (!tryScalar(v)) failExpected(what);
        return v;
    }

    // A word: a run of characters other than whitespace, quotes and `;{}[]`, in which round
    // brackets may nest (as in OpenFOAM: `List<scalar>`, `div(phi,U)`); an unmatched ')' ends it.
    // Returns an empty view (consuming nothing) if the next token is not a word.
    std::string_view tryWord();
    std::string_view readWord(std::string_view what);
    // A double-quoted string; returns its content with escapes left as they are.
    std::string_view readString(std::string_view what);

    // Skips the value of a dictionary entry whose keyword was just read: either a `{ ... }`
    // sub-dictionary or tokens up to the terminating ';' (brackets must balance). In a binary
    // file a `List<T> N(<raw bytes>)` value is stepped over using T's size from the header.
    void skipEntryValue(const FoamHeader& header);
    // Skips a balanced `{ ... }` block whose '{' is the next token.
    void skipBlock(const FoamHeader& header);

    // After a list count N: consumes the binary block `(<N * itemBytes raw bytes>)` and returns a
    // pointer to its first raw byte. An empty list may be written as nothing at all or as "()".
    // `noun` names the items ("labels", "vectors"); `archWhat` the header setting that fixed the
    // size ("label=64"). If the block does not end where `itemBytes` says but would with
    // `altItemBytes` bytes per item, the error says the header's arch does not match the data.
    const char* readBinaryBlock(std::int64_t count, std::size_t itemBytes, std::string_view noun,
                                std::string_view archWhat, std::size_t altItemBytes,
                                std::string_view altArchWhat);

    // The fast path of readBinaryBlock for a well-formed non-empty block: returns its data, or
    // nullptr (consuming nothing) if anything is unusual; then call readBinaryBlock, which
    // handles the empty forms and words the error.
    const char* tryBinaryBlock(std::int64_t count, std::size_t itemBytes) {
        skipSpace();
        if (count <= 0 || p_ == end_ || *p_ != '(') return nullptr;
        const std::size_t left = remaining() - 1; // after '('
        if (static_cast<std::uint64_t>(count) > left / itemBytes) return nullptr;
        const std::size_t bytes = static_cast<std::size_t>(count) * itemBytes;
        if (bytes >= left || p_[1 + bytes] != ')') return nullptr;
        const char* data = p_ + 1;
        p_ += bytes + 2;
        return data;
    }

    // Requires that only whitespace and comments remain.
    void expectEnd(std::string_view after);

    // Fails unless `count` items of at least `minBytes` each fit into the bytes left. Called
    // before anything is allocated from a count read from the file.
    void checkCountFits(std::int64_t count, std::size_t minBytes, std::string_view noun,
                        std::size_t countPos);
    // checkCountFits for a binary block about to be read (arguments as for readBinaryBlock):
    // if the block cannot fit but would with `altItemBytes`, the error blames the header's arch.
    void checkBinaryFits(std::int64_t count, std::size_t itemBytes, std::string_view noun,
                         std::string_view archWhat, std::size_t altItemBytes,
                         std::string_view altArchWhat, std::size_t countPos);

    // Error reporting: the position is a byte offset into the data.
    [[noreturn]] void fail(std::size_t offset, const std::string& what) const;
    [[noreturn]] void failHere(const std::string& what) {
        skipSpace();
        fail(pos(), what);
    }
    // "expected <what>, found <description of the next token>" at the next token.
    [[noreturn]] void failExpected(std::string_view what);
    // A short description of the token at `offset`: 'text', "end of file" or a raw byte value.
    [[nodiscard]] std::string describeAt(std::size_t offset) const;
    // 1-based line number of `offset`.
    [[nodiscard]] std::int64_t lineAt(std::size_t offset) const;

private:
    // A number must be followed by a delimiter, so that "12abc" or "1.5" (as a label) is not
    // silently split into two tokens.
    [[nodiscard]] bool endsToken(const char* s) const { return endsNumber(s, end_, kFoamDelim); }
    static std::uint64_t accumulateWide(std::uint64_t acc, char digit) {
        const auto d = static_cast<std::uint64_t>(digit - '0');
        if (acc > (UINT64_MAX - d) / 10) return UINT64_MAX;
        return acc * 10 + d;
    }
    void skipComment();
    // If the block opened by the '(' at `open` ends (with ')') after `altItemBytes` per item,
    // fails saying the header's arch does not match the data; returns otherwise.
    void checkArchMismatch(std::size_t open, std::uint64_t count, std::size_t itemBytes,
                           std::string_view noun, std::string_view archWhat,
                           std::size_t altItemBytes, std::string_view altArchWhat) const;
    // Steps over the raw block of a binary `List<T> N(...)`; false (nothing consumed) if T is
    // not a type OpenFOAM writes raw.
    bool skipBinaryListValue(std::string_view listType, std::int64_t count,
                             const FoamHeader& header);

    const char* begin_;
    const char* p_;
    const char* end_;
    std::filesystem::path file_;
    bool binaryPositions_ = false;
};

} // namespace tsfsl::detail
