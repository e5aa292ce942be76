#include "tsfsl/tetra/TetgenCells.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <algorithm>
#include <cerrno>
#include <optional>
#include <string>
#include <sys/wait.h>
#include <tetgen.h>
#include <unistd.h>
#include <unordered_map>
#include <vector>

namespace tsfsl {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

// What TetGen made of one input: every point (the input's first) and 4 ids per tet.
struct TetgenResult {
    int nPoints = 0;
    std::vector<double> points; // 3 per point after the input's
    std::vector<int> tets;
};

bool writeAll(int fd, const void* data, std::size_t n) {
    const char* p = static_cast<const char*>(data);
    while (n > 0) {
        const ssize_t w = ::write(fd, p, n);
        if (w <= 0) return false;
        p += w, n -= std::size_t(w);
    }
    return true;
}

// TetGen ("pYQ") on `in` in a child process: TetGen 1.5's library build frees its mesh twice when
// it gives up on an input (terminatetetgen, then the destructor), which would take the whole
// program down. A child that fails or crashes means TetGen cannot take this input: nullopt.
std::optional<TetgenResult> tetrahedralizeIsolated(tetgenio& in) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("TetGen: cannot create a pipe");
    const pid_t pid = ::fork();
    if (pid < 0) {
        ::close(fds[0]), ::close(fds[1]);
        throw std::runtime_error("TetGen: cannot fork");
    }
    if (pid == 0) { // the child: run TetGen, send the result, leave without cleaning up
        ::close(fds[0]);
        tetgenio out;
        char switches[] = "pYQ";
        try {
            tetrahedralize(switches, &in, &out);
        } catch (...) {
            ::_exit(2);
        }
        const int head[3] = {out.numberofpoints, out.numberoftetrahedra, out.numberofcorners};
        const bool ok =
            writeAll(fds[1], head, sizeof head) &&
            writeAll(fds[1], out.pointlist + 3 * std::size_t(in.numberofpoints),
                     sizeof(double) * 3 * std::size_t(out.numberofpoints - in.numberofpoints)) &&
            writeAll(fds[1], out.tetrahedronlist,
                     sizeof(int) * std::size_t(out.numberofcorners) *
                         std::size_t(out.numberoftetrahedra));
        ::_exit(ok ? 0 : 3);
    }
    ::close(fds[1]);
    std::vector<char> bytes;
    char buffer[1 << 16];
    for (;;) {
        const ssize_t r = ::read(fds[0], buffer, sizeof buffer);
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) break;
        bytes.insert(bytes.end(), buffer, buffer + r);
    }
    ::close(fds[0]);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || bytes.size() < 3 * sizeof(int))
        return std::nullopt;
    int head[3];
    std::copy_n(bytes.data(), sizeof head, reinterpret_cast<char*>(head));
    TetgenResult r;
    r.nPoints = head[0];
    const std::size_t newPoints = std::size_t(std::max(0, head[0] - in.numberofpoints));
    const std::size_t nTets = std::size_t(std::max(0, head[1]));
    if (head[2] != 4 ||
        bytes.size() != sizeof head + newPoints * 3 * sizeof(double) + nTets * 4 * sizeof(int))
        return std::nullopt;
    r.points.resize(3 * newPoints);
    r.tets.resize(4 * nTets);
    // (std::copy_n: memcpy may not be given the null data() of an empty vector)
    const char* at = bytes.data() + sizeof head;
    std::copy_n(at, r.points.size() * sizeof(double), reinterpret_cast<char*>(r.points.data()));
    at += r.points.size() * sizeof(double);
    std::copy_n(at, r.tets.size() * sizeof(int), reinterpret_cast<char*>(r.tets.data()));
    return r;
}

