// The byte layout of a .tsfsl file (formats/tsfsl-format.md, "File layout"): section types and
// the offsets of every fixed-size record. Little-endian throughout. The reader, the writer and
// the tests share these so that the specification is written down in code exactly once (the
// words inside a brick's TSFSL array likewise: FaceRecord.hpp).
#pragma once

#include <cstddef>
#include <cstdint>

namespace tsfsl::format {

// A section's type (section table entry, field `type`). Minor versions may add types; a reader
// skips the types it does not know, so existing types never change meaning.
enum class SectionType : std::uint32_t {
    Metadata = 1,      // JSON text, UTF-8; count = bytes
    FieldTable = 2,    // the fields; count = fields
    KdTree = 3,        // kD-tree nodes; count = nodes
    BrickHeader = 4,   // one brick's header and field ranges; count = fields
    Positions = 5,     // f32 x, y, z per vertex; count = vertices
    Words = 6,         // the TSFSL array (u32); count = words
    BoundaryFaces = 7, // u32 face header addresses; count = faces
    CellIds = 8,       // u32 global cell id per local cell; count = cells
    FieldValues = 9,   // f32 per cell or per vertex of one brick and field; count = values
};

inline constexpr std::uint32_t kNoIndex = 0xFFFFFFFFu; // brick/field of a section that has none

namespace layout {

// ---- header: 64 bytes at offset 0 ------------------------------------------------------------
inline constexpr std::size_t kHeaderSize = 64;
inline constexpr std::size_t kMagic = 0;         // u8[8]
inline constexpr std::size_t kVersionMajor = 8;  // u16
inline constexpr std::size_t kVersionMinor = 10; // u16
inline constexpr std::size_t kFlags = 12;        // u32, 0 (a reader refuses unknown flags)
inline constexpr std::size_t kFileSize = 16;     // u64
inline constexpr std::size_t kTableOffset = 24;  // u64
inline constexpr std::size_t kSectionCount = 32; // u32
inline constexpr std::size_t kReserved36 = 36;   // u32, 0
inline constexpr std::size_t kTableHash = 40;    // u64, xxh64 of the section table bytes
inline constexpr std::size_t kReserved48 = 48;   // u64, 0
inline constexpr std::size_t kHeaderHash = 56;   // u64, xxh64 of header bytes [0, 56)

// ---- section table entry: 48 bytes --------------------------------------------------------------
inline constexpr std::size_t kEntrySize = 48;
inline constexpr std::size_t kEntryType = 0;         // u32
inline constexpr std::size_t kEntryBrick = 4;        // u32 or kNoIndex
inline constexpr std::size_t kEntryField = 8;        // u32 or kNoIndex
inline constexpr std::size_t kEntryReserved = 12;    // u32, 0
inline constexpr std::size_t kEntryOffset = 16;      // u64, multiple of kAlignment
inline constexpr std::size_t kEntryPayloadSize = 24; // u64, payload bytes (unpadded)
inline constexpr std::size_t kEntryHash = 32;        // u64, xxh64 of the payload
inline constexpr std::size_t kEntryCount = 40;       // u64, elements (see SectionType)

// ---- field table: u32 count, then per field a 4-byte prefix and the name ------------------------
inline constexpr std::size_t kFieldTableCount = 0;  // u32
inline constexpr std::size_t kFieldEntryPrefix = 4; // u8 centring, u8 reserved 0, u16 name bytes

// ---- kD-tree node: 24 bytes -------------------------------------------------------------------
inline constexpr std::size_t kKdNodeSize = 24;
inline constexpr std::size_t kKdAxis = 0;  // u8, then 7 zero bytes
inline constexpr std::size_t kKdSplit = 8; // f64
inline constexpr std::size_t kKdLow = 16;  // u32
inline constexpr std::size_t kKdHigh = 20; // u32

// ---- brick header: 104 bytes, then per field f32 min, f32 max
// ------------------------------------
inline constexpr std::size_t kBrickHeaderSize = 104;
inline constexpr std::size_t kBrickLo = 0;             // f64[3]
inline constexpr std::size_t kBrickHi = 24;            // f64[3]
inline constexpr std::size_t kBrickOrigin = 48;        // f64[3]
inline constexpr std::size_t kBrickIndexBits = 72;     // u8
inline constexpr std::size_t kBrickKind = 73;          // u8
inline constexpr std::size_t kBrickReserved74 = 74;    // u16, 0
inline constexpr std::size_t kBrickCells = 76;         // u32
inline constexpr std::size_t kBrickPoints = 80;        // u32
inline constexpr std::size_t kBrickVertices = 84;      // u32
inline constexpr std::size_t kBrickWords = 88;         // u32
inline constexpr std::size_t kBrickBoundaryFaces = 92; // u32
inline constexpr std::size_t kBrickFields = 96;        // u32, equals the field table's count
inline constexpr std::size_t kBrickReserved100 = 100;  // u32, 0
inline constexpr std::size_t kFieldRangeSize = 8;      // f32 min, f32 max

} // namespace layout
} // namespace tsfsl::format
