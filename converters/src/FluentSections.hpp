// The sections of a Fluent mesh file that hold the mesh, one parser each, and what they held.
//
// A section is `(index (header) (data))` (Ansys Fluent User's Guide, appendix "Case and Data
// File Formats", "Grid Sections"): the dimension (2), the machine configuration (4), nodes (10),
// cells (12), faces (13) and zone names (39, 45), with the binary twins 20xx (single precision)
// and 30xx (double precision) of 10, 12 and 13.
// Each parser is called by the walk over the file (FluentReader.cpp) after the section's index
// and leaves `p` after the section's closing ')'; the walk then assembles what they kept.
//
// Integer width in binary sections. The 20/30 prefix of a binary section index gives the
// precision of its floating-point data only: the Ansys Fluent User's Guide ("Formatting
// Conventions in Binary Files") says the index is "preceded by 20 for single-precision binary
// data, or by 30 for double-precision binary data". Integers are 4 bytes in 2012/3012 (cells) and
// 2013/3013 (faces) alike, in every implementation found:
//  * readers: VTK's vtkFLUENTReader.cxx (IO/Geometry) reads 4-byte integers for 2012, 3012, 2013
//    and 3013 with the same functions (GetCellsBinary, GetFacesBinary); PETSc's plexfluent.c
//    "always read[s] 32-bit ints" in binary sections;
//  * writers: VTK's vtkFluentWriter puts `int` arrays into 3012/3013 next to doubles in 3010, and
//    MSU SimCenter's UG_IO library (ug_io_write_fluent.c) fwrites its 32-bit INT_ into 3012/3013
//    after a machine-configuration section (4 (60 0 0 1 2 4 4 4 8 4 4)) that declares 4-byte ints;
//    the ANSYS Meshing file quoted in meshio issue #90 has (4 (60 0 0 1 2 4 4 4 8 4 8)).
// Only meshio's ansys/_ansys.py takes 3012/3013 as int64, because its writer names the section
// after the numpy dtype it happens to write. So 4 bytes are read; a section whose data fit
// 8-byte integers exactly, and not 4-byte ones, is read with 8 (such meshio files). No complete
// binary Fluent file was found in the searched repositories. The machine-configuration section's
// first number gives the byte order: 60 is little-endian (as vtkFLUENTReader reads it), anything
// else big-endian (UG_IO writes 23 or 10 on big-endian machines).
// Internal to converters/.
#pragma once

#include "FluentScanner.hpp"
#include "tsfsl/converters/FluentReader.hpp"
#include "tsfsl/math/HugePages.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace tsfsl::detail::fluent {

struct Declaration {
    std::int64_t total = 0;
    const char* at = nullptr;
};

struct Range {
    std::int64_t first = 0, last = 0;
    const char* at = nullptr; // the section's '('
};

// Faces parsed from one stretch of a face section, in file order.
struct FaceChunk {
    std::vector<std::int32_t> sizes;
    std::vector<Label> verts;  // 0-based node labels
    std::vector<Label> c0, c1; // 1-based cells, 0 = none
    std::int64_t nBoundary = 0;
    std::uint64_t maxNode = 0, maxCell = 0; // largest 1-based labels met, and where
    const char* maxNodeAt = nullptr;
    const char* maxCellAt = nullptr;

    void clear() {
        sizes.clear(), verts.clear(), c0.clear(), c1.clear();
        nBoundary = 0, maxNode = maxCell = 0, maxNodeAt = maxCellAt = nullptr;
    }
};

struct FaceZone {
    std::int64_t id = 0, first = 0, last = 0;
    int bc = 0; // boundary-condition code
    const char* at = nullptr;
    std::size_t begin = 0, end = 0; // its faces in the FaceStore
    std::int64_t nBoundary = 0;
    std::uint64_t maxNode = 0, maxCell = 0;
    const char* maxNodeAt = nullptr;
    const char* maxCellAt = nullptr;
    bool binary = false; // the positions above are in binary data

    void resetStats() { nBoundary = 0, maxNode = maxCell = 0, maxNodeAt = maxCellAt = nullptr; }
};

