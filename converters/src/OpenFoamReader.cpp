// OpenFOAM polyMesh importer (see OpenFoamReader.hpp).
//
// Plan: open every mesh file (mapped, or inflated from .gz), parse its header and first list size,
// and cross-check those sizes and the boundary patches before anything big is allocated. Then
// points, faces, owner and neighbour are parsed concurrently (one task per file), each checking
// its labels as it goes, and finally the fields of the chosen time directory (one task each).
// Lists are read by FoamLists.hpp, fields by OpenFoamFields.hpp; this file holds the mesh files
// (OpenFOAM User Guide, "Mesh description": points, faces, owner, neighbour, boundary).
#include "tsfsl/converters/OpenFoamReader.hpp"

#include "FileBuffer.hpp"
#include "FoamLists.hpp"
#include "FoamTokenizer.hpp"
#include "NumberText.hpp"
#include "OpenFoamFields.hpp"
#include "tsfsl/converters/ImportError.hpp"
#include "tsfsl/math/HugePages.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <exception>
#include <functional>
#include <memory>
#include <oneapi/tbb/task_group.h>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace tsfsl {

namespace fs = std::filesystem;
using detail::FileBuffer;
using detail::fileOrGz;
using detail::FoamHeader;
using detail::FoamTokenizer;
using detail::isDir;
using detail::isFile;
using namespace detail::foam;

