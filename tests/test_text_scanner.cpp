// The importers' shared lexing (converters/src/TextScanner.hpp): every scanner against a
// reference (std::to_string, snprintf, strtod) over random values, at the very end of its buffer
// and before every delimiter; what it must refuse; and, through FoamTokenizer, that a malformed
// number is reported at its line (text) or byte offset (binary) with what was expected.
#include "FoamTokenizer.hpp"
#include "TextScanner.hpp"
#include "tsfsl/converters/ImportError.hpp"

#include <bit>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <gtest/gtest.h>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace tsfsl::detail;

// Fluent's class: numbers end at blanks and parentheses only.
constexpr CharClass kParens = charClass("()", kBlank);

// The text copied into a buffer of exactly its size, so that a scanner reading past the end
// touches memory it does not own (which the sanitizer build reports).
struct Exact {
    explicit Exact(const std::string& s) : bytes(s.begin(), s.end()) {}
    std::vector<char> bytes;
    [[nodiscard]] const char* b() const { return bytes.data(); }
    [[nodiscard]] const char* e() const { return bytes.data() + bytes.size(); }
};

// Every way a number may legitimately end in OpenFOAM's syntax, and the end of the data.
std::vector<std::string> foamEndings() {
    std::vector<std::string> out{""};
    for (int c = 0; c < 256; ++c)
        if (kFoamDelim[static_cast<std::size_t>(c)]) out.emplace_back(1, static_cast<char>(c));
    return out;
}

std::uint64_t randomWithDigits(std::mt19937_64& rng, int digits, int base) {
    std::uint64_t lo = 1, hi = 1;
    for (int i = 1; i < digits; ++i)
        lo *= static_cast<std::uint64_t>(base);
    hi = lo * static_cast<std::uint64_t>(base) - 1; // may wrap for 16 hex digits: then use max
    if (digits == 1) lo = 0;
    if (hi < lo) hi = UINT64_MAX;
    return std::uniform_int_distribution<std::uint64_t>(lo, hi)(rng);
}

TEST(TextScanner, CharClassHoldsExactlyItsCharacters) {
    for (int c = 0; c < 256; ++c) {
        const bool blank =
            c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
        EXPECT_EQ(kBlank[static_cast<std::size_t>(c)], blank) << c;
        EXPECT_EQ(kParens[static_cast<std::size_t>(c)], blank || c == '(' || c == ')') << c;
    }
}

TEST(TextScanner, SkipBlanksStopsAtTheFirstOtherByteOrTheEnd) {
    const Exact all(" \t\n\r\f\v");
    EXPECT_EQ(skipBlanks(all.b(), all.e()), all.e());
    const Exact some("  \n x ");
    EXPECT_EQ(skipBlanks(some.b(), some.e()), some.b() + 4);
    EXPECT_EQ(skipBlanks(some.e(), some.e()), some.e());
}

TEST(TextScanner, UnsignedRoundTripsEveryWidthBeforeEveryDelimiter) {
    std::mt19937_64 rng(12);
    for (int digits = 1; digits <= 18; ++digits)
        for (const std::string& end : foamEndings())
            for (int k = 0; k < 20; ++k) {
                const std::uint64_t v = randomWithDigits(rng, digits, 10);
                const std::string text = std::to_string(v);
                const Exact in(text + end);
                std::uint64_t got = 0;
                const char* q = scanUnsigned(in.b(), in.e(), got, kFoamDelim);
                ASSERT_EQ(q, in.b() + text.size()) << text + end;
                EXPECT_EQ(got, v);
            }
}

TEST(TextScanner, UnsignedRefusesWhatIsNotOne) {
    std::uint64_t v = 7;
    for (const std::string bad :
         {"", "x", "-1", "+1", "12a", "1.5", "1e5", "0x1f", "1234567890123456789", "(1"}) {
        const Exact in(bad);
        EXPECT_EQ(scanUnsigned(in.b(), in.e(), v, kFoamDelim), nullptr) << bad;
        EXPECT_EQ(v, 7u) << "written on failure: " << bad;
    }
    // The delimiter class decides: ';' ends a number in OpenFOAM, not in Fluent.
    const Exact semi("42;");
    EXPECT_NE(scanUnsigned(semi.b(), semi.e(), v, kFoamDelim), nullptr);
    EXPECT_EQ(scanUnsigned(semi.b(), semi.e(), v, kParens), nullptr);
}

