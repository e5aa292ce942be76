// VTK importer (see VtkReader.hpp).
//
// Plan: VTK's own reader fills a vtkUnstructuredGrid (and, for a .vtm, polydata patches). Its
// complaints, which VTK prints rather than throws, are collected for the duration of the read
// (VtkMessages.hpp) and become an ImportError. The grid's raw arrays (cell types, offsets,
// connectivity, polyhedron face streams) are then checked and turned into face loops in two
// passes: the first counts and validates, the second copies vertex ids in parallel. The VTK
// objects are released before the loops go to matchCellFaces, which builds the PolyMesh.
//
// The legacy reader is wrapped (CheckedLegacyReader.hpp): VTK 9.1 decomposes polyhedron face
// streams without bounds checks. Cell types and raw cell arrays are decoded by VtkCells.hpp.
#include "tsfsl/converters/VtkReader.hpp"

#include "CheckedLegacyReader.hpp"
#include "CoordTable.hpp"
#include "NumberText.hpp"
#include "VtkCells.hpp"
#include "VtkMessages.hpp"
#include "VtkXmlSizes.hpp"
#include "tsfsl/converters/ImportError.hpp"
#include "tsfsl/math/HugePages.hpp"
#include "tsfsl/mesh/CellFaceMatching.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <exception>
#include <fstream>
#include <map>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_invoke.h>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkCompositeDataSet.h>
#include <vtkDataArray.h>
#include <vtkDataObjectTreeIterator.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkInformation.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLMultiBlockDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>

