// Fluent mesh importer (see FluentReader.hpp).
//
// Plan: one pass over the file, section by section, each handed to its parser
// (FluentSections.hpp). At the end the counts are cross-checked, every face gets its owner (the
// cell its normal leaves), boundary faces their patch, and the faces are put into OpenFOAM's
// order.
#include "tsfsl/converters/FluentReader.hpp"

#include "Extrude2D.hpp"
#include "FileBuffer.hpp"
#include "FluentScanner.hpp"
#include "FluentSections.hpp"
#include "NumberText.hpp"
#include "tsfsl/converters/ImportError.hpp"
#include "tsfsl/mesh/FaceOrdering.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <oneapi/tbb/parallel_for.h>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace tsfsl {

namespace fs = std::filesystem;
using detail::FileBuffer;
using detail::isIn;
using detail::kBlank;
using detail::skipBlanks;

namespace {

using namespace detail::fluent;
using detail::str;

// --- the walk over the file -------------------------------------------------------------------

// The walk over the file's sections and the assembly of what the section parsers kept.
class Reader : SectionReader {
public:
    using SectionReader::SectionReader;

    void parse(FileBuffer& buf);
    PolyMesh build();

    using SectionReader::binary;
    using SectionReader::dim;
    bool extruded = false;
    std::string header;

private:
    void section(const char*& p);

    void checkTotals();
    std::vector<Patch> makePatches(std::vector<Label>& zonePatch);
    PolyMesh assemble(const std::vector<Label>& zonePatch, std::vector<Patch> patches);
    PolyMesh extrude(const std::vector<Label>& zonePatch, std::vector<Patch> patches);