TEST(TextScanner, HexRoundTripsEveryWidthInBothCases) {
    std::mt19937_64 rng(16);
    for (int digits = 1; digits <= 16; ++digits)
        for (const char* format : {"%" PRIx64, "%" PRIX64})
            for (const std::string end : {"", " ", ")", "(", "\n"})
                for (int k = 0; k < 20; ++k) {
                    const std::uint64_t v = randomWithDigits(rng, digits, 16);
                    char buf[32];
                    std::snprintf(buf, sizeof buf, format, v);
                    const Exact in(buf + end);
                    std::uint64_t got = 0;
                    const char* q = scanHex(in.b(), in.e(), got, kParens);
                    ASSERT_EQ(q, in.b() + std::strlen(buf)) << buf + end;
                    EXPECT_EQ(got, v) << buf;
                }
}

TEST(TextScanner, HexRefusesWhatIsNotOne) {
    std::uint64_t v = 0;
    for (const std::string bad : {"", "g", "1g", "-1", "0x1f", "12345678901234567", "1f;"}) {
        const Exact in(bad);
        EXPECT_EQ(scanHex(in.b(), in.e(), v, kParens), nullptr) << bad;
    }
    for (int c = 0; c < 256; ++c) {
        const int want = std::isxdigit(c)
                             ? static_cast<int>(std::strtol(
                                   std::string(1, static_cast<char>(c)).c_str(), nullptr, 16))
                             : -1;
        EXPECT_EQ(hexDigit(static_cast<char>(c)), want) << c;
    }
}

// The double scanners agree bit for bit with strtod (correctly rounded) on every way mesh
// writers print numbers.
TEST(TextScanner, DoublesMatchStrtodInEveryNotation) {
    std::mt19937_64 rng(53);
    std::uniform_real_distribution<double> unit(-1, 1);
    std::uniform_int_distribution<int> exponent(-30, 30);
    int simple = 0;
    for (int k = 0; k < 20000; ++k) {
        const double x = std::ldexp(unit(rng), exponent(rng));
        for (const char* format : {"%.17g", "%.10e", "%g", "%.6f", "%.3E", "%.0f"}) {
            char buf[64];
            std::snprintf(buf, sizeof buf, format, x);
            const double want = std::strtod(buf, nullptr);
            for (const std::string end : {"", " ", ")", ";"}) {
                const Exact in(buf + end);
                double got = 0;
                const char* q = scanDouble(in.b(), in.e(), got, kFoamDelim);
                ASSERT_EQ(q, in.b() + std::strlen(buf)) << buf + end;
                EXPECT_EQ(std::bit_cast<std::uint64_t>(got), std::bit_cast<std::uint64_t>(want))
                    << buf;
                double fast = 0;
                if (const char* r = scanSimpleDouble(in.b(), in.e(), fast, kFoamDelim)) {
                    ++simple;
                    EXPECT_EQ(r, q) << buf;
                    EXPECT_EQ(std::bit_cast<std::uint64_t>(fast),
                              std::bit_cast<std::uint64_t>(want))
                        << buf;
                }
            }
        }
    }
    EXPECT_GT(simple, 20000) << "the exact fast path took almost nothing";
}