// All faces of the file in file order: CSR vertex lists and the raw cells of each record.
struct FaceStore {
    std::vector<Offset> offsets{0};
    std::vector<Label> verts;
    std::vector<Label> c0, c1;

    [[nodiscard]] std::size_t size() const { return c0.size(); }
    void append(const FaceChunk& ch, FaceZone& z) {
        verts.insert(verts.end(), ch.verts.begin(), ch.verts.end());
        c0.insert(c0.end(), ch.c0.begin(), ch.c0.end());
        c1.insert(c1.end(), ch.c1.begin(), ch.c1.end());
        Offset at = offsets.back();
        for (const std::int32_t n : ch.sizes)
            offsets.push_back(at += n);
        z.nBoundary += ch.nBoundary;
        if (ch.maxNode > z.maxNode) z.maxNode = ch.maxNode, z.maxNodeAt = ch.maxNodeAt;
        if (ch.maxCell > z.maxCell) z.maxCell = ch.maxCell, z.maxCellAt = ch.maxCellAt;
    }
    void truncate(std::size_t faces) {
        offsets.resize(faces + 1);
        verts.resize(static_cast<std::size_t>(offsets.back()));
        c0.resize(faces);
        c1.resize(faces);
    }
    // Room for `faces` more faces with about `vertices` vertices, so that a big section is stored
    // without growing (and copying) the arrays; `total` is the declared face count, if any.
    void reserveMore(std::size_t faces, std::size_t vertices, std::size_t total) {
        auto grow = [](auto& v, std::size_t need) {
            if (v.capacity() - v.size() >= need) return;
            reserveHugePages(v, std::max(v.size() + need, v.capacity() + v.capacity() / 2));
        };
        const std::size_t f = std::max(faces, total > size() ? total - size() : 0);
        grow(c0, f);
        grow(c1, f);
        grow(offsets, f);
        grow(verts, vertices);
    }
};

struct CellZone {
    std::int64_t id = 0, first = 0, last = 0;
    const char* at = nullptr;
};

struct ZoneName {
    std::int64_t id = 0;
    std::string type, name;
    const char* at = nullptr;
};

// One parser per section; what they read is kept in the members below, which the walk over the
// file (a class derived from this one) cross-checks and assembles when the file has been read.
class SectionReader {
public:
    SectionReader(const Src& s, const FluentReadOptions& o) : s_(s), opt_(o) {}

    void dimensionSection(const char*& p, const Section& sec);
    void machineSection(const char*& p, const Section& sec);
    void nodeSection(const char*& p, const Section& sec);
    void cellSection(const char*& p, const Section& sec);
    void faceSection(const char*& p, const Section& sec);
    void zoneSection(const char*& p, const Section& sec);

    int dim = 0;
    bool binary = false;

protected:
    // From p on the file holds binary data (errors there name byte offsets).
    void markBinary(const char* p) {
        binary = true;
        if (!s_.firstBinary) s_.firstBinary = p;
    }

    Src s_;
    const FluentReadOptions& opt_;
    bool facesSeen_ = false;

    std::optional<Declaration> nodesDecl_, cellsDecl_, facesDecl_;
    std::vector<Vec3> points_;
    std::vector<Range> nodeRanges_;
    std::vector<CellZone> cellZones_;
    std::vector<FaceZone> faceZones_;
    FaceStore store_;
    std::vector<ZoneName> names_;

private:
    void setDimension(int d, const char* at);
    void checkZoneHeader(const Section& sec, const std::string& kind, std::int64_t zone,
                         std::int64_t first, std::int64_t last,
                         const std::optional<Declaration>& decl);
    void skipEmpty(const char*& p, const Section& sec);

    struct Header {
        std::array<std::uint64_t, 8> v{};
        int n = 0;
    };
    Header readHeader(const char*& p, const Section& sec, const char* layout);
    const char* endBinary(const char* p, const Section& sec, std::size_t expectBytes,
                          const char* dataAt, const std::string& what);

    const char* dimAt_ = nullptr;
    bool swap_ = false; // big-endian binary data
    std::vector<FaceChunk> facePool_;
    std::vector<std::vector<Vec3>> nodePool_;
};

} // namespace tsfsl::detail::fluent
