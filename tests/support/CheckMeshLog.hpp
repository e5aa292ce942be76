// The figures of one OpenFOAM checkMesh run (plain or -allGeometry), parsed from its printed
// output (plain string parsing of the v1912 layout), for the conformance tests.
#pragma once

#include "tsfsl/math/Vec3.hpp"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace tsfsl::test {

struct CheckMeshLog {
    std::map<std::string, std::int64_t> meshStats; // "points", "faces", "internal faces", ...
    std::map<std::string, std::int64_t> cellTypes; // "hexahedra", ..., "polyhedra"
    std::map<int, std::int64_t> polyhedraByFaces;
    std::map<std::string, std::int64_t> patchFaces;
    double totalVolume = NAN;
    Vec3 bbLo, bbHi;
    std::int64_t incorrectlyOrientedFaces = 0; // "***Error in face pyramids: N faces ..."
    // The verdict: "Mesh OK." or "Failed N mesh checks." (failedChecks stays -1 without either),
    // and each " ***..." line up to its first digit, e.g. "***Error in face pyramids:".
    bool meshOk = false;
    int failedChecks = -1;
    std::vector<std::string> errors;

    // The quality figures, NaN (or -1 for counts) where the log does not print them. Counts of
    // offending entities are 0 where the log says the check is OK.
    int geometricDirections = -1, solutionDirections = -1; // "Mesh has N ... directions"
    std::int64_t regions = -1;                             // "Number of regions: N"
    bool upperTriangularError = false;                     // "***Faces not in upper triangular"
    std::int64_t misalignedEdges = 0;                      // "***Number of edges not aligned"
    Vec3 boundaryOpenness{NAN, NAN, NAN};
    bool boundaryOpen = false;
    double maxCellOpenness = NAN; // absent when checkMesh reports high aspect ratio cells
    std::int64_t openCells = 0;
    double maxAspectRatio = NAN; // absent when checkMesh reports open cells
    std::int64_t highAspectRatioCells = 0;
    double minFaceArea = NAN, maxFaceArea = NAN; // (only the minimum when zero areas are found)
    double minVolume = NAN, maxVolume = NAN;     // (only the minimum when bad volumes are found)
    std::int64_t zeroVolumeCells = 0;
    double maxNonOrthogonality = NAN, averageNonOrthogonality = NAN;
    std::int64_t severelyNonOrthogonalFaces = 0, nonOrthogonalityErrors = 0;
    double maxSkewness = NAN;
    std::int64_t highlySkewFaces = 0;
    // -allGeometry only (-1 / NaN in a plain run)
    std::int64_t faceTetErrors = -1;
    double minFlatness = NAN, averageFlatness = NAN;
    std::int64_t warpedFaces = -1;
    double minDeterminant = NAN, averageDeterminant = NAN;
    std::int64_t lowDeterminantCells = -1;
    std::int64_t concaveCells = -1;
    double minFaceWeight = NAN, averageFaceWeight = NAN;
    std::int64_t lowWeightFaces = -1;
    double minVolumeRatio = NAN, averageVolumeRatio = NAN;
    std::int64_t lowVolumeRatioFaces = -1;
};

// "    key words:   123" -> ("key words", 123); nullopt for any other line.
inline std::optional<std::pair<std::string, std::int64_t>> keyCount(const std::string& line) {
    const auto colon = line.find(':');
    if (colon == std::string::npos || line.empty() || line[0] != ' ') return std::nullopt;
    const std::string key =
        line.substr(line.find_first_not_of(' '), colon - line.find_first_not_of(' '));
    if (key.empty() || key.find_first_not_of("abcdefghijklmnopqrstuvwxyz ") != std::string::npos)
        return std::nullopt;
    std::istringstream rest(line.substr(colon + 1));
    std::int64_t n;
    std::string extra;
    if (!(rest >> n) || (rest >> extra)) return std::nullopt;
    return std::make_pair(key, n);
}

// The number after `marker` in `line`, if the marker is there.
inline std::optional<double> numberAfter(const std::string& line, std::string_view marker) {
    const auto at = line.find(marker);
    if (at == std::string::npos) return std::nullopt;
    std::istringstream in(line.substr(at + marker.size()));
    double v;
    return in >> v ? std::optional<double>(v) : std::nullopt;
}

