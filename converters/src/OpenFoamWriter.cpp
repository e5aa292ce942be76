// OpenFOAM polyMesh writer (see OpenFoamWriter.hpp).
//
// Files are laid out as OpenFOAM v1912's own writers do (README of the corpus): ASCII lists one
// entry per line, faces `n(v0 v1 ...)` with faces of more than 10 vertices over several lines,
// binary lists as `N(<raw little-endian bytes>)`, an empty binary list as its size alone.
// Every file goes to a temporary name in its directory first (OutputTemporary.hpp) and is
// renamed into place, so a reader never sees half a file. The mesh and field files of a case
// are renamed together once all are written (Publication), so a write that fails or is killed
// before leaves the previous case whole.
#include "tsfsl/converters/OpenFoamWriter.hpp"

#include "tsfsl/formats/OutputTemporary.hpp"
#include "tsfsl/mesh/FaceOrdering.hpp"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <unistd.h>
#include <vector>
#include <zlib.h>

namespace tsfsl {

namespace fs = std::filesystem;

namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
static_assert(std::endian::native == std::endian::little,
              "the binary writer emits the machine's byte order and labels it LSB");

[[noreturn]] void ioError(const fs::path& path, const std::string& what, int err) {
    throw std::system_error(err, std::generic_category(), path.string() + ": " + what);
}

// Renames written files into place together, at publish(); until then the previous files stay,
// and a Publication destroyed unpublished removes the temporaries. Removals (a file's other
// spelling, NAME against NAME.gz) wait for publish() too. A kill during publish() itself, a few
// renames, can still mix the two cases.
class Publication {
public:
    Publication() = default;
    Publication(const Publication&) = delete;
    Publication& operator=(const Publication&) = delete;
    ~Publication() {
        if (published_) return;
        for (const auto& [tmp, path] : renames_)
            ::unlink(tmp.c_str());
    }
    void rename(fs::path tmp, fs::path path) {
        renames_.emplace_back(std::move(tmp), std::move(path));
    }
    void remove(fs::path path) { removals_.push_back(std::move(path)); }
    void publish() {
        for (const auto& [tmp, path] : renames_)
            if (::rename(tmp.c_str(), path.c_str()) != 0)
                throw std::system_error(errno, std::generic_category(),
                                        path.string() + ": cannot rename into place");
        published_ = true;
        std::error_code ec;
        for (const fs::path& p : removals_)
            fs::remove(p, ec);
    }

private:
    std::vector<std::pair<fs::path, fs::path>> renames_;
    std::vector<fs::path> removals_;
    bool published_ = false;
};

// A file written under a temporary name and renamed over `path` by commit(), or by the
// Publication it is given.
class AtomicFile {
public:
    AtomicFile(fs::path path, bool gz) : path_(std::move(path)), gz_(gz) {
        tmp_ = format::outputTemporary(path_);
        const int fd = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
        if (fd < 0) ioError(tmp_, "cannot create", errno);
        if (gz_) {
            gzFile_ = gzdopen(fd, "wb6");
            if (!gzFile_) {
                ::close(fd);
                ::unlink(tmp_.c_str());
                ioError(tmp_, "cannot start gzip stream", ENOMEM);
            }
            gzbuffer(gzFile_, 1 << 18);
        } else {
            fd_ = fd;
        }
    }
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;
    ~AtomicFile() {
        if (committed_) return;
        if (gzFile_) gzclose(gzFile_);
        if (fd_ >= 0) ::close(fd_);
        ::unlink(tmp_.c_str());
    }

    void write(const char* data, std::size_t size) {
        while (size > 0) {
            const std::size_t chunk = std::min<std::size_t>(size, 1 << 30);
            if (gz_) {
                const int n = gzwrite(gzFile_, data, static_cast<unsigned>(chunk));
                if (n <= 0) ioError(tmp_, "gzip write failed", EIO);
                data += n, size -= static_cast<std::size_t>(n);
            } else {
                const ssize_t n = ::write(fd_, data, chunk);
                if (n < 0 && errno == EINTR) continue;
                if (n < 0) ioError(tmp_, "write failed", errno);
                data += n, size -= static_cast<std::size_t>(n);
            }
        }
    }