namespace tsfsl {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

using detail::str;
using namespace detail::vtk;

// --- reading through VTK ----------------------------------------------------------------------

enum class FileKind : std::uint8_t { Legacy, Xml, Multiblock };

std::string lowerExtension(const fs::path& p) {
    std::string e = p.extension().string();
    for (char& c : e)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

// The first bytes of a file (for telling formats apart when the name does not).
std::string fileStart(const fs::path& file, std::size_t n) {
    std::ifstream in(file, std::ios::binary);
    std::string s(n, '\0');
    in.read(s.data(), static_cast<std::streamsize>(n));
    s.resize(static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
    return s;
}

std::optional<FileKind> kindOf(const fs::path& file) {
    const std::string e = lowerExtension(file);
    if (e == ".vtk") return FileKind::Legacy;
    if (e == ".vtu") return FileKind::Xml;
    if (e == ".vtm") return FileKind::Multiblock;
    const std::string head = fileStart(file, 1024);
    if (head.starts_with("# vtk DataFile Version")) return FileKind::Legacy;
    if (head.find("<VTKFile") != std::string::npos) {
        if (head.find("vtkMultiBlockDataSet") != std::string::npos) return FileKind::Multiblock;
        if (head.find("UnstructuredGrid") != std::string::npos) return FileKind::Xml;
    }
    return std::nullopt;
}

// A polydata block of a multiblock: one boundary patch.
struct PatchBlock {
    std::string name;
    vtkSmartPointer<vtkPolyData> data;
    std::string type = "patch";
};

// The patch type our VTM writer stores in a patch block's field data (a one-value string array
// "PatchType"), if the block has one.
std::optional<std::string> storedPatchType(vtkPolyData* poly) {
    vtkFieldData* fd = poly->GetFieldData();
    auto* a = fd ? vtkStringArray::SafeDownCast(fd->GetAbstractArray("PatchType")) : nullptr;
    if (!a || a->GetNumberOfValues() != 1 || a->GetValue(0).empty()) return std::nullopt;
    return a->GetValue(0);
}

struct VtkInput {
    vtkSmartPointer<vtkUnstructuredGrid> grid;
    std::vector<PatchBlock> patches;
    std::string kind;
};

[[noreturn]] void throwVtkFailure(const fs::path& file, const std::string& expected,
                                  const VtkMessages& messages, const std::string& ours = {}) {
    std::string what = expected;
    if (!ours.empty()) what += ": " + ours;
    if (!messages.empty())
        what += (ours.empty() ? ": VTK says: " : "; VTK says: ") + messages.joined();
    throw ImportError::inFile(file, what);
}

VtkInput readLegacy(const fs::path& file) {
    MessageCapture capture;
    vtkNew<MessageObserver> observer;
    observer->sink = &capture.messages();
    auto reader = vtkSmartPointer<CheckedLegacyReader>::New();
    observe(reader, observer);
    reader->SetFileName(file.c_str());
    reader->Update();
    const std::string what = "expected a legacy VTK unstructured grid";
    if (!reader->problem.empty() || !capture.messages().empty())
        throwVtkFailure(file, what, capture.messages(), reader->problem);
    VtkInput in;
    in.grid = reader->GetOutput();
    in.kind = reader->binary ? "legacy binary" : "legacy ascii";
    return in;
}

// Runs one of VTK's XML readers on `file`, every message of it and its XML parser going to
// `capture` (the reader keeps the observer alive).
template <class XmlReader>
vtkSmartPointer<XmlReader> runXmlReader(const fs::path& file, MessageCapture& capture) {
    vtkNew<MessageObserver> observer;
    observer->sink = &capture.messages();
    auto reader = vtkSmartPointer<XmlReader>::New();
    observe(reader, observer);
    reader->SetReaderErrorObserver(observer);
    reader->SetParserErrorObserver(observer);
    reader->SetFileName(file.c_str());
    reader->Update();
    return reader;
}

VtkInput readXml(const fs::path& file) {
    checkXmlSizes(file);
    MessageCapture capture;
    auto reader = runXmlReader<vtkXMLUnstructuredGridReader>(file, capture);
    if (!capture.messages().empty())
        throwVtkFailure(file, "expected a VTK XML unstructured grid (.vtu)", capture.messages());
    VtkInput in;
    in.grid = reader->GetOutput();
    in.kind = "xml";
    return in;
}

VtkInput readMultiblock(const fs::path& file) {
    checkMultiblockSizes(file);
    MessageCapture capture;
    auto reader = runXmlReader<vtkXMLMultiBlockDataReader>(file, capture);
    const std::string what = "expected a VTK XML multiblock (.vtm) with an unstructured grid";
    if (!capture.messages().empty()) throwVtkFailure(file, what, capture.messages());
    auto* blocks = vtkMultiBlockDataSet::SafeDownCast(reader->GetOutputDataObject(0));
    if (!blocks) throwVtkFailure(file, what, capture.messages(), "VTK returned no multiblock");

    VtkInput in;
    in.kind = "xml multiblock";
    vtkSmartPointer<vtkDataObjectTreeIterator> it;
    it.TakeReference(blocks->NewTreeIterator());
    it->VisitOnlyLeavesOn();
    it->SkipEmptyNodesOn();
    std::string gridName;
    for (it->InitTraversal(); !it->IsDoneWithTraversal(); it->GoToNextItem()) {
        std::string name;
        if (it->HasCurrentMetaData())
            if (const char* n = it->GetCurrentMetaData()->Get(vtkCompositeDataSet::NAME()))
                name = n;
        vtkDataObject* obj = it->GetCurrentDataObject();
        if (auto* grid = vtkUnstructuredGrid::SafeDownCast(obj)) {
            if (in.grid)
                throwVtkFailure(file, what, capture.messages(),
                                "it holds more than one unstructured grid ('" + gridName +
                                    "' and '" + name + "'); only one internal mesh can be read");
            in.grid = grid;
            gridName = name;
        } else if (auto* poly = vtkPolyData::SafeDownCast(obj)) {
            // Blocks without polygons (say lagrangian clouds) hold no boundary faces, unless a
            // patch type says they are an empty patch (as our writer writes one).
            const auto type = storedPatchType(poly);
            if (poly->GetNumberOfPolys() == 0 && !type) continue;
            if (name.empty()) name = "patch" + str(static_cast<std::int64_t>(in.patches.size()));
            in.patches.push_back({name, poly, type.value_or("patch")});
        }
    }
    if (!in.grid)
        throwVtkFailure(file, what, capture.messages(), "it holds no unstructured grid block");
    return in;
}

// --- points, loops, labels, fields --------------------------------------------------------------

// Sizes a fresh array in huge pages where possible: the loop arrays of a large mesh run to
// hundreds of MB, and faulting them in 4 KiB pages costs more than filling them.
template <class T> void sizeHuge(std::vector<T>& v, std::size_t n) {
    std::vector<T> fresh;
    reserveHugePages(fresh, n);
    fresh.resize(n);
    v = std::move(fresh);
}

template <class T> void copyPoints(const T* src, std::vector<Vec3>& out) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, out.size(), 1 << 16), [&](const auto& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i)
            out[i] = {static_cast<double>(src[3 * i]), static_cast<double>(src[3 * i + 1]),
                      static_cast<double>(src[3 * i + 2])};
    });
}

