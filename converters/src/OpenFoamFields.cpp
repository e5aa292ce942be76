// The fields of an OpenFOAM case (see OpenFoamFields.hpp).
#include "OpenFoamFields.hpp"

#include "FileBuffer.hpp"
#include "FoamLists.hpp"
#include "FoamTokenizer.hpp"
#include "tsfsl/converters/FoamDimensions.hpp"
#include "tsfsl/converters/ImportError.hpp"
#include "tsfsl/math/HugePages.hpp"

#include <algorithm>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace tsfsl::detail::foam {

namespace fs = std::filesystem;

namespace {

std::optional<double> timeValue(const std::string& name) {
    // Time names are plain numbers ("0", "0.5", "1e-05"); "inf" or "nan" are not times.
    const std::size_t d = !name.empty() && name[0] == '-' ? 1 : 0;
    if (name.size() <= d || static_cast<unsigned>(name[d] - '0') >= 10u) return std::nullopt;
    double v = 0;
    const char* b = name.data();
    const char* e = b + name.size();
    const auto r = fast_float::from_chars(b, e, v);
    if (r.ec != std::errc() || r.ptr != e || name.empty()) return std::nullopt;
    return v;
}

// The class of a file in a time directory from its header, or "" if it is not an OpenFOAM file
// (no FoamFile header at its start: notes, scripts, backups). A file that starts a FoamFile
// header but breaks off is an error, so a damaged field is not silently left out.
std::string sniffClass(const fs::path& file) {
    std::optional<FileBuffer> b = FileBuffer::open(file, 64 * 1024);
    if (!b) return {};
    FoamTokenizer tok(b->data(), b->size(), b->path());
    try {
        tok.skipSpace();
        if (tok.tryWord() != "FoamFile") return {};
    } catch (const ImportError&) {
        return {}; // e.g. an unterminated comment: not something OpenFOAM wrote
    }
    try {
        FoamTokenizer header(b->data(), b->size(), b->path());
        return header.readHeader().foamClass;
    } catch (const ImportError&) {
        if (!b->truncated()) throw;
    }
    // A header longer than the sniffed bytes: look at the whole file.
    b = FileBuffer::open(file);
    if (!b) return {};
    FoamTokenizer header(b->data(), b->size(), b->path());
    return header.readHeader().foamClass;
}

bool isVolField(const std::string& cls) {
    return cls == "volScalarField" || cls == "volVectorField";
}

// Vol fields in `dir`, by name (a file and its .gz twin count once).
std::vector<FieldFile> volFieldsIn(const fs::path& dir) {
    std::vector<FieldFile> out;
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
        std::error_code ec2;
        if (!e.is_regular_file(ec2)) continue;
        std::string name = e.path().filename().string();
        if (name.ends_with(".gz")) name.resize(name.size() - 3);
        if (name.empty() || name.front() == '.') continue;
        if (std::any_of(out.begin(), out.end(), [&](const FieldFile& f) { return f.name == name; }))
            continue;
        const fs::path path = dir / name;
        if (isVolField(sniffClass(path))) out.push_back({name, path});
    }
    std::sort(out.begin(), out.end(),
              [](const FieldFile& a, const FieldFile& b) { return a.name < b.name; });
    return out;
}

// For a requested field that is missing: a hint if it lies in constant/, where OpenFOAM keeps
// no time's values (a field there is never read as one).
std::string fieldInConstantHint(const fs::path& caseDir, const std::vector<std::string>& names) {
    for (const std::string& name : names)
        if (fileOrGz(caseDir / "constant" / name))
            return " (constant/" + name +
                   " exists, but fields are read from time directories such as 0/: move or copy "
                   "it there)";
    return {};
}