    void commit(Publication* publication) {
        if (gz_) {
            const int rc = gzclose(gzFile_);
            gzFile_ = nullptr;
            if (rc != Z_OK) ioError(tmp_, "gzip close failed", EIO);
        } else {
            const int rc = ::close(fd_);
            fd_ = -1;
            if (rc != 0) ioError(tmp_, "close failed", errno);
        }
        committed_ = true; // the temporary is the publication's, or renamed, from here
        if (publication) {
            publication->rename(tmp_, path_);
            return;
        }
        if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
            const int err = errno;
            ::unlink(tmp_.c_str());
            ioError(path_, "cannot rename into place", err);
        }
    }

private:
    fs::path path_, tmp_;
    bool gz_;
    int fd_ = -1;
    gzFile gzFile_ = nullptr;
    bool committed_ = false;
};

// Buffered text/binary output into an AtomicFile.
class Out {
public:
    Out(const fs::path& path, bool gz, int precision, bool singlePrecision,
        Publication* publication = nullptr)
        : file_(path, gz), publication_(publication), precision_(precision),
          single_(singlePrecision) {
        buf_.reserve(kFlushAt + 4096);
    }

    Out& operator<<(std::string_view s) {
        buf_.append(s);
        maybeFlush();
        return *this;
    }
    Out& operator<<(char c) {
        buf_.push_back(c);
        return *this;
    }
    void label(std::int64_t v) {
        char tmp[24];
        const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
        buf_.append(tmp, r.ptr);
        maybeFlush();
    }
    void scalar(double v) {
        char tmp[64];
        std::to_chars_result r;
        if (single_) {
            const auto f = static_cast<float>(v);
            r = precision_ <= 0
                    ? std::to_chars(tmp, tmp + sizeof tmp, f)
                    : std::to_chars(tmp, tmp + sizeof tmp, f, std::chars_format::general,
                                    std::min(precision_, 9));
        } else {
            r = precision_ <= 0
                    ? std::to_chars(tmp, tmp + sizeof tmp, v)
                    : std::to_chars(tmp, tmp + sizeof tmp, v, std::chars_format::general,
                                    std::min(precision_, 17));
        }
        buf_.append(tmp, r.ptr);
        maybeFlush();
    }
    void raw(const void* data, std::size_t size) {
        if (size >= kFlushAt) {
            flush();
            file_.write(static_cast<const char*>(data), size);
            return;
        }
        buf_.append(static_cast<const char*>(data), size);
        maybeFlush();
    }
    void commit() {
        flush();
        file_.commit(publication_);
    }

private:
    static constexpr std::size_t kFlushAt = 1 << 20;
    void maybeFlush() {
        if (buf_.size() >= kFlushAt) flush();
    }
    void flush() {
        file_.write(buf_.data(), buf_.size());
        buf_.clear();
    }

    AtomicFile file_;
    Publication* publication_;
    std::string buf_;
    int precision_;
    bool single_;
};

struct Format {
    bool binary;
    int labelBits, scalarBits;
    bool gz;
    int precision;
};

std::string archString(const Format& f) {
    return "LSB;label=" + std::to_string(f.labelBits) + ";scalar=" + std::to_string(f.scalarBits);
}

// The path to write `dir/name` to (plus .gz). A stale twin with the other compression is
// removed, as readers look for the plain name first.
fs::path target(const fs::path& dir, const std::string& name, const Format& f,
                Publication& publication) {
    fs::path plain = dir / name, gz = dir / (name + ".gz");
    publication.remove(f.gz ? plain : gz);
    return f.gz ? gz : plain;
}