namespace {

using detail::str;

std::unique_ptr<Source> openSource(const fs::path& path) {
    return std::make_unique<Source>(FileBuffer::require(path));
}

// --- mesh files -------------------------------------------------------------------------------

// The number after `key:` in an owner note such as "nPoints:882  nCells:400 ...", if any.
std::optional<std::int64_t> noteValue(std::string_view note, std::string_view key) {
    std::size_t at = 0;
    while ((at = note.find(key, at)) != std::string_view::npos) {
        const bool startsWord = at == 0 || note[at - 1] == ' ' || note[at - 1] == '\t';
        at += key.size();
        if (!startsWord || at >= note.size() || note[at] != ':') continue;
        ++at;
        while (at < note.size() && note[at] == ' ')
            ++at;
        std::int64_t v = 0;
        const auto r = std::from_chars(note.data() + at, note.data() + note.size(), v);
        if (r.ec == std::errc()) return v;
        return std::nullopt;
    }
    return std::nullopt;
}

// Estimates the vertex references of an ASCII face list from its size in bytes, so the flat
// vertex array is allocated about once. Labels below nPoints have at most `digits` digits; most
// have that many, so (digits + separator - 1) bytes per label slightly over-estimates the count.
std::size_t estimateFaceVertices(std::size_t bytes, std::int64_t nFaces, std::int64_t nPoints) {
    int digits = 1;
    for (std::int64_t v = std::max<std::int64_t>(nPoints - 1, 0); v >= 10; v /= 10)
        ++digits;
    const std::size_t framing = static_cast<std::size_t>(nFaces) * 4; // "n(" ")" "\n"
    const std::size_t body = bytes > framing ? bytes - framing : 0;
    return std::min(body / static_cast<std::size_t>(std::max(digits, 2)), bytes / 2);
}

struct Faces {
    std::vector<Offset> offsets;
    std::vector<Label> vertices;
};

// faceList: ASCII `N( n(v0 v1 ...) ... )`, or binary `N( n(<raw>) ... )`.
void readFaceList(Source& s, const ListStart& ls, std::int64_t nPoints, Faces& f) {
    FoamTokenizer& tok = s.tok;
    const FoamHeader& h = s.hdr;
    const auto n = static_cast<std::size_t>(ls.count);
    const std::string noun = "faces";
    reserveHugePages(f.offsets, n + 1);
    f.offsets.push_back(0);
    // Binary: each face is its size as text plus at least "()" around its raw labels.
    reserveHugePages(
        f.vertices, h.binary ? (tok.remaining() - std::min(tok.remaining(), n * 4)) / h.labelBytes()
                             : estimateFaceVertices(tok.remaining(), ls.count, nPoints));
    if (ls.uniform) tok.failExpected("'(' opening the list of " + str(ls.count) + " faces");
    openList(tok, ls, noun);
    const std::size_t lb = h.labelBytes();
    const char* e = tok.dataEnd();
    const auto np = static_cast<std::uint64_t>(nPoints);
    for (std::size_t i = 0; i < n; ++i) {
        if (!h.binary) {
            // Fast path: "n(v0 v1 ...)" with plain labels in range, any whitespace between.
            const char* p = detail::skipBlanks(tok.cursor(), e);
            std::uint64_t nv;
            const char* q = detail::scanUnsigned(p, e, nv, detail::kFoamDelim);
            if (q && q != e && *q == '(' && nv <= static_cast<std::uint64_t>(e - q) / 2)
                [[likely]] {
                ++q;
                const std::size_t base = f.vertices.size();
                for (std::uint64_t j = 0; j < nv && q; ++j) {
                    std::uint64_t v;
                    q = detail::scanUnsigned(detail::skipBlanks(q, e), e, v, detail::kFoamDelim);
                    if (q && v < np)
                        f.vertices.push_back(static_cast<Label>(v));
                    else
                        q = nullptr;
                }
                if (q) q = detail::skipBlanks(q, e);
                if (q && q != e && *q == ')') [[likely]] {
                    tok.setCursor(q + 1);
                    f.offsets.push_back(static_cast<Offset>(f.vertices.size()));
                    if (i % kReleaseEvery == 0) s.buf.release(s.offsetOf(p));
                    continue;
                }
                f.vertices.resize(base);
            }
            tok.setCursor(p);
        }
        tok.skipSpace();
        const std::size_t sizeAt = tok.pos();
        std::int64_t nv;
        if (!tok.tryLabel(nv)) [[unlikely]]
            missingItem(tok, static_cast<std::int64_t>(i), ls, noun, "the vertex count of face");
        const std::size_t perVertex = h.binary ? lb : 2;
        if (nv < 0 || static_cast<std::uint64_t>(nv) > tok.remaining() / perVertex) [[unlikely]]
            tok.fail(sizeAt, "face " + str(static_cast<std::int64_t>(i)) + " claims " + str(nv) +
                                 " vertices, more than the " +
                                 str(static_cast<std::int64_t>(tok.remaining())) +
                                 " bytes left in the file can hold");
        auto vertexCheck = [&](std::int64_t v, std::int64_t j, std::size_t at) {
            if (v < 0 || v >= nPoints) [[unlikely]]
                tok.fail(at, "vertex " + str(j) + " of face " + str(static_cast<std::int64_t>(i)) +
                                 " is " + str(v) +
                                 ", out of range: expected a point label in [0, " + str(nPoints) +
                                 ")");
        };
        if (h.binary) {
            const char* block = tok.tryBinaryBlock(nv, lb);
            if (!block) [[unlikely]]
                block = tok.readBinaryBlock(
                    nv, lb, "vertex labels of face " + str(static_cast<std::int64_t>(i)),
                    labelArch(h.labelBits), lb == 4 ? 8 : 4, labelArch(lb == 4 ? 64 : 32));
            const std::size_t base = s.offsetOf(block);
            for (std::int64_t j = 0; j < nv; ++j) {
                const std::int64_t v = loadLabel(block + lb * static_cast<std::size_t>(j), h);
                vertexCheck(v, j, base + lb * static_cast<std::size_t>(j));
                f.vertices.push_back(static_cast<Label>(v));
            }
        } else if (tok.tryChar('(')) {
            for (std::int64_t j = 0; j < nv; ++j) {
                tok.skipSpace();
                const std::size_t at = tok.pos();
                std::int64_t v;
                if (!tok.tryLabel(v)) [[unlikely]] {
                    if (tok.peek() == ')')
                        tok.failHere("face " + str(static_cast<std::int64_t>(i)) + " ends after " +
                                     str(j) + " vertices (its size says " + str(nv) + ")");
                    tok.failExpected("vertex " + str(j) + " of face " +
                                     str(static_cast<std::int64_t>(i)) + " (" + str(nv) +
                                     " vertices)");
                }
                vertexCheck(v, j, at);
                f.vertices.push_back(static_cast<Label>(v));
            }
            if (!tok.tryChar(')')) [[unlikely]]
                tok.failExpected("')' closing face " + str(static_cast<std::int64_t>(i)) + " (" +
                                 str(nv) + " vertices)");
        } else if (tok.tryChar('{')) {
            // `n{v}`: OpenFOAM's form for a list whose entries are all equal.
            tok.skipSpace();
            const std::size_t at = tok.pos();
            std::int64_t v;
            if (!tok.tryLabel(v))
                tok.failExpected("the vertex label of uniform face " +
                                 str(static_cast<std::int64_t>(i)));
            vertexCheck(v, 0, at);
            f.vertices.insert(f.vertices.end(), static_cast<std::size_t>(nv),
                              static_cast<Label>(v));
            tok.expectChar('}', "'}' closing face " + str(static_cast<std::int64_t>(i)));
        } else {
            tok.failExpected("'(' opening face " + str(static_cast<std::int64_t>(i)) + " (" +
                             str(nv) + " vertices)");
        }
        f.offsets.push_back(static_cast<Offset>(f.vertices.size()));
        if (i % kReleaseEvery == 0) s.buf.release(sizeAt);
    }
    closeList(tok, ls, noun);
    tok.expectEnd("the list of faces");
}

// faceCompactList: the offsets list (nFaces + 1 labels) then the flat vertex list.
void readFaceCompactList(Source& s, const ListStart& ls, std::int64_t nPoints, Faces& f) {
    FoamTokenizer& tok = s.tok;
    const auto n = static_cast<std::size_t>(ls.count);
    reserveHugePages(f.offsets, std::max<std::size_t>(n, 1));
    f.offsets.assign(std::max<std::size_t>(n, 1), 0);
    std::int64_t prev = 0;
    bool first = true;
    // Offsets index the flat vertex list, which PolyMesh addresses with 64 bits.
    readLabels(
        s, ls, "face offsets", "face offset", 1, f.offsets.data(),
        [&](std::int64_t v) {
            const bool ok = first ? v == 0 : v >= prev;
            first = false;
            prev = v;
            return ok;
        },
        [&](std::int64_t i, std::int64_t v) {
            return "face offset " + str(i) + " is " + str(v) +
                   (i == 0 ? ", expected 0 (offsets start at 0)"
                           : ", expected offsets that do not decrease (the previous one is " +
                                 str(f.offsets[static_cast<std::size_t>(i - 1)]) + ")");
        },
        INT64_MAX);
    const Offset total = f.offsets[std::max<std::size_t>(n, 1) - 1];
    const ListStart flat = readListStart(s, "face vertex labels", 2, {.labels = 1}, INT64_MAX);
    if (flat.count != total)
        tok.fail(flat.countPos, "the face offsets end at " + str(total) +
                                    " but the face vertex list has " + str(flat.count) +
                                    " labels (expected equal sizes)");
    reserveHugePages(f.vertices, static_cast<std::size_t>(flat.count));
    f.vertices.resize(static_cast<std::size_t>(flat.count));
    readLabels(
        s, flat, "face vertex labels", "face vertex label", nPoints, f.vertices.data(),
        [&](std::int64_t v) { return v >= 0 && v < nPoints; },
        [&](std::int64_t i, std::int64_t v) {
            // Name the face: the first whose end offset lies beyond the flat index.
            const auto it = std::upper_bound(f.offsets.begin(), f.offsets.end(), i);
            const auto face = std::max<std::ptrdiff_t>(it - f.offsets.begin() - 1, 0);
            return "vertex label " + str(i) + " (of face " + str(face) + ") is " + str(v) +
                   ", out of range: expected a point label in [0, " + str(nPoints) + ")";
        });
    tok.expectEnd("the face vertex list");
    if (n == 0) f.offsets.assign(1, 0);
}
struct PatchEntry {
    Patch patch;
    std::size_t pos = 0; // of its name in the boundary file
};

std::vector<PatchEntry> readBoundary(Source& s, std::size_t& countPos) {
    FoamTokenizer& tok = s.tok;
    const ListStart ls = readListStart(s, "patches", 3, {.minBytes = 3});
    countPos = ls.countPos;
    if (ls.uniform) tok.failExpected("'(' opening the list of " + str(ls.count) + " patches");
    openList(tok, ls, "patches");
    std::vector<PatchEntry> patches;
    patches.reserve(static_cast<std::size_t>(ls.count));
    for (std::int64_t i = 0; i < ls.count; ++i) {
        tok.skipSpace();
        PatchEntry e;
        e.pos = tok.pos();
        const std::string_view name = tok.tryWord();
        if (name.empty()) missingItem(tok, i, ls, "patches", "the name of patch");
        e.patch.name = std::string(name);
        const std::string what = "patch '" + e.patch.name + "'";
        tok.expectChar('{', "'{' opening the dictionary of " + what);
        bool haveType = false, haveSize = false, haveStart = false;
        for (;;) {
            if (tok.tryChar('}')) break;
            tok.skipSpace();
            if (tok.atEnd()) tok.fail(e.pos, "the dictionary of " + what + " has no closing '}'");
            const std::string_view key = tok.tryWord();
            if (key.empty()) tok.failExpected("a keyword or '}' in the dictionary of " + what);
            if (key == "type") {
                e.patch.type = std::string(tok.readWord("the type of " + what));
                e.patch.entries.push_back({"type", e.patch.type});
                haveType = true;
            } else if (key == "nFaces" || key == "startFace") {
                tok.skipSpace();
                const std::size_t at = tok.pos();
                const std::int64_t v =
                    tok.readLabel("a face count for " + std::string(key) + " of " + what);
                if (v < 0 || v > kMaxLabel)
                    tok.fail(at, std::string(key) + " of " + what + " is " + str(v) +
                                     ", expected a label in [0, " + str(kMaxLabel) + "]");
                (key == "nFaces" ? e.patch.size : e.patch.start) = static_cast<Label>(v);
                (key == "nFaces" ? haveSize : haveStart) = true;
            } else {
                // Kept verbatim (neighbourPatch, transform, inGroups, ...): a writer gives
                // the patch back as it was.
                std::string keyword(key);
                tok.skipSpace();
                const std::size_t from = tok.pos();
                tok.skipEntryValue(s.hdr);
                e.patch.entries.push_back({std::move(keyword), entryText(s, from)});
                continue;
            }
            tok.expectChar(';', "';' after " + std::string(key) + " of " + what);
        }
        if (!haveType || !haveSize || !haveStart)
            tok.fail(e.pos, what + " lacks its " +
                                (!haveType ? "type" : (!haveSize ? "nFaces" : "startFace")) +
                                " entry");
        patches.push_back(std::move(e));
    }
    closeList(tok, ls, "patches");
    tok.expectEnd("the list of patches");
    return patches;
}

// Below this many input bytes the tasks run one after the other on the calling thread: for small
// meshes starting the thread pool costs more than the parse.
constexpr std::size_t kParallelBytes = std::size_t{4} << 20;

// Runs the tasks (concurrently if `parallel`) and rethrows the first failure in task order, so
// the reported error does not depend on scheduling.
void runAll(std::vector<std::function<void()>>& tasks, bool parallel) {
    std::vector<std::exception_ptr> errors(tasks.size());
    auto run = [&](std::size_t i) {
        try {
            tasks[i]();
        } catch (...) {
            errors[i] = std::current_exception();
        }
    };
    if (parallel) {
        oneapi::tbb::task_group tg;
        for (std::size_t i = 0; i < tasks.size(); ++i)
            tg.run([&run, i] { run(i); });
        tg.wait();
    } else {
        for (std::size_t i = 0; i < tasks.size(); ++i)
            run(i);
    }
    for (const std::exception_ptr& e : errors)
        if (e) std::rethrow_exception(e);
}

struct Paths {
    fs::path polyMesh;
    fs::path caseDir; // empty if the polyMesh directory is not inside CASE/constant/
};

// ParaView opens a case through an empty marker file in it, CASE/case.foam (or .OpenFOAM):
// such a file stands for its directory.
bool isCaseMarker(const fs::path& p) {
    const fs::path ext = p.extension();
    return (ext == ".foam" || ext == ".OpenFOAM") && isFile(p);
}

std::optional<Paths> resolvePaths(fs::path p) {
    if (!p.has_filename() && p.has_parent_path()) p = p.parent_path();
    if (isCaseMarker(p)) p = p.has_parent_path() ? p.parent_path() : fs::path(".");
    if (isDir(p / "constant" / "polyMesh") && fileOrGz(p / "constant" / "polyMesh" / "faces"))
        return Paths{p / "constant" / "polyMesh", p};
    if (isDir(p) && fileOrGz(p / "faces")) {
        Paths r{p, {}};
        auto trimmed = [](fs::path q) {
            q = q.lexically_normal();
            return q.has_filename() || !q.has_parent_path() ? q : q.parent_path();
        };
        fs::path q = trimmed(p);
        if (q.filename() != "polyMesh") {
            std::error_code ec;
            q = trimmed(fs::absolute(p, ec)); // e.g. "." inside a polyMesh directory
        }
        if (q.filename() == "polyMesh" && q.parent_path().filename() == "constant") {
            r.caseDir = q.parent_path().parent_path();
            if (r.caseDir.empty()) r.caseDir = ".";
        }
        return r;
    }
    return std::nullopt;
}

} // namespace