    bool treeSeen_ = false; // cell or face tree sections (mesh adaption), which are not resolved
    std::int64_t nCells_ = 0, nFaces_ = 0;
};

void Reader::parse(FileBuffer& buf) {
    const char* p = s_.b;
    for (;;) {
        p = skipBlanks(p, s_.e);
        if (p == s_.e) break;
        if (*p != '(')
            s_.fail(p, "expected '(' starting a section, found " + s_.describe(p) +
                           (*p == ')' ? " (one ')' too many)" : ""));
        section(p);
        buf.release(static_cast<std::size_t>(p - s_.b));
    }
}

void Reader::section(const char*& p) {
    Section sec{0, p};
    ++p;
    p = skipBlanks(p, s_.e);
    std::uint64_t index = 0;
    const char* q = scanDecimal(p, s_.e, index);
    if (!q || index > 99999)
        s_.fail(p,
                "expected a section index (a decimal number) after '(', found " + s_.describe(p));
    p = q;
    sec.index = static_cast<int>(index);
    switch (sec.index) {
    case 1: { // header
        const char* at = skipBlanks(p, s_.e);
        if (at != s_.e && *at == '"') {
            const std::string_view h = readString(s_, p);
            if (header.empty()) header = std::string(h);
        }
        p = skipBalanced(s_, p, 1, sec);
        return;
    }
    case 2:
        dimensionSection(p, sec);
        return;
    case 4:
        machineSection(p, sec);
        return;
    case 10:
    case 2010:
    case 3010:
        nodeSection(p, sec);
        return;
    case 12:
    case 2012:
    case 3012:
        cellSection(p, sec);
        return;
    case 13:
    case 2013:
    case 3013:
        faceSection(p, sec);
        return;
    case 39:
    case 45:
        zoneSection(p, sec);
        return;
    default:
        break;
    }
    // Cell and face trees (58/59 and binary twins) come from hanging-node adaption; skipped, but
    // remembered for the message should their parent cells then lack faces.
    if (sec.index % 1000 == 58 || sec.index % 1000 == 59) treeSeen_ = true;
    if (sec.index >= 2000) {
        markBinary(p);
        p = skipBinarySection(s_, p, sec);
    } else {
        p = skipBalanced(s_, p, 1, sec);
    }
}

// --- after parsing ----------------------------------------------------------------------------

void Reader::checkTotals() {
    if (!facesSeen_)
        throw ImportError::inFile(
            s_.file, nodeRanges_.empty()
                         ? "no mesh in the file: it has no node (10) or face (13) sections"
                         : "the file has no face sections (13): tsfsl reads Fluent's face-based "
                           "meshes (nodes, faces with their cells) only");
    if (nodeRanges_.empty())
        throw ImportError::inFile(s_.file, "the file has no node sections (10, 2010 or 3010)");

    // Node sections: together exactly 1..N, none twice.
    std::sort(nodeRanges_.begin(), nodeRanges_.end(),
              [](const Range& a, const Range& b) { return a.first < b.first; });
    std::int64_t next = 1;
    for (const Range& r : nodeRanges_) {
        if (r.first < next)
            s_.fail(r.at, "the node section defines nodes " + idx(r.first) + " to " + idx(r.last) +
                              ", some of which another node section already defines");
        if (r.first > next)
            s_.fail(r.at, "nodes " + idx(next) + " to " + idx(r.first - 1) +
                              " are defined by no node section (this one starts at " +
                              idx(r.first) + ")");
        next = r.last + 1;
    }
    const std::int64_t nPoints = next - 1;
    if (nodesDecl_ && nPoints != nodesDecl_->total)
        s_.fail(nodesDecl_->at, "the file declares " + str(nodesDecl_->total) +
                                    " nodes but its node sections define " + str(nPoints));
    points_.resize(static_cast<std::size_t>(nPoints));

    // Face sections: together exactly 1..F.
    std::vector<const FaceZone*> zs;
    for (const FaceZone& z : faceZones_)
        zs.push_back(&z);
    std::sort(zs.begin(), zs.end(),
              [](const FaceZone* a, const FaceZone* b) { return a->first < b->first; });
    next = 1;
    for (const FaceZone* z : zs) {
        if (z->first < next)
            s_.fail(z->at, "face zone " + str(z->id) + " holds faces " + idx(z->first) + " to " +
                               idx(z->last) + ", some of which another face section holds too");
        if (z->first > next)
            s_.fail(z->at, "faces " + idx(next) + " to " + idx(z->first - 1) +
                               " are in no face section (face zone " + str(z->id) + " starts at " +
                               idx(z->first) + ")");
        next = z->last + 1;
    }
    const std::int64_t nFaces = next - 1;
    if (facesDecl_ && nFaces != facesDecl_->total)
        s_.fail(facesDecl_->at, "the file declares " + str(facesDecl_->total) +
                                    " faces but its face sections hold " + str(nFaces));

    // Largest node and cell labels the faces use, and where.
    std::uint64_t maxNode = 0, maxCell = 0;
    const FaceZone* nodeAt = nullptr;
    const FaceZone* cellAt = nullptr;
    for (const FaceZone& c : faceZones_) {
        if (c.maxNode > maxNode) maxNode = c.maxNode, nodeAt = &c;
        if (c.maxCell > maxCell) maxCell = c.maxCell, cellAt = &c;
    }
    auto failAt = [&](const FaceZone* z, const char* p, const std::string& what) {
        if (z->binary) s_.failByte(p, what);
        s_.fail(p, what);
    };
    if (nodeAt && maxNode > static_cast<std::uint64_t>(nPoints))
        failAt(nodeAt, nodeAt->maxNodeAt,
               "a face names node " + idx(static_cast<std::int64_t>(maxNode)) +
                   " but the node sections define " + str(nPoints) + " nodes");

    // Cells: the declared total, else the cell sections, else what the faces name.
    std::sort(cellZones_.begin(), cellZones_.end(),
              [](const CellZone& a, const CellZone& b) { return a.first < b.first; });
    std::int64_t nCells = 0;
    if (cellsDecl_)
        nCells = cellsDecl_->total;
    else if (!cellZones_.empty())
        nCells = cellZones_.back().last;
    else
        nCells = static_cast<std::int64_t>(maxCell);
    if (!cellZones_.empty()) {
        next = 1;
        for (const CellZone& z : cellZones_) {
            if (z.first < next)
                s_.fail(z.at, "cell zone " + str(z.id) + " holds cells " + idx(z.first) + " to " +
                                  idx(z.last) + ", some of which another cell zone holds too");
            if (z.first > next)
                s_.fail(z.at, "cells " + idx(next) + " to " + idx(z.first - 1) +
                                  " are in no cell zone (cell zone " + str(z.id) + " starts at " +
                                  idx(z.first) + ")");
            next = z.last + 1;
        }
        if (next - 1 != nCells)
            s_.fail(cellsDecl_ ? cellsDecl_->at : cellZones_.back().at,
                    "the file declares " + str(nCells) + " cells but its cell zones hold " +
                        str(next - 1));
    }
    if (cellAt && maxCell > static_cast<std::uint64_t>(nCells))
        failAt(
            cellAt, cellAt->maxCellAt,
            "a face names cell " + idx(static_cast<std::int64_t>(maxCell)) + " but the mesh has " +
                str(nCells) + " cells" +
                (cellsDecl_ ? " (declared at " + s_.where(cellsDecl_->at) + ")" : std::string()));
    if (nCells == 0) throw ImportError::inFile(s_.file, "the mesh has no cells");
    // Each face bounds at most two cells: a larger total cannot all be referenced.
    if (nCells > 2 * nFaces) {
        // where the count comes from: the declaration, the last cell zone, or the face naming it
        const std::string cells = str(nCells) + " cells but its " + str(nFaces) +
                                  " faces can bound at most " + str(2 * nFaces);
        if (cellsDecl_) s_.fail(cellsDecl_->at, "the file declares " + cells);
        if (!cellZones_.empty()) s_.fail(cellZones_.back().at, "the cell zones hold " + cells);
        if (cellAt) failAt(cellAt, cellAt->maxCellAt, "the faces name " + cells);
        throw ImportError::inFile(s_.file, "the faces name " + cells);
    }
    nCells_ = nCells;
    nFaces_ = nFaces;

    // Every cell needs faces around it: 4 at least in 3D (3 edges in 2D, checked when extruding).
    std::vector<std::uint8_t> used(static_cast<std::size_t>(nCells) + 1, 0);
    for (const std::vector<Label>* side : {&store_.c0, &store_.c1})
        for (const Label v : *side) {
            std::uint8_t& u = used[static_cast<std::size_t>(v)];
            u = static_cast<std::uint8_t>(u + (u < 255 ? 1 : 0));
        }
    for (std::int64_t cell = 1; cell <= nCells; ++cell) {
        const int k = used[static_cast<std::size_t>(cell)];
        if (k > 0 && k < 4 && dim == 3) {
            const char* at = cellsDecl_ ? cellsDecl_->at : nullptr;
            for (const CellZone& z : cellZones_)
                if (z.first <= cell && cell <= z.last) at = z.at;
            const std::string what =
                "cell " + idx(cell) + " has " + str(k) + " faces; a 3D cell needs at least 4";
            if (at) s_.fail(at, what);
            throw ImportError::inFile(s_.file, what);
        }
        if (k == 0) {
            const char* at = cellsDecl_ ? cellsDecl_->at : nullptr;
            for (const CellZone& z : cellZones_)
                if (z.first <= cell && cell <= z.last) at = z.at;
            const std::string what =
                "cell " + idx(cell) + " is named by no face: every cell needs the faces around it" +
                (treeSeen_ ? " (the file has cell/face tree sections 58/59 from hanging-node "
                             "adaption, which this reader does not resolve)"
                           : std::string());
            if (at) s_.fail(at, what);
            throw ImportError::inFile(s_.file, what);
        }
    }
}

std::vector<Patch> Reader::makePatches(std::vector<Label>& zonePatch) {
    std::vector<Patch> patches;
    zonePatch.assign(faceZones_.size(), -1);
    auto taken = [&](const std::string& name) {
        return std::any_of(patches.begin(), patches.end(),
                           [&](const Patch& p) { return p.name == name; });
    };
    for (std::size_t i = 0; i < faceZones_.size(); ++i) {
        const FaceZone& z = faceZones_[i];
        if (z.nBoundary == 0) continue; // interior: internal faces
        Patch patch;
        const ZoneName* n = nullptr;
        for (const ZoneName& zn : names_)
            if (zn.id == z.id) n = &zn;
        std::string type;
        if (n) {
            patch.name = n->name;
            type = n->type;
        } else {
            patch.name = "zone" + str(z.id);
            // Fluent's boundary-condition codes, used when no zone section names the zone.
            type = z.bc == 3 ? "wall" : z.bc == 7 ? "symmetry" : "";
        }
        patch.type = type == "wall" ? "wall" : type == "symmetry" ? "symmetryPlane" : "patch";
        if (taken(patch.name)) {
            std::string base = patch.name;
            for (int k = 1; taken(patch.name); ++k)
                patch.name = base + "_" + str(k);
        }
        zonePatch[i] = static_cast<Label>(patches.size());
        patches.push_back(std::move(patch));
    }
    return patches;
}

// The faces in file order, oriented: the normal of a record points from c1 into c0, so c1 is the
// owner where there is one; a boundary face with c1 = 0 is reversed to point out of c0. Done in
// place: c1 becomes the owner array, c0 the neighbour array.
PolyMesh Reader::assemble(const std::vector<Label>& zonePatch, std::vector<Patch> patches) {
    FaceStore& st = store_;
    const std::size_t nF = st.size();
    std::vector<Label> facePatch(nF, -1);
    oneapi::tbb::parallel_for(std::size_t{0}, faceZones_.size(), [&](std::size_t zi) {
        const FaceZone& z = faceZones_[zi];
        const Label patch = zonePatch[zi];
        oneapi::tbb::parallel_for(oneapi::tbb::blocked_range<std::size_t>(z.begin, z.end),
                                  [&](const auto& r) {
                                      for (std::size_t f = r.begin(); f != r.end(); ++f) {
                                          const Label a = st.c0[f], b = st.c1[f];
                                          if (b == 0) {
                                              std::reverse(st.verts.begin() + st.offsets[f],
                                                           st.verts.begin() + st.offsets[f + 1]);
                                              st.c1[f] = a - 1;
                                              st.c0[f] = kNoCell;
                                          } else {
                                              st.c1[f] = b - 1;
                                              st.c0[f] = a == 0 ? kNoCell : a - 1;
                                          }
                                          if (st.c0[f] == kNoCell) facePatch[f] = patch;
                                      }
                                  });
    });
    PolyMesh mesh;
    mesh.points = std::move(points_);
    mesh.faceOffsets = std::move(st.offsets);
    mesh.faceVertices = std::move(st.verts);
    mesh.owner = std::move(st.c1);
    mesh.neighbour = std::move(st.c0);
    mesh.nCells = static_cast<Label>(nCells_);
    mesh.patches = std::move(patches);
    orderFacesUpperTriangular(mesh, facePatch);
    return mesh;
}

// One cell thick in z (Extrude2D.hpp), with the file's messages: Fluent's cell numbers.
PolyMesh Reader::extrude(const std::vector<Label>& zonePatch, std::vector<Patch> patches) {
    if (2 * static_cast<std::int64_t>(points_.size()) > kMaxLabel ||
        nFaces_ + 2 * nCells_ > kMaxLabel)
        throw ImportError::inFile(s_.file, "the extruded mesh has more points or faces than "
                                           "tsfsl's 32-bit labels address");
    std::vector<Label> edgePatch(store_.size());
    for (std::size_t zi = 0; zi < faceZones_.size(); ++zi)
        std::fill(edgePatch.begin() + static_cast<std::ptrdiff_t>(faceZones_[zi].begin),
                  edgePatch.begin() + static_cast<std::ptrdiff_t>(faceZones_[zi].end),
                  zonePatch[zi]);
    const detail::EdgeMesh2D in{points_, store_.verts, store_.c0, store_.c1, edgePatch, nCells_};
    try {
        PolyMesh mesh = detail::extrudeOneCellThick(in, *opt_.extrudeDepth, std::move(patches));
        extruded = true;
        return mesh;
    } catch (const detail::OpenCellLoop& e) {
        throw ImportError::inFile(s_.file, "2D cell " + idx(e.cell + 1) + ": its " +
                                               str(static_cast<std::int64_t>(e.edges)) +
                                               " faces do not form one closed loop, so it "
                                               "cannot be extruded");
    }
}

PolyMesh Reader::build() {
    checkTotals();
    std::vector<Label> zonePatch;
    std::vector<Patch> patches = makePatches(zonePatch);
    if (dim == 2) return extrude(zonePatch, std::move(patches));
    return assemble(zonePatch, std::move(patches));
}

// Looks like a Fluent file: after blanks, '(' and a decimal section index.
bool looksFluent(std::string_view head) {
    std::size_t i = 0;
    if (head.substr(0, 3) == "\xEF\xBB\xBF") i = 3;
    while (i < head.size() && isIn(kBlank, head[i]))
        ++i;
    if (i >= head.size() || head[i] != '(') return false;
    ++i;
    while (i < head.size() && head[i] == ' ')
        ++i;
    const std::size_t d = i;
    while (i < head.size() && static_cast<unsigned>(head[i] - '0') < 10u)
        ++i;
    if (i == d || i - d > 5 || i >= head.size()) return false;
    return isIn(kBlank, head[i]) || head[i] == '(' || head[i] == '"';
}

} // namespace