// A FoamFile of `dir/name` with its header written.
struct FoamOut : Out {
    FoamOut(Publication& publication, const fs::path& dir, const std::string& name, const Format& f,
            std::string_view foamClass, std::string_view location, std::string_view note = {})
        : Out(target(dir, name, f, publication), f.gz, f.precision, f.scalarBits == 32,
              &publication) {
        header(name, f, foamClass, location, note);
    }

private:
    void header(const std::string& name, const Format& f, std::string_view foamClass,
                std::string_view location, std::string_view note) {
        Out& out = *this;
        out << "/*--------------------------------*- C++ -*----------------------------------*\\\n"
               "| Written by tsfsl in OpenFOAM format                                         |\n"
               "\\*---------------------------------------------------------------------------*/\n"
               "FoamFile\n{\n    version     2.0;\n    format      "
            << (f.binary ? "binary" : "ascii") << ";\n    class       " << foamClass << ";\n"
            << "    arch        \"" << archString(f) << "\";\n";
        if (!note.empty()) out << "    note        \"" << note << "\";\n";
        if (!location.empty()) out << "    location    \"" << location << "\";\n";
        out << "    object      " << name << ";\n}\n"
            << "// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * "
               "//\n\n";
    }
};

constexpr std::string_view kFooter =
    "\n\n// ************************************************************************* //\n";

// Binary labels of the file's width from 32- or 64-bit source values.
template <class T> void rawLabels(Out& out, const T* data, std::size_t n, int labelBits) {
    if (labelBits == static_cast<int>(8 * sizeof(T))) {
        out.raw(data, n * sizeof(T));
        return;
    }
    std::vector<char> chunk;
    constexpr std::size_t kChunk = 1 << 16;
    for (std::size_t b = 0; b < n; b += kChunk) {
        const std::size_t e = std::min(n, b + kChunk);
        chunk.resize((e - b) * static_cast<std::size_t>(labelBits / 8));
        for (std::size_t i = b; i < e; ++i) {
            if (labelBits == 32) {
                const auto v = static_cast<std::int32_t>(data[i]);
                std::memcpy(chunk.data() + 4 * (i - b), &v, 4);
            } else {
                const auto v = static_cast<std::int64_t>(data[i]);
                std::memcpy(chunk.data() + 8 * (i - b), &v, 8);
            }
        }
        out.raw(chunk.data(), chunk.size());
    }
}

void rawScalars(Out& out, const double* data, std::size_t n, int scalarBits) {
    if (scalarBits == 64) {
        out.raw(data, n * sizeof(double));
        return;
    }
    std::vector<float> chunk;
    constexpr std::size_t kChunk = 1 << 16;
    for (std::size_t b = 0; b < n; b += kChunk) {
        const std::size_t e = std::min(n, b + kChunk);
        chunk.resize(e - b);
        for (std::size_t i = b; i < e; ++i)
            chunk[i - b] = static_cast<float>(data[i]);
        out.raw(chunk.data(), chunk.size() * sizeof(float));
    }
}

// A label list: ASCII one per line, binary as a raw block (empty: the size alone).
template <class T> void writeLabelList(Out& out, const T* data, std::size_t n, const Format& f) {
    out.label(static_cast<std::int64_t>(n));
    out << '\n';
    if (f.binary) {
        if (n == 0) return;
        out << '(';
        rawLabels(out, data, n, f.labelBits);
        out << ')';
        return;
    }
    out << "(\n";
    for (std::size_t i = 0; i < n; ++i) {
        out.label(static_cast<std::int64_t>(data[i]));
        out << '\n';
    }
    out << ')';
}

