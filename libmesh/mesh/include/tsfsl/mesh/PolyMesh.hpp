// PolyMesh: the face-based mesh model every importer feeds and every later stage reads.
//
// The layout follows OpenFOAM's polyMesh (and Fluent's face lists): a cell exists only as the set
// of faces that name it as owner or neighbour. Faces are stored as CSR (offsets + vertex indices).
//
// Conventions (the invariants importers must establish, `checkMesh()` reports violations):
//  * faces [0, nInternalFaces) are internal (owner and neighbour), faces [nInternalFaces, nFaces)
//    are boundary faces (neighbour == kNoCell), grouped by patch in patch order;
//  * the right-hand-rule normal of a face points out of its owner (into its neighbour);
//  * patches are contiguous face ranges covering exactly the boundary faces.
//
// Index width: points, faces and cells are addressed by `Label` (signed 32 bit), as OpenFOAM's
// default `label=32` build does; a mesh with 2^31 or more points, faces or cells is refused with a
// clear message (see `kMaxLabel`). CSR offsets into the flat vertex list are 64 bit, so the total
// number of face-vertex references is not limited by the label width.
#pragma once

#include "tsfsl/math/Vec3.hpp"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace tsfsl {

using Label = std::int32_t;
using Offset = std::int64_t;

inline constexpr Label kNoCell = -1;
inline constexpr std::int64_t kMaxLabel = std::numeric_limits<Label>::max();

// One entry of an OpenFOAM dictionary, kept as read so that a writer can give it back unchanged:
// the keyword and the text of its value, verbatim (`cyclicAMI`, `(0 0 1)`, `List<word> 1(wall)`,
// or a `{ ... }` sub-dictionary with its braces). Where the source file was binary, list values
// hold the file's raw bytes: `FoamFormat` says how to read them.
struct DictionaryEntry {
    std::string keyword;
    std::string value;
};

// The binary layout of an OpenFOAM file that DictionaryEntry values were taken from.
struct FoamFormat {
    bool binary = false;
    int labelBits = 32, scalarBits = 64;
};

// A named boundary patch: the face range [start, start + size).
struct Patch {
    std::string name;
    std::string type; // OpenFOAM patch type: wall, patch, empty, symmetryPlane, cyclicAMI, ...
    Label start = 0;
    Label size = 0;
    // Every other entry of the patch's dictionary in the source (inGroups, neighbourPatch,
    // transform, ...), in file order; nFaces and startFace are not kept (start and size are).
    std::vector<DictionaryEntry> entries{};
};

enum class FieldCentring : std::uint8_t { Cell, Point };

// A named field, scalar (components == 1) or 3-vector (components == 3), values interleaved.
struct Field {
    std::string name;
    FieldCentring centring = FieldCentring::Cell;
    int components = 1;
    std::vector<double> values; // size = components * (nCells or nPoints)
    // Units for people, "" where the source does not say: "m^2 s^-2", "1" for dimensionless
    // (OpenFOAM: from the field's dimensions, FoamDimensions.hpp).
    std::string units{};
    // OpenFOAM: the field file's top-level entries in file order (dimensions, boundaryField and
    // any others), with `internalField` as a placeholder of empty value where the values go.
    // Empty for fields from other formats. `foamFormat` is the source file's layout (binary
    // boundary values are kept as raw bytes).
    std::vector<DictionaryEntry> foamEntries{};
    FoamFormat foamFormat{};

    [[nodiscard]] std::size_t count() const {
        return components > 0 ? values.size() / static_cast<std::size_t>(components) : 0;
    }
};

struct PolyMesh {
    std::vector<Vec3> points;
    std::vector<Offset> faceOffsets{0}; // size nFaces + 1, faceOffsets[0] == 0
    std::vector<Label> faceVertices;    // size faceOffsets.back()
    std::vector<Label> owner;           // size nFaces
    std::vector<Label> neighbour;       // size nFaces, kNoCell for boundary faces
    Label nInternalFaces = 0;
    Label nCells = 0;
    std::vector<Patch> patches;
    std::vector<Field> fields;
    // The time the fields hold values at, named as the source names it (OpenFOAM: the time
    // directory, "0.5", "150"); empty where the source has no times.
    std::string time;

    [[nodiscard]] Label nPoints() const { return static_cast<Label>(points.size()); }
    [[nodiscard]] Label nFaces() const { return static_cast<Label>(owner.size()); }
    [[nodiscard]] Label nBoundaryFaces() const { return nFaces() - nInternalFaces; }

    [[nodiscard]] std::span<const Label> face(Label f) const {
        const auto b = static_cast<std::size_t>(faceOffsets[static_cast<std::size_t>(f)]);
        const auto e = static_cast<std::size_t>(faceOffsets[static_cast<std::size_t>(f) + 1]);
        return {faceVertices.data() + b, e - b};
    }
    [[nodiscard]] Label faceSize(Label f) const {
        return static_cast<Label>(faceOffsets[static_cast<std::size_t>(f) + 1] -
                                  faceOffsets[static_cast<std::size_t>(f)]);
    }
    [[nodiscard]] bool isInternal(Label f) const {
        return neighbour[static_cast<std::size_t>(f)] != kNoCell;
    }

    [[nodiscard]] const Field* findField(std::string_view name) const {
        for (const Field& fl : fields)
            if (fl.name == name) return &fl;
        return nullptr;
    }
};

// Cell -> faces adjacency (CSR), derived from owner/neighbour. Faces of a cell are listed in
// increasing face order; whether the cell owns one is `mesh.owner[f] == c`.
struct CellFaces {
    std::vector<Offset> offsets; // size nCells + 1
    std::vector<Label> faces;

    [[nodiscard]] std::span<const Label> of(Label c) const {
        const auto b = static_cast<std::size_t>(offsets[static_cast<std::size_t>(c)]);
        const auto e = static_cast<std::size_t>(offsets[static_cast<std::size_t>(c) + 1]);
        return {faces.data() + b, e - b};
    }
    [[nodiscard]] Label count(Label c) const {
        return static_cast<Label>(offsets[static_cast<std::size_t>(c) + 1] -
                                  offsets[static_cast<std::size_t>(c)]);
    }
};

// Builds the cell -> faces adjacency. Owner/neighbour labels outside [0, nCells) are skipped
// (checkMesh() reports them), so this never reads or writes out of bounds.
CellFaces buildCellFaces(const PolyMesh& mesh);

} // namespace tsfsl
