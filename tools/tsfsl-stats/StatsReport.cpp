#include "StatsReport.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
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

const char* statusName(QualityStatus s) {
    switch (s) {
    case QualityStatus::Ok:
        return "ok";
    case QualityStatus::Warning:
        return "warning";
    case QualityStatus::Failed:
        return "failed";
    case QualityStatus::Skipped:
        return "skipped";
    }
    return "?";
}

std::string idList(const QualityCheck& c) {
    std::string s;
    for (std::size_t i = 0; i < c.firstIds.size(); ++i)
        s.append(i ? " " : "").append(std::to_string(c.firstIds[i]));
    if (c.count > static_cast<std::int64_t>(c.firstIds.size())) s += " ...";
    return s;
}

// A figure for the table: "-" where there is none (NaN: an empty set, or not computed).
std::string num(double v) {
    return std::isnan(v) ? std::string("-") : fmt::format("{:.6g}", v);
}

std::int64_t countOf(const MeshQualityReport& q, std::string_view name) {
    const QualityCheck* c = q.find(name);
    return c ? c->count : 0;
}

// The quality section of the table: checkMesh's figures, then its checks and verdict.
void qualityTable(const StatsReport& r, std::string& out) {
    const MeshQualityReport& q = r.quality;
    out += fmt::format("\nMesh quality (checkMesh{}: OpenFOAM v1912's formulas and thresholds)\n",
                       r.allGeometry ? " -allGeometry" : "");
    if (q.computed) {
        const MeshQualityFigures& f = q.figures;
        const auto dirs = [](const std::array<bool, 3>& d) {
            return fmt::format("({} {} {})", int{d[0]}, int{d[1]}, int{d[2]});
        };
        out += fmt::format("  {:<26} {} geometric {}, {} solution {}\n", "directions",
                           f.nGeometricDirections, dirs(f.geometricDirections),
                           f.nSolutionDirections, dirs(f.solutionDirections));
        out += fmt::format("  {:<26} {}\n", "regions", f.regions);
        out += fmt::format("  {:<26} {}\n", "boundary openness", vecText(f.boundaryOpenness));
        // figure, min, average, max, unit, threshold, entities beyond it, where the worst is
        out += fmt::format("  {:<20} {:>12} {:>12} {:>12}  {:<9} {:<10} {:>9}  {}\n", "figure",
                           "min", "average", "max", "unit", "threshold", "beyond", "worst at");
        const auto row = [&](std::string_view name, double mn, double avg, double mx,
                             std::string_view unit, std::string_view threshold, std::int64_t beyond,
                             std::string_view entity, std::int64_t at) {
            std::string l = fmt::format("  {:<20} {:>12} {:>12} {:>12}  {:<9} {:<10} {:>9}  {}",
                                        name, num(mn), num(avg), num(mx), unit, threshold, beyond,
                                        at >= 0 ? fmt::format("{} {}", entity, at) : std::string());
            l.erase(l.find_last_not_of(' ') + 1);
            out += l + "\n";
        };
        constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
        const bool all = r.allGeometry;
        row("face area", f.minFaceArea, kNone, f.maxFaceArea, "length^2", "< 1e-300",
            countOf(q, "faceAreas"), "face", f.minFaceAreaFace);
        row("cell volume", f.minVolume, kNone, f.maxVolume, "length^3", "< 1e-300",
            countOf(q, "cellVolumes"), "cell", f.minVolumeCell);
        row("non-orthogonality", kNone, f.averageNonOrthogonality, f.maxNonOrthogonality, "degrees",
            "> 70", f.severelyNonOrthogonalFaces, "face", f.maxNonOrthogonalityFace);
        row("skewness", kNone, kNone, f.maxSkewness, "-", "> 4", countOf(q, "skewness"), "face",
            f.maxSkewnessFace);
        row("aspect ratio", kNone, kNone, f.maxAspectRatio, "-", "> 1000", f.highAspectRatioCells,
            "cell", f.maxAspectRatioCell);
        row("cell openness", kNone, kNone, f.maxCellOpenness, "-", "> 1e-6", f.openCells, "cell",
            -1);
        row("face flatness", f.minFlatness, f.averageFlatness, kNone, "-", "< 0.8",
            countOf(q, "faceFlatness"), "face", -1);
        row("cell determinant", f.minDeterminant, f.averageDeterminant, kNone, "-", "< 0.001",
            countOf(q, "cellDeterminant"), "cell", f.minDeterminantCell);
        if (all) {
            row("face weight", f.minFaceWeight, f.averageFaceWeight, kNone, "-", "< 0.05",
                countOf(q, "faceWeights"), "face", -1);
            row("volume ratio", f.minVolumeRatio, f.averageVolumeRatio, kNone, "-", "< 0.01",
                countOf(q, "volumeRatio"), "face", -1);
        }
        if (f.nonOrthogonalityErrors > 0)
            out += fmt::format("  {} faces at 90 degrees or more (non-orthogonality errors)\n",
                               f.nonOrthogonalityErrors);
    } else {
        out += "  figures skipped: fatal findings (see the checks above)\n";
    }
    out += fmt::format("\n  {:<20} {:<6} {:<8} {:>10}  {}\n", "check", "of", "status", "count",
                       "first ids");
    for (const QualityCheck& c : q.checks) {
        const bool skipped = c.status == QualityStatus::Skipped;
        std::string l =
            fmt::format("  {:<20} {:<6} {:<8} {:>10}  {}", c.name, c.entity, statusName(c.status),
                        skipped ? std::string("-") : std::to_string(c.count),
                        skipped ? std::string() : idList(c));
        l.erase(l.find_last_not_of(' ') + 1);
        out += l + "\n";
    }
    out += fmt::format("  => {}\n", q.verdict());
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
    qualityTable(r, out);

    out += "\nTime\n";
    line("read", fmt::format("{:10.3f} s", r.readSeconds));
    line("checks",
         fmt::format("{:10.3f} s (geometry {:.3f} s)", r.checkSeconds, r.checks.geometrySeconds));
    line("statistics", fmt::format("{:10.3f} s", r.statsSeconds));
    line("quality", fmt::format("{:10.3f} s (after the checks' geometry)", r.quality.seconds));
    return out;
}