// A vector list; `get(i)` gives vector i, `rawBytes` the same data as packed doubles.
template <class Get>
void writeVectorList(Out& out, std::size_t n, const Format& f, Get get, const void* rawBytes) {
    out.label(static_cast<std::int64_t>(n));
    out << '\n';
    if (f.binary) {
        if (n == 0) return;
        out << '(';
        if (f.scalarBits == 64) {
            out.raw(rawBytes, n * 3 * sizeof(double));
        } else {
            std::vector<float> chunk;
            constexpr std::size_t kChunk = 1 << 16;
            for (std::size_t b = 0; b < n; b += kChunk) {
                const std::size_t e = std::min(n, b + kChunk);
                chunk.clear();
                for (std::size_t i = b; i < e; ++i) {
                    const Vec3 v = get(i);
                    chunk.insert(chunk.end(), {static_cast<float>(v.x), static_cast<float>(v.y),
                                               static_cast<float>(v.z)});
                }
                out.raw(chunk.data(), chunk.size() * sizeof(float));
            }
        }
        out << ')';
        return;
    }
    out << "(\n";
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3 v = get(i);
        out << '(';
        out.scalar(v.x);
        out << ' ';
        out.scalar(v.y);
        out << ' ';
        out.scalar(v.z);
        out << ")\n";
    }
    out << ')';
}

void writeScalarList(Out& out, const double* v, std::size_t n, const Format& f) {
    out.label(static_cast<std::int64_t>(n));
    out << '\n';
    if (f.binary) {
        if (n == 0) return;
        out << '(';
        rawScalars(out, v, n, f.scalarBits);
        out << ')';
        return;
    }
    out << "(\n";
    for (std::size_t i = 0; i < n; ++i) {
        out.scalar(v[i]);
        out << '\n';
    }
    out << ')';
}

void writeFaces(Out& out, const PolyMesh& mesh, const Format& f, bool compact) {
    const auto nFaces = static_cast<std::size_t>(mesh.nFaces());
    if (compact) {
        // Offsets are labels in the file: they must fit its label width.
        writeLabelList(out, mesh.faceOffsets.data(), nFaces + 1, f);
        out << '\n';
        writeLabelList(out, mesh.faceVertices.data(), mesh.faceVertices.size(), f);
        return;
    }
    out.label(static_cast<std::int64_t>(nFaces));
    out << "\n(\n";
    for (std::size_t i = 0; i < nFaces; ++i) {
        const auto face = mesh.face(static_cast<Label>(i));
        if (f.binary) {
            out.label(static_cast<std::int64_t>(face.size()));
            if (!face.empty()) {
                out << '(';
                rawLabels(out, face.data(), face.size(), f.labelBits);
                out << ')';
            }
            out << '\n';
        } else if (face.size() <= 10) {
            out.label(static_cast<std::int64_t>(face.size()));
            out << '(';
            for (std::size_t j = 0; j < face.size(); ++j) {
                if (j) out << ' ';
                out.label(face[j]);
            }
            out << ")\n";
        } else {
            // OpenFOAM's layout for lists longer than its short-list limit of 10.
            out << '\n';
            out.label(static_cast<std::int64_t>(face.size()));
            out << "\n(\n";
            for (const Label v : face) {
                out.label(v);
                out << '\n';
            }
            out << ")\n\n";
        }
    }
    out << ')';
}

// OpenFOAM words may not contain whitespace, quotes or these punctuation characters.
bool isValidWord(std::string_view w) {
    if (w.empty()) return false;
    int depth = 0;
    for (const char c : w) {
        if (static_cast<unsigned char>(c) <= ' ' || c == 0x7f) return false;
        if (std::string_view("\"';{}[]\\/$#").find(c) != std::string_view::npos) return false;
        if (c == '(') ++depth;
        if (c == ')' && --depth < 0) return false;
    }
    if (depth != 0) return false;
    // OpenFOAM's tokenizer takes anything starting like a number for one: even "1stWall" breaks
    // its boundary file (checked with v1912).
    return !(w[0] >= '0' && w[0] <= '9') && w[0] != '-' && w[0] != '+' && w[0] != '.';
}