std::vector<Vec3> pointsOf(vtkPointSet* set) {
    const vtkIdType n = set->GetNumberOfPoints();
    std::vector<Vec3> out;
    sizeHuge(out, static_cast<std::size_t>(n));
    if (n == 0) return out;
    vtkDataArray* a = set->GetPoints()->GetData();
    if (a->GetDataType() == VTK_FLOAT && a->HasStandardMemoryLayout())
        copyPoints(static_cast<const float*>(a->GetVoidPointer(0)), out);
    else if (a->GetDataType() == VTK_DOUBLE && a->HasStandardMemoryLayout())
        copyPoints(static_cast<const double*>(a->GetVoidPointer(0)), out);
    else
        for (vtkIdType i = 0; i < n; ++i) {
            double p[3];
            a->GetTuple(i, p);
            out[static_cast<std::size_t>(i)] = {p[0], p[1], p[2]};
        }
    return out;
}

// Cell-data arrays that label boundary faces through 2D cells, in order of preference.
constexpr std::array<std::string_view, 6> kPatchIdArrays = {
    "patchID", "patch", "patchId", "boundary_id", "CellEntityIds", "gmsh:physical"};

bool isIntegerType(int t) {
    switch (t) {
    case VTK_CHAR:
    case VTK_SIGNED_CHAR:
    case VTK_UNSIGNED_CHAR:
    case VTK_SHORT:
    case VTK_UNSIGNED_SHORT:
    case VTK_INT:
    case VTK_UNSIGNED_INT:
    case VTK_LONG:
    case VTK_UNSIGNED_LONG:
    case VTK_LONG_LONG:
    case VTK_UNSIGNED_LONG_LONG:
    case VTK_ID_TYPE:
        return true;
    default:
        return false;
    }
}

vtkDataArray* findPatchIdArray(vtkUnstructuredGrid* grid) {
    vtkCellData* cd = grid->GetCellData();
    for (std::string_view name : kPatchIdArrays) {
        vtkDataArray* a = cd->GetArray(std::string(name).c_str());
        if (a && isIntegerType(a->GetDataType()) && a->GetNumberOfComponents() == 1 &&
            a->GetNumberOfTuples() == grid->GetNumberOfCells())
            return a;
    }
    return nullptr;
}

struct TypeCensus {
    std::array<vtkIdType, 256> count{};
};

std::string listTypes(const TypeCensus& census, bool (*select)(int)) {
    std::string s;
    for (int t = 0; t < 256; ++t)
        if (census.count[static_cast<std::size_t>(t)] > 0 && select(t))
            s += (s.empty() ? "" : ", ") + cellTypeLabel(t) + ": " +
                 str(census.count[static_cast<std::size_t>(t)]) + " cells";
    return s;
}

// Refuses, before any work, cells that cannot become volume cells or boundary labels.
void refuseUnreadable(const fs::path& file, const TypeCensus& census, bool havePatchIds,
                      const VtkReadOptions& options) {
    const std::string unsupported = listTypes(
        census, [](int t) { return !shapeOf(t) && t != VTK_POLYHEDRON && !isLowerDimType(t); });
    if (!unsupported.empty())
        throw ImportError::inFile(file, "unsupported cell types: " + unsupported +
                                            "; only linear 3D cells (tetra, hexahedron, wedge, "
                                            "pyramid, voxel, pentagonal and hexagonal prism, "
                                            "polyhedron) can be read");
    if (options.skip2d) return;
    // With a patch-id array the 2D cells are welcome; 0D/1D cells (and strips) still are not.
    const std::string refused =
        listTypes(census, havePatchIds ? +[](int t) { return isLowerDimType(t) && !is2dType(t); }
                                       : isLowerDimType);
    if (refused.empty()) return;
    std::string names;
    for (std::string_view n : kPatchIdArrays)
        names += (names.empty() ? "" : ", ") + std::string(n);
    throw ImportError::inFile(file,
                              "the grid holds cells that are not volumes: " + refused +
                                  (havePatchIds ? std::string()
                                                : "; 2D cells label boundary faces only with an "
                                                  "integer patch-id cell array (" +
                                                      names + ")") +
                                  "; skip them with VtkReadOptions::skip2d");
}

// A grid's cells as raw arrays; offsets and connectivity in the cell array's own width.
template <class Id> struct CellView {
    vtkIdType nCells = 0, nPoints = 0;
    const unsigned char* types = nullptr;
    const Id* off = nullptr;
    const Id* conn = nullptr;
    const vtkIdType* faces = nullptr; // polyhedron face streams
    vtkIdType nFaceValues = 0;
    const vtkIdType* locs = nullptr; // start of each cell's face stream, -1 if none
};

// The grid's cells as face loops, with the 2D cells as boundary labels.
struct GridCells {
    CellFaceLoops loops;
    BoundaryFaceLabels labels;
    std::vector<vtkIdType> kept; // file cell of each 3D cell; empty when every cell is 3D
    Label skipped = 0;
    std::string patchIdArray; // name of the array used for labels, if any
};

