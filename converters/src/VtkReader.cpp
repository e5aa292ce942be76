// VTK importer (see VtkReader.hpp).
//
// Plan: VTK's own reader fills a vtkUnstructuredGrid (and, for a .vtm, polydata patches). Its
// complaints, which VTK prints rather than throws, are collected for the duration of the read
// (observers on the reader, plus an output window that routes this thread's messages to the
// read in progress) and become an ImportError. The grid's raw arrays (cell types, offsets,
// connectivity, polyhedron face streams) are then checked and turned into face loops in two
// passes: the first counts and validates, the second copies vertex ids in parallel. The VTK
// objects are released before the loops go to matchCellFaces, which builds the PolyMesh.
//
// The legacy reader is wrapped: VTK 9.1 decomposes polyhedron face streams without bounds checks
// (a stream that claims more faces than its cell holds reads past the buffer), so our subclass
// reads the sections itself through vtkDataReader's parsing routines and validates every
// polyhedron before handing the cells to the grid.
#include "tsfsl/io/VtkReader.hpp"

#include "CoordTable.hpp"
#include "NumberText.hpp"
#include "tsfsl/io/ImportError.hpp"
#include "tsfsl/mesh/CellFaceMatching.hpp"
#include "tsfsl/mesh/HugePages.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_invoke.h>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>
#include <vtkByteSwap.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkCommand.h>
#include <vtkCompositeDataSet.h>
#include <vtkDataArray.h>
#include <vtkDataObjectTreeIterator.h>
#include <vtkExecutive.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkInformation.h>
#include <vtkLogger.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkObjectFactory.h>
#include <vtkOutputWindow.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkTypeInt32Array.h>
#include <vtkTypeInt64Array.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridReader.h>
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

// --- VTK's messages ---------------------------------------------------------------------------

// Turns "ERROR: In ./IO/XML/vtkXMLReader.cxx, line 521\nvtkXMLUnstructuredGridReader (0x55..):
// Error parsing input file.\n\n" into "Error parsing input file." (the source location and the
// object address mean nothing to a user).
std::string cleanVtkMessage(std::string_view raw) {
    std::string text;
    std::size_t pos = 0;
    while (pos < raw.size()) {
        std::size_t end = raw.find('\n', pos);
        if (end == std::string_view::npos) end = raw.size();
        std::string_view line = raw.substr(pos, end - pos);
        pos = end + 1;
        if (line.starts_with("ERROR: In ") || line.starts_with("Warning: In ") ||
            line.starts_with("Generic Warning: In "))
            continue;
        // "ClassName (0x...): message"
        if (const std::size_t at = line.find(" (0x"); at != std::string_view::npos) {
            if (const std::size_t close = line.find("): ", at); close != std::string_view::npos)
                line.remove_prefix(close + 3);
        }
        for (char c : line) {
            const bool space = c == ' ' || c == '\t' || c == '\r';
            if (space && (text.empty() || text.back() == ' ')) continue;
            text += space ? ' ' : c;
        }
        if (!text.empty() && text.back() != ' ') text += ' ';
    }
    while (!text.empty() && text.back() == ' ')
        text.pop_back();
    return text;
}

// What VTK said during one read: errors and warnings alike (a reader warns about data it could
// not read, e.g. "Error reading binary data!", and then goes on), cleaned, without repeats.
struct VtkMessages {
    std::vector<std::string> texts;

    void add(const char* raw) {
        if (!raw) return;
        std::string t = cleanVtkMessage(raw);
        if (t.empty() || std::find(texts.begin(), texts.end(), t) != texts.end()) return;
        texts.push_back(std::move(t));
    }
    [[nodiscard]] bool empty() const { return texts.empty(); }
    // The executive's "Algorithm X(0x..) returned failure for request: vtkInformation (...)
    // Debug: Off ..." follows the reader's own message and only dumps pipeline state: it is
    // left out, or cut to "X failed" when nothing else was said.
    [[nodiscard]] std::string joined() const {
        std::vector<std::string> said, failures;
        for (const std::string& t : texts) {
            const std::size_t at = t.find(" returned failure for request");
            if (t.starts_with("Algorithm ") && at != std::string::npos) {
                std::string who = t.substr(10, at - 10);
                if (const std::size_t p = who.find("(0x"); p != std::string::npos) who.resize(p);
                failures.push_back(who + " failed");
            } else {
                said.push_back(t);
            }
        }
        std::string s;
        for (const std::string& t : said.empty() ? failures : said)
            s += (s.empty() ? "" : "; ") + t;
        return s;
    }
};

