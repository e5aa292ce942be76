// VTU writer (see VtuWriter.hpp).
//
// The grid is built in bulk: per cell, first its VTK type and the sizes of its point list and (a
// polyhedron) face stream (in parallel), then a prefix sum, then the fill, again in parallel.
// Points and fields are handed to VTK without a copy (VTK arrays over the mesh's own memory,
// which outlives the write).
#include "tsfsl/converters/VtuWriter.hpp"

#include "NumberText.hpp"
#include "tsfsl/formats/OutputTemporary.hpp"
#include "tsfsl/mesh/CellShape.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>
#include <set>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkCommand.h>
#include <vtkDoubleArray.h>
#include <vtkExecutive.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>
#include <vtkXMLWriter.h>

namespace tsfsl {

namespace fs = std::filesystem;

namespace {

using detail::str;

[[noreturn]] void inconsistent(const std::string& what) {
    throw std::invalid_argument("writeVtu: inconsistent mesh: " + what);
}

// Everything the grid is built from must be in range: VTK would write garbage silently.
void requireConsistent(const PolyMesh& m) {
    const std::size_t nFaces = m.owner.size();
    if (m.nCells < 0) inconsistent("nCells is " + str(m.nCells));
    if (m.neighbour.size() != nFaces)
        inconsistent(str(static_cast<std::int64_t>(nFaces)) + " owners but " +
                     str(static_cast<std::int64_t>(m.neighbour.size())) + " neighbours");
    if (m.faceOffsets.size() != nFaces + 1 || m.faceOffsets.front() != 0 ||
        m.faceOffsets.back() != static_cast<Offset>(m.faceVertices.size()))
        inconsistent("face offsets do not match the faces and their vertices");
    for (std::size_t f = 0; f < nFaces; ++f) {
        if (m.faceOffsets[f + 1] < m.faceOffsets[f])
            inconsistent("face offsets decrease at face " + str(static_cast<std::int64_t>(f)));
        if (m.owner[f] < 0 || m.owner[f] >= m.nCells)
            inconsistent("face " + str(static_cast<std::int64_t>(f)) + " has owner " +
                         str(m.owner[f]));
        if (m.neighbour[f] != kNoCell && (m.neighbour[f] < 0 || m.neighbour[f] >= m.nCells))
            inconsistent("face " + str(static_cast<std::int64_t>(f)) + " has neighbour " +
                         str(m.neighbour[f]));
    }
    const Label nPoints = m.nPoints();
    for (std::size_t i = 0; i < m.faceVertices.size(); ++i)
        if (m.faceVertices[i] < 0 || m.faceVertices[i] >= nPoints)
            inconsistent("face vertex " + str(m.faceVertices[i]) + " out of range for " +
                         str(nPoints) + " points");
    for (const Field& f : m.fields) {
        const std::size_t n =
            static_cast<std::size_t>(f.centring == FieldCentring::Cell ? m.nCells : nPoints);
        if ((f.components != 1 && f.components != 3) ||
            f.values.size() != n * static_cast<std::size_t>(f.components))
            inconsistent("field '" + f.name + "' has " +
                         str(static_cast<std::int64_t>(f.values.size())) + " values for " +
                         str(static_cast<std::int64_t>(n)) + " items of " + str(f.components) +
                         " components");
    }
}

// A set of point ids for one cell at a time: open addressing in a table of at least twice the
// cell's vertex references, emptied by clearing only the slots used.
class PointSet {
public:
    void start(std::size_t refs) {
        for (Label m : members_)
            slots_[slotOf(m)] = -1;
        members_.clear();
        if (slots_.size() < 2 * refs) {
            std::size_t n = 64;
            while (n < 2 * refs)
                n *= 2;
            slots_.assign(n, -1);
        }
        mask_ = slots_.size() - 1;
    }
    void insert(Label v) {
        std::size_t s = hash(v) & mask_;
        while (slots_[s] >= 0) {
            if (slots_[s] == v) return;
            s = (s + 1) & mask_;
        }
        slots_[s] = v;
        members_.push_back(v);
    }
    [[nodiscard]] const std::vector<Label>& members() const { return members_; }

private:
    static std::size_t hash(Label v) {
        return static_cast<std::size_t>(static_cast<std::uint32_t>(v) * 0x9e3779b1U) >> 7;
    }
    // Where v sits now (it is in the table).
    [[nodiscard]] std::size_t slotOf(Label v) const {
        std::size_t s = hash(v) & mask_;
        while (slots_[s] != v)
            s = (s + 1) & mask_;
        return s;
    }
    std::vector<Label> slots_;
    std::vector<Label> members_;
    std::size_t mask_ = 0;
};

// A VTK double array over memory the mesh owns (VTK neither copies nor frees it).
vtkSmartPointer<vtkDoubleArray> wrap(const double* data, std::size_t count, int components,
                                     const std::string& name) {
    auto a = vtkSmartPointer<vtkDoubleArray>::New();
    a->SetNumberOfComponents(components);
    if (!name.empty()) a->SetName(name.c_str());
    // The writer only reads the array; SetArray takes a non-const pointer nonetheless.
    a->SetArray(const_cast<double*>(data), static_cast<vtkIdType>(count), 1);
    return a;
}

// --- standard cells -----------------------------------------------------------------------------

// A cell's faces as loops oriented out of the cell, in fixed buffers: the standard shapes have
// at most 6 faces of at most 4 vertices.
struct SmallCell {
    int nFaces = 0;
    int size[6] = {};
    Label v[6][4] = {};