// A directory with constant/ or system/ (a case without a mesh yet, say) is OpenFOAM's too, so
// that its reader, not format detection, says what is missing.
bool looksLikeCase(fs::path p) {
    if (isCaseMarker(p)) p = p.has_parent_path() ? p.parent_path() : fs::path(".");
    return isDir(p / "constant") || isDir(p / "system");
}

bool isOpenFoamPath(const fs::path& path) {
    return resolvePaths(path).has_value() || looksLikeCase(path);
}

namespace {
PolyMesh readOpenFoamMapped(const fs::path& path, const OpenFoamReadOptions& options,
                            OpenFoamCaseInfo* info) {
    const std::optional<Paths> paths = resolvePaths(path);
    if (!paths) {
        std::error_code ec;
        if (!fs::exists(path, ec)) throw ImportError::inFile(path, "no such file or directory");
        fs::path c = path;
        if (isCaseMarker(c)) c = c.has_parent_path() ? c.parent_path() : fs::path(".");
        if (isDir(c / "constant" / "polyMesh"))
            throw ImportError::inFile(c / "constant" / "polyMesh",
                                      "holds no mesh (no faces file): make one first (blockMesh, "
                                      "snappyHexMesh, or a converter such as fluentMeshToFoam)");
        if (looksLikeCase(c))
            throw ImportError::inFile(c, "an OpenFOAM case without a mesh (no constant/polyMesh): "
                                         "make one first (blockMesh, snappyHexMesh, ...)");
        throw ImportError::inFile(path, "not an OpenFOAM case (no constant/polyMesh/faces) or "
                                        "polyMesh directory (no faces file)");
    }
    const fs::path& dir = paths->polyMesh;

    // Headers and list sizes first: cheap, and they let every size be cross-checked before the
    // big allocations.
    std::unique_ptr<Source> points = openSource(dir / "points");
    std::unique_ptr<Source> faces = openSource(dir / "faces");
    std::unique_ptr<Source> owner = openSource(dir / "owner");
    std::unique_ptr<Source> neighbour = openSource(dir / "neighbour");
    std::unique_ptr<Source> boundary = openSource(dir / "boundary");
    expectClass(*points, {"vectorField"});
    expectClass(*faces, {"faceList", "faceCompactList"});
    expectClass(*owner, {"labelList"});
    expectClass(*neighbour, {"labelList"});
    expectClass(*boundary, {"polyBoundaryMesh"});
    const bool compact = faces->hdr.foamClass == "faceCompactList";
    const bool binaryFaces = faces->hdr.binary;
    const int labelBits = faces->hdr.labelBits, scalarBits = points->hdr.scalarBits;

    const ListStart facesLs = compact ? readListStart(*faces, "face offsets", 2, {.labels = 1})
                                      : readListStart(*faces, "faces", 3, {.minBytes = 2});
    const std::int64_t nFaces =
        compact ? std::max<std::int64_t>(facesLs.count - 1, 0) : facesLs.count;
    // A uniform point list (all points equal) cannot sensibly hold more points than the faces
    // reference.
    const auto maxUniformPoints = static_cast<std::int64_t>(
        std::min<std::size_t>(faces->buf.size(), static_cast<std::size_t>(kMaxLabel)));
    const ListStart pointsLs = readListStart(*points, "points", 7, {.scalars = 3});
    const ListStart ownerLs = readListStart(*owner, "owner labels", 2, {.labels = 1});
    const ListStart neighbourLs = readListStart(*neighbour, "neighbour labels", 2, {.labels = 1});
    if (pointsLs.uniform && pointsLs.count > maxUniformPoints)
        points->tok.fail(pointsLs.countPos,
                         "uniform list of " + str(pointsLs.count) +
                             " points is longer than the faces can use (at most " +
                             str(maxUniformPoints) + ")");
    if (ownerLs.count != nFaces)
        owner->tok.fail(ownerLs.countPos, "owner has " + str(ownerLs.count) +
                                              " labels but there are " + str(nFaces) +
                                              " faces (expected one owner per face)");
    if (neighbourLs.count > nFaces)
        neighbour->tok.fail(neighbourLs.countPos, "neighbour has " + str(neighbourLs.count) +
                                                      " labels but there are only " + str(nFaces) +
                                                      " faces (expected one per internal face)");
    const std::int64_t nPoints = pointsLs.count;
    const std::int64_t nInternal = neighbourLs.count;

    // The owner note, where present, must agree with the files.
    const std::string& note = owner->hdr.note;
    auto noteMismatch = [&](std::string_view key, std::int64_t actual, std::string_view source) {
        const auto v = noteValue(note, key);
        if (v && *v != actual)
            owner->tok.fail(owner->hdr.notePos, "header note says " + std::string(key) + ":" +
                                                    str(*v) + " but " + std::string(source) +
                                                    " gives " + str(actual));
    };

    // Patches must be contiguous and cover the boundary faces [nInternal, nFaces) exactly.
    std::size_t patchCountPos = 0;
    std::vector<PatchEntry> patchEntries = readBoundary(*boundary, patchCountPos);
    {
        std::int64_t next = nInternal;
        for (const PatchEntry& e : patchEntries) {
            if (e.patch.start != next)
                boundary->tok.fail(e.pos, "patch '" + e.patch.name + "' starts at face " +
                                              str(e.patch.start) + ", expected " + str(next) +
                                              " (patches must be contiguous and cover the boundary "
                                              "faces [" +
                                              str(nInternal) + ", " + str(nFaces) + "))");
            next += e.patch.size;
            if (next > nFaces)
                boundary->tok.fail(e.pos, "patch '" + e.patch.name + "' ends at face " + str(next) +
                                              ", beyond the " + str(nFaces) + " faces");
        }
        if (next != nFaces)
            boundary->tok.fail(patchCountPos,
                               "the patches cover the faces [" + str(nInternal) + ", " + str(next) +
                                   ") but the boundary faces are [" + str(nInternal) + ", " +
                                   str(nFaces) +
                                   ") (expected patches covering every boundary face)");
    }
    boundary.reset();

    PolyMesh mesh;
    Faces faceData;
    std::int64_t maxOwner = -1, maxNeighbour = -1;
    const std::size_t meshBytes =
        points->buf.size() + faces->buf.size() + owner->buf.size() + neighbour->buf.size();
    std::vector<std::function<void()>> tasks{
        [&] {
            reserveHugePages(mesh.points, static_cast<std::size_t>(nPoints));
            std::vector<Vec3>& pts = mesh.points;
            readVectors(*points, pointsLs, "points", "point", maxUniformPoints,
                        [&pts](std::size_t, double x, double y, double z) {
                            pts.push_back(Vec3{x, y, z});
                        });
            points->tok.expectEnd("the list of points");
            points.reset();
        },
        [&] {
            if (compact)
                readFaceCompactList(*faces, facesLs, nPoints, faceData);
            else
                readFaceList(*faces, facesLs, nPoints, faceData);
            faces.reset();
        },
        [&] {
            reserveHugePages(mesh.owner, static_cast<std::size_t>(nFaces));
            mesh.owner.resize(static_cast<std::size_t>(nFaces));
            std::int64_t mx = -1;
            readLabels(
                *owner, ownerLs, "owner labels", "owner label", nFaces, mesh.owner.data(),
                [&mx](std::int64_t v) {
                    mx = std::max(mx, v);
                    return v >= 0 && v < kMaxLabel;
                },
                [](std::int64_t i, std::int64_t v) {
                    return "owner of face " + str(i) + " is " + str(v) +
                           ", expected a cell label >= 0" +
                           (v >= 0 ? " and below " + str(kMaxLabel) : std::string());
                });
            owner->tok.expectEnd("the list of owner labels");
            maxOwner = mx;
        },
        [&] {
            reserveHugePages(mesh.neighbour, static_cast<std::size_t>(nFaces));
            mesh.neighbour.assign(static_cast<std::size_t>(nFaces), kNoCell);
            std::int64_t mx = -1;
            readLabels(
                *neighbour, neighbourLs, "neighbour labels", "neighbour label", nFaces,
                mesh.neighbour.data(),
                [&mx](std::int64_t v) {
                    mx = std::max(mx, v);
                    return v >= 0 && v < kMaxLabel;
                },
                [](std::int64_t i, std::int64_t v) {
                    return "neighbour of internal face " + str(i) + " is " + str(v) +
                           ", expected a cell label >= 0 (the neighbour file lists internal faces "
                           "only)";
                });
            neighbour->tok.expectEnd("the list of neighbour labels");
            neighbour.reset();
            maxNeighbour = mx;
        }};
    runAll(tasks, meshBytes >= kParallelBytes);

    // Checked after the files themselves, whose own errors are more specific.
    const std::int64_t nCells = std::max(maxOwner, maxNeighbour) + 1;
    noteMismatch("nPoints", nPoints, "the points file");
    noteMismatch("nFaces", nFaces, "the faces file");
    noteMismatch("nInternalFaces", nInternal, "the neighbour file");
    noteMismatch("nCells", nCells, "the largest owner/neighbour label + 1");
    owner.reset();

    mesh.faceOffsets = std::move(faceData.offsets);
    mesh.faceVertices = std::move(faceData.vertices);
    mesh.nInternalFaces = static_cast<Label>(nInternal);
    mesh.nCells = static_cast<Label>(nCells);
    mesh.patches.reserve(patchEntries.size());
    for (PatchEntry& e : patchEntries)
        mesh.patches.push_back(std::move(e.patch));

    // Fields.
    const fs::path timeDir = chooseTimeDir(paths->caseDir, options);
    if (!timeDir.empty()) {
        const std::vector<FieldFile> files = fieldFiles(paths->caseDir, timeDir, options.fields);
        std::vector<Field> fields(files.size());
        std::vector<std::function<void()>> fieldTasks;
        for (std::size_t i = 0; i < files.size(); ++i)
            fieldTasks.emplace_back([&, i] { fields[i] = readField(files[i], mesh.nCells); });
        // A field value takes some 16 bytes of text.
        runAll(fieldTasks,
               files.size() > 1 &&
                   static_cast<std::size_t>(mesh.nCells) * files.size() * 16 >= kParallelBytes);
        mesh.fields = std::move(fields);
        mesh.time = timeDir.filename().string();
    }

    if (info) {
        info->polyMeshDir = dir;
        info->caseDir = paths->caseDir;
        info->timeDir = timeDir;
        info->binary = binaryFaces;
        info->labelBits = labelBits;
        info->scalarBits = scalarBits;
    }
    return mesh;
}
} // namespace

PolyMesh readOpenFoam(const fs::path& path, const OpenFoamReadOptions& options,
                      OpenFoamCaseInfo* info) {
    // (a file truncated while it is mapped and parsed: an error naming it, FileBuffer.hpp)
    return detail::readWhole([&] { return readOpenFoamMapped(path, options, info); });
}

} // namespace tsfsl