// The read in progress on this thread, if any.
thread_local VtkMessages* tCurrentRead = nullptr;

// Process-wide output window that hands the messages of a read in progress to that read and
// passes everything else on to the window that was installed before. This catches what no
// observer sees: messages of VTK's internal objects (the executive, the XML parser, the readers
// of a multiblock's pieces) and generic warnings without an object.
class RoutingOutputWindow : public vtkOutputWindow {
public:
    static RoutingOutputWindow* New();

    void DisplayText(const char* t) override {
        if (!capture(t) && previous_) previous_->DisplayText(t);
    }
    void DisplayErrorText(const char* t) override {
        if (!capture(t) && previous_) previous_->DisplayErrorText(t);
    }
    void DisplayWarningText(const char* t) override {
        if (!capture(t) && previous_) previous_->DisplayWarningText(t);
    }
    void DisplayGenericWarningText(const char* t) override {
        if (!capture(t) && previous_) previous_->DisplayGenericWarningText(t);
    }
    void DisplayDebugText(const char* t) override {
        if (previous_) previous_->DisplayDebugText(t);
    }
    void setPrevious(vtkOutputWindow* w) { previous_ = w; }

private:
    static bool capture(const char* t) {
        if (!tCurrentRead) return false;
        tCurrentRead->add(t);
        return true;
    }
    vtkSmartPointer<vtkOutputWindow> previous_;

public:
    // VTK's type boilerplate; last, as it ends without a ';'.
    vtkTypeMacro(RoutingOutputWindow, vtkOutputWindow)
};
vtkStandardNewMacro(RoutingOutputWindow);

void installRoutingOutputWindow() {
    static std::once_flag once;
    std::call_once(once, [] {
        vtkSmartPointer<vtkOutputWindow> previous = vtkOutputWindow::GetInstance();
        if (RoutingOutputWindow::SafeDownCast(previous)) return;
        auto window = vtkSmartPointer<RoutingOutputWindow>::New();
        window->setPrevious(previous);
        vtkOutputWindow::SetInstance(window);
    });
}

// VTK 9 hands every message without an observer to vtkLogger, which prints it to stderr before
// (and besides) the output window sees it. While any read runs, vtkLogger's stderr output is
// off; the output window still gets every message.
class LoggerSilence {
public:
    LoggerSilence() {
        const std::lock_guard lock(mutex_);
        if (depth_++ == 0) {
            saved_ = vtkLogger::GetCurrentVerbosityCutoff();
            vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
        }
    }
    ~LoggerSilence() {
        const std::lock_guard lock(mutex_);
        if (--depth_ == 0) vtkLogger::SetStderrVerbosity(saved_);
    }
    LoggerSilence(const LoggerSilence&) = delete;
    LoggerSilence& operator=(const LoggerSilence&) = delete;

private:
    static inline std::mutex mutex_;
    static inline int depth_ = 0;
    static inline vtkLogger::Verbosity saved_ = vtkLogger::VERBOSITY_WARNING;
};

// Collects VTK's messages while alive (one per read; reads on other threads are unaffected).
class MessageCapture {
public:
    MessageCapture() : outer_(tCurrentRead) {
        installRoutingOutputWindow();
        tCurrentRead = &messages_;
    }
    ~MessageCapture() { tCurrentRead = outer_; }
    MessageCapture(const MessageCapture&) = delete;
    MessageCapture& operator=(const MessageCapture&) = delete;

    [[nodiscard]] VtkMessages& messages() { return messages_; }

private:
    LoggerSilence silence_;
    VtkMessages messages_;
    VtkMessages* outer_;
};

// Error and warning observer for a reader (VTK then calls it instead of the output window).
class MessageObserver : public vtkCommand {
public:
    static MessageObserver* New() { return new MessageObserver; }
    void Execute(vtkObject*, unsigned long, void* callData) override {
        if (sink) sink->add(static_cast<const char*>(callData));
    }
    VtkMessages* sink = nullptr;
};