// One cell's boundary triangles (oriented out of the cell, ids into `points`) as TetGen's input;
// its tets go into out.tets and out.tetCell, its new points into `points`. False if TetGen
// cannot take the cell.
bool tetrahedralizeCell(const std::vector<std::array<Label, 3>>& triangles, Label cell,
                        std::vector<Vec3>& points, TetMesh& out) {
    std::unordered_map<Label, int> local;
    std::vector<Label> global;
    for (const auto& t : triangles)
        for (const Label v : t)
            if (local.emplace(v, int(global.size())).second) global.push_back(v);
    tetgenio in;
    in.firstnumber = 0;
    in.numberofpoints = int(global.size());
    in.pointlist = new REAL[3 * global.size()];
    for (std::size_t i = 0; i < global.size(); ++i) {
        const Vec3& p = points[std::size_t(global[i])];
        in.pointlist[3 * i] = p.x, in.pointlist[3 * i + 1] = p.y, in.pointlist[3 * i + 2] = p.z;
    }
    in.numberoffacets = int(triangles.size());
    in.facetlist = new tetgenio::facet[triangles.size()];
    for (std::size_t i = 0; i < triangles.size(); ++i) {
        tetgenio::facet& f = in.facetlist[i];
        tetgenio::init(&f);
        f.numberofpolygons = 1;
        f.polygonlist = new tetgenio::polygon[1];
        tetgenio::init(&f.polygonlist[0]);
        f.polygonlist[0].numberofvertices = 3;
        f.polygonlist[0].vertexlist = new int[3];
        for (int k = 0; k < 3; ++k)
            f.polygonlist[0].vertexlist[k] = local.at(triangles[i][std::size_t(k)]);
    }
    const std::optional<TetgenResult> result = tetrahedralizeIsolated(in);
    if (!result) return false;
    const int nIn = in.numberofpoints;
    if (result->nPoints < nIn)
        throw TetrahedralizationError(cell, "TetGen changed the boundary of cell " +
                                                std::to_string(cell));
    // TetGen keeps the input points first ("Y": none added on the boundary); the rest are inside.
    for (int i = nIn; i < result->nPoints; ++i) {
        global.push_back(Label(points.size()));
        const double* q = &result->points[3 * std::size_t(i - nIn)];
        points.push_back({q[0], q[1], q[2]});
    }
    for (std::size_t t = 0; t < result->tets.size() / 4; ++t) {
        std::array<Label, 4> tet{};
        for (std::size_t k = 0; k < 4; ++k) {
            const int v = result->tets[4 * t + k];
            if (v < 0 || v >= result->nPoints)
                throw TetrahedralizationError(cell, "TetGen returned a bad point id for cell " +
                                                        std::to_string(cell));
            tet[k] = global[std::size_t(v)];
        }
        const auto at = [&](Label v) {
            const Vec3& p = points[std::size_t(v)];
            return Kernel::Point_3(p.x, p.y, p.z);
        };
        // orient it positively (exactly), whatever TetGen's convention
        if (CGAL::orientation(at(tet[0]), at(tet[1]), at(tet[2]), at(tet[3])) == CGAL::NEGATIVE)
            std::swap(tet[1], tet[2]);
        out.tets.push_back(tet);
        out.tetCell.push_back(cell);
    }
    return true;
}

} // namespace

std::vector<Label> retetrahedralizeCells(const PolyMesh& mesh,
                                         const FaceTriangulation& triangulation,
                                         std::span<const Label> fanCentroid,
                                         std::span<const Label> cells, TetMesh& tets) {
    std::vector<Label> refused;
    if (cells.empty()) return refused;
    // TetGen's tets for each cell it takes, beside the mesh's (their new points go into
    // tets.points at once)
    TetMesh made;
    std::vector<Label> replaced;
    const CellFaces cellFaces = buildCellFaces(mesh);
    std::vector<std::array<Label, 3>> triangles, faceTriangles;
    for (const Label c : cells) {
        triangles.clear();
        for (const Label f : cellFaces.of(c)) {
            faceTriangles.clear();
            appendFaceTriangles(mesh, triangulation, f, fanCentroid[std::size_t(f)], faceTriangles);
            const bool owned = mesh.owner[std::size_t(f)] == c;
            for (std::array<Label, 3> t : faceTriangles) {
                if (!owned) std::swap(t[1], t[2]); // out of this cell
                triangles.push_back(t);
            }
        }
        const bool ok = tetrahedralizeCell(triangles, c, tets.points, made);
        (ok ? replaced : refused).push_back(c);
    }
    // the replaced cells' own tets out, TetGen's in
    const auto isReplaced = [&](Label c) {
        return std::binary_search(replaced.begin(), replaced.end(), c);
    };
    std::size_t kept = 0;
    for (std::size_t i = 0; i < tets.tets.size(); ++i)
        if (!isReplaced(tets.tetCell[i]))
            tets.tets[kept] = tets.tets[i], tets.tetCell[kept] = tets.tetCell[i], ++kept;
    tets.tets.resize(kept);
    tets.tetCell.resize(kept);
    tets.tets.insert(tets.tets.end(), made.tets.begin(), made.tets.end());
    tets.tetCell.insert(tets.tetCell.end(), made.tetCell.begin(), made.tetCell.end());
    return refused;
}

} // namespace tsfsl
