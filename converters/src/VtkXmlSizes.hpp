// The sizes a VTK XML file (.vtu, .vtp) declares, checked against what the file can hold before
// VTK's reader sees it. VTK 9.1's XML readers allocate what a Piece's counts and a binary block's
// header claim before reading a byte of the data (vtkXMLDataParser::ReadBlock takes a block's
// size from its header, vtkXMLDataReader sizes each array by NumberOfPoints or NumberOfCells), so
// a damaged or hostile header of a few bytes asks for petabytes. Internal to converters/.
//
// What holds a claim:
// - uncompressed binary data: the header's byte count, within the bytes the file has left;
// - compressed data: the header's blocks, whose compressed sizes must fit in the file and whose
//   sizes unpacked may not exceed what the compressor can expand them to (zlib at most 1032:1,
//   LZ4 255:1; LZMA, with no small bound, up to the machine's memory);
// - ASCII data: two characters per value at least (a digit and a separator), within the text
//   before the next element.
// Each array's count (tuples × components × bytes per value) must fit in its data.
#pragma once

#include <filesystem>

namespace tsfsl::detail::vtk {

// Throws an ImportError naming the file, the byte offset of the element and what it claims
// when a size exceeds what holds it. Leaves every other fault to VTK's reader.
void checkXmlSizes(const std::filesystem::path& file);
// checkXmlSizes on every file a multiblock (.vtm) names.
void checkMultiblockSizes(const std::filesystem::path& file);

} // namespace tsfsl::detail::vtk