void observe(vtkAlgorithm* reader, MessageObserver* observer) {
    reader->AddObserver(vtkCommand::ErrorEvent, observer);
    reader->AddObserver(vtkCommand::WarningEvent, observer);
    if (vtkExecutive* exec = reader->GetExecutive()) {
        exec->AddObserver(vtkCommand::ErrorEvent, observer);
        exec->AddObserver(vtkCommand::WarningEvent, observer);
    }
}

// --- cell types -------------------------------------------------------------------------------

std::string cellTypeName(int type) {
    switch (type) {
#define TSFSL_VTK_TYPE(t)                                                                          \
    case t:                                                                                        \
        return #t;
        TSFSL_VTK_TYPE(VTK_EMPTY_CELL)
        TSFSL_VTK_TYPE(VTK_VERTEX)
        TSFSL_VTK_TYPE(VTK_POLY_VERTEX)
        TSFSL_VTK_TYPE(VTK_LINE)
        TSFSL_VTK_TYPE(VTK_POLY_LINE)
        TSFSL_VTK_TYPE(VTK_TRIANGLE)
        TSFSL_VTK_TYPE(VTK_TRIANGLE_STRIP)
        TSFSL_VTK_TYPE(VTK_POLYGON)
        TSFSL_VTK_TYPE(VTK_PIXEL)
        TSFSL_VTK_TYPE(VTK_QUAD)
        TSFSL_VTK_TYPE(VTK_TETRA)
        TSFSL_VTK_TYPE(VTK_VOXEL)
        TSFSL_VTK_TYPE(VTK_HEXAHEDRON)
        TSFSL_VTK_TYPE(VTK_WEDGE)
        TSFSL_VTK_TYPE(VTK_PYRAMID)
        TSFSL_VTK_TYPE(VTK_PENTAGONAL_PRISM)
        TSFSL_VTK_TYPE(VTK_HEXAGONAL_PRISM)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_EDGE)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_TRIANGLE)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_QUAD)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_POLYGON)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_TETRA)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_HEXAHEDRON)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_WEDGE)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_PYRAMID)
        TSFSL_VTK_TYPE(VTK_BIQUADRATIC_QUAD)
        TSFSL_VTK_TYPE(VTK_TRIQUADRATIC_HEXAHEDRON)
        TSFSL_VTK_TYPE(VTK_TRIQUADRATIC_PYRAMID)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_LINEAR_QUAD)
        TSFSL_VTK_TYPE(VTK_QUADRATIC_LINEAR_WEDGE)
        TSFSL_VTK_TYPE(VTK_BIQUADRATIC_QUADRATIC_WEDGE)
        TSFSL_VTK_TYPE(VTK_BIQUADRATIC_QUADRATIC_HEXAHEDRON)
        TSFSL_VTK_TYPE(VTK_BIQUADRATIC_TRIANGLE)
        TSFSL_VTK_TYPE(VTK_CUBIC_LINE)
        TSFSL_VTK_TYPE(VTK_CONVEX_POINT_SET)
        TSFSL_VTK_TYPE(VTK_POLYHEDRON)
        TSFSL_VTK_TYPE(VTK_PARAMETRIC_CURVE)
        TSFSL_VTK_TYPE(VTK_PARAMETRIC_SURFACE)
        TSFSL_VTK_TYPE(VTK_PARAMETRIC_TRI_SURFACE)
        TSFSL_VTK_TYPE(VTK_PARAMETRIC_QUAD_SURFACE)
        TSFSL_VTK_TYPE(VTK_PARAMETRIC_TETRA_REGION)
        TSFSL_VTK_TYPE(VTK_PARAMETRIC_HEX_REGION)
        TSFSL_VTK_TYPE(VTK_HIGHER_ORDER_EDGE)
        TSFSL_VTK_TYPE(VTK_HIGHER_ORDER_TRIANGLE)
        TSFSL_VTK_TYPE(VTK_HIGHER_ORDER_QUAD)
        TSFSL_VTK_TYPE(VTK_HIGHER_ORDER_POLYGON)
        TSFSL_VTK_TYPE(VTK_HIGHER_ORDER_TETRAHEDRON)
        TSFSL_VTK_TYPE(VTK_HIGHER_ORDER_WEDGE)
        TSFSL_VTK_TYPE(VTK_HIGHER_ORDER_PYRAMID)
        TSFSL_VTK_TYPE(VTK_HIGHER_ORDER_HEXAHEDRON)
        TSFSL_VTK_TYPE(VTK_LAGRANGE_CURVE)
        TSFSL_VTK_TYPE(VTK_LAGRANGE_TRIANGLE)
        TSFSL_VTK_TYPE(VTK_LAGRANGE_QUADRILATERAL)
        TSFSL_VTK_TYPE(VTK_LAGRANGE_TETRAHEDRON)
        TSFSL_VTK_TYPE(VTK_LAGRANGE_HEXAHEDRON)
        TSFSL_VTK_TYPE(VTK_LAGRANGE_WEDGE)
        TSFSL_VTK_TYPE(VTK_LAGRANGE_PYRAMID)
        TSFSL_VTK_TYPE(VTK_BEZIER_CURVE)
        TSFSL_VTK_TYPE(VTK_BEZIER_TRIANGLE)
        TSFSL_VTK_TYPE(VTK_BEZIER_QUADRILATERAL)
        TSFSL_VTK_TYPE(VTK_BEZIER_TETRAHEDRON)
        TSFSL_VTK_TYPE(VTK_BEZIER_HEXAHEDRON)
        TSFSL_VTK_TYPE(VTK_BEZIER_WEDGE)
        TSFSL_VTK_TYPE(VTK_BEZIER_PYRAMID)