// Reads `count` scalars into out[0, count): the values of a scalar field (readField, below).
void readScalars(Source& s, const ListStart& ls, std::string_view noun, std::string_view item,
                 std::int64_t maxUniform, double* out) {
    FoamTokenizer& tok = s.tok;
    const FoamHeader& h = s.hdr;
    const bool single = h.scalarBits == 32;
    const auto n = static_cast<std::size_t>(ls.count);
    if (ls.uniform) {
        openUniformList(tok, ls, noun, maxUniform);
        double v = 0;
        if (!tok.tryScalar(v))
            tok.failExpected("the value of the uniform list of " + std::string(noun));
        if (single) v = roundToFloat(v);
        std::fill(out, out + n, v);
        closeUniformList(tok, noun);
        return;
    }
    if (!h.binary) {
        openList(tok, ls, noun);
        const char* e = tok.dataEnd();
        for (std::size_t i = 0; i < n; ++i) {
            double v;
            const char* p = detail::skipBlanks(tok.cursor(), e);
            if (const char* q = detail::scanDouble(p, e, v, detail::kFoamDelim)) [[likely]] {
                tok.setCursor(q);
            } else {
                tok.setCursor(p);
                if (!tok.tryScalar(v)) [[unlikely]]
                    missingItem(tok, static_cast<std::int64_t>(i), ls, noun, item);
            }
            out[i] = single ? roundToFloat(v) : v;
        }
        closeList(tok, ls, noun);
        return;
    }
    const std::size_t sb = h.scalarBytes();
    const char* block = tok.readBinaryBlock(ls.count, sb, noun, scalarArch(h.scalarBits),
                                            sb == 8 ? 4 : 8, scalarArch(sb == 8 ? 32 : 64));
    for (std::size_t i = 0; i < n; ++i)
        out[i] = loadScalar(block + sb * i, h);
}

} // namespace

fs::path chooseTimeDir(const fs::path& caseDir, const OpenFoamReadOptions& options) {
    if (options.time == "none" || caseDir.empty()) return {};
    if (!options.time.empty()) {
        const fs::path exact = caseDir / options.time;
        if (isDir(exact)) return exact;
        // Allow "0.50" to name directory "0.5".
        if (const auto want = timeValue(options.time)) {
            std::error_code ec;
            for (const fs::directory_entry& e : fs::directory_iterator(caseDir, ec)) {
                const auto t = timeValue(e.path().filename().string());
                std::error_code ec2;
                if (t && *t == *want && e.is_directory(ec2)) return e.path();
            }
        }
        throw ImportError::inFile(exact, "time directory '" + options.time + "' not found");
    }
    std::vector<std::pair<double, fs::path>> times;
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(caseDir, ec)) {
        std::error_code ec2;
        if (!e.is_directory(ec2)) continue;
        if (const auto t = timeValue(e.path().filename().string()))
            times.emplace_back(*t, e.path());
    }
    std::sort(times.begin(), times.end(),
              [](const auto& a, const auto& b) { return a.first > b.first; });
    // The latest time that has fields; with fields named, the latest that has every one.
    auto holdsAll = [&](const fs::path& dir) {
        return std::all_of(options.fields.begin(), options.fields.end(),
                           [&](const std::string& name) { return fileOrGz(dir / name); });
    };
    for (const auto& [t, dir] : times)
        if (options.fields.empty() ? !volFieldsIn(dir).empty() : holdsAll(dir)) return dir;
    if (!options.fields.empty()) {
        std::string names;
        for (const std::string& name : options.fields)
            names += (names.empty() ? "'" : ", '") + name + "'";
        throw ImportError::inFile(caseDir, "no time directory holds the requested field" +
                                               std::string(options.fields.size() > 1 ? "s " : " ") +
                                               names +
                                               fieldInConstantHint(caseDir, options.fields));
    }
    return {};
}

std::vector<FieldFile> fieldFiles(const fs::path& caseDir, const fs::path& timeDir,
                                  const std::vector<std::string>& names) {
    if (names.empty()) return volFieldsIn(timeDir);
    std::vector<FieldFile> files;
    for (const std::string& name : names) {
        if (!fileOrGz(timeDir / name))
            throw ImportError::inFile(timeDir / name, "requested field '" + name + "' not found" +
                                                          fieldInConstantHint(caseDir, {name}));
        files.push_back({name, timeDir / name});
    }
    return files;
}