namespace {
PolyMesh readFluentMapped(const fs::path& file, const FluentReadOptions& options,
                          FluentFileInfo* info) {
    if (options.extrudeDepth &&
        !(std::isfinite(*options.extrudeDepth) && *options.extrudeDepth > 0))
        throw ImportError::inFile(file, "the extrude depth must be a positive number, got " +
                                            std::to_string(*options.extrudeDepth));
    FileBuffer buf = FileBuffer::require(file);
    Src s;
    s.b = buf.data();
    s.e = buf.data() + buf.size();
    s.file = buf.path();
    if (buf.size() >= 2 && static_cast<unsigned char>(s.b[0]) == 0x1f &&
        static_cast<unsigned char>(s.b[1]) == 0x8b)
        throw ImportError::inFile(s.file, "the file is gzip-compressed; name it " +
                                              s.file.filename().string() +
                                              ".gz to have it decompressed");
    Reader r(s, options);
    r.parse(buf);
    PolyMesh mesh = r.build();
    if (info) {
        info->dimension = r.dim == 0 ? 3 : r.dim;
        info->binary = r.binary;
        info->extruded = r.extruded;
        info->header = r.header;
    }
    return mesh;
}
} // namespace

PolyMesh readFluent(const fs::path& file, const FluentReadOptions& options, FluentFileInfo* info) {
    // (a file truncated while it is mapped and parsed: an error naming it, FileBuffer.hpp)
    return detail::readWhole([&] { return readFluentMapped(file, options, info); });
}

bool isFluentPath(const fs::path& path) {
    std::string name = path.filename().string();
    for (char& c : name)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (name.ends_with(".gz")) name.resize(name.size() - 3);
    const bool named = name.ends_with(".msh") || name.ends_with(".cas");
    std::optional<bool> sniffed;
    try {
        if (std::optional<FileBuffer> b = FileBuffer::open(path, 4096))
            sniffed = looksFluent(b->view());
    } catch (const ImportError&) {
    }
    return sniffed.value_or(named);
}

} // namespace tsfsl