#undef TSFSL_VTK_TYPE
    default:
        return "unknown cell type";
    }
}

std::string cellTypeLabel(int type) {
    return cellTypeName(type) + " (" + str(type) + ")";
}

// A linear 3D cell as face loops over its local vertex numbers, each loop ordered so that its
// right-hand normal points out of the cell for VTK's vertex order (checked by the tests through
// positive volumes).
struct CellShape {
    int nPoints = 0;
    int nFaces = 0;
    std::array<std::int8_t, 8> faceSize{};
    std::array<std::array<std::int8_t, 6>, 8> faces{};
    int loopVertices = 0; // sum of faceSize
};

constexpr CellShape makeShape(int nPoints, std::initializer_list<std::initializer_list<int>> fs) {
    CellShape s;
    s.nPoints = nPoints;
    for (const auto& f : fs) {
        int k = 0;
        for (int v : f)
            s.faces[static_cast<std::size_t>(s.nFaces)][static_cast<std::size_t>(k++)] =
                static_cast<std::int8_t>(v);
        s.faceSize[static_cast<std::size_t>(s.nFaces)] = static_cast<std::int8_t>(k);
        s.loopVertices += k;
        ++s.nFaces;
    }
    return s;
}

// (0,1,2) has its normal towards 3.
constexpr CellShape kTetra = makeShape(4, {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}});
// Voxel points run x fastest, then y, then z (not around the faces as a hexahedron's do).
constexpr CellShape kVoxel = makeShape(
    8, {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {1, 3, 7, 5}, {3, 2, 6, 7}, {2, 0, 4, 6}});
// (0,1,2,3) has its normal towards (4,5,6,7).
constexpr CellShape kHexahedron = makeShape(
    8, {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}});
// (0,1,2) has its normal away from (3,4,5).
constexpr CellShape kWedge =
    makeShape(6, {{0, 1, 2}, {3, 5, 4}, {0, 3, 4, 1}, {1, 4, 5, 2}, {2, 5, 3, 0}});
// (0,1,2,3) has its normal towards the apex 4.
constexpr CellShape kPyramid =
    makeShape(5, {{0, 3, 2, 1}, {0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}});
// Prisms as the hexahedron: bottom polygon with its normal towards the top one.
constexpr CellShape kPentagonalPrism = makeShape(10, {{0, 4, 3, 2, 1},
                                                      {5, 6, 7, 8, 9},
                                                      {0, 1, 6, 5},
                                                      {1, 2, 7, 6},
                                                      {2, 3, 8, 7},
                                                      {3, 4, 9, 8},
                                                      {4, 0, 5, 9}});
