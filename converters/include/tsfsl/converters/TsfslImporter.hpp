// TsfslImporter: a `.tsfsl` file (formats/tsfsl-format.md) read back as a PolyMesh, as far as the
// file holds the mesh, so that `tsfsl-convert mesh.tsfsl -o mesh.vtu` (or any other output) works.
//
// What comes back:
//  * cells, numbered by their stored global ids (the source mesh's cell numbers); a cell that
//    several bricks hold is taken once;
//  * faces: every face of every cell with its vertex loop (the polygon, without fan centroids);
//    faces two cells share are matched (CellFaceMatching.hpp), oriented out of the lower cell,
//    in OpenFOAM's upper-triangular order;
//  * points: the bricks' positions (origin + float32 offset, snapped to the file's one grid), so
//    a point several bricks hold is the same point in each and is merged by exact coordinates;
//  * fields: every field of the file (scalars only: the writer stores vector fields as their
//    magnitude "|U|" if at all), cell fields per cell, point fields per point, float32 values.
// What cannot come back (the file does not hold it):
//  * patches: boundary faces are all in one patch "defaultFaces" (type "patch");
//  * the point numbering (points are numbered in order of first use, brick by brick) and points
//    no face uses; the face numbering and each loop's first vertex;
//  * full precision: positions are rounded to a grid of 2^-23 of the mesh's extent (points closer
//    than that merge), field values to float32;
//  * vector fields, fields not stored, the fields' time, OpenFOAM dictionaries;
//  * cells missing from every brick (cell ids are renumbered densely, in increasing order, when
//    some are missing; TsfslImportInfo says how many).
#pragma once

#include "tsfsl/formats/TsfslFormat.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace tsfsl {

struct TsfslImportOptions {
    std::vector<std::string> fields; // fields to keep (empty = all; a missing one is an error)
};

struct TsfslImportInfo {
    std::int64_t bricks = 0;
    std::int64_t duplicateCells = 0;      // cell copies skipped (a cell held by several bricks)
    std::int64_t missingCells = 0;        // ids below the largest that no brick holds
    std::string sourcePath, sourceFormat; // from the metadata ("" if absent)
};

// Throws ImportError naming the file: for a file that breaks the specification (with the
// reader's byte offset and section), that cannot be read, or a field asked for that it lacks.
PolyMesh readTsfslMesh(const std::filesystem::path& file, const TsfslImportOptions& options = {},
                       TsfslImportInfo* info = nullptr);

// The same for a file already read (readTsfsl): `file` names it in the messages.
PolyMesh tsfslMesh(const format::TsfslFile& tf, const std::filesystem::path& file,
                   const TsfslImportOptions& options = {}, TsfslImportInfo* info = nullptr);

// True if the path ends in ".tsfsl" (any case) or is a file that starts with the format's magic.
bool isTsfslPath(const std::filesystem::path& path);

} // namespace tsfsl