namespace {

// A figure for JSON: null where there is none (NaN).
nlohmann::ordered_json jnum(double v) {
    return std::isnan(v) ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(v);
}
nlohmann::ordered_json jid(std::int64_t id) {
    return id < 0 ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(id);
}

nlohmann::ordered_json qualityJson(const StatsReport& r) {
    using nlohmann::ordered_json;
    const MeshQualityReport& q = r.quality;
    ordered_json j;
    j["allGeometry"] = r.allGeometry;
    j["computed"] = q.computed;
    if (q.computed) {
        const MeshQualityFigures& f = q.figures;
        const auto mask = [](const std::array<bool, 3>& d) {
            return ordered_json::array({int{d[0]}, int{d[1]}, int{d[2]}});
        };
        ordered_json fig;
        fig["geometricDirections"] = {{"count", f.nGeometricDirections},
                                      {"mask", mask(f.geometricDirections)}};
        fig["solutionDirections"] = {{"count", f.nSolutionDirections},
                                     {"mask", mask(f.solutionDirections)}};
        fig["regions"] = f.regions;
        fig["boundaryOpenness"] = {f.boundaryOpenness.x, f.boundaryOpenness.y,
                                   f.boundaryOpenness.z};
        fig["cellOpenness"] = {{"max", jnum(f.maxCellOpenness)}, {"openCells", f.openCells}};
        fig["aspectRatio"] = {{"max", jnum(f.maxAspectRatio)},
                              {"maxCell", jid(f.maxAspectRatioCell)},
                              {"highAspectRatioCells", f.highAspectRatioCells}};
        fig["faceArea"] = {{"min", jnum(f.minFaceArea)},
                           {"max", jnum(f.maxFaceArea)},
                           {"minFace", jid(f.minFaceAreaFace)},
                           {"zeroAreaFaces", countOf(q, "faceAreas")}};
        fig["cellVolume"] = {{"min", jnum(f.minVolume)},
                             {"max", jnum(f.maxVolume)},
                             {"total", jnum(f.totalVolume)},
                             {"minCell", jid(f.minVolumeCell)},
                             {"zeroVolumeCells", countOf(q, "cellVolumes")}};
        fig["nonOrthogonality"] = {{"max", jnum(f.maxNonOrthogonality)},
                                   {"average", jnum(f.averageNonOrthogonality)},
                                   {"maxFace", jid(f.maxNonOrthogonalityFace)},
                                   {"severelyNonOrthogonalFaces", f.severelyNonOrthogonalFaces},
                                   {"errors", f.nonOrthogonalityErrors}};
        fig["skewness"] = {{"max", jnum(f.maxSkewness)},
                           {"maxFace", jid(f.maxSkewnessFace)},
                           {"highlySkewFaces", countOf(q, "skewness")}};
        fig["faceFlatness"] = {{"min", jnum(f.minFlatness)},
                               {"average", jnum(f.averageFlatness)},
                               {"warpedFaces", countOf(q, "faceFlatness")}};
        fig["cellDeterminant"] = {{"min", jnum(f.minDeterminant)},
                                  {"average", jnum(f.averageDeterminant)},
                                  {"minCell", jid(f.minDeterminantCell)},
                                  {"lowDeterminantCells", countOf(q, "cellDeterminant")}};
        fig["faceWeight"] = {{"min", jnum(f.minFaceWeight)},
                             {"average", jnum(f.averageFaceWeight)},
                             {"lowWeightFaces", r.allGeometry
                                                    ? ordered_json(countOf(q, "faceWeights"))
                                                    : ordered_json(nullptr)}};
        fig["volumeRatio"] = {{"min", jnum(f.minVolumeRatio)},
                              {"average", jnum(f.averageVolumeRatio)},
                              {"lowVolumeRatioFaces", r.allGeometry
                                                          ? ordered_json(countOf(q, "volumeRatio"))
                                                          : ordered_json(nullptr)}};
        j["figures"] = fig;
    }
    ordered_json checks = ordered_json::array();
    for (const QualityCheck& c : q.checks)
        checks.push_back({{"name", c.name},
                          {"description", c.description},
                          {"entity", c.entity},
                          {"status", statusName(c.status)},
                          {"count", c.count},
                          {"firstIds", c.firstIds}});
    j["checks"] = checks;
    j["failedChecks"] = q.failedChecks();
    j["meshOk"] = q.meshOk();
    j["verdict"] = q.verdict();
    return j;
}

} // namespace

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
    j["quality"] = qualityJson(r);
    j["timeSeconds"] = {{"read", r.readSeconds},
                        {"checks", r.checkSeconds},
                        {"statistics", r.statsSeconds},
                        {"quality", r.quality.seconds}};
    return j.dump(2) + "\n";
}

} // namespace tsfsl