// Patch types OpenFOAM accepts without further entries. Constraint types (empty, symmetry...)
// also need fields of the same type on them.
bool isPlainPatchType(std::string_view t) {
    return t == "patch" || t == "wall";
}
bool isConstraintPatchType(std::string_view t) {
    return t == "empty" || t == "symmetry" || t == "symmetryPlane" || t == "wedge";
}

// `keyword value;` as OpenFOAM lays entries out (keyword padded to 16 columns), or for a
// sub-dictionary value `keyword` and the `{ ... }` block on the next line.
void writeEntry(Out& out, std::string_view keyword, std::string_view value, int indent) {
    const std::string pad(static_cast<std::size_t>(indent), ' ');
    out << pad << keyword;
    if (!value.empty() && value.front() == '{') {
        out << "\n" << pad << value << "\n";
        return;
    }
    out << std::string(keyword.size() < 16 ? 16 - keyword.size() : 1, ' ') << value << ";\n";
}

void writeBoundary(Publication& publication, const fs::path& dir, const PolyMesh& mesh,
                   const Format& f) {
    Format text = f;
    text.binary = false; // like OpenFOAM: the boundary dictionary is text in either format
    FoamOut out(publication, dir, "boundary", text, "polyBoundaryMesh", "constant/polyMesh");
    out.label(static_cast<std::int64_t>(mesh.patches.size()));
    out << "\n(\n";
    for (const Patch& p : mesh.patches) {
        out << "    " << p.name << "\n    {\n";
        if (!p.entries.empty()) {
            // A patch read from OpenFOAM: every entry as it was (cyclicAMI's neighbourPatch and
            // transform, inGroups, ...), its type as the model has it now.
            for (const DictionaryEntry& e : p.entries)
                writeEntry(out, e.keyword, e.keyword == "type" ? p.type : e.value, 8);
        } else {
            const bool known = isPlainPatchType(p.type) || isConstraintPatchType(p.type);
            out << "        type            "
                << (known ? std::string_view(p.type) : std::string_view("patch")) << ";\n";
            // Other types (a Fluent zone type, say) keep their name as OpenFOAM's physicalType.
            if (!known && !p.type.empty()) out << "        physicalType    " << p.type << ";\n";
            if (p.type == "wall" || isConstraintPatchType(p.type))
                out << "        inGroups        1(" << p.type << ");\n";
        }
        out << "        nFaces          ";
        out.label(p.size);
        out << ";\n        startFace       ";
        out.label(p.start);
        out << ";\n    }\n";
    }
    out << ")" << kFooter;
    out.commit();
}

// `internalField uniform v;` where every cell has the same value (as OpenFOAM writes it, and
// what a boundary entry `value $internalField;` needs), else the nonuniform list.
void writeInternalField(Out& out, const Field& field, const Format& f) {
    const bool vector = field.components == 3;
    const std::size_t n = field.count();
    const double* v = field.values.data();
    const auto k = static_cast<std::size_t>(field.components);
    const bool uniform =
        n > 0 && std::all_of(v, v + n * k, [&, i = std::size_t{0}](double x) mutable {
            return std::bit_cast<std::uint64_t>(x) == std::bit_cast<std::uint64_t>(v[i++ % k]);
        });
    out << "internalField   ";
    if (uniform) {
        out << "uniform ";
        if (vector) out << "(";
        for (std::size_t c = 0; c < k; ++c) {
            if (c) out << " ";
            out.scalar(v[c]);
        }
        if (vector) out << ")";
        out << ";\n";
        return;
    }
    out << "nonuniform " << (vector ? "List<vector>" : "List<scalar>") << ' ';
    if (vector)
        writeVectorList(
            out, n, f,
            [v](std::size_t i) {
                return Vec3{v[3 * i], v[3 * i + 1], v[3 * i + 2]};
            },
            v);
    else
        writeScalarList(out, v, n, f);
    out << "\n;\n";
}