// The quality lines of a checkMesh log (see CheckMeshLog), one line at a time.
inline void parseQualityLine(const std::string& line, CheckMeshLog& log) {
    const auto count = [](std::optional<double> v) { return static_cast<std::int64_t>(*v); };
    if (const auto n = numberAfter(line, "Mesh has "); n) {
        if (line.find(" geometric ") != std::string::npos)
            log.geometricDirections = static_cast<int>(*n);
        if (line.find(" solution ") != std::string::npos)
            log.solutionDirections = static_cast<int>(*n);
    }
    if (const auto n = numberAfter(line, "Number of regions: ")) log.regions = count(n);
    if (line.find("***Faces not in upper triangular order") != std::string::npos)
        log.upperTriangularError = true;
    if (const auto n = numberAfter(line, "non-empty directions: ")) log.misalignedEdges = count(n);
    if (const auto at = line.find("Boundary openness ("); at != std::string::npos) {
        std::string v = line.substr(at + 19);
        v = v.substr(0, v.find(')'));
        std::istringstream b(v);
        b >> log.boundaryOpenness.x >> log.boundaryOpenness.y >> log.boundaryOpenness.z;
        log.boundaryOpen = line.find("***") != std::string::npos;
    }
    if (const auto v = numberAfter(line, "Max cell openness = ")) log.maxCellOpenness = *v;
    if (const auto v = numberAfter(line, "max cell openness: ")) {
        log.maxCellOpenness = *v;
        log.openCells = count(numberAfter(line, "number of open cells "));
    }
    if (const auto v = numberAfter(line, "Max aspect ratio = ")) log.maxAspectRatio = *v;
    if (const auto v = numberAfter(line, "Max aspect ratio: ")) {
        log.maxAspectRatio = *v;
        log.highAspectRatioCells = count(numberAfter(line, "number of cells "));
    }
    if (const auto v = numberAfter(line, "Minimum face area = ")) log.minFaceArea = *v;
    if (const auto v = numberAfter(line, "Maximum face area = ")) log.maxFaceArea = *v;
    if (const auto v = numberAfter(line, "Minimum area: ")) log.minFaceArea = *v;
    if (const auto v = numberAfter(line, "Min volume = ")) log.minVolume = *v;
    if (const auto v = numberAfter(line, "Max volume = ")) log.maxVolume = *v;
    if (const auto v = numberAfter(line, "Minimum negative volume: ")) {
        log.minVolume = *v;
        log.zeroVolumeCells = count(numberAfter(line, "Number of negative volume cells: "));
    }
    if (const auto v = numberAfter(line, "Mesh non-orthogonality Max: ")) {
        log.maxNonOrthogonality = *v;
        log.averageNonOrthogonality = *numberAfter(line, " average: ");
    }
    if (const auto n = numberAfter(line, "degrees) faces: "))
        log.severelyNonOrthogonalFaces = count(n);
    if (const auto n = numberAfter(line, "Number of non-orthogonality errors: "))
        log.nonOrthogonalityErrors = count(n);
    if (const auto v = numberAfter(line, "Max skewness = ")) {
        log.maxSkewness = *v;
        if (const auto n = numberAfter(line, ", ")) log.highlySkewFaces = count(n);
    }
    if (line.find("Face tets OK.") != std::string::npos) log.faceTetErrors = 0;
    if (const auto n = numberAfter(line, "***Error in face tets: ")) log.faceTetErrors = count(n);
    if (const auto v = numberAfter(line, "Face flatness (1 = flat, 0 = butterfly) : min = ")) {
        log.minFlatness = *v;
        log.averageFlatness = *numberAfter(line, "average = ");
        log.warpedFaces = 0;
    }
    if (line.find("All face flatness OK.") != std::string::npos) log.warpedFaces = 0;
    if (const auto n = numberAfter(line, "*There are ");
        n && line.find("projected") != std::string::npos)
        log.warpedFaces = count(n);
    if (const auto v = numberAfter(line, "Cell determinant (wellposedness) : minimum: ")) {
        log.minDeterminant = *v;
        log.averageDeterminant = *numberAfter(line, " average: ");
        log.lowDeterminantCells = 0;
    }
    if (const auto n = numberAfter(line, "determinant (< 0.001) found, number of cells: "))
        log.lowDeterminantCells = count(n);
    if (line.find("Concave cell check OK.") != std::string::npos) log.concaveCells = 0;
    if (const auto n =
            numberAfter(line, "Concave cells (using face planes) found, number of cells: "))
        log.concaveCells = count(n);
    if (const auto v = numberAfter(line, "Face interpolation weight : minimum: ")) {
        log.minFaceWeight = *v;
        log.averageFaceWeight = *numberAfter(line, " average: ");
        log.lowWeightFaces = 0;
    }
    if (const auto n = numberAfter(line, "interpolation weight (< 0.05) found, number of faces: "))
        log.lowWeightFaces = count(n);
    if (const auto v = numberAfter(line, "Face volume ratio : minimum: ")) {
        log.minVolumeRatio = *v;
        log.averageVolumeRatio = *numberAfter(line, " average: ");
        log.lowVolumeRatioFaces = 0;
    }
    if (const auto n = numberAfter(line, "volume ratio (< 0.01) found, number of faces: "))
        log.lowVolumeRatioFaces = count(n);
}

