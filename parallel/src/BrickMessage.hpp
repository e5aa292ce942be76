// A format::Brick as the bytes one rank sends the rank that writes the file.
#pragma once

#include "ByteBuffer.hpp"
#include "tsfsl/formats/TsfslFormat.hpp"

#include <stdexcept>
#include <string>

namespace tsfsl::parallel::detail {

inline void putBrick(Bytes& b, const format::Brick& k) {
    put(b, k.lo), put(b, k.hi), put(b, k.origin);
    put(b, k.indexBits), put(b, k.kind);
    put(b, k.nCells), put(b, k.nPoints), put(b, k.nVertices);
    putSpan<float>(b, k.positions);
    putSpan<std::uint32_t>(b, k.words);
    putSpan<std::uint32_t>(b, k.boundaryFaces);
    putSpan<std::uint32_t>(b, k.cellIds);
    put<std::uint64_t>(b, k.fields.size());
    for (const std::vector<float>& f : k.fields)
        putSpan<float>(b, f);
    putSpan<format::FieldRange>(b, k.fieldRanges);
}

inline format::Brick getBrick(ByteReader& r) {
    format::Brick k;
    k.lo = r.get<std::array<double, 3>>(), k.hi = r.get<std::array<double, 3>>();
    k.origin = r.get<std::array<double, 3>>();
    k.indexBits = r.get<std::uint8_t>(), k.kind = r.get<format::GeometryKind>();
    k.nCells = r.get<std::uint32_t>(), k.nPoints = r.get<std::uint32_t>();
    k.nVertices = r.get<std::uint32_t>();
    k.positions = r.getVector<float>();
    k.words = r.getVector<std::uint32_t>();
    k.boundaryFaces = r.getVector<std::uint32_t>();
    k.cellIds = r.getVector<std::uint32_t>();
    const auto nFields = r.get<std::uint64_t>();
    if (nFields > 65535)
        throw std::runtime_error("a brick message with " + std::to_string(nFields) + " fields");
    k.fields.resize(nFields);
    for (std::vector<float>& f : k.fields)
        f = r.getVector<float>();
    k.fieldRanges = r.getVector<format::FieldRange>();
    return k;
}

} // namespace tsfsl::parallel::detail
