// TsfslImporter (see TsfslImporter.hpp).
//
// Each cell is taken from one brick that holds it and walked on its cycle (formats' BrickWalker,
// formats/tsfsl-format.md): the faces of its sequence point into it, the faces it lies behind out
// of it. Those loops, in global point ids, go to matchCellFaces, which pairs the faces two cells
// share.
#include "tsfsl/converters/TsfslImporter.hpp"

#include "CoordTable.hpp"
#include "tsfsl/converters/ImportError.hpp"
#include "tsfsl/formats/TsfslReader.hpp"
#include "tsfsl/formats/TsfslTraversal.hpp"
#include "tsfsl/mesh/CellFaceMatching.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <system_error>
#include <vector>

namespace tsfsl {

namespace fs = std::filesystem;

namespace {

using format::Brick;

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
    } catch (const format::FormatError& e) {
        // The reader's message starts with the file name and the byte offset already.
        std::string what = e.what();
        const std::string prefix = file.string() + ": byte " + std::to_string(e.offset()) + ": ";
        if (what.starts_with(prefix)) what.erase(0, prefix.size());
        throw ImportError::atByte(file, static_cast<std::int64_t>(e.offset()), what);
    } catch (const std::exception& e) { // cannot be read at all (the OS's reason)
        fail(file, e.what());
    }
    return tsfslMesh(tf, file, options, info);
}

PolyMesh tsfslMesh(const format::TsfslFile& tf, const fs::path& file,
                   const TsfslImportOptions& options, TsfslImportInfo* info) {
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

    // Global cells: the distinct stored ids in increasing order (a cell cut by a split plane is
    // in several bricks; the first copy is taken). Sorted rather than indexed by id, so memory
    // follows the file's size, not the largest id in it.
    struct Copy {
        std::uint32_t id, brick, local;
    };
    std::vector<Copy> copies;
    for (std::size_t b = 0; b < tf.bricks.size(); ++b)
        for (std::uint32_t c = 0; c < tf.bricks[b].nCells; ++c)
            copies.push_back({tf.bricks[b].cellIds[c], static_cast<std::uint32_t>(b), c});
    std::stable_sort(copies.begin(), copies.end(),
                     [](const Copy& x, const Copy& y) { return x.id < y.id; });
    const std::size_t nCopies = copies.size();
    copies.erase(std::unique(copies.begin(), copies.end(),
                             [](const Copy& x, const Copy& y) { return x.id == y.id; }),
                 copies.end());
    if (copies.size() > static_cast<std::size_t>(kMaxLabel))
        fail(file, std::to_string(copies.size()) + " cells, beyond 32-bit labels");
    const std::size_t nc = copies.size();

    // Points: every brick's mesh points (origin + offset), merged by exact coordinates.
    std::vector<Vec3> points;
    std::vector<std::vector<Label>> globalOf(tf.bricks.size()); // brick vertex -> point
    std::size_t nBrickPoints = 0;
    for (const Brick& b : tf.bricks)
        nBrickPoints += b.nPoints;
    detail::CoordTable table(nBrickPoints); // the file's grid makes a shared point bit-identical
    for (std::size_t bi = 0; bi < tf.bricks.size(); ++bi) {
        const Brick& b = tf.bricks[bi];
        globalOf[bi].resize(b.nPoints);
        for (std::uint32_t v = 0; v < b.nPoints; ++v) {
            double xyz[3];
            for (std::size_t a = 0; a < 3; ++a)
                xyz[a] = b.origin[a] + static_cast<double>(b.positions[3 * std::size_t{v} + a]);
            const Vec3 p{xyz[0], xyz[1], xyz[2]};
            const Label id = table.insert(detail::keyOf(p)); // numbered in order of insertion
            if (static_cast<std::size_t>(id) == points.size()) points.push_back(p);
            globalOf[bi][v] = id;
        }
    }

    // Fields: cell values from the copy taken, point values from any brick (they agree).
    std::vector<std::vector<double>> values(keep.size());
    for (std::size_t k = 0; k < keep.size(); ++k) {
        const std::size_t f = keep[k];
        if (tf.fields[f].centring == format::Centring::Cell) {
            values[k].resize(nc);
            for (std::size_t c = 0; c < nc; ++c)
                values[k][c] = tf.bricks[copies[c].brick].fields[f][copies[c].local];
        } else {
            values[k].resize(points.size());
            for (std::size_t b = 0; b < tf.bricks.size(); ++b)
                for (std::uint32_t v = 0; v < tf.bricks[b].nPoints; ++v)
                    values[k][static_cast<std::size_t>(globalOf[b][v])] = tf.bricks[b].fields[f][v];
        }
    }

    // Each cell's faces, walked on its cycle (formats' BrickWalker; the reader checked the links).
    // A face record points toward the cell in front of it: reversed for that cell, as is for the
    // cell behind, so every loop points out of its cell.
    std::vector<format::BrickWalker> walkers;
    walkers.reserve(tf.bricks.size());
    try {
        for (const Brick& b : tf.bricks)
            walkers.emplace_back(b);
    } catch (const std::invalid_argument& e) {
        fail(file, e.what());
    }
    CellFaceLoops cells;
    std::vector<format::FaceSide> cycle;
    std::vector<std::uint32_t> vertices;
    std::vector<Label> loop;
    for (const Copy& copy : copies) {
        const format::BrickWalker& w = walkers[copy.brick];
        w.facesOfCell(w.firstFace(copy.local), cycle);
        for (const format::FaceSide& s : cycle) {
            w.faceVertices(s.face, vertices);
            const std::size_t n = vertices.size();
            loop.resize(n);
            for (std::size_t i = 0; i < n; ++i)
                loop[s.cellInFront ? n - 1 - i : i] = globalOf[copy.brick][vertices[i]];
            cells.addLoop(loop);
        }
        cells.endCell();
    }
    walkers.clear();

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
        mesh.fields.push_back(std::move(f));
    }

    if (info) {
        *info = {};
        info->bricks = static_cast<std::int64_t>(tf.bricks.size());
        info->duplicateCells = static_cast<std::int64_t>(nCopies - nc);
        info->missingCells = nc == 0 ? 0 : std::int64_t{copies.back().id} + 1 - std::int64_t(nc);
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