inline CheckMeshLog parseCheckMeshLog(std::istream& in) {
    CheckMeshLog log;
    enum class Section { None, Stats, Types, Breakdown, Patches } section = Section::None;
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream words(line);
        if (line.starts_with("Mesh stats"))
            section = Section::Stats;
        else if (line.starts_with("Overall number of cells"))
            section = Section::Types;
        else if (line.find("Breakdown of polyhedra") != std::string::npos)
            section = Section::Breakdown;
        else if (line.find("Patch ") != std::string::npos &&
                 line.find("Faces") != std::string::npos)
            section = Section::Patches;
        else if (line.empty() || line.starts_with("Checking"))
            section = Section::None;
        else if (section == Section::Stats || section == Section::Types) {
            if (const auto kv = keyCount(line))
                (section == Section::Stats ? log.meshStats : log.cellTypes)[kv->first] = kv->second;
        } else if (section == Section::Breakdown) {
            int faces;
            std::int64_t n;
            if (words >> faces >> n) log.polyhedraByFaces[faces] = n;
        } else if (section == Section::Patches) {
            std::string name;
            std::int64_t faces, points;
            if (words >> name >> faces >> points) log.patchFaces[name] = faces;
        }
        // "Total volume = 3.0000000000000018.  Cell volumes OK." (the '.' ends the sentence)
        if (const auto v = numberAfter(line, "Total volume = ")) log.totalVolume = *v;
        if (const auto n = numberAfter(line, "***Error in face pyramids: "))
            log.incorrectlyOrientedFaces = static_cast<std::int64_t>(*n);
        if (const auto at = line.find("Overall domain bounding box ("); at != std::string::npos) {
            std::string box = line.substr(at + 28);
            for (char& ch : box)
                if (ch == '(' || ch == ')') ch = ' ';
            std::istringstream b(box);
            b >> log.bbLo.x >> log.bbLo.y >> log.bbLo.z >> log.bbHi.x >> log.bbHi.y >> log.bbHi.z;
        }
        if (const auto at = line.find("***"); at != std::string::npos) {
            std::string key = line.substr(at, line.find_first_of("0123456789", at) - at);
            key.erase(key.find_last_not_of(' ') + 1);
            log.errors.push_back(key);
        }
        parseQualityLine(line, log);
        if (line.starts_with("Mesh OK.")) log.meshOk = true, log.failedChecks = 0;
        if (const auto n = numberAfter(line, "Failed "); n && line.starts_with("Failed "))
            log.meshOk = false, log.failedChecks = static_cast<int>(*n);
    }
    return log;
}

inline CheckMeshLog parseCheckMeshLog(const std::filesystem::path& file) {
    std::ifstream in(file);
    if (!in) throw std::runtime_error("cannot read " + file.string());
    return parseCheckMeshLog(in);
}

} // namespace tsfsl::test
