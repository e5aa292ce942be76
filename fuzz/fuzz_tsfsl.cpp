// Fuzz target: the .tsfsl reader and validator (formats/), and the traversal of every brick of a
// file that validates: every face's record, its vertices and triangles, every cycle and every step
// across (BrickWalker trusts a validated brick's links, so no validated file may make it read out
// of bounds). The input's first byte picks: even, the rest as it is; odd, the rest resealed
// (its file size and checksums set to what the bytes are), so that mutations get past the
// checksums to the validator and the walk.
#include "FuzzInput.hpp"
#include "support/FileEditor.hpp"
#include "tsfsl/formats/TsfslReader.hpp"
#include "tsfsl/formats/TsfslTraversal.hpp"

#include <array>
#include <cstdint>
#include <exception>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace tsfsl::format;
    const auto [which, rest] = tsfsl::fuzz::choose(data, size);
    tsfsl::format::testing::FileEditor ed({rest.begin(), rest.end()});
    if (which % 2 && rest.size() >= tsfsl::format::layout::kHeaderSize) {
        ed.set<std::uint64_t>(tsfsl::format::layout::kFileSize, rest.size());
        ed.rehash();
    }
    const std::vector<unsigned char>& bytes = ed.bytes();
    TsfslFile file;
    try {
        file = readTsfsl(bytes.data(), bytes.size(), "fuzz.tsfsl");
    } catch (const FormatError&) {
        return 0;
    } catch (const std::runtime_error&) {
        return 0;
    }
    std::vector<std::uint32_t> vertices;
    std::vector<std::array<std::uint32_t, 3>> triangles;
    std::vector<FaceSide> cycle;
    for (const Brick& brick : file.bricks) {
        const BrickWalker walk(brick);
        walk.forEachFace([&](std::uint32_t face) {
            walk.faceVertices(face, vertices);
            walk.triangles(face, triangles);
            (void)walk.centroid(face);
            (void)walk.radius2(face);
            (void)walk.shape(face);
            (void)walk.recordEnd(face);
        });
        for (std::uint32_t cell = 0; cell < walk.cellCount(); ++cell) {
            const FaceSide first = walk.firstFace(cell);
            walk.facesOfCell(first, cycle);
            for (const FaceSide s : cycle) {
                (void)walk.cellOf(s);
                if (const auto other = walk.across(s)) (void)walk.cellOf(*other);
            }
        }
    }
    return 0;
}