// The 3D cells' face loops into out.loops (and, with keepIndex, their file indices into
// out.kept), checking every cell on the way: two parallel passes over chunks of cells, count and
// check, then (after a prefix sum over the chunks) fill. A bad cell is reported by the lowest
// index.
template <class Id>
void buildLoops(const fs::path& file, const CellView<Id>& g, bool keepIndex, GridCells& out) {
    constexpr vtkIdType kChunk = 16384;
    const auto nChunks = static_cast<std::size_t>((g.nCells + kChunk - 1) / kChunk);
    const auto chunkEnd = [&](std::size_t k) {
        return std::min(g.nCells, static_cast<vtkIdType>(k + 1) * kChunk);
    };
    struct ChunkCount {
        Label cells = 0;
        Offset loops = 0, vertices = 0;
        vtkIdType badCell = -1;
        std::string why;
    };
    std::vector<ChunkCount> counts(nChunks);
    tbb::parallel_for(std::size_t{0}, nChunks, [&](std::size_t k) {
        ChunkCount& cc = counts[k];
        const auto bad = [&](vtkIdType c, std::string why) {
            cc.badCell = c;
            cc.why = std::move(why);
        };
        for (vtkIdType c = static_cast<vtkIdType>(k) * kChunk; c < chunkEnd(k); ++c) {
            const int type = g.types[c];
            const vtkIdType npts = g.off[c + 1] - g.off[c];
            if (const LinearCellFaces* shape = shapeOf(type)) {
                if (npts != shape->nPoints)
                    return bad(c, str(npts) + " points, not " + str(shape->nPoints));
                const Id* pts = g.conn + g.off[c];
                for (vtkIdType i = 0; i < npts; ++i)
                    if (pts[i] < 0 || pts[i] >= g.nPoints)
                        return bad(c, "names point " + str(pts[i]) + ", out of range for " +
                                          str(g.nPoints) + " points");
                cc.loops += shape->nFaces;
                cc.vertices += shape->loopVertices;
            } else if (type == VTK_POLYHEDRON) {
                const vtkIdType loc = g.locs ? g.locs[c] : -1;
                if (!g.faces || loc < 0 || loc >= g.nFaceValues) return bad(c, "no face stream");
                StreamCount count;
                if (auto why = checkFaceStream(g.faces + loc, g.nFaceValues - loc, g.nPoints, false,
                                               count))
                    return bad(c, std::move(*why));
                cc.loops += count.loops;
                cc.vertices += count.vertices;
            } else {
                continue; // lower-dimensional, allowed by now
            }
            ++cc.cells;
        }
    });
    for (const ChunkCount& cc : counts)
        if (cc.badCell >= 0)
            throw ImportError::inFile(file, "cell " + str(cc.badCell) + " (" +
                                                cellTypeLabel(g.types[cc.badCell]) +
                                                "): " + cc.why);

    std::vector<Label> cellStart(nChunks + 1, 0);
    std::vector<Offset> loopStart(nChunks + 1, 0), vertexStart(nChunks + 1, 0);
    for (std::size_t k = 0; k < nChunks; ++k) {
        cellStart[k + 1] = cellStart[k] + counts[k].cells;
        loopStart[k + 1] = loopStart[k] + counts[k].loops;
        vertexStart[k + 1] = vertexStart[k] + counts[k].vertices;
    }
    // Fresh memory costs its page faults (dearly on virtual machines): two threads take them.
    CellFaceLoops& loops = out.loops;
    tbb::parallel_invoke(
        [&] { sizeHuge(loops.loopVertices, static_cast<std::size_t>(vertexStart[nChunks])); },
        [&] {
            sizeHuge(loops.loopOffsets, static_cast<std::size_t>(loopStart[nChunks]) + 1);
            sizeHuge(loops.cellFaceOffsets, static_cast<std::size_t>(cellStart[nChunks]) + 1);
            if (keepIndex) sizeHuge(out.kept, static_cast<std::size_t>(cellStart[nChunks]));
        });

    tbb::parallel_for(std::size_t{0}, nChunks, [&](std::size_t k) {
        Offset* cellEnd = loops.cellFaceOffsets.data() + cellStart[k] + 1;
        Offset* loopEnd = loops.loopOffsets.data() + loopStart[k] + 1;
        Label* dst = loops.loopVertices.data() + vertexStart[k];
        vtkIdType* kept = keepIndex ? out.kept.data() + cellStart[k] : nullptr;
        Offset loop = loopStart[k], vertex = vertexStart[k];
        for (vtkIdType c = static_cast<vtkIdType>(k) * kChunk; c < chunkEnd(k); ++c) {
            const int type = g.types[c];
            if (const LinearCellFaces* shape = shapeOf(type)) {
                const Id* pts = g.conn + g.off[c];
                for (int f = 0; f < shape->nFaces; ++f) {
                    const auto& face = shape->faces[static_cast<std::size_t>(f)];
                    const int m = shape->faceSize[static_cast<std::size_t>(f)];
                    for (int i = 0; i < m; ++i)
                        *dst++ = static_cast<Label>(pts[face[static_cast<std::size_t>(i)]]);
                    *loopEnd++ = vertex += m;
                }
                loop += shape->nFaces;
            } else if (type == VTK_POLYHEDRON) { // checked in the first pass
                const vtkIdType* s = g.faces + g.locs[c];
                const vtkIdType nf = *s++;
                for (vtkIdType f = 0; f < nf; ++f) {
                    const vtkIdType m = *s++;
                    for (vtkIdType i = 0; i < m; ++i)
                        *dst++ = static_cast<Label>(s[i]);
                    s += m;
                    *loopEnd++ = vertex += m;
                }
                loop += nf;
            } else {
                continue;
            }
            *cellEnd++ = loop;
            if (kept) *kept++ = c;
        }
    });
}

