// Writing .tsfsl files as a stream, brick by brick, so that a converter never holds the whole
// file in memory (formats/tsfsl-format.md). The file appears atomically: everything goes to a
// temporary file in the target's directory, renamed over the target by finish().
#pragma once

#include "tsfsl/formats/TsfslFormat.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace tsfsl::format {

class TsfslWriter {
public:
    // Creates the temporary file next to `path`. validateBricks: run validateBrick on each brick
    // before writing it (a caller that validates bricks in parallel itself may switch it off;
    // with it off, an invalid brick makes a file the reader refuses, nothing worse).
    explicit TsfslWriter(std::string path, bool validateBricks = true);
    ~TsfslWriter(); // removes the temporary file unless finish() succeeded
    TsfslWriter(const TsfslWriter&) = delete;
    TsfslWriter& operator=(const TsfslWriter&) = delete;

    // Once, before the first brick (a file without fields may leave it out).
    void writeFields(const std::vector<FieldInfo>& fields);

    // Brick `index`, in any order, each index once. Not thread-safe: the caller serialises calls.
    // Throws FormatError for an invalid brick and std::invalid_argument for a repeated index (the
    // writer stays usable after both), std::runtime_error for an I/O failure (the writer is dead).
    void writeBrick(std::uint32_t index, const Brick& brick);

    // Checks that bricks 0..n-1 were each written once and that the kD-tree is a tree whose
    // leaves name each of them once with boxes on the right side of every split above them;
    // writes the kD-tree, the metadata, the section table and the header; renames the temporary
    // file over `path`. Throws std::runtime_error naming the path (and the OS error text for I/O
    // failures); after a throw nothing is left behind and an existing file at `path` is intact.
    void finish(const std::vector<KdNode>& nodes, const std::string& metadataJson);

    // Bytes in the file so far (the header's placeholder and padding included).
    [[nodiscard]] std::uint64_t bytesWritten() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// The whole file at once (bricks[i] is brick i).
void writeTsfsl(const std::string& path, const TsfslFile& file);

} // namespace tsfsl::format