Field readField(const FieldFile& ff, Label nCells) {
    Source s(FileBuffer::require(ff.path));
    FoamTokenizer& tok = s.tok;
    expectClass(s, {"volScalarField", "volVectorField"});
    const bool vector = s.hdr.foamClass == "volVectorField";
    Field field;
    field.name = ff.name;
    field.centring = FieldCentring::Cell;
    field.components = vector ? 3 : 1;
    const auto n = static_cast<std::size_t>(nCells);
    // Raw binary bytes of another byte order could not be written back as they are.
    const bool keepEntries = !(s.hdr.binary && s.hdr.swapBytes);
    field.foamFormat = {s.hdr.binary, s.hdr.labelBits, s.hdr.scalarBits};
    bool haveInternal = false;
    for (;;) {
        if (tok.atEnd()) {
            if (haveInternal) return field;
            tok.failHere("no internalField entry in the field file");
        }
        const std::size_t keyAt = tok.pos();
        const std::string_view key =
            tok.peek() == '"' ? tok.readString("a keyword") : tok.tryWord();
        if (key.empty()) tok.failExpected("a keyword (looking for internalField)");
        if (key.starts_with('#'))
            tok.fail(keyAt, "directive " + std::string(key) +
                                " is not supported (expected plain entries)");
        if (key != "internalField") {
            // dimensions, boundaryField and the rest: kept verbatim for a writer (binary
            // lists as the file's bytes; foamFormat says how to read them)
            std::string keyword(key);
            tok.skipSpace();
            const std::size_t from = tok.pos();
            tok.skipEntryValue(s.hdr);
            std::string text = entryText(s, from);
            if (keyword == "dimensions") field.units = foamDimensionsUnits(text);
            if (keepEntries) field.foamEntries.push_back({std::move(keyword), std::move(text)});
            continue;
        }
        if (haveInternal) tok.fail(keyAt, "a second internalField entry");
        haveInternal = true;
        if (keepEntries) field.foamEntries.push_back({"internalField", {}});
        const std::string_view kind = tok.readWord("uniform or nonuniform after internalField");
        if (kind == "uniform") {
            if (vector) {
                tok.expectChar('(', "'(' opening the uniform vector value");
                double c[3];
                for (double& v : c) {
                    v = tok.readScalar("a vector component");
                    if (s.hdr.scalarBits == 32) v = roundToFloat(v);
                }
                tok.expectChar(')', "')' closing the uniform vector value (3 components)");
                reserveHugePages(field.values, 3 * n);
                field.values.resize(3 * n);
                for (std::size_t i = 0; i < n; ++i)
                    std::copy(c, c + 3, field.values.begin() + static_cast<std::ptrdiff_t>(3 * i));
            } else {
                double v = tok.readScalar("the uniform scalar value");
                if (s.hdr.scalarBits == 32) v = roundToFloat(v);
                reserveHugePages(field.values, n);
                field.values.assign(n, v);
            }
        } else if (kind == "nonuniform") {
            const std::string_view want = vector ? "List<vector>" : "List<scalar>";
            tok.skipSpace();
            const std::size_t typeAt = tok.pos();
            const std::string_view type = tok.tryWord();
            if (type != want)
                tok.fail(typeAt, "expected " + std::string(want) + " after nonuniform (class " +
                                     s.hdr.foamClass + "), found " +
                                     (type.empty() ? tok.describeAt(typeAt)
                                                   : "'" + std::string(type) + "'"));
            const std::string noun = vector ? "cell vectors" : "cell values";
            const ListStart ls =
                readListStart(s, noun, vector ? 7 : 2, {.scalars = vector ? 3u : 1u});
            if (ls.count != nCells)
                tok.fail(ls.countPos, "internalField has " + str(ls.count) +
                                          " values but the mesh has " + str(nCells) +
                                          " cells (expected one value per cell)");
            reserveHugePages(field.values, static_cast<std::size_t>(field.components) * n);
            field.values.resize(static_cast<std::size_t>(field.components) * n);
            if (vector) {
                double* out = field.values.data();
                readVectors(s, ls, noun, "cell vector", nCells,
                            [out](std::size_t i, double x, double y, double z) {
                                out[3 * i] = x, out[3 * i + 1] = y, out[3 * i + 2] = z;
                            });
            } else {
                readScalars(s, ls, noun, "cell value", nCells, field.values.data());
            }
        } else {
            tok.fail(tok.pos() - kind.size(),
                     "expected uniform or nonuniform after internalField, found '" +
                         std::string(kind) + "'");
        }
        tok.expectChar(';', "';' ending the internalField entry");
    }
}

} // namespace tsfsl::detail::foam