// 2D cells with patch ids become boundary labels: patch "patch<ID>" per distinct id, in
// increasing order.
template <class Id>
void labelTwoDCells(const fs::path& file, const CellView<Id>& g, vtkDataArray* patchIds,
                    BoundaryFaceLabels& labels) {
    const auto idOf = [&](vtkIdType c) {
        return static_cast<std::int64_t>(patchIds->GetComponent(c, 0));
    };
    std::map<std::int64_t, Label> patchOf;
    for (vtkIdType c = 0; c < g.nCells; ++c)
        if (is2dType(g.types[c])) patchOf.emplace(idOf(c), 0);
    for (auto& [id, index] : patchOf) {
        index = static_cast<Label>(labels.patches.size());
        labels.patches.push_back({"patch" + str(id), "patch", 0, 0, {}});
    }
    for (vtkIdType c = 0; c < g.nCells; ++c) {
        const int type = g.types[c];
        if (!is2dType(type)) continue;
        const Id* pts = g.conn + g.off[c];
        const vtkIdType npts = g.off[c + 1] - g.off[c];
        if (npts < 3 || (type == VTK_TRIANGLE && npts != 3) ||
            ((type == VTK_QUAD || type == VTK_PIXEL) && npts != 4))
            throw ImportError::inFile(file, "cell " + str(c) + " (" + cellTypeLabel(type) +
                                                ") has " + str(npts) + " points");
        for (vtkIdType k = 0; k < npts; ++k) {
            // A pixel's points run x fastest, not around it.
            const Id p = pts[type == VTK_PIXEL && k >= 2 ? 5 - k : k];
            if (p < 0 || p >= g.nPoints)
                throw ImportError::inFile(
                    file, "cell " + str(c) + " (" + cellTypeLabel(type) + ") names point " +
                              str(p) + ", out of range for " + str(g.nPoints) + " points");
            labels.faceVertices.push_back(static_cast<Label>(p));
        }
        labels.faceOffsets.push_back(static_cast<Offset>(labels.faceVertices.size()));
        labels.facePatch.push_back(patchOf[idOf(c)]);
    }
}