TEST(TextScanner, DoublesInTheirOtherSpellings) {
    const auto scan = [](const std::string& s, double& v) {
        const Exact in(s);
        const char* q = scanDouble(in.b(), in.e(), v, kParens);
        return q ? q - in.b() : -1;
    };
    double v = 0;
    EXPECT_EQ(scan("+1.5", v), 4);
    EXPECT_EQ(v, 1.5);
    EXPECT_EQ(scan(".5)", v), 2);
    EXPECT_EQ(v, 0.5);
    EXPECT_EQ(scan("1.", v), 2);
    EXPECT_EQ(v, 1.0);
    EXPECT_EQ(scan("-0", v), 2);
    EXPECT_TRUE(std::signbit(v));
    EXPECT_EQ(scan("1e23", v), 4); // beyond the fast path's powers of ten
    EXPECT_EQ(v, 1e23);
    EXPECT_EQ(scan("12345678901234567890123", v), 23); // beyond its 19 digits
    EXPECT_EQ(v, 12345678901234567890123.0);
    EXPECT_EQ(scan("inf", v), 3);
    EXPECT_TRUE(std::isinf(v));
    // (fast_float 3 gives an out-of-range magnitude as infinity, without an error)
    EXPECT_EQ(scan("1e999", v), 5);
    EXPECT_EQ(v, HUGE_VAL);
    EXPECT_EQ(scan("nan ", v), 3);
    EXPECT_TRUE(std::isnan(v));
    for (const std::string bad :
         {"", "-", "+", ".", "e5", "1e", "1e+", "1.5x", "1;", "--1", "1..5", "0x10"})
        EXPECT_EQ(scan(bad, v), -1) << bad;
}

TEST(TextScanner, ScannersNeverReadPastTheEnd) {
    // Every prefix of numbers that would go on: the scanner sees only [b, e).
    for (const std::string s : {"123456789", "-1.25e-7", "ffffabcd", "1.5e+10"})
        for (std::size_t n = 0; n <= s.size(); ++n) {
            const Exact in(s.substr(0, n));
            std::uint64_t u = 0;
            double d = 0;
            for (const char* q : {scanUnsigned(in.b(), in.e(), u, kFoamDelim),
                                  scanHex(in.b(), in.e(), u, kFoamDelim),
                                  scanDouble(in.b(), in.e(), d, kFoamDelim)})
                if (q) {
                    EXPECT_TRUE(q > in.b() && q <= in.e()) << s.substr(0, n);
                }
        }
}

// Malformed numbers reach the person with their place: a line in text, a byte offset after the
// header of a binary file.
std::string header(const char* format) {
    return std::string("FoamFile\n{\n    format ") + format + ";\n    class labelList;\n}\n";
}

// Runs `read`, which must fail, and checks where the error puts it and what it says.
template <class Read>
void expectFailure(Read&& read, tsfsl::ImportError::Where where, std::int64_t position,
                   const std::string& says) {
    try {
        read();
        ADD_FAILURE() << "read without an error; expected: " << says;
    } catch (const tsfsl::ImportError& e) {
        EXPECT_EQ(e.where(), where) << e.what();
        EXPECT_EQ(e.position(), position) << e.what();
        EXPECT_NE(e.what_expected().find(says), std::string::npos) << e.what();
    }
}

TEST(TextScanner, MalformedNumberIsReportedAtItsLine) {
    for (int line = 0; line < 5; ++line) {
        std::string text = header("ascii");
        const int headerLines = 5;
        for (int i = 0; i < line; ++i)
            text += "12 3.5\n";
        text += "1.5x\n";
        FoamTokenizer tok(text.data(), text.size(), "points");
        tok.readHeader();
        for (int i = 0; i < line; ++i) {
            EXPECT_EQ(tok.readLabel("a label"), 12);
            EXPECT_EQ(tok.readScalar("a scalar"), 3.5);
        }
        expectFailure([&] { tok.readScalar("coordinate x"); }, tsfsl::ImportError::Where::Line,
                      headerLines + line + 1, "expected coordinate x, found '1.5x'");
    }
}

TEST(TextScanner, MalformedNumberInABinaryFileIsReportedAtItsByte) {
    const std::string head = header("binary");
    const std::string text = head + "3 (7 8 9x)";
    FoamTokenizer tok(text.data(), text.size(), "faces");
    tok.readHeader();
    EXPECT_EQ(tok.readLabel("a count"), 3);
    tok.expectChar('(', "'('");
    EXPECT_EQ(tok.readLabel("a label"), 7);
    EXPECT_EQ(tok.readLabel("a label"), 8);
    expectFailure([&] { tok.readLabel("a face label"); }, tsfsl::ImportError::Where::Byte,
                  static_cast<std::int64_t>(head.size() + 7), "expected a face label, found '9x'");
}

} // namespace
