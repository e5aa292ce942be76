// StatsReport: what tsfsl-stats found (statistics, mesh checks, checkMesh's quality report), and
// its two renderings (an aligned table for people, JSON for machines; the JSON keys are
// documented in docs/stats-json.md).
#pragma once

#include "tsfsl/converters/MeshReader.hpp"
#include "tsfsl/mesh/MeshCheck.hpp"
#include "tsfsl/mesh/MeshQuality.hpp"
#include "tsfsl/mesh/MeshStats.hpp"

#include <optional>
#include <string>
#include <vector>

namespace tsfsl {

struct FieldInfo {
    std::string name;
    FieldCentring centring;
    int components;
};

struct StatsReport {
    MeshSource source;
    double readSeconds = 0, checkSeconds = 0, statsSeconds = 0;
    MeshCheckReport checks;
    std::optional<MeshStats> stats; // absent when labels are out of range
    MeshQualityReport quality;      // checkMesh's figures and verdict (its own wall time)
    bool allGeometry = false;       // quality as checkMesh -allGeometry (--all-checks)
    std::vector<Patch> patches;
    std::vector<FieldInfo> fields;
};

std::string formatStatsTable(const StatsReport& report);
std::string formatStatsJson(const StatsReport& report);

} // namespace tsfsl
