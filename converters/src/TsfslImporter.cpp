// TsfslImporter (see TsfslImporter.hpp).
//
// Per brick, the TSFSL array is walked once in storage order: each cell's sequence gives the
// faces it has in front of it; its terminator and the back links after it give the faces it lies
// behind (the cycle of formats/tsfsl-format.md). Seen from the cell, a face of its sequence
// points into it (reversed: out of it), a face it lies behind points out of it already. Those
// loops, in global point ids, go to matchCellFaces, which pairs the faces two cells share.
#include "tsfsl/io/TsfslImporter.hpp"

#include "tsfsl/format/TsfslReader.hpp"
#include "tsfsl/io/ImportError.hpp"
#include "tsfsl/mesh/CellFaceMatching.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <system_error>
#include <unordered_map>
#include <vector>

namespace tsfsl {

namespace fs = std::filesystem;

namespace {

using format::Brick;

// Exact coordinates as a hash key (-0 taken as +0): the file's grid makes a shared point
// bit-identical in every brick.
struct PointKey {
    std::array<std::uint64_t, 3> bits{};
    bool operator==(const PointKey&) const = default;
};
struct PointKeyHash {
    std::size_t operator()(const PointKey& k) const {
        std::uint64_t h = 0x9e3779b97f4a7c15ULL;
        for (const std::uint64_t b : k.bits) {
            h ^= b + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
            h *= 0xff51afd7ed558ccdULL;
            h ^= h >> 33;
        }
        return static_cast<std::size_t>(h);
    }
};

// One face record of a brick's TSFSL array: where its polygon's indices start and how many.
struct Record {
    std::uint32_t indexWord = 0; // first word of the index stream
    std::uint32_t skip = 0;      // indices before the polygon (the centroid)
    std::uint32_t n = 0;         // polygon vertices
    std::uint32_t words = 0;     // header + geometry words
};

std::uint32_t indexWords(std::uint32_t count, int bits) {
    return bits == 16 ? (count + 1) / 2 : count;
}

Record recordAt(const Brick& b, std::uint32_t at) {
    const std::vector<std::uint32_t>& w = b.words;
    const std::uint32_t shape = format::shapeOf(w[at]);
    Record r;
    std::uint32_t extra = 0, count = 0; // words before the indices, index count
    if (shape == 3 || shape == 4) {
        r.n = shape, count = shape;
    } else if (shape >= 5 && shape <= format::kMaxShortFan) {
        extra = 1, r.skip = 1, r.n = shape, count = 1 + shape; // r2, then c v0..
    } else if (shape == format::kShapeLongFan) {
        extra = 2, r.skip = 1, r.n = w[at + 1], count = 1 + r.n; // n, r2, then c v0..
    } else { // triangulated: n | t << 16, r2, c v0.., triangles
        extra = 2, r.skip = 1, r.n = w[at + 1] & 0xFFFFu;
        count = 1 + r.n + 3 * (w[at + 1] >> 16);
    }
    r.indexWord = at + 1 + extra;
    r.words = 1 + extra + indexWords(count, b.indexBits);
    return r;
}

std::uint32_t indexAt(const Brick& b, const Record& r, std::uint32_t i) {
    const std::uint32_t k = r.skip + i;
    if (b.indexBits == 32) return b.words[r.indexWord + k];
    const std::uint32_t word = b.words[r.indexWord + k / 2];
    return k % 2 == 0 ? word & 0xFFFFu : word >> 16;
}

[[noreturn]] void fail(const fs::path& file, const std::string& what) {
    throw ImportError::inFile(file, what);
}

} // namespace

bool isTsfslPath(const fs::path& path) {
    std::string e = path.extension().string();
    for (char& c : e)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (e == ".tsfsl") return true;
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return false;
    std::ifstream in(path, std::ios::binary);
    std::array<unsigned char, format::kMagic.size()> head{};
    in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
    return in.gcount() == static_cast<std::streamsize>(head.size()) && head == format::kMagic;
}

PolyMesh readTsfslMesh(const fs::path& file, const TsfslImportOptions& options,
                       TsfslImportInfo* info) {
    std::error_code ec;
    if (fs::is_directory(file, ec)) fail(file, "is a directory, expected a .tsfsl file");
    format::TsfslFile tf;
    try {
        tf = format::readTsfsl(file.string());
    } catch (const std::exception& e) {
        // The reader's message starts with the file name already.
        std::string what = e.what();
        const std::string prefix = file.string() + ": ";
        if (what.starts_with(prefix)) what.erase(0, prefix.size());
        fail(file, what);
    }

    // Fields kept: all, or those named (each must be there).
    std::vector<std::size_t> keep;
    if (options.fields.empty()) {
        for (std::size_t i = 0; i < tf.fields.size(); ++i)
            keep.push_back(i);
    } else {
        for (const std::string& name : options.fields) {
            std::size_t i = 0;
            while (i < tf.fields.size() && tf.fields[i].name != name)
                ++i;
            if (i == tf.fields.size()) {
                std::string have;
                for (const auto& f : tf.fields)
                    have += (have.empty() ? "" : ", ") + f.name;
                fail(file, "no field '" + name +
                               "' (the file holds: " + (have.empty() ? "none" : have) + ")");
            }
            keep.push_back(i);
        }
    }

    // Global cells: ids as stored, densely renumbered if some are missing.
    std::uint32_t maxId = 0;
    bool anyCell = false;
    for (const Brick& b : tf.bricks)
        for (const std::uint32_t id : b.cellIds)
            maxId = std::max(maxId, id), anyCell = true;
    if (anyCell && maxId >= static_cast<std::uint32_t>(kMaxLabel))
        fail(file, "cell id " + std::to_string(maxId) + " beyond 32-bit labels");
    const std::size_t idRange = anyCell ? std::size_t{maxId} + 1 : 0;
    std::vector<Label> cellOfId(idRange, -1);
    for (const Brick& b : tf.bricks)
        for (const std::uint32_t id : b.cellIds)
            cellOfId[id] = 0;
    Label nCells = 0;
    for (Label& c : cellOfId)
        if (c == 0) c = nCells++;
    const auto nc = static_cast<std::size_t>(nCells);

    // Loops per cell in arrival order (cells arrive brick by brick), then put in cell order.
    CellFaceLoops arrived;
    std::vector<Label> arrivedCell;
    std::vector<char> seen(nc, 0);
    std::vector<Vec3> points;
    std::unordered_map<PointKey, Label, PointKeyHash> pointOfKey;
    std::vector<std::vector<double>> values(keep.size());
    for (std::size_t k = 0; k < keep.size(); ++k)
        values[k].assign(
            tf.fields[keep[k]].centring == format::Centring::Cell ? nc : std::size_t{0}, 0.0);
    std::int64_t duplicates = 0;

    std::vector<Label> globalOf;            // brick vertex -> point
    std::vector<std::int32_t> recordOfWord; // header word -> record index, else -1
    std::vector<Record> records;
    std::vector<Label> loop;
    for (const Brick& b : tf.bricks) {
        globalOf.assign(b.nPoints, -1);
        for (std::uint32_t v = 0; v < b.nPoints; ++v) {
            double xyz[3];
            for (std::size_t a = 0; a < 3; ++a)
                xyz[a] = b.origin[a] + static_cast<double>(b.positions[3 * std::size_t{v} + a]);
            const Vec3 p{xyz[0], xyz[1], xyz[2]};
            const PointKey key{{std::bit_cast<std::uint64_t>(p.x + 0.0),
                                std::bit_cast<std::uint64_t>(p.y + 0.0),
                                std::bit_cast<std::uint64_t>(p.z + 0.0)}};
            const auto [it, fresh] = pointOfKey.try_emplace(key, static_cast<Label>(points.size()));
            if (fresh) points.push_back(p);
            globalOf[v] = it->second;
        }
        for (std::size_t k = 0; k < keep.size(); ++k) {
            const std::vector<float>& src = b.fields[keep[k]];
            if (tf.fields[keep[k]].centring != format::Centring::Point) continue;
            if (values[k].size() < points.size()) values[k].resize(points.size(), 0.0);
            for (std::uint32_t v = 0; v < b.nPoints; ++v)
                values[k][static_cast<std::size_t>(globalOf[v])] = src[v];
        }

        // The records, and the sequence of each local cell: [first record, end record).
        records.clear();
        recordOfWord.assign(b.words.size(), -1);
        std::vector<std::uint32_t> seqStart(b.nCells + 1, 0), terminator(b.nCells, 0);
        std::uint32_t at = 0;
        for (std::uint32_t c = 0; c < b.nCells; ++c) {
            seqStart[c] = static_cast<std::uint32_t>(records.size());
            while (true) {
                const Record r = recordAt(b, at);
                recordOfWord[at] = static_cast<std::int32_t>(records.size());
                records.push_back(r);
                const bool last = format::isLast(b.words[at]);
                at += r.words;
                if (last) break;
            }
            terminator[c] = b.words[at];
            at += 2; // terminator, cell word
        }
        seqStart[b.nCells] = static_cast<std::uint32_t>(records.size());
        // Header word of each record, for the back links.
        std::vector<std::uint32_t> headerOf(records.size());
        for (std::size_t w = 0; w < recordOfWord.size(); ++w)
            if (recordOfWord[w] >= 0)
                headerOf[static_cast<std::size_t>(recordOfWord[w])] = static_cast<std::uint32_t>(w);

        const auto addLoop = [&](const Record& r, bool reversed) {
            loop.resize(r.n);
            for (std::uint32_t i = 0; i < r.n; ++i)
                loop[reversed ? r.n - 1 - i : i] = globalOf[indexAt(b, r, i)];
            arrived.addLoop(loop);
        };
        for (std::uint32_t c = 0; c < b.nCells; ++c) {
            const auto cell = static_cast<std::size_t>(cellOfId[b.cellIds[c]]);
            if (seen[cell]) {
                ++duplicates;
                continue;
            }
            seen[cell] = 1;
            for (std::size_t k = 0; k < keep.size(); ++k)
                if (tf.fields[keep[k]].centring == format::Centring::Cell)
                    values[k][cell] = b.fields[keep[k]][c];
            for (std::uint32_t i = seqStart[c]; i < seqStart[c + 1]; ++i)
                addLoop(records[i], true); // stored pointing into the cell
            // The faces the cell lies behind: from the terminator along back links until a link
            // with the flag set (back to the cell's first face). The reader checked the cycles.
            std::uint32_t word = terminator[c];
            for (std::size_t guard = 0; !format::flagOf(word) && guard <= records.size(); ++guard) {
                const auto r = static_cast<std::size_t>(recordOfWord[format::linkOf(word)]);
                addLoop(records[r], false); // points out of the cell already
                word = b.words[headerOf[r]];
            }
            arrived.endCell();
            arrivedCell.push_back(static_cast<Label>(cell));
        }
    }

    // Cell order.
    std::vector<Label> arrival(nc);
    for (std::size_t i = 0; i < arrivedCell.size(); ++i)
        arrival[static_cast<std::size_t>(arrivedCell[i])] = static_cast<Label>(i);
    CellFaceLoops cells;
    cells.loopVertices.reserve(arrived.loopVertices.size());
    cells.loopOffsets.reserve(arrived.loopOffsets.size());
    for (std::size_t c = 0; c < nc; ++c) {
        const auto a = static_cast<std::size_t>(arrival[c]);
        for (Offset l = arrived.cellFaceOffsets[a]; l < arrived.cellFaceOffsets[a + 1]; ++l) {
            const auto lu = static_cast<std::size_t>(l);
            cells.addLoop(std::span<const Label>(
                arrived.loopVertices.data() + arrived.loopOffsets[lu],
                static_cast<std::size_t>(arrived.loopOffsets[lu + 1] - arrived.loopOffsets[lu])));
        }
        cells.endCell();
    }
    arrived = {};

    CellFaceMatchOptions mo;
    mo.orientCells = false; // stored orientation is the source's: inverted cells stay inverted
    PolyMesh mesh;
    try {
        mesh = matchCellFaces(std::move(points), cells, nullptr, mo);
    } catch (const std::invalid_argument& e) {
        fail(file, e.what());
    }
    for (std::size_t k = 0; k < keep.size(); ++k) {
        Field f;
        f.name = tf.fields[keep[k]].name;
        f.centring = tf.fields[keep[k]].centring == format::Centring::Cell ? FieldCentring::Cell
                                                                           : FieldCentring::Point;
        f.components = 1;
        f.values = std::move(values[k]);
        if (f.centring == FieldCentring::Point) f.values.resize(mesh.points.size(), 0.0);
        mesh.fields.push_back(std::move(f));
    }

    if (info) {
        *info = {};
        info->bricks = static_cast<std::int64_t>(tf.bricks.size());
        info->duplicateCells = duplicates;
        info->missingCells = static_cast<std::int64_t>(idRange) - nCells;
        // The metadata is the writer's JSON: read what it says of the source, ignore the rest.
        const auto meta = nlohmann::json::parse(tf.metadata, nullptr, false);
        if (meta.is_object() && meta.contains("source") && meta["source"].is_object()) {
            const auto& s = meta["source"];
            if (s.contains("path") && s["path"].is_string()) info->sourcePath = s["path"];
            if (s.contains("format") && s["format"].is_string()) info->sourceFormat = s["format"];
        }
    }
    return mesh;
}

} // namespace tsfsl