    [[nodiscard]] bool inFace(int k, Label x) const {
        for (int i = 0; i < size[k]; ++i)
            if (v[k][i] == x) return true;
        return false;
    }
    // The vertex joined to x by an edge of a face other than `base`, not itself in `base`
    // (hexahedra and prisms: the vertex above x), or -1.
    [[nodiscard]] Label across(int base, Label x) const {
        for (int k = 0; k < nFaces; ++k) {
            if (k == base) continue;
            for (int i = 0; i < size[k]; ++i) {
                const Label u = v[k][i], w = v[k][(i + 1) % size[k]];
                if (u == x && !inFace(base, w)) return w;
                if (w == x && !inFace(base, u)) return u;
            }
        }
        return -1;
    }
};

bool loadSmallCell(const PolyMesh& mesh, const CellFaces& cellFaces, Label c, SmallCell& s) {
    const auto faces = cellFaces.of(c);
    if (faces.size() > 6) return false;
    s.nFaces = 0;
    for (const Label f : faces) {
        const auto fv = mesh.face(f);
        const int n = static_cast<int>(fv.size());
        if (n < 3 || n > 4) return false;
        const int k = s.nFaces++;
        s.size[k] = n;
        // faces point out of their owner: the neighbour sees them reversed
        const bool own = mesh.owner[static_cast<std::size_t>(f)] == c;
        for (int i = 0; i < n; ++i)
            s.v[k][i] = fv[static_cast<std::size_t>(own ? i : n - 1 - i)];
    }
    return true;
}

// The VTK type of a cell of this shape (VTK_POLYHEDRON where VTK has no standard cell for it).
int vtkTypeOf(CellShape shape) {
    switch (shape) {
    case CellShape::Hexahedron:
        return VTK_HEXAHEDRON;
    case CellShape::Prism:
        return VTK_WEDGE;
    case CellShape::Pyramid:
        return VTK_PYRAMID;
    case CellShape::Tetrahedron:
        return VTK_TETRA;
    default:
        return VTK_POLYHEDRON;
    }
}

int pointsOfType(int type) {
    switch (type) {
    case VTK_HEXAHEDRON:
        return 8;
    case VTK_WEDGE:
        return 6;
    case VTK_PYRAMID:
        return 5;
    case VTK_TETRA:
        return 4;
    default:
        return 0;
    }
}

// The cell's points in the order VTK defines for `type` (a standard type) into `out`; false
// when its faces do not fit the type's model (then it is written as a polyhedron). The cell's
// loops point out of it: reversed, a loop's right-hand normal points into the cell, which is
// VTK's first face of a hexahedron, pyramid and tetrahedron; a wedge's (0,1,2) points out.
bool vtkOrder(const SmallCell& s, int type, vtkIdType* out) {
    const int baseSize = type == VTK_HEXAHEDRON || type == VTK_PYRAMID ? 4 : 3;
    int base = -1;
    for (int k = 0; k < s.nFaces && base < 0; ++k)
        if (s.size[k] == baseSize) base = k;
    if (base < 0) return false;
    const Label* b = s.v[base];
    int n = 0;
    if (type == VTK_WEDGE) {
        out[0] = b[0], out[1] = b[1], out[2] = b[2];
        n = 3;
    } else {
        for (int i = 0; i < baseSize; ++i)
            out[i] = b[i == 0 ? 0 : baseSize - i];
        n = baseSize;
    }
    if (type == VTK_HEXAHEDRON || type == VTK_WEDGE) {
        for (int i = 0; i < n; ++i) {
            const Label up = s.across(base, static_cast<Label>(out[i]));
            if (up < 0) return false;
            out[n + i] = up;
        }
        n *= 2;
    } else {
        // tetrahedron, pyramid: the apex is the one vertex off the base
        Label apex = -1;
        for (int k = 0; k < s.nFaces && apex < 0; ++k)
            for (int i = 0; i < s.size[k] && apex < 0; ++i)
                if (!s.inFace(base, s.v[k][i])) apex = s.v[k][i];
        if (apex < 0) return false;
        out[n++] = apex;
    }
    for (int i = 0; i < n; ++i) // distinct points (a model cell has them; be sure)
        for (int j = 0; j < i; ++j)
            if (out[i] == out[j]) return false;
    return true;
}

vtkSmartPointer<vtkStringArray> strings(const char* name, const std::vector<std::string>& values) {
    auto a = vtkSmartPointer<vtkStringArray>::New();
    a->SetName(name);
    a->SetNumberOfValues(static_cast<vtkIdType>(values.size()));
    for (std::size_t i = 0; i < values.size(); ++i)
        a->SetValue(static_cast<vtkIdType>(i), values[i]);
    return a;
}

vtkSmartPointer<vtkUnstructuredGrid> buildGrid(const PolyMesh& mesh, VtuWriteReport& report) {
    static_assert(sizeof(Vec3) == 3 * sizeof(double), "points are handed to VTK as doubles");
    const CellFaces cellFaces = buildCellFaces(mesh);
    const Label nCells = mesh.nCells;
    const std::size_t nc = static_cast<std::size_t>(nCells);

    // A polyhedron's distinct points, in the order its faces first name them, through a small
    // hash set per thread (a per-point stamp array would be read at random: the points of a cell
    // lie anywhere in the point list; sorting each cell's vertex list costs more).
    tbb::enumerable_thread_specific<PointSet> sets;
    const auto distinctPoints = [&](Label c, PointSet& set) {
        Offset refs = 0;
        for (Label f : cellFaces.of(c))
            refs += mesh.faceSize(f);
        set.start(static_cast<std::size_t>(refs));
        for (Label f : cellFaces.of(c))
            for (Label v : mesh.face(f))
                set.insert(v);
    };
    // The cell's VTK type, its points in VTK's order if it is a standard cell.
    const auto typeOf = [&](Label c, vtkIdType* order) {
        const int type = vtkTypeOf(classifyCell(mesh, cellFaces, c));
        if (type == VTK_POLYHEDRON) return type;
        SmallCell s;
        return loadSmallCell(mesh, cellFaces, c, s) && vtkOrder(s, type, order) ? type
                                                                                : VTK_POLYHEDRON;
    };

    // Sizes: points per cell; face stream (nFaces, then size and vertices per face) of each
    // polyhedron.
    auto types = vtkSmartPointer<vtkUnsignedCharArray>::New();
    types->SetNumberOfValues(nCells);
    unsigned char* type = types->GetPointer(0);
    std::vector<vtkIdType> streamStart(nc + 1, 0), pointStart(nc + 1, 0);
    tbb::parallel_for(tbb::blocked_range<Label>(0, nCells, 1024), [&](const auto& r) {
        PointSet& set = sets.local();
        vtkIdType order[8];
        for (Label c = r.begin(); c != r.end(); ++c) {
            const auto cu = static_cast<std::size_t>(c);
            const int t = typeOf(c, order);
            type[cu] = static_cast<unsigned char>(t);
            if (t != VTK_POLYHEDRON) {
                pointStart[cu + 1] = pointsOfType(t);
                continue;
            }
            vtkIdType stream = 1;
            for (Label f : cellFaces.of(c))
                stream += 1 + mesh.faceSize(f);
            distinctPoints(c, set);
            streamStart[cu + 1] = stream;
            pointStart[cu + 1] = static_cast<vtkIdType>(set.members().size());
        }
    });
    for (std::size_t c = 0; c < nc; ++c) {
        streamStart[c + 1] += streamStart[c];
        pointStart[c + 1] += pointStart[c];
        switch (type[c]) {
        case VTK_HEXAHEDRON:
            ++report.hexahedra;
            break;
        case VTK_WEDGE:
            ++report.wedges;
            break;
        case VTK_PYRAMID:
            ++report.pyramids;
            break;
        case VTK_TETRA:
            ++report.tetrahedra;
            break;
        default:
            ++report.polyhedra;
        }
    }
    const bool anyPolyhedron = report.polyhedra > 0;

    auto offsets = vtkSmartPointer<vtkIdTypeArray>::New();
    auto conn = vtkSmartPointer<vtkIdTypeArray>::New();
    offsets->SetNumberOfValues(nCells + 1);
    conn->SetNumberOfValues(pointStart[nc]);
    vtkIdType* ids = conn->GetPointer(0);
    std::copy(pointStart.begin(), pointStart.end(), offsets->GetPointer(0));
    // Face locations and streams for polyhedra only (VTK: location -1 for the other cells).
    auto faceLocations = vtkSmartPointer<vtkIdTypeArray>::New();
    auto faces = vtkSmartPointer<vtkIdTypeArray>::New();
    vtkIdType* locs = nullptr;
    vtkIdType* stream = nullptr;
    if (anyPolyhedron) {
        faceLocations->SetNumberOfValues(nCells);
        faces->SetNumberOfValues(streamStart[nc]);
        locs = faceLocations->GetPointer(0);
        stream = faces->GetPointer(0);
    }

    tbb::parallel_for(tbb::blocked_range<Label>(0, nCells, 1024), [&](const auto& r) {
        PointSet& set = sets.local();
        for (Label c = r.begin(); c != r.end(); ++c) {
            const auto cu = static_cast<std::size_t>(c);
            if (type[cu] != VTK_POLYHEDRON) {
                typeOf(c, ids + pointStart[cu]);
                if (locs) locs[cu] = -1;
                continue;
            }
            locs[cu] = streamStart[cu];
            vtkIdType* s = stream + streamStart[cu];
            *s++ = cellFaces.count(c);
            for (Label f : cellFaces.of(c)) {
                const auto verts = mesh.face(f);
                *s++ = static_cast<vtkIdType>(verts.size());
                // Faces point out of their owner: the neighbour sees them reversed.
                if (mesh.owner[static_cast<std::size_t>(f)] == c)
                    s = std::copy(verts.begin(), verts.end(), s);
                else
                    s = std::copy(verts.rbegin(), verts.rend(), s);
            }
            distinctPoints(c, set);
            std::copy(set.members().begin(), set.members().end(), ids + pointStart[cu]);
        }
    });

    auto cells = vtkSmartPointer<vtkCellArray>::New();
    cells->SetData(offsets, conn);
    auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
    auto points = vtkSmartPointer<vtkPoints>::New();
    points->SetData(
        wrap(mesh.points.empty() ? nullptr : &mesh.points[0].x, 3 * mesh.points.size(), 3, ""));
    grid->SetPoints(points);
    if (anyPolyhedron)
        grid->SetCells(types, cells, faceLocations, faces);
    else
        grid->SetCells(types, cells);
    for (const Field& f : mesh.fields) {
        auto a = wrap(f.values.data(), f.values.size(), f.components, f.name);
        if (f.centring == FieldCentring::Cell)
            grid->GetCellData()->AddArray(a);
        else
            grid->GetPointData()->AddArray(a);
    }
    return grid;
}

// --- patches ------------------------------------------------------------------------------------

// One patch as polydata: its faces as stored (out of the domain), its points (numbered in order
// of first use), the point fields on them and, per face, the cell fields of the face's cell.
vtkSmartPointer<vtkPolyData> buildPatch(const PolyMesh& mesh, const Patch& patch,
                                        std::vector<Label>& localOf) {
    std::vector<Label> used;
    auto offsets = vtkSmartPointer<vtkIdTypeArray>::New();
    auto conn = vtkSmartPointer<vtkIdTypeArray>::New();
    offsets->SetNumberOfValues(patch.size + 1);
    vtkIdType* off = offsets->GetPointer(0);
    off[0] = 0;
    for (Label i = 0; i < patch.size; ++i) {
        const auto face = mesh.face(patch.start + i);
        for (const Label v : face) {
            auto& l = localOf[static_cast<std::size_t>(v)];
            if (l < 0) {
                l = static_cast<Label>(used.size());
                used.push_back(v);
            }
            conn->InsertNextValue(l);
        }
        off[i + 1] = conn->GetNumberOfValues();
    }
    for (const Label v : used)
        localOf[static_cast<std::size_t>(v)] = -1;

    auto pts = vtkSmartPointer<vtkDoubleArray>::New();
    pts->SetNumberOfComponents(3);
    pts->SetNumberOfTuples(static_cast<vtkIdType>(used.size()));
    for (std::size_t i = 0; i < used.size(); ++i)
        pts->SetTypedTuple(static_cast<vtkIdType>(i),
                           &mesh.points[static_cast<std::size_t>(used[i])].x);
    auto points = vtkSmartPointer<vtkPoints>::New();
    points->SetData(pts);
    auto polys = vtkSmartPointer<vtkCellArray>::New();
    polys->SetData(offsets, conn);
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    poly->SetPoints(points);
    poly->SetPolys(polys);
    for (const Field& f : mesh.fields) {
        auto a = vtkSmartPointer<vtkDoubleArray>::New();
        a->SetName(f.name.c_str());
        a->SetNumberOfComponents(f.components);
        const auto nc = static_cast<std::size_t>(f.components);
        if (f.centring == FieldCentring::Cell) {
            a->SetNumberOfTuples(patch.size);
            for (Label i = 0; i < patch.size; ++i)
                a->SetTypedTuple(
                    i, f.values.data() +
                           nc * static_cast<std::size_t>(
                                    mesh.owner[static_cast<std::size_t>(patch.start + i)]));
            poly->GetCellData()->AddArray(a);
        } else {
            a->SetNumberOfTuples(static_cast<vtkIdType>(used.size()));
            for (std::size_t i = 0; i < used.size(); ++i)
                a->SetTypedTuple(static_cast<vtkIdType>(i),
                                 f.values.data() + nc * static_cast<std::size_t>(used[i]));
            poly->GetPointData()->AddArray(a);
        }
    }
    poly->GetFieldData()->AddArray(strings("PatchType", {patch.type}));
    return poly;
}

// Patches must tile the boundary faces for their blocks to be the boundary.
void requirePatches(const PolyMesh& m) {
    for (const Patch& p : m.patches)
        if (p.start < m.nInternalFaces || p.size < 0 || p.start + p.size > m.nFaces())
            inconsistent("patch '" + p.name + "' covers faces [" + str(p.start) + ", " +
                         str(std::int64_t{p.start} + p.size) + "), outside the boundary faces [" +
                         str(m.nInternalFaces) + ", " + str(m.nFaces()) + ")");
}

// "a, b, c" (at most `shown` of them, then "and N more").
std::string listOf(const std::vector<std::string>& items, std::size_t shown = 12) {
    std::string s;
    for (std::size_t i = 0; i < items.size() && i < shown; ++i)
        s += (i ? ", " : "") + items[i];
    if (items.size() > shown)
        s += ", and " + str(static_cast<std::int64_t>(items.size() - shown)) + " more";
    return s;
}

// A file name for a patch: letters, digits, '.', '_', '-' kept, anything else '_'; unique among
// `taken` (compared without case, for case-insensitive file systems).
std::string patchFileName(const std::string& name, std::set<std::string>& taken) {
    std::string base;
    for (const char ch : name) {
        const auto u = static_cast<unsigned char>(ch);
        base += std::isalnum(u) || ch == '.' || ch == '_' || ch == '-' ? ch : '_';
    }
    if (base.empty() || base.find_first_not_of('.') == std::string::npos) base = "patch";
    auto lower = [](std::string s) {
        for (char& ch : s)
            ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        return s;
    };
    std::string candidate = base;
    for (int i = 1; taken.contains(lower(candidate)); ++i)
        candidate = base + "_" + std::to_string(i);
    taken.insert(lower(candidate));
    return candidate;
}

std::string xmlEscaped(const std::string& s) {
    std::string out;
    for (const char ch : s) {
        switch (ch) {
        case '&':
            out += "&amp;";
            break;
        case '<':
            out += "&lt;";
            break;
        case '>':
            out += "&gt;";
            break;
        case '"':
            out += "&quot;";
            break;
        case '\'':
            out += "&apos;";
            break;
        default:
            out += ch;
        }
    }
    return out;
}

// --- writing ------------------------------------------------------------------------------------

// Collects the writer's complaints (VTK would print them).
class MessageObserver : public vtkCommand {
public:
    static MessageObserver* New() { return new MessageObserver; }
    void Execute(vtkObject*, unsigned long, void* callData) override {
        if (!callData) return;
        std::string t = static_cast<const char*>(callData);
        // Drop VTK's "ERROR: In file, line N" and "Class (0x..): " prefixes.
        if (const auto nl = t.find('\n'); t.starts_with("ERROR: In ") && nl != std::string::npos)
            t.erase(0, nl + 1);
        if (const auto at = t.find("): "); at != std::string::npos && t.find(" (0x") < at)
            t.erase(0, at + 3);
        while (!t.empty() && (t.back() == '\n' || t.back() == ' '))
            t.pop_back();
        // The executive's "Algorithm X returned failure for request: <pipeline dump>" only
        // repeats that the writer failed (Write() says so too).
        if (t.starts_with("Algorithm ") && t.find(" returned failure for request") != t.npos)
            return;
        text += (text.empty() ? "" : "; ") + t;
    }
    std::string text;
};

void configure(vtkXMLWriter* writer, const VtuWriteOptions& options) {
    writer->SetHeaderTypeToUInt64(); // arrays beyond 4 GiB
    if (options.ascii) {
        writer->SetDataModeToAscii();
    } else {
        writer->SetDataModeToAppended();
        writer->EncodeAppendedDataOff(); // raw bytes, not base64
    }
    if (options.compress && !options.ascii) {
        writer->SetCompressorTypeToZLib();
        // zlib's fastest level: files some 3% larger than at VTK's default (5), written in half
        // the time (1.5M polyhedra: 18 s instead of 43 s).
        writer->SetCompressionLevel(1);
    } else {
        writer->SetCompressorTypeToNone();
    }
}

// Writes `data` to `file` (no rename) with VTK's XML writer of type Writer; on failure removes
// what it wrote and throws, naming `shownAs`.
template <class Writer>
void writeXml(vtkDataObject* data, const fs::path& file, const fs::path& shownAs,
              const VtuWriteOptions& options) {
    auto writer = vtkSmartPointer<Writer>::New();
    vtkNew<MessageObserver> observer;
    writer->AddObserver(vtkCommand::ErrorEvent, observer);
    writer->AddObserver(vtkCommand::WarningEvent, observer);
    writer->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, observer);
    writer->SetInputData(data);
    writer->SetFileName(file.c_str());
    configure(writer, options);
    const int ok = writer->Write();
    writer = nullptr;
    if (!ok || !observer->text.empty()) {
        std::error_code ec;
        if (fs::is_regular_file(file, ec)) fs::remove(file, ec); // ours, half written
        throw std::system_error(std::make_error_code(std::errc::io_error),
                                "cannot write " + shownAs.string() +
                                    (observer->text.empty() ? "" : ": " + observer->text));
    }
}

fs::path directoryOf(const fs::path& file) {
    const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw std::system_error(std::make_error_code(std::errc::no_such_file_or_directory),
                                "cannot write " + file.string() + ": no directory " + dir.string());
    return dir;
}

void renameOrThrow(const fs::path& from, const fs::path& to) {
    std::error_code ec;
    fs::rename(from, to, ec);
    if (ec) throw std::system_error(ec, "cannot rename " + from.string() + " to " + to.string());
}

// An existing directory NAME/ next to NAME.vtm may be replaced only if it is an earlier output:
// nothing in it but internal.vtu and boundary/.
bool isEarlierOutput(const fs::path& dir) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        const std::string n = e.path().filename().string();
        if (!(n == "internal.vtu" && e.is_regular_file(ec)) &&
            !(n == "boundary" && e.is_directory(ec)))
            return false;
    }
    return !ec;
}

} // namespace