GridCells cellsOf(const fs::path& file, vtkUnstructuredGrid* grid, const VtkReadOptions& options) {
    GridCells out;
    const vtkIdType nCells = grid->GetNumberOfCells();
    const vtkIdType nPoints = grid->GetNumberOfPoints();
    if (nCells == 0) throw ImportError::inFile(file, "the unstructured grid has no cells");
    if (nPoints > kMaxLabel || nCells > kMaxLabel)
        throw ImportError::inFile(file, "the grid has " + str(nPoints) + " points and " +
                                            str(nCells) +
                                            " cells; at most 2^31-1 of each can be addressed");
    vtkCellArray* cells = grid->GetCells();
    vtkUnsignedCharArray* typeArray = grid->GetCellTypesArray();
    if (!cells || !typeArray || typeArray->GetNumberOfValues() != nCells ||
        cells->GetNumberOfCells() != nCells)
        throw ImportError::inFile(file, "the grid's cell types and cells disagree in number");
    const unsigned char* types = typeArray->GetPointer(0);

    TypeCensus census;
    for (vtkIdType c = 0; c < nCells; ++c)
        ++census.count[types[c]];
    vtkIdType nLower = 0, n2d = 0;
    for (int t = 0; t < 256; ++t) {
        if (isLowerDimType(t)) nLower += census.count[static_cast<std::size_t>(t)];
        if (is2dType(t)) n2d += census.count[static_cast<std::size_t>(t)];
    }
    vtkDataArray* patchIds = n2d > 0 ? findPatchIdArray(grid) : nullptr;
    refuseUnreadable(file, census, patchIds != nullptr, options);
    if (nLower == nCells)
        throw ImportError::inFile(file, "the grid has no volume cells, only " +
                                            listTypes(census, isLowerDimType));
    if (patchIds) out.patchIdArray = patchIds->GetName();
    out.skipped = static_cast<Label>(nLower - (patchIds ? n2d : 0));

    vtkIdTypeArray* faceArray = grid->GetFaces();
    vtkIdTypeArray* locArray = grid->GetFaceLocations();
    withCellStorage(cells, [&](const auto* off, const auto* conn) {
        using Id = std::remove_cvref_t<decltype(*off)>;
        CellView<Id> g;
        g.nCells = nCells, g.nPoints = nPoints, g.types = types, g.off = off, g.conn = conn;
        if (faceArray)
            g.faces = faceArray->GetPointer(0), g.nFaceValues = faceArray->GetNumberOfValues();
        if (locArray && locArray->GetNumberOfValues() == nCells) g.locs = locArray->GetPointer(0);
        if (auto bad = checkOffsets(off, nCells, cells->GetNumberOfConnectivityIds()))
            throw ImportError::inFile(file, "bad cell connectivity: " + *bad);
        buildLoops(file, g, nLower > 0, out);
        if (patchIds) labelTwoDCells(file, g, patchIds, out.labels);
    });
    return out;
}

// Points of the patch blocks are mapped to internal points by exact coordinates (CoordTable.hpp):
// foamToVTK writes the same float values into both.
using detail::CoordTable;
using detail::keyOf;

// Adds the polygons of the patch blocks to `labels`, their points mapped to internal points.
void addPatchLabels(const fs::path& file, const std::vector<PatchBlock>& blocks,
                    const std::vector<Vec3>& points, BoundaryFaceLabels& labels) {
    if (blocks.empty()) return;
    std::vector<std::vector<Vec3>> blockPoints;
    std::size_t total = 0;
    for (const PatchBlock& b : blocks) {
        blockPoints.push_back(pointsOf(b.data));
        total += blockPoints.back().size();
    }
    CoordTable table(total);
    std::vector<std::vector<Label>> keyOfPoint(blocks.size());
    for (std::size_t b = 0; b < blocks.size(); ++b) {
        keyOfPoint[b].reserve(blockPoints[b].size());
        for (const Vec3& p : blockPoints[b])
            keyOfPoint[b].push_back(table.insert(keyOf(p)));
    }
    // Scanning the (many) internal points against the (few) patch points keeps the table small.
    std::vector<Label> internalOfKey(table.size(), -1);
    for (std::size_t i = 0; i < points.size(); ++i)
        if (const Label k = table.find(keyOf(points[i]));
            k >= 0 && internalOfKey[static_cast<std::size_t>(k)] < 0)
            internalOfKey[static_cast<std::size_t>(k)] = static_cast<Label>(i);

    for (std::size_t b = 0; b < blocks.size(); ++b) {
        const Label patch = static_cast<Label>(labels.patches.size());
        labels.patches.push_back({blocks[b].name, blocks[b].type, 0, 0, {}});
        vtkCellArray* polys = blocks[b].data->GetPolys();
        const vtkIdType nPolys = polys->GetNumberOfCells();
        const vtkIdType nPts = static_cast<vtkIdType>(blockPoints[b].size());
        withCellStorage(polys, [&](const auto* off, const auto* conn) {
            if (auto bad = checkOffsets(off, nPolys, polys->GetNumberOfConnectivityIds()))
                throw ImportError::inFile(file, "patch block '" + blocks[b].name + "': " + *bad);
            for (vtkIdType c = 0; c < nPolys; ++c) {
                if (off[c + 1] - off[c] < 3)
                    throw ImportError::inFile(file, "patch block '" + blocks[b].name +
                                                        "': polygon " + str(c) + " has " +
                                                        str(off[c + 1] - off[c]) + " points");
                for (auto k = off[c]; k < off[c + 1]; ++k) {
                    const auto v = conn[k];
                    if (v < 0 || v >= nPts)
                        throw ImportError::inFile(
                            file, "patch block '" + blocks[b].name + "': polygon " + str(c) +
                                      " names point " + str(v) + ", out of range for " + str(nPts));
                    const Label internal = internalOfKey[static_cast<std::size_t>(
                        keyOfPoint[b][static_cast<std::size_t>(v)])];
                    if (internal < 0) {
                        const Vec3& p = blockPoints[b][static_cast<std::size_t>(v)];
                        throw ImportError::inFile(
                            file, "patch block '" + blocks[b].name + "': point " + str(v) + " (" +
                                      std::to_string(p.x) + " " + std::to_string(p.y) + " " +
                                      std::to_string(p.z) +
                                      ") is no point of the internal mesh (patch points are "
                                      "matched by exact coordinates)");
                    }
                    labels.faceVertices.push_back(internal);
                }
                labels.faceOffsets.push_back(static_cast<Offset>(labels.faceVertices.size()));
                labels.facePatch.push_back(patch);
            }
        });
    }
}