// A field read from OpenFOAM is written with its own entries (dimensions, boundary conditions,
// anything else) in their order and in its own file format, since binary boundary values are
// kept as the file's bytes. Other fields get dimensionless `calculated` boundaries.
void writeField(Publication& publication, const fs::path& dir, const PolyMesh& mesh,
                const Field& field, const Format& f, const std::string& time) {
    const bool vector = field.components == 3;
    const bool asRead = !field.foamEntries.empty();
    Format ff = f;
    if (asRead) {
        ff.binary = field.foamFormat.binary;
        ff.labelBits = field.foamFormat.labelBits;
        ff.scalarBits = field.foamFormat.scalarBits;
    }
    FoamOut out(publication, dir, field.name, ff, vector ? "volVectorField" : "volScalarField",
                time);
    if (asRead) {
        for (const DictionaryEntry& e : field.foamEntries) {
            if (e.keyword == "internalField")
                writeInternalField(out, field, ff);
            else
                writeEntry(out, e.keyword, e.value, 0);
            out << "\n";
        }
        out << kFooter;
        out.commit();
        return;
    }
    const std::string_view zero = vector ? "(0 0 0)" : "0";
    out << "dimensions      [0 0 0 0 0 0 0];\n\n";
    writeInternalField(out, field, ff);
    out << "\nboundaryField\n{\n"
        << "    \".*\"\n    {\n        type            calculated;\n        value           "
           "uniform "
        << zero << ";\n    }\n";
    // Constraint patches reject a calculated field; explicit names take precedence over ".*".
    for (const Patch& p : mesh.patches)
        if (isConstraintPatchType(p.type))
            out << "    " << p.name << "\n    {\n        type            " << p.type
                << ";\n    }\n";
    out << "}" << kFooter;
    out.commit();
}

void writeTextFile(const fs::path& path, std::string_view foamClass, std::string_view object,
                   std::string_view body) {
    Out out(path, false, 0, false);
    out << "/*--------------------------------*- C++ -*----------------------------------*\\\n"
           "| Written by tsfsl in OpenFOAM format                                         |\n"
           "\\*---------------------------------------------------------------------------*/\n"
           "FoamFile\n{\n    version     2.0;\n    format      ascii;\n    class       "
        << foamClass << ";\n    location    \"system\";\n    object      " << object << ";\n}\n"
        << "// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //\n\n"
        << body << kFooter;
    out.commit();
}

// Copies `from` to `to` (a new file) through a temporary name, so that no half file is left.
void copyFileAtomically(const fs::path& from, const fs::path& to) {
    const fs::path tmp = format::outputTemporary(to);
    std::error_code ec;
    fs::copy_file(from, tmp, fs::copy_options::overwrite_existing, ec);
    if (!ec) fs::rename(tmp, to, ec);
    if (ec) {
        std::error_code ignored;
        fs::remove(tmp, ignored);
        throw std::system_error(ec, "cannot copy " + from.string() + " to " + to.string());
    }
}

// Copies the files of `from` (recursively) that `to` lacks; files already there are the case's
// own and are never replaced. `skip` (a directory under `from`) is left out.
void copyMissing(const fs::path& from, const fs::path& to, const fs::path& skip) {
    std::error_code ec;
    if (!fs::is_directory(from, ec)) return;
    fs::create_directories(to);
    for (const fs::directory_entry& e : fs::directory_iterator(from)) {
        const fs::path target = to / e.path().filename();
        if (e.path() == skip) continue;
        if (e.is_directory()) {
            copyMissing(e.path(), target, skip);
        } else if (e.is_regular_file() && !fs::exists(fs::symlink_status(target))) {
            copyFileAtomically(e.path(), target);
        }
    }
}

void writeTextFileIfMissing(const fs::path& path, std::string_view foamClass,
                            std::string_view object, std::string_view body) {
    if (fs::exists(fs::symlink_status(path))) return;
    writeTextFile(path, foamClass, object, body);
}