void writeVtu(const PolyMesh& mesh, const fs::path& file, const VtuWriteOptions& options,
              VtuWriteReport* report) {
    requireConsistent(mesh);
    const fs::path dir = directoryOf(file);
    VtuWriteReport local;
    VtuWriteReport& rep = report ? *report : local;
    rep = {};
    vtkSmartPointer<vtkUnstructuredGrid> grid = buildGrid(mesh, rep);
    if (!mesh.patches.empty()) {
        std::vector<std::string> names, types;
        for (const Patch& p : mesh.patches)
            names.push_back(p.name), types.push_back(p.type);
        // ParaView shows field data in its information panel: the patches are named there at least
        grid->GetFieldData()->AddArray(strings("PatchNames", names));
        grid->GetFieldData()->AddArray(strings("PatchTypes", types));
        rep.warnings.push_back("patches not written (a .vtu holds volume cells only; a .vtm "
                               "holds the patches too): " +
                               listOf(names));
    }

    // Written next to the target and renamed over it, so that readers never see half a file.
    const fs::path tmp = format::outputTemporary(dir / file.filename());
    writeXml<vtkXMLUnstructuredGridWriter>(grid, tmp, file, options);
    std::error_code ec;
    fs::rename(tmp, file, ec);
    if (ec) {
        std::error_code ignored;
        fs::remove(tmp, ignored);
        throw std::system_error(ec, "cannot rename " + tmp.string() + " to " + file.string());
    }
}