template <class T>
void copyValues(const T* src, int nComp, vtkIdType nTuples, const std::vector<vtkIdType>* rows,
                std::vector<double>& out) {
    const std::size_t nc = static_cast<std::size_t>(nComp);
    if (!rows) {
        out.resize(static_cast<std::size_t>(nTuples) * nc);
        for (std::size_t i = 0; i < out.size(); ++i)
            out[i] = static_cast<double>(src[i]);
        return;
    }
    out.resize(rows->size() * nc);
    for (std::size_t i = 0; i < rows->size(); ++i)
        for (std::size_t k = 0; k < nc; ++k)
            out[i * nc + k] =
                static_cast<double>(src[static_cast<std::size_t>((*rows)[i]) * nc + k]);
}

Field fieldOf(vtkDataArray* a, FieldCentring centring, const std::vector<vtkIdType>* rows) {
    Field f;
    f.name = a->GetName();
    f.centring = centring;
    f.components = a->GetNumberOfComponents();
    const vtkIdType n = a->GetNumberOfTuples();
    if (a->HasStandardMemoryLayout()) {
        switch (a->GetDataType()) {
            vtkTemplateMacro(copyValues(static_cast<const VTK_TT*>(a->GetVoidPointer(0)),
                                        f.components, n, rows, f.values));
        default:
            break;
        }
        if (!f.values.empty() || n == 0) return f;
    }
    const std::size_t nc = static_cast<std::size_t>(f.components);
    const std::size_t count = rows ? rows->size() : static_cast<std::size_t>(n);
    f.values.resize(count * nc);
    for (std::size_t i = 0; i < count; ++i)
        for (std::size_t k = 0; k < nc; ++k)
            f.values[i * nc + k] =
                a->GetComponent(rows ? (*rows)[i] : static_cast<vtkIdType>(i), static_cast<int>(k));
    return f;
}

// Cell and point arrays with 1 or 3 components become fields (cell arrays restricted to the 3D
// cells), in file order or in the order asked for; a cell and a point array may share a name.
std::vector<Field> fieldsOf(const fs::path& file, vtkUnstructuredGrid* grid, const GridCells& gc,
                            const VtkReadOptions& options) {
    struct Candidate {
        vtkDataArray* array;
        FieldCentring centring;
    };
    std::vector<Candidate> candidates;
    std::vector<std::string> oddComponents; // names of arrays skipped for their components
    const auto collect = [&](vtkDataSetAttributes* attrs, FieldCentring centring,
                             vtkIdType nTuples) {
        for (int i = 0; i < attrs->GetNumberOfArrays(); ++i) {
            vtkDataArray* a = attrs->GetArray(i); // null for string and other non-numeric arrays
            if (!a || !a->GetName() || !*a->GetName()) continue;
            const std::string name = a->GetName();
            if (centring == FieldCentring::Cell && name == gc.patchIdArray) continue;
            if (name == "vtkGhostType" || name == "vtkOriginalCellIds" ||
                name == "vtkOriginalPointIds")
                continue;
            if (a->GetNumberOfComponents() != 1 && a->GetNumberOfComponents() != 3) {
                oddComponents.push_back(name);
                continue;
            }
            if (a->GetNumberOfTuples() != nTuples)
                throw ImportError::inFile(
                    file, std::string(centring == FieldCentring::Cell ? "cell" : "point") +
                              " data array '" + name + "' has " + str(a->GetNumberOfTuples()) +
                              " tuples, expected " + str(nTuples));
            candidates.push_back({a, centring});
        }
    };
    collect(grid->GetCellData(), FieldCentring::Cell, grid->GetNumberOfCells());
    collect(grid->GetPointData(), FieldCentring::Point, grid->GetNumberOfPoints());

    const std::vector<vtkIdType>* rows = gc.kept.empty() ? nullptr : &gc.kept;
    std::vector<Field> fields;
    const auto convert = [&](const Candidate& c) {
        fields.push_back(
            fieldOf(c.array, c.centring, c.centring == FieldCentring::Cell ? rows : nullptr));
    };
    if (options.fields.empty()) {
        for (const Candidate& c : candidates)
            convert(c);
        return fields;
    }
    for (const std::string& want : options.fields) {
        bool found = false;
        for (const Candidate& c : candidates)
            if (want == c.array->GetName()) convert(c), found = true;
        if (found) continue;
        if (std::find(oddComponents.begin(), oddComponents.end(), want) != oddComponents.end())
            throw ImportError::inFile(file, "requested field '" + want +
                                                "' has neither 1 nor 3 components");
        std::string have;
        for (const Candidate& c : candidates)
            have += (have.empty() ? "" : ", ") + std::string(c.array->GetName());
        throw ImportError::inFile(file, "requested field '" + want + "' not found (fields: " +
                                            (have.empty() ? "none" : have) + ")");
    }
    return fields;
}

} // namespace

