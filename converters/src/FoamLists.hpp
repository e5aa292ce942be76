// The lists of an OpenFOAM file, shared by the polyMesh and the field readers.
//
// A Source is one file held in memory with its tokenizer and its FoamFile header. A list is its
// size, then its items in one of three forms (OpenFOAM User Guide, "Basic input/output file
// format", "Lists"): ASCII `N( item item ... )`, the uniform `N{item}` for N equal items, or,
// in a binary file, `N(<raw bytes>)` of items as wide as the header's arch says. Every size is
// checked against the bytes the file has left before anything is allocated from it.
#pragma once

#include "ByteOrder.hpp"
#include "FileBuffer.hpp"
#include "FoamTokenizer.hpp"
#include "NumberText.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>

namespace tsfsl::detail::foam {

constexpr std::size_t kReleaseEvery = 1 << 16; // items between FileBuffer::release() calls

// One input file: its bytes, a tokenizer over them and its parsed header.
struct Source {
    explicit Source(FileBuffer b)
        : buf(std::move(b)), tok(buf.data(), buf.size(), buf.path()), hdr(tok.readHeader()) {}

    FileBuffer buf;
    FoamTokenizer tok;
    FoamHeader hdr;

    [[nodiscard]] std::size_t offsetOf(const char* p) const {
        return static_cast<std::size_t>(p - buf.data());
    }
};

// Fails (at line 1) unless the file's header gives one of `classes`.
void expectClass(const Source& s, std::initializer_list<std::string_view> classes);

// The text of the entry value that starts at byte `from` and that the tokenizer has just passed
// (skipEntryValue or a read and its ';'): a `{ ... }` block with its braces, anything else
// without the ';' that ended it and without the blanks around it.
std::string entryText(const Source& s, std::size_t from);

// --- binary helpers ---------------------------------------------------------------------------

inline std::int64_t loadLabel(const char* p, const FoamHeader& h) {
    return loadInt(p, h.labelBytes(), h.swapBytes);
}
inline double loadScalar(const char* p, const FoamHeader& h) {
    return loadFloat(p, h.scalarBytes(), h.swapBytes);
}

// Rounds to the nearest float, as a single-precision build would hold the value. Out of line on
// purpose: GCC 12's SLP vectorizer was seen to drop this double -> float -> double round trip
// when inlined into the vector loop below (both -O2 and -O3).
[[gnu::noinline]] inline double roundToFloat(double v) {
    return static_cast<double>(static_cast<float>(v));
}

// The arch words of a binary list's message ("label=32", "scalar=64").
std::string labelArch(int bits);
std::string scalarArch(int bits);

// --- list framing -----------------------------------------------------------------------------

struct ListStart {
    std::int64_t count = 0;
    std::size_t countPos = 0;
    bool uniform = false; // ASCII `N{value}` form
};

// What one item of a binary list is made of: `labels` labels and `scalars` scalars, or (for
// lists of lists such as faceList) at least `minBytes` bytes.
struct BinaryItem {
    std::size_t labels = 0, scalars = 0, minBytes = 0;
};

// Reads a list size and checks it against the tsfsl label width and the bytes left in the file
// (each item needs at least `minBytesAscii` bytes in ASCII, its binary size in binary), so no
// caller ever sizes an allocation from an impossible count.
ListStart readListStart(Source& s, std::string_view noun, std::size_t minBytesAscii,
                        BinaryItem item, std::int64_t maxCount = kMaxLabel);

// Fails where item `i` of a list should be: the list ends early, or something else is there.
[[noreturn]] void missingItem(FoamTokenizer& tok, std::int64_t i, const ListStart& ls,
                              std::string_view noun, std::string_view item);

void openList(FoamTokenizer& tok, const ListStart& ls, std::string_view noun);
void closeList(FoamTokenizer& tok, const ListStart& ls, std::string_view noun);

// A uniform list `N{value}` (OpenFOAM's form for N equal items): its length is checked against
// what the mesh allows before anything is filled, since it costs the file no bytes.
void openUniformList(FoamTokenizer& tok, const ListStart& ls, std::string_view noun,
                     std::int64_t maxUniform);
void closeUniformList(FoamTokenizer& tok, std::string_view noun);

// --- list items -------------------------------------------------------------------------------

// Reads the `count` labels of a list whose size was just read into out[0, count). `valid(v)`
// accepts a value; `describe(i, v)` words the problem with one it rejects.
template <class T, class Valid, class Describe>
void readLabels(Source& s, const ListStart& ls, std::string_view noun, std::string_view item,
                std::int64_t maxUniform, T* out, Valid&& valid, Describe&& describe,
                std::int64_t maxValue = kMaxLabel) {
    FoamTokenizer& tok = s.tok;
    const FoamHeader& h = s.hdr;
    auto check = [&](std::int64_t v, std::int64_t i, std::size_t at) {
        if (v > maxValue) [[unlikely]]
            tok.fail(at, std::string(item) + " " + str(i) + " is " + str(v) +
                             ", beyond tsfsl's 32-bit label width (at most " + str(maxValue) + ")");
        if (!valid(v)) [[unlikely]]
            tok.fail(at, describe(i, v));
    };
    const auto n = static_cast<std::size_t>(ls.count);
    if (ls.uniform) {
        openUniformList(tok, ls, noun, maxUniform);
        tok.skipSpace();
        const std::size_t at = tok.pos();
        std::int64_t v = 0;
        if (!tok.tryLabel(v))
            tok.failExpected("the value of the uniform list of " + std::string(noun));
        check(v, 0, at);
        std::fill(out, out + n, static_cast<T>(v));
        closeUniformList(tok, noun);
        return;
    }
    if (!h.binary) {
        openList(tok, ls, noun);
        const char* e = tok.dataEnd();
        for (std::size_t i = 0; i < n; ++i) {
            // Fast path: a plain non-negative label; anything else goes through the tokenizer.
            const char* p = detail::skipBlanks(tok.cursor(), e);
            std::uint64_t u;
            if (const char* q = detail::scanUnsigned(p, e, u, detail::kFoamDelim)) [[likely]] {
                check(static_cast<std::int64_t>(u), static_cast<std::int64_t>(i), s.offsetOf(p));
                out[i] = static_cast<T>(u);
                tok.setCursor(q);
            } else {
                tok.setCursor(p);
                tok.skipSpace();
                const std::size_t at = tok.pos();
                std::int64_t v;
                if (!tok.tryLabel(v)) [[unlikely]]
                    missingItem(tok, static_cast<std::int64_t>(i), ls, noun, item);
                check(v, static_cast<std::int64_t>(i), at);
                out[i] = static_cast<T>(v);
            }
            if (i % kReleaseEvery == 0) s.buf.release(tok.pos());
        }
        closeList(tok, ls, noun);
        return;
    }
    const std::size_t lb = h.labelBytes();
    const char* block = tok.readBinaryBlock(ls.count, lb, noun, labelArch(h.labelBits),
                                            lb == 4 ? 8 : 4, labelArch(lb == 4 ? 64 : 32));
    const std::size_t base = s.offsetOf(block);
    // In slices, so the mapped pages behind can be released as we go.
    for (std::size_t b = 0; b < n; b += kReleaseEvery) {
        const std::size_t e = std::min(n, b + kReleaseEvery);
        if (lb == 4) {
            for (std::size_t i = b; i < e; ++i) {
                const std::int64_t v = loadRaw<std::int32_t>(block + 4 * i, h.swapBytes);
                check(v, static_cast<std::int64_t>(i), base + 4 * i);
                out[i] = static_cast<T>(v);
            }
        } else {
            for (std::size_t i = b; i < e; ++i) {
                const std::int64_t v = loadRaw<std::int64_t>(block + 8 * i, h.swapBytes);
                check(v, static_cast<std::int64_t>(i), base + 8 * i);
                out[i] = static_cast<T>(v);
            }
        }
        s.buf.release(base + e * lb);
    }
}

// Reads `count` vectors (3 scalars in brackets in ASCII) and hands each to store(i, x, y, z).
// Forced inline into its callers (the points, a vector field), as it was before this file was
// split from OpenFoamReader.cpp: called, it made reading a case with fields 0.3 % more
// instructions (callgrind, docs/benchmarks.md "Issue 12: the split").
template <class Store>
[[gnu::always_inline]] inline void readVectors(Source& s, const ListStart& ls,
                                               std::string_view noun, std::string_view item,
                                               std::int64_t maxUniform, Store&& store) {
    FoamTokenizer& tok = s.tok;
    const FoamHeader& h = s.hdr;
    const bool single = h.scalarBits == 32;
    const auto n = static_cast<std::size_t>(ls.count);
    auto component = [&](double& v, std::size_t i, const char* name) {
        if (!tok.tryScalar(v)) [[unlikely]]
            tok.failExpected("the " + std::string(name) + " component of " + std::string(item) +
                             " " + str(static_cast<std::int64_t>(i)) + " of " + str(ls.count));
        // An ASCII file of a single-precision build holds floats; keep exactly those.
        if (single) v = roundToFloat(v);
    };
    auto one = [&](std::size_t i) {
        double x, y, z;
        if (!tok.tryChar('(')) [[unlikely]]
            missingItem(tok, static_cast<std::int64_t>(i), ls, noun,
                        "'(' opening " + std::string(item));
        component(x, i, "x");
        component(y, i, "y");
        component(z, i, "z");
        if (!tok.tryChar(')')) [[unlikely]]
            tok.failExpected("')' closing " + std::string(item) + " " +
                             str(static_cast<std::int64_t>(i)) + " (3 components)");
        return std::array<double, 3>{x, y, z};
    };
    if (ls.uniform) {
        openUniformList(tok, ls, noun, maxUniform);
        const auto v = one(0);
        for (std::size_t i = 0; i < n; ++i)
            store(i, v[0], v[1], v[2]);
        closeUniformList(tok, noun);
        return;
    }
    if (!h.binary) {
        openList(tok, ls, noun);
        const char* e = tok.dataEnd();
        for (std::size_t i = 0; i < n; ++i) {
            // Fast path: "(x y z)" with plain numbers; anything else goes through the tokenizer.
            const char* p = detail::skipBlanks(tok.cursor(), e);
            double c[3];
            const char* q = p != e && *p == '(' ? p + 1 : nullptr;
            for (int k = 0; k < 3 && q; ++k)
                q = detail::scanDouble(detail::skipBlanks(q, e), e, c[k], detail::kFoamDelim);
            if (q) q = detail::skipBlanks(q, e);
            if (q && q != e && *q == ')') [[likely]] {
                if (single) {
                    c[0] = roundToFloat(c[0]);
                    c[1] = roundToFloat(c[1]);
                    c[2] = roundToFloat(c[2]);
                }
                store(i, c[0], c[1], c[2]);
                tok.setCursor(q + 1);
            } else {
                tok.setCursor(p);
                const auto v = one(i);
                store(i, v[0], v[1], v[2]);
            }
            if (i % kReleaseEvery == 0) s.buf.release(tok.pos());
        }
        closeList(tok, ls, noun);
        return;
    }
    const std::size_t sb = h.scalarBytes();
    const char* block = tok.readBinaryBlock(ls.count, 3 * sb, noun, scalarArch(h.scalarBits),
                                            3 * (sb == 8 ? 4 : 8), scalarArch(sb == 8 ? 32 : 64));
    for (std::size_t i = 0; i < n; ++i) {
        const char* p = block + 3 * sb * i;
        store(i, loadScalar(p, h), loadScalar(p + sb, h), loadScalar(p + 2 * sb, h));
        if (i % kReleaseEvery == 0) s.buf.release(s.offsetOf(p));
    }
    s.buf.release(s.offsetOf(block) + n * 3 * sb);
}

} // namespace tsfsl::detail::foam
