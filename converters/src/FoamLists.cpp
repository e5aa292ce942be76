// The lists of an OpenFOAM file (see FoamLists.hpp).
#include "FoamLists.hpp"

#include "tsfsl/converters/ImportError.hpp"

#include <string>
#include <string_view>

namespace tsfsl::detail::foam {

void expectClass(const Source& s, std::initializer_list<std::string_view> classes) {
    for (std::string_view c : classes)
        if (s.hdr.foamClass == c) return;
    std::string want;
    for (std::string_view c : classes)
        want += (want.empty() ? "" : " or ") + std::string(c);
    throw ImportError::atLine(s.buf.path(), 1,
                              "expected a FoamFile of class " + want + ", found class '" +
                                  s.hdr.foamClass + "'");
}

std::string entryText(const Source& s, std::size_t from) {
    std::string_view v(s.buf.data() + from, s.tok.pos() - from);
    if (!v.empty() && v.back() == ';') v.remove_suffix(1);
    while (!v.empty() && detail::isIn(detail::kBlank, v.back()))
        v.remove_suffix(1);
    return std::string(v);
}

std::string labelArch(int bits) {
    return "label=" + std::to_string(bits);
}
std::string scalarArch(int bits) {
    return "scalar=" + std::to_string(bits);
}

ListStart readListStart(Source& s, std::string_view noun, std::size_t minBytesAscii,
                        BinaryItem item, std::int64_t maxCount) {
    FoamTokenizer& tok = s.tok;
    ListStart ls;
    tok.skipSpace();
    ls.countPos = tok.pos();
    if (!tok.tryLabel(ls.count)) tok.failExpected("the size of the list of " + std::string(noun));
    if (ls.count < 0) tok.fail(ls.countPos, "negative list size " + str(ls.count));
    if (ls.count > maxCount)
        tok.fail(ls.countPos, "a list of " + str(ls.count) + " " + std::string(noun) +
                                  " is beyond tsfsl's 32-bit label width (at most " +
                                  str(maxCount) + ")");
    if (!s.hdr.binary && tok.peek() == '{') {
        ls.uniform = true;
        return ls;
    }
    const FoamHeader& h = s.hdr;
    if (!h.binary) {
        tok.checkCountFits(ls.count, minBytesAscii, noun, ls.countPos);
    } else if (item.minBytes != 0) {
        tok.checkCountFits(ls.count, item.minBytes, noun, ls.countPos);
    } else {
        const std::size_t bytes = item.labels * h.labelBytes() + item.scalars * h.scalarBytes();
        const std::size_t alt =
            item.labels * (12 - h.labelBytes()) + item.scalars * (12 - h.scalarBytes());
        const std::string arch = item.labels ? labelArch(h.labelBits) : scalarArch(h.scalarBits);
        const std::string altArch =
            item.labels ? labelArch(96 - h.labelBits) : scalarArch(96 - h.scalarBits);
        tok.checkBinaryFits(ls.count, bytes, noun, arch, item.labels && item.scalars ? 0 : alt,
                            altArch, ls.countPos);
    }
    return ls;
}

[[noreturn]] void missingItem(FoamTokenizer& tok, std::int64_t i, const ListStart& ls,
                              std::string_view noun, std::string_view item) {
    if (tok.peek() == ')')
        tok.failHere("the list of " + str(ls.count) + " " + std::string(noun) + " ends after " +
                     str(i) + " entries (its size says " + str(ls.count) + ")");
    tok.failExpected(std::string(item) + " " + str(i) + " of " + str(ls.count));
}

void closeList(FoamTokenizer& tok, const ListStart& ls, std::string_view noun) {
    if (!tok.tryChar(')'))
        tok.failExpected("')' closing the list of " + str(ls.count) + " " + std::string(noun));
}

void openList(FoamTokenizer& tok, const ListStart& ls, std::string_view noun) {
    if (!tok.tryChar('('))
        tok.failExpected("'(' opening the list of " + str(ls.count) + " " + std::string(noun));
}

void openUniformList(FoamTokenizer& tok, const ListStart& ls, std::string_view noun,
                     std::int64_t maxUniform) {
    if (ls.count > maxUniform)
        tok.fail(ls.countPos, "uniform list of " + str(ls.count) + " " + std::string(noun) +
                                  " is longer than the mesh allows (at most " + str(maxUniform) +
                                  ")");
    tok.expectChar('{', "'{'");
}

void closeUniformList(FoamTokenizer& tok, std::string_view noun) {
    tok.expectChar('}', "'}' closing the uniform list of " + std::string(noun));
}

} // namespace tsfsl::detail::foam