constexpr CellShape kHexagonalPrism = makeShape(12, {{0, 5, 4, 3, 2, 1},
                                                     {6, 7, 8, 9, 10, 11},
                                                     {0, 1, 7, 6},
                                                     {1, 2, 8, 7},
                                                     {2, 3, 9, 8},
                                                     {3, 4, 10, 9},
                                                     {4, 5, 11, 10},
                                                     {5, 0, 6, 11}});

const CellShape* shapeOf(int type) {
    switch (type) {
    case VTK_TETRA:
        return &kTetra;
    case VTK_VOXEL:
        return &kVoxel;
    case VTK_HEXAHEDRON:
        return &kHexahedron;
    case VTK_WEDGE:
        return &kWedge;
    case VTK_PYRAMID:
        return &kPyramid;
    case VTK_PENTAGONAL_PRISM:
        return &kPentagonalPrism;
    case VTK_HEXAGONAL_PRISM:
        return &kHexagonalPrism;
    default:
        return nullptr;
    }
}

bool is2dType(int type) {
    return type == VTK_TRIANGLE || type == VTK_QUAD || type == VTK_POLYGON || type == VTK_PIXEL;
}
// Cells below three dimensions that skip2d also drops (0D and 1D cells carry no faces at all).
bool isLowerDimType(int type) {
    return is2dType(type) || type == VTK_VERTEX || type == VTK_POLY_VERTEX || type == VTK_LINE ||
           type == VTK_POLY_LINE || type == VTK_TRIANGLE_STRIP;
}

// --- polyhedron face streams ------------------------------------------------------------------

struct StreamCount {
    Offset loops = 0;
    Offset vertices = 0;
    vtkIdType used = 0; // values of the stream, nFaces included
};

// Checks the face stream `s[0, n)` of one polyhedron, laid out as (nFaces, n0, ids.., n1, ..):
// the faces must fit in the n values, each with at least 3 vertex ids in [0, nPoints).
// `exact`: the stream must use all n values (a legacy cell holds exactly its stream). Returns
// what is wrong, for a message naming the cell.
template <class Id>
std::optional<std::string> checkFaceStream(const Id* s, vtkIdType n, vtkIdType nPoints, bool exact,
                                           StreamCount& count) {
    if (n < 1) return "its face stream is empty";
    const std::int64_t nFaces = s[0];
    if (nFaces < 4)
        return "its face stream starts with " + str(nFaces) +
               " faces (a closed polyhedron needs at least 4)";
    if (nFaces > n)
        return "its face stream claims " + str(nFaces) + " faces but holds only " + str(n - 1) +
               " values";
    vtkIdType pos = 1;
    count.loops = nFaces;
    count.vertices = 0;
    for (std::int64_t f = 0; f < nFaces; ++f) {
        if (pos >= n)
            return "its face stream claims " + str(nFaces) + " faces but ends after " + str(f);
        const std::int64_t m = s[pos++];
        if (m < 3)
            return "face " + str(f) + " of its face stream has " + str(m) +
                   " vertices (at least 3 needed)";
        if (m > n - pos)
            return "face " + str(f) + " of its face stream claims " + str(m) +
                   " vertices but only " + str(n - pos) + " values are left";
        for (const Id* v = s + pos; v != s + pos + m; ++v)
            if (*v < 0 || *v >= nPoints)
                return "face " + str(f) + " of its face stream names vertex " + str(*v) +
                       ", out of range for " + str(nPoints) + " points";
        pos += static_cast<vtkIdType>(m);
        count.vertices += m;
    }
    if (exact && pos != n)
        return "its face stream of " + str(nFaces) + " faces ends after " + str(pos) +
               " of the cell's " + str(n) + " values";
    count.used = pos;
    return std::nullopt;
}

// Calls fn(Id const* offsets, Id const* connectivity) with the cell array's raw storage.
template <class Fn> decltype(auto) withCellStorage(vtkCellArray* cells, Fn&& fn) {
    if (cells->IsStorage64Bit())
        return fn(cells->GetOffsetsArray64()->GetPointer(0),
                  cells->GetConnectivityArray64()->GetPointer(0));
    return fn(cells->GetOffsetsArray32()->GetPointer(0),
              cells->GetConnectivityArray32()->GetPointer(0));
}

