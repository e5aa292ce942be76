// Test support: GoogleTest expectations on a mesh read back, shared by the importer and writer
// tests: that checkMesh finds nothing, and that its cells are the source's. Header-only.
#pragma once

#include "tsfsl/mesh/Geometry.hpp"
#include "tsfsl/mesh/MeshCheck.hpp"
#include "tsfsl/mesh/PolyMesh.hpp"

#include <cstddef>
#include <gtest/gtest.h>

namespace tsfsl::test {

// Every check of checkMesh passes (no finding counts anything).
inline void expectClean(const PolyMesh& m) {
    const MeshCheckReport r = checkMesh(m);
    for (const CheckFinding& f : r.findings)
        EXPECT_EQ(f.count, 0) << f.name << ": " << f.description;
}

// Same cells in the same order: compares volumes and centres cell by cell.
inline void expectSameCells(const PolyMesh& read, const PolyMesh& source, double tol) {
    ASSERT_EQ(read.nCells, source.nCells);
    const MeshGeometry a = computeMeshGeometry(read);
    const MeshGeometry b = computeMeshGeometry(source);
    for (Label c = 0; c < read.nCells; ++c) {
        const auto i = static_cast<std::size_t>(c);
        EXPECT_NEAR(a.cells[i].volume, b.cells[i].volume, tol) << "cell " << c;
        EXPECT_NEAR(a.cells[i].centre.x, b.cells[i].centre.x, tol) << "cell " << c;
        EXPECT_NEAR(a.cells[i].centre.y, b.cells[i].centre.y, tol) << "cell " << c;
        EXPECT_NEAR(a.cells[i].centre.z, b.cells[i].centre.z, tol) << "cell " << c;
    }
}

} // namespace tsfsl::test
