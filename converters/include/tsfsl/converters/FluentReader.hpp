// Fluent mesh importer: `.msh` and the mesh sections of `.cas` files (ASCII and binary, plain or
// `.gz`), as written by Fluent, TGrid/Fluent Meshing, foamMeshToFluent and other tools.
//
// The file is a sequence of S-expression sections `(index ...)`: section indices are decimal,
// data inside sections hexadecimal, all indices 1-based. Sections read: 0 comment, 1 header,
// 2 dimensions, 4 machine configuration (byte order), 10/2010/3010 nodes, 12/2012/3012 cells,
// 13/2013/3013 faces (linear, triangular, quadrilateral, polygonal or mixed), 39/45 zones (patch
// names and types); every other section is skipped by balanced parentheses (strings may hold
// parentheses), or, for binary ones, to its `End of Binary Section`. Binary sections hold 4-byte
// integers (8-byte ones are recognised by their length) and floats (20xx) or doubles (30xx).
// Declared totals (`(10 (0 1 N 0 3))` ...) must agree with the sections.
//
// Orientation: a face record's right-hand normal points from its c1 (left) cell into its c0
// (right) cell; 0 means no cell. The owner is the cell the normal leaves, the face is reversed
// where needed, and the result is put into upper-triangular order (FaceOrdering.hpp), so a
// boundary face always points out of the domain. Cells keep the file's numbering (cell i is
// Fluent cell i + 1), points too; faces are renumbered by that order.
//
// Patches: each face zone with boundary faces becomes a patch, in the order of the zones in the
// file, named by its zone (39/45) entry, else `zone<ID>` (decimal id). Zone type `wall` gives
// patch type `wall`, `symmetry` gives `symmetryPlane`, any other `patch`; a zone without entry is
// typed by its boundary-condition code (3 wall, 7 symmetry). Faces between two cells are
// internal faces, whatever their zone.
//
// A 2D mesh (dimension 2) is refused unless `extrudeDepth` is set: then it is extruded one cell
// thick in z as fluentMeshToFoam does: the file's nodes at z = +depth/2, their copies (numbered
// after them) at z = -depth/2, each 2-node face a quad, the front and back faces of the cells in
// one patch `frontAndBackPlanes` of type `empty` after the others.
//
// `NAME.gz` is decompressed (FileBuffer); a missing NAME is also looked for as NAME.gz.
#pragma once

#include "tsfsl/mesh/PolyMesh.hpp"

#include <filesystem>
#include <optional>
#include <string>

namespace tsfsl {

struct FluentReadOptions {
    std::optional<double> extrudeDepth; // 2D meshes only; must be > 0
};

struct FluentFileInfo {
    int dimension = 3;   // as the file says (2 for a mesh that was extruded)
    bool binary = false; // any binary section met
    bool extruded = false;
    std::string header; // the first (1 "...") header text, if any
};

// Throws ImportError (file, line or byte offset, what was expected) on bad input.
PolyMesh readFluent(const std::filesystem::path& file, const FluentReadOptions& options = {},
                    FluentFileInfo* info = nullptr);

// True if the file looks like a Fluent mesh or case file: its first bytes (decompressed for .gz)
// are, after blanks, '(' and a decimal section index. When the file cannot be read, true for the
// names X.msh, X.cas and their .gz.
bool isFluentPath(const std::filesystem::path& path);

} // namespace tsfsl