// Offsets start at 0, never decrease and end at the connectivity size: otherwise a cell range
// would lie outside the connectivity array.
template <class Id>
std::optional<std::string> checkOffsets(const Id* off, vtkIdType nCells, vtkIdType nConn) {
    if (nCells > 0 && off[0] != 0) return "cell offsets start at " + str(off[0]) + ", not 0";
    for (vtkIdType c = 0; c < nCells; ++c)
        if (off[c + 1] < off[c])
            return "cell offsets decrease at cell " + str(c) + " (" + str(off[c]) + " then " +
                   str(off[c + 1]) + ")";
    if (off[nCells] != nConn)
        return "cell offsets end at " + str(off[nCells]) + " but the connectivity holds " +
               str(nConn) + " ids";
    return std::nullopt;
}

// --- the legacy reader, checked ---------------------------------------------------------------

// vtkUnstructuredGridReader with the cell sections checked before they reach the grid (see the
// note at the top). Problems VTK itself reports go through its messages as usual; the ones only
// we see are kept in `problem`.
class CheckedLegacyReader : public vtkUnstructuredGridReader {
public:
    static CheckedLegacyReader* New();
    int ReadMeshSimple(const std::string& fname, vtkDataObject* output) override;

    std::string problem;
    bool binary = false;

private:
    // Closes the file however ReadMeshSimple returns.
    struct FileCloser {
        vtkDataReader* r;
        ~FileCloser() { r->CloseVTKFile(); }
    };

    bool fail(std::string what) {
        if (problem.empty()) problem = std::move(what);
        return false;
    }
    // For ReadMeshSimple: VTK's pipeline takes 1 as "done", and the problem is ours to report.
    int stop(std::string what) {
        fail(std::move(what));
        return 1;
    }
    // Whether `count` values of at least `bytesEach` bytes can still follow in the file: counts
    // read from the file size our arrays, and a garbled count must not allocate terabytes.
    bool fits(vtkIdType count, int bytesEach) {
        const std::streamoff here = GetIStream()->tellg();
        if (here < 0 || fileSize_ < 0) return true;
        return count <= (fileSize_ - here + 1) / bytesEach;
    }
    std::streamoff fileSize_ = -1;

    bool readLegacyCells(vtkSmartPointer<vtkCellArray>& cells);
    bool readCellTypes(std::vector<int>& types);
    bool setCells(vtkUnstructuredGrid* grid, vtkCellArray* cells, std::vector<int>& types);

public:
    // VTK's type boilerplate; last, as it ends without a ';'.
    vtkTypeMacro(CheckedLegacyReader, vtkUnstructuredGridReader)
};
vtkStandardNewMacro(CheckedLegacyReader);