void writeVtm(const PolyMesh& mesh, const fs::path& file, const VtuWriteOptions& options,
              VtuWriteReport* report) {
    requireConsistent(mesh);
    requirePatches(mesh);
    const fs::path dir = directoryOf(file);
    VtuWriteReport local;
    VtuWriteReport& rep = report ? *report : local;
    rep = {};

    const std::string stem = file.stem().string();
    const fs::path dataDir = dir / stem;
    const fs::path tmpDir = format::outputTemporary(dataDir);
    const fs::path oldDir = format::outputTemporary(dataDir); // the old data, while swapping
    const fs::path tmpFile = format::outputTemporary(dir / file.filename());
    std::error_code ec;
    if (fs::exists(dataDir, ec) && !(fs::is_directory(dataDir, ec) && isEarlierOutput(dataDir)))
        throw std::system_error(std::make_error_code(std::errc::file_exists),
                                "cannot write " + file.string() + ": " + dataDir.string() +
                                    " exists and is not the data directory of an earlier .vtm "
                                    "(it holds more than internal.vtu and boundary/)");
    bool movedOld = false;
    try {
        fs::remove_all(tmpDir, ec);
        fs::create_directories(tmpDir / "boundary");

        vtkSmartPointer<vtkUnstructuredGrid> grid = buildGrid(mesh, rep);
        writeXml<vtkXMLUnstructuredGridWriter>(grid, tmpDir / "internal.vtu",
                                               dataDir / "internal.vtu", options);
        grid = nullptr;

        std::string blocks;
        std::set<std::string> taken;
        std::vector<Label> localOf(static_cast<std::size_t>(mesh.nPoints()), -1);
        std::vector<std::string> lostEntries;
        for (const Patch& p : mesh.patches) {
            const std::string name = patchFileName(p.name, taken) + ".vtp";
            auto poly = buildPatch(mesh, p, localOf);
            writeXml<vtkXMLPolyDataWriter>(poly, tmpDir / "boundary" / name,
                                           dataDir / "boundary" / name, options);
            blocks += "      <DataSet name='" + xmlEscaped(p.name) + "' file='" +
                      xmlEscaped(stem + "/boundary/" + name) + "' />\n";
            if (!p.entries.empty()) {
                std::string keys;
                for (const DictionaryEntry& e : p.entries)
                    keys += (keys.empty() ? "" : ", ") + e.keyword;
                lostEntries.push_back(p.name + " (" + keys + ")");
            }
        }
        if (!lostEntries.empty())
            rep.warnings.push_back("OpenFOAM patch entries not written (a .vtm holds each patch's "
                                   "name, type and faces only): " +
                                   listOf(lostEntries));

        // The layout of foamToVTK's multiblock (version 1.0: no block indices needed).
        std::ofstream out(tmpFile, std::ios::binary);
        out << "<?xml version='1.0'?>\n"
               "<VTKFile type='vtkMultiBlockDataSet' version='1.0' byte_order='LittleEndian' "
               "header_type='UInt64'>\n"
               "  <vtkMultiBlockDataSet>\n"
               "    <DataSet name='internal' file='"
            << xmlEscaped(stem + "/internal.vtu") << "' />\n"
            << "    <Block name='boundary'>\n"
            << blocks << "    </Block>\n  </vtkMultiBlockDataSet>\n</VTKFile>\n";
        out.close();
        if (!out)
            throw std::system_error(std::make_error_code(std::errc::io_error),
                                    "cannot write " + file.string());

        // Swap the directory in, then the file that names it.
        if (fs::exists(dataDir, ec)) {
            renameOrThrow(dataDir, oldDir);
            movedOld = true;
        }
        renameOrThrow(tmpDir, dataDir);
        renameOrThrow(tmpFile, file);
    } catch (...) {
        std::error_code ignored;
        fs::remove(tmpFile, ignored);
        fs::remove_all(tmpDir, ignored);
        if (movedOld && !fs::exists(dataDir, ignored)) fs::rename(oldDir, dataDir, ignored);
        throw;
    }
    if (movedOld) fs::remove_all(oldDir, ec);
}

} // namespace tsfsl