void writeSystem(const fs::path& caseDir, const OpenFoamWriteOptions& o, const std::string& time) {
    const fs::path dir = caseDir / "system";
    fs::create_directories(dir);
    const std::string start = time.empty() ? "0" : time;
    // Just enough for utilities (checkMesh, foamToVTK, postProcess) to run on the case; a
    // case's own files are kept.
    writeTextFileIfMissing(
        dir / "controlDict", "dictionary", "controlDict",
        "application     none;\n\nstartFrom       latestTime;\n\nstartTime       " + start +
            ";\n\nstopAt          endTime;\n\nendTime         " + start +
            ";\n\ndeltaT          1;\n\nwriteControl    timeStep;\n\nwriteInterval   1;\n\n"
            "purgeWrite      0;\n\nwriteFormat     " +
            std::string(o.binary ? "binary" : "ascii") + ";\n\nwritePrecision  " +
            std::to_string(o.precision > 0 ? o.precision : 17) + ";\n\nwriteCompression " +
            (o.compress ? "on" : "off") +
            ";\n\ntimeFormat      general;\n\ntimePrecision   6;\n\n"
            "runTimeModifiable false;\n");
    writeTextFileIfMissing(dir / "fvSchemes", "dictionary", "fvSchemes",
                           "ddtSchemes\n{\n    default         steadyState;\n}\n\n"
                           "gradSchemes\n{\n    default         Gauss linear;\n}\n\n"
                           "divSchemes\n{\n    default         none;\n}\n\n"
                           "laplacianSchemes\n{\n    default         Gauss linear corrected;\n}\n\n"
                           "interpolationSchemes\n{\n    default         linear;\n}\n\n"
                           "snGradSchemes\n{\n    default         corrected;\n}\n");
    writeTextFileIfMissing(dir / "fvSolution", "dictionary", "fvSolution", "solvers\n{\n}\n");
}

// The time directory the fields go to (see OpenFoamWriteOptions::time).
std::string fieldTime(const PolyMesh& mesh, const OpenFoamWriteOptions& o) {
    if (!o.time.empty()) return o.time;
    return mesh.time.empty() ? "0" : mesh.time;
}

void validate(const PolyMesh& mesh, const OpenFoamWriteOptions& o) {
    auto bad = [](const std::string& what) {
        throw std::invalid_argument("writeOpenFoam: " + what);
    };
    if (o.labelBits != 32 && o.labelBits != 64) bad("labelBits must be 32 or 64");
    if (o.scalarBits != 32 && o.scalarBits != 64) bad("scalarBits must be 32 or 64");
    const auto nFaces = static_cast<std::size_t>(mesh.nFaces());
    if (mesh.faceOffsets.empty()) bad("faceOffsets must have nFaces + 1 entries");
    if (mesh.faceOffsets.size() != nFaces + 1 || mesh.faceOffsets.front() != 0 ||
        static_cast<std::size_t>(mesh.faceOffsets.back()) != mesh.faceVertices.size())
        bad("faceOffsets must have nFaces + 1 entries from 0 to faceVertices.size()");
    if (mesh.neighbour.size() != nFaces) bad("neighbour must have one entry per face");
    if (mesh.nInternalFaces < 0 || static_cast<std::size_t>(mesh.nInternalFaces) > nFaces)
        bad("nInternalFaces out of range");
    if (o.labelBits == 32 && mesh.faceVertices.size() > static_cast<std::size_t>(kMaxLabel))
        bad("more than 2^31-1 face vertices cannot be written with label=32");
    for (const Patch& p : mesh.patches)
        if (!isValidWord(p.name)) bad("patch name '" + p.name + "' is not a valid OpenFOAM word");
    if (o.time != "none") {
        for (const Field& fl : mesh.fields) {
            if (fl.centring != FieldCentring::Cell) continue;
            if (!isValidWord(fl.name))
                bad("field name '" + fl.name + "' is not a valid OpenFOAM word");
            if (fl.components != 1 && fl.components != 3)
                bad("field '" + fl.name + "' has " + std::to_string(fl.components) +
                    " components; only scalars and vectors can be written");
            if (fl.values.size() != static_cast<std::size_t>(fl.components) *
                                        static_cast<std::size_t>(std::max(mesh.nCells, 0)))
                bad("field '" + fl.name + "' does not have one value per cell");
        }
        const std::string time = fieldTime(mesh, o);
        if (time.empty() || time.find('/') != std::string::npos || time == "constant" ||
            time == "system" || time == "." || time == "..")
            bad("time '" + time + "' is not a time directory name");
    }
}

} // namespace