int CheckedLegacyReader::ReadMeshSimple(const std::string& fname, vtkDataObject* output) {
    auto* grid = vtkUnstructuredGrid::SafeDownCast(output);
    if (!grid) return 0;
    problem.clear();
    if (!OpenVTKFile(fname.c_str())) return 1; // VTK has said why
    FileCloser closer{this};
    std::error_code ec;
    const auto size = fs::file_size(fname, ec);
    fileSize_ = ec ? -1 : static_cast<std::streamoff>(size);
    if (!ReadHeader(fname.c_str())) return 1;
    binary = GetFileType() == VTK_BINARY;

    char word[256];
    if (!ReadString(word)) return stop("the file ends after its header");
    if (std::strcmp(LowerCase(word), "dataset") != 0)
        return stop(std::string("expected DATASET after the header, found '") + word + "'");
    if (!ReadString(word)) return stop("the file ends after DATASET");
    if (std::strcmp(LowerCase(word), "unstructured_grid") != 0) {
        std::string type = word;
        for (char& c : type)
            c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
        return stop("the dataset is " + type +
                    ", not UNSTRUCTURED_GRID: only unstructured grids hold volume cells");
    }

    vtkSmartPointer<vtkCellArray> cells;
    std::vector<int> types;
    bool haveTypes = false;
    vtkIdType nPoints = -1;
    while (ReadString(word)) {
        LowerCase(word);
        if (std::strcmp(word, "field") == 0) {
            vtkFieldData* fd = ReadFieldData();
            if (!fd) return stop("cannot read the FIELD section");
            grid->SetFieldData(fd);
            fd->Delete();
        } else if (std::strcmp(word, "points") == 0) {
            if (!Read(&nPoints) || nPoints < 0) return stop("cannot read the number of POINTS");
            if (nPoints > std::numeric_limits<vtkIdType>::max() / 3 ||
                !fits(3 * nPoints, binary ? 4 : 2))
                return stop("POINTS claims " + str(nPoints) +
                            " points, more than the rest of the file holds");
            if (!ReadPointCoordinates(grid, nPoints)) return stop("cannot read the POINTS");
        } else if (std::strcmp(word, "cells") == 0) {
            if (!readLegacyCells(cells)) return 1;
        } else if (std::strcmp(word, "cell_types") == 0) {
            if (!readCellTypes(types)) return 1;
            haveTypes = true;
        } else if (std::strcmp(word, "cell_data") == 0 || std::strcmp(word, "point_data") == 0) {
            const bool cellData = word[0] == 'c';
            // The grid must have its cells before arrays are attached to them.
            if (!cells || !haveTypes)
                return stop(std::string(cellData ? "CELL_DATA" : "POINT_DATA") +
                            " comes before CELLS and CELL_TYPES");
            if (!setCells(grid, cells, types)) return 1;
            vtkIdType n = 0;
            if (!Read(&n)) return stop("cannot read the size of the data section");
            const vtkIdType expected = cellData ? grid->GetNumberOfCells() : nPoints;
            if (n != expected)
                return stop(std::string(cellData ? "CELL_DATA" : "POINT_DATA") + " is for " +
                            str(n) + (cellData ? " cells" : " points") + ", the grid has " +
                            str(expected));
            // Reads every following section too (POINT_DATA after CELL_DATA).
            if (cellData)
                ReadCellData(grid, n);
            else
                ReadPointData(grid, n);
            return 1;
        } else {
            return stop(std::string("unexpected keyword '") + word + "'");
        }
    }
    if (nPoints < 0) return stop("the file has no POINTS section");
    if (!cells) return stop("the file has no CELLS section");
    if (!haveTypes) return stop("the file has no CELL_TYPES section");
    setCells(grid, cells, types);
    return 1;
}

bool CheckedLegacyReader::readLegacyCells(vtkSmartPointer<vtkCellArray>& cells) {
    if (FileMajorVersion >= 5) {
        // "CELLS nOffsets nConnectivity", then OFFSETS and CONNECTIVITY arrays, read by VTK
        // after a look at the two sizes.
        const std::streampos start = GetIStream()->tellg();
        vtkIdType nOffsets = 0, nIds = 0;
        if (!Read(&nOffsets) || !Read(&nIds) || nOffsets < 0 || nIds < 0)
            return fail("cannot read the two sizes after CELLS");
        if (nOffsets > std::numeric_limits<vtkIdType>::max() - nIds ||
            !fits(nOffsets + nIds, binary ? 4 : 2))
            return fail("CELLS claims " + str(nOffsets) + " offsets and " + str(nIds) +
                        " ids, more than the rest of the file holds");
        GetIStream()->seekg(start);
        if (!ReadCells(cells) || !cells) return fail("cannot read the CELLS section");
        const vtkIdType nCells = cells->GetNumberOfCells();
        const vtkIdType nConn = cells->GetNumberOfConnectivityIds();
        if (auto bad = withCellStorage(cells, [&](const auto* off, const auto*) {
                return checkOffsets(off, nCells, nConn);
            }))
            return fail("CELLS: " + *bad);
        return true;
    }
    // Before 5.0: "CELLS nCells size" and then size ints, each cell as (n, ids...).
    vtkIdType nCells = 0, size = 0;
    if (!Read(&nCells) || !Read(&size) || nCells < 0 || size < 0)
        return fail("cannot read the two sizes after CELLS");
    if (!fits(size, binary ? 4 : 2))
        return fail("CELLS claims " + str(size) + " values, more than the rest of the file holds");
    std::vector<int> raw(static_cast<std::size_t>(size));
    if (!ReadCellsLegacy(size, raw.data()))
        return fail("cannot read the " + str(size) + " values of CELLS");
    auto offsets = vtkSmartPointer<vtkIdTypeArray>::New();
    auto conn = vtkSmartPointer<vtkIdTypeArray>::New();
    offsets->SetNumberOfValues(nCells + 1);
    if (size < nCells)
        return fail("CELLS has " + str(size) + " values for " + str(nCells) + " cells");
    conn->SetNumberOfValues(size - nCells);
    vtkIdType* off = offsets->GetPointer(0);
    vtkIdType* ids = conn->GetPointer(0);
    vtkIdType pos = 0, out = 0;
    for (vtkIdType c = 0; c < nCells; ++c) {
        if (pos >= size)
            return fail("CELLS ends after " + str(c) + " of its " + str(nCells) + " cells");
        const vtkIdType n = raw[static_cast<std::size_t>(pos++)];
        if (n < 0 || n > size - pos)
            return fail("cell " + str(c) + " in CELLS claims " + str(n) + " values, " +
                        str(size - pos) + " are left");
        off[c] = out;
        for (vtkIdType k = 0; k < n; ++k)
            ids[out++] = raw[static_cast<std::size_t>(pos++)];
    }
    off[nCells] = out;
    if (pos != size)
        return fail("CELLS holds " + str(size) + " values but its " + str(nCells) + " cells use " +
                    str(pos));
    cells = vtkSmartPointer<vtkCellArray>::New();
    cells->SetData(offsets, conn);
    return true;
}

