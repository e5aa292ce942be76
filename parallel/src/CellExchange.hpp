// The cells of a decomposed case, from the ranks that read its subdomains to the ranks whose
// regions they lie in (RegionTree.hpp), and the part each rank bricks, made from what it got.
//
// A rank gets each cell of its region, and the halo: each cell outside it with a face to one of
// those, so that such a face is a face to another brick, as in the whole mesh, not a boundary
// face. Every face travels in the whole mesh's orientation and numbering (decomposePar's
// addressing): its points, its owner and neighbour cells, and its patch.
#pragma once

#include "ByteBuffer.hpp"
#include "tsfsl/builder/TsfslBuilder.hpp"
#include "tsfsl/converters/OpenFoamDecomposedCase.hpp"
#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/parallel/RegionTree.hpp"

#include <string>
#include <vector>

namespace tsfsl::parallel::detail {

// What every rank knows of the whole case (rank 0 reads it from processor0 and sends it).
struct CaseLayout {
    std::vector<Patch> patches; // the whole mesh's patches (start and size unknown: 0)
    struct FieldLayout {
        std::string name, units;
        FieldCentring centring = FieldCentring::Cell;
        int components = 1;
    };
    std::vector<FieldLayout> fields;
};
CaseLayout caseLayoutOf(const PolyMesh& subdomain);
Bytes encodeLayout(const CaseLayout& layout);
CaseLayout decodeLayout(const Bytes& bytes);
// Throws std::runtime_error, naming `where`, when a subdomain's patches (processor patches
// apart) or fields differ from the layout.
void checkLayout(const CaseLayout& layout, const PolyMesh& subdomain, const std::string& where);

// A subdomain read by this rank, with what the exchange needs of it.
struct Subdomain {
    ProcessorMesh read;
    std::string name; // processorN, for messages
    CellFaces cellFaces;
    std::vector<BoundingBox> cellBoxes;
    // per face of a processor patch: the cell on the other side (in the whole mesh) and its box
    std::vector<Label> otherCell;
    std::vector<BoundingBox> otherBox;
};
void prepareSubdomain(Subdomain& s);

// Fills otherCell and otherBox of every subdomain of every rank (a collective: every rank
// calls it). Throws std::runtime_error for a processor face without its partner.
void joinProcessorFaces(std::vector<Subdomain>& subdomains);

// Per rank, the bytes of the cells, faces and points that rank needs from these subdomains: the
// cells with their values, then each face once (per subdomain), then each point once.
std::vector<Bytes> cellMessages(const std::vector<Subdomain>& subdomains, const RegionTree& tree,
                                const CaseLayout& layout);

struct AssembledPart {
    PolyMesh mesh;
    TsfslPart part;
    std::int64_t regionCells = 0, haloCells = 0;
};
// The part of this rank from the messages every rank sent it. Throws std::runtime_error for
// messages that do not make a mesh (a cell twice, a face or point missing).
// (Each message is freed once read.)
AssembledPart assemblePart(std::vector<Bytes>&& messages, const CaseLayout& layout,
                           const BoundingBox& region, const PositionGrid& grid);

} // namespace tsfsl::parallel::detail