PolyMesh readVtk(const fs::path& file, const VtkReadOptions& options, VtkFileInfo* info) {
    std::error_code ec;
    const fs::file_status st = fs::status(file, ec);
    if (!fs::exists(st)) throw ImportError::inFile(file, "no such file");
    if (fs::is_directory(st))
        throw ImportError::inFile(file, "is a directory, expected a VTK file (.vtk, .vtu, .vtm)");
    if (fs::file_size(file, ec) == 0 && !ec)
        throw ImportError::inFile(file, "empty file, expected a VTK file (.vtk, .vtu, .vtm)");
    const std::optional<FileKind> kind = kindOf(file);
    const auto isPolyData = [&] {
        const std::string head = fileStart(file, 1024);
        return head.find("type=\"PolyData\"") != std::string::npos ||
               head.find("type='PolyData'") != std::string::npos;
    };
    if (!kind && isPolyData())
        throw ImportError::inFile(file, "holds VTK polydata (a surface), expected an unstructured "
                                        "grid (.vtk, .vtu) or a multiblock (.vtm)");
    if (!kind)
        throw ImportError::inFile(file, "not a VTK file: expected a legacy .vtk, an XML "
                                        "unstructured grid .vtu or an XML multiblock .vtm");

    const auto t0 = Clock::now();
    VtkInput in = *kind == FileKind::Legacy ? readLegacy(file)
                  : *kind == FileKind::Xml  ? readXml(file)
                                            : readMultiblock(file);
    const double readSeconds = secondsSince(t0);
    if (!in.grid || in.grid->GetNumberOfPoints() == 0)
        throw ImportError::inFile(file, "the unstructured grid has no points");

    // Cells and points (with fields) side by side: both are mostly page faults of fresh arrays.
    // Errors of either are reported in a fixed order, cells first.
    const auto t1 = Clock::now();
    GridCells gc;
    std::vector<Vec3> points;
    std::exception_ptr cellError, pointError;
    tbb::parallel_invoke(
        [&] {
            try {
                gc = cellsOf(file, in.grid, options);
            } catch (...) {
                cellError = std::current_exception();
            }
        },
        [&] {
            try {
                points = pointsOf(in.grid);
            } catch (...) {
                pointError = std::current_exception();
            }
        });
    if (cellError) std::rethrow_exception(cellError);
    if (pointError) std::rethrow_exception(pointError);
    double matchSeconds = secondsSince(t1);
    std::vector<Field> fields = fieldsOf(file, in.grid, gc, options);
    const auto tl = Clock::now();
    addPatchLabels(file, in.patches, points, gc.labels);
    const std::string kindName = in.kind;
    // VTK's copy is no longer needed: free it before the matching allocates its own.
    in = {};
    const double lf = secondsSince(tl);

    const auto t2 = Clock::now();
    CellFaceMatchReport report;
    const bool haveLabels = !gc.labels.facePatch.empty() || !gc.labels.patches.empty();
    PolyMesh mesh;
    try {
        mesh = matchCellFaces(std::move(points), gc.loops, haveLabels ? &gc.labels : nullptr, {},
                              &report);
    } catch (const std::invalid_argument& e) {
        throw ImportError::inFile(file, e.what());
    }
    matchSeconds += secondsSince(t2) + lf;
    mesh.fields = std::move(fields);

    if (info) {
        info->kind = kindName;
        info->skipped2dCells = gc.skipped;
        info->reorientedCells = report.reorientedCells;
        info->vtkReadSeconds = readSeconds;
        info->matchSeconds = matchSeconds;
    }
    return mesh;
}

bool isVtkPath(const fs::path& path) {
    const std::string e = lowerExtension(path);
    if (e == ".vtk" || e == ".vtu" || e == ".vtm") return true;
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return false;
    return kindOf(path).has_value(); // by content: legacy header or <VTKFile ... UnstructuredGrid>
}

} // namespace tsfsl
