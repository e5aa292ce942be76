#include "StatsReport.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace tsfsl {
namespace {

constexpr const char* kShapeKeys[kCellShapeCount] = {
    "hexahedra", "prisms", "wedges", "pyramids", "tetWedges", "tetrahedra", "polyhedra"};

std::string vecText(const Vec3& v) {
    return fmt::format("({:.6g} {:.6g} {:.6g})", v.x, v.y, v.z);
}

std::string idList(const CheckFinding& f) {
    std::string s;
    for (std::size_t i = 0; i < f.firstIds.size(); ++i)
        s.append(i ? " " : "").append(std::to_string(f.firstIds[i]));
    if (f.count > static_cast<std::int64_t>(f.firstIds.size())) s += " ...";
    return s;
}

const char* centringName(FieldCentring c) {
    return c == FieldCentring::Cell ? "cell" : "point";
}

} // namespace

std::string formatStatsTable(const StatsReport& r) {
    std::string out;
    auto line = [&](std::string_view label, const std::string& value) {
        out += fmt::format("  {:<26} {}\n", label, value);
    };
    auto count = [&](std::string_view label, std::int64_t n) {
        line(label, fmt::format("{:>12}", n));
    };

    out += fmt::format("{} ({}, {})\n\n", r.source.path.string(), formatName(r.source.format),
                       r.source.detail);
    if (r.stats) {
        const MeshStats& s = *r.stats;
        out += "Mesh\n";
        count("cells", s.cells);
        count("faces", s.faces);
        count("  internal faces", s.internalFaces);
        count("  boundary faces", s.boundaryFaces);
        count("points", s.points);
        count("patches", static_cast<std::int64_t>(r.patches.size()));
        out += "\nCell types (as checkMesh)\n";
        for (int i = 0; i < kCellShapeCount; ++i)
            count(cellShapeName(static_cast<CellShape>(i)),
                  s.cellShapes[static_cast<std::size_t>(i)]);
        if (!s.polyhedraByFaceCount.empty()) {
            std::string b;
            for (const auto& [faces, n] : s.polyhedraByFaceCount)
                b += fmt::format(" {}:{}", faces, n);
            line("  polyhedra by faces", b.substr(1));
        }
        out += "\nShape\n";
        line("faces per cell", fmt::format("min {}  mean {:.2f}  max {}", s.minFacesPerCell,
                                           s.meanFacesPerCell, s.maxFacesPerCell));
        line("vertices per face",
             fmt::format("min {}  max {}", s.minVerticesPerFace, s.maxVerticesPerFace));
        line("total volume",
             fmt::format("{:.10g} (length unit of the file, cubed)", s.totalVolume));
        line("bounding box", vecText(s.bounds.lo) + " to " + vecText(s.bounds.hi));
        line("  size", vecText(s.bounds.size()));
    } else {
        out += "Mesh statistics skipped: labels out of range (see the checks below)\n";
    }

    if (!r.patches.empty()) {
        std::size_t w = 4;
        for (const Patch& p : r.patches)
            w = std::max(w, p.name.size());
        out += fmt::format("\nPatches\n  {:<{}}  {:<14} {:>10} {:>10}\n", "name", w, "type",
                           "start", "faces");
        for (const Patch& p : r.patches)
            out +=
                fmt::format("  {:<{}}  {:<14} {:>10} {:>10}\n", p.name, w, p.type, p.start, p.size);
    }
    if (!r.fields.empty()) {
        out += "\nFields\n";
        for (const FieldInfo& f : r.fields)
            out += fmt::format("  {:<26} {} {}\n", f.name, centringName(f.centring),
                               f.components == 1 ? "scalar" : "vector");
    }

    out += fmt::format("\nMesh checks\n  {:<24} {:<7} {:<8} {:>10} {:>9}  {}\n", "check", "of",
                       "severity", "count", "time s", "first ids");
    for (const CheckFinding& f : r.checks.findings) {
        const char* sev = f.severity == CheckSeverity::Fatal ? "fatal" : "warning";
        out += fmt::format("  {:<24} {:<7} {:<8} {:>10} {:>9.3f}  {}\n", f.name, f.entity, sev,
                           f.skipped ? std::string("skipped") : std::to_string(f.count), f.seconds,
                           idList(f));
    }
    out += r.checks.fatal() ? "  => FATAL: later stages cannot work on this mesh\n"
                            : "  => no fatal findings\n";

    out += "\nTime\n";
    line("read", fmt::format("{:10.3f} s", r.readSeconds));
    line("checks",
         fmt::format("{:10.3f} s (geometry {:.3f} s)", r.checkSeconds, r.checks.geometrySeconds));
    line("statistics", fmt::format("{:10.3f} s", r.statsSeconds));
    return out;
}

std::string formatStatsJson(const StatsReport& r) {
    using nlohmann::ordered_json;
    ordered_json j;
    j["input"] = {{"path", r.source.path.string()},
                  {"format", std::string(formatName(r.source.format))},
                  {"detail", r.source.detail}};
    if (r.stats) {
        const MeshStats& s = *r.stats;
        j["counts"] = {{"cells", s.cells},
                       {"faces", s.faces},
                       {"internalFaces", s.internalFaces},
                       {"boundaryFaces", s.boundaryFaces},
                       {"points", s.points},
                       {"patches", r.patches.size()}};
        ordered_json shapes;
        for (int i = 0; i < kCellShapeCount; ++i)
            shapes[kShapeKeys[i]] = s.cellShapes[static_cast<std::size_t>(i)];
        j["cellTypes"] = shapes;
        ordered_json byFaces = ordered_json::object();
        for (const auto& [faces, n] : s.polyhedraByFaceCount)
            byFaces[std::to_string(faces)] = n;
        j["polyhedraByFaceCount"] = byFaces;
        j["facesPerCell"] = {
            {"min", s.minFacesPerCell}, {"mean", s.meanFacesPerCell}, {"max", s.maxFacesPerCell}};
        j["verticesPerFace"] = {{"min", s.minVerticesPerFace}, {"max", s.maxVerticesPerFace}};
        j["totalVolume"] = s.totalVolume;
        j["boundingBox"] = {{"min", {s.bounds.lo.x, s.bounds.lo.y, s.bounds.lo.z}},
                            {"max", {s.bounds.hi.x, s.bounds.hi.y, s.bounds.hi.z}}};
    }
    ordered_json patches = ordered_json::array();
    for (const Patch& p : r.patches)
        patches.push_back(
            {{"name", p.name}, {"type", p.type}, {"startFace", p.start}, {"nFaces", p.size}});
    j["patches"] = patches;
    ordered_json fields = ordered_json::array();
    for (const FieldInfo& f : r.fields)
        fields.push_back({{"name", f.name},
                          {"centring", centringName(f.centring)},
                          {"components", f.components}});
    j["fields"] = fields;
    ordered_json checks = ordered_json::array();
    for (const CheckFinding& f : r.checks.findings)
        checks.push_back({{"name", f.name},
                          {"description", f.description},
                          {"entity", f.entity},
                          {"severity", f.severity == CheckSeverity::Fatal ? "fatal" : "warning"},
                          {"skipped", f.skipped},
                          {"count", f.count},
                          {"firstIds", f.firstIds},
                          {"seconds", f.seconds}});
    j["checks"] = checks;
    j["fatal"] = r.checks.fatal();
    j["timeSeconds"] = {
        {"read", r.readSeconds}, {"checks", r.checkSeconds}, {"statistics", r.statsSeconds}};
    return j.dump(2) + "\n";
}

} // namespace tsfsl