void writeOpenFoam(const PolyMesh& input, const fs::path& caseDir, const OpenFoamWriteOptions& o) {
    validate(input, o);
    // OpenFOAM wants internal faces in upper-triangular order; renumber a copy when needed.
    std::optional<PolyMesh> ordered;
    if (o.renumber && !isUpperTriangular(input)) {
        ordered = input;
        orderFacesUpperTriangular(*ordered);
    }
    const PolyMesh& mesh = ordered ? *ordered : input;
    const Format f{o.binary, o.labelBits, o.scalarBits, o.compress, o.precision};
    const fs::path dir = caseDir / "constant" / "polyMesh";
    fs::create_directories(dir);
    const std::size_t nFaces = static_cast<std::size_t>(mesh.nFaces());
    const std::string location = "constant/polyMesh";
    Publication publication;

    {
        FoamOut out(publication, dir, "points", f, "vectorField", location);
        const std::vector<Vec3>& pts = mesh.points;
        writeVectorList(
            out, pts.size(), f, [&pts](std::size_t i) { return pts[i]; }, pts.data());
        out << kFooter;
        out.commit();
    }
    {
        const bool compact = o.binary ? o.compactFaces : o.compactAsciiFaces;
        FoamOut out(publication, dir, "faces", f, compact ? "faceCompactList" : "faceList",
                    location);
        writeFaces(out, mesh, f, compact);
        out << kFooter;
        out.commit();
    }
    {
        const std::string note = "nPoints:" + std::to_string(mesh.nPoints()) +
                                 "  nCells:" + std::to_string(mesh.nCells) +
                                 "  nFaces:" + std::to_string(nFaces) +
                                 "  nInternalFaces:" + std::to_string(mesh.nInternalFaces);
        FoamOut out(publication, dir, "owner", f, "labelList", location, note);
        writeLabelList(out, mesh.owner.data(), nFaces, f);
        out << kFooter;
        out.commit();
    }
    {
        FoamOut out(publication, dir, "neighbour", f, "labelList", location);
        writeLabelList(out, mesh.neighbour.data(), static_cast<std::size_t>(mesh.nInternalFaces),
                       f);
        out << kFooter;
        out.commit();
    }
    writeBoundary(publication, dir, mesh, f);
    const std::string time = o.time == "none" ? std::string() : fieldTime(mesh, o);
    if (!o.settingsFrom.empty()) {
        copyMissing(o.settingsFrom / "system", caseDir / "system", {});
        copyMissing(o.settingsFrom / "constant", caseDir / "constant",
                    o.settingsFrom / "constant" / "polyMesh");
    }
    writeSystem(caseDir, o, time);

    if (!time.empty()) {
        const fs::path timeDir = caseDir / time;
        fs::create_directories(timeDir);
        for (const Field& field : mesh.fields)
            if (field.centring == FieldCentring::Cell)
                writeField(publication, timeDir, mesh, field, f, time);
        // What else the source's time directory holds (surface fields such as phi, uniform/)
        // is valid here only while the faces keep their numbering; with it the solver goes on
        // exactly as it would in the source case, without it phi is recomputed from U.
        if (!o.settingsFrom.empty() && !ordered && time == input.time)
            copyMissing(o.settingsFrom / time, timeDir, o.settingsFrom / time / "polyMesh");
    }
    publication.publish();
}

} // namespace tsfsl