bool CheckedLegacyReader::readCellTypes(std::vector<int>& types) {
    vtkIdType n = 0;
    if (!Read(&n) || n < 0) return fail("cannot read the number of CELL_TYPES");
    if (!fits(n, binary ? 4 : 2))
        return fail("CELL_TYPES claims " + str(n) + " types, more than the rest of the file holds");
    types.assign(static_cast<std::size_t>(n), 0);
    if (binary) {
        char line[256];
        GetIStream()->getline(line, 256); // the rest of the CELL_TYPES line
        GetIStream()->read(reinterpret_cast<char*>(types.data()),
                           static_cast<std::streamsize>(sizeof(int) * types.size()));
        if (GetIStream()->gcount() != static_cast<std::streamsize>(sizeof(int) * types.size()))
            return fail("the file ends inside the " + str(n) + " binary CELL_TYPES");
        vtkByteSwap::Swap4BERange(types.data(), static_cast<std::size_t>(n));
    } else {
        for (vtkIdType i = 0; i < n; ++i)
            if (!Read(&types[static_cast<std::size_t>(i)]))
                return fail("cannot read cell type " + str(i) + " of " + str(n) + " in CELL_TYPES");
    }
    return true;
}

bool CheckedLegacyReader::setCells(vtkUnstructuredGrid* grid, vtkCellArray* cells,
                                   std::vector<int>& types) {
    if (grid->GetCells() && grid->GetNumberOfCells() > 0) return true; // already set
    const vtkIdType nCells = cells->GetNumberOfCells();
    if (static_cast<vtkIdType>(types.size()) != nCells)
        return fail("CELLS lists " + str(nCells) + " cells but CELL_TYPES " + str(types.size()));
    const vtkIdType nPoints = grid->GetNumberOfPoints();
    // Polyhedra carry their face stream in place of their points; VTK decomposes it unchecked.
    const auto bad = withCellStorage(cells, [&](const auto* off, const auto* conn) {
        std::optional<std::string> what;
        StreamCount count;
        for (vtkIdType c = 0; c < nCells && !what; ++c)
            if (types[static_cast<std::size_t>(c)] == VTK_POLYHEDRON)
                if ((what =
                         checkFaceStream(conn + off[c], off[c + 1] - off[c], nPoints, true, count)))
                    *what = "cell " + str(c) + " (" + cellTypeLabel(VTK_POLYHEDRON) + "): " + *what;
        return what;
    });
    if (bad) return fail(*bad);
    grid->SetCells(types.data(), cells);
    return true;
}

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
                                  "; skip them with --skip-2d (VtkReadOptions::skip2d)");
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
            if (const CellShape* shape = shapeOf(type)) {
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
            if (const CellShape* shape = shapeOf(type)) {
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
