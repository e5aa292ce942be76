#include "tsfsl/tetra/TetgenCells.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <algorithm>
#include <cerrno>
#include <exception>
#include <fcntl.h>
#include <optional>
#include <span>
#include <string>
#include <sys/wait.h>
#include <tetgen.h>
#include <thread>
#include <unistd.h>
#include <unordered_map>
#include <vector>

namespace tsfsl {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

// One cell's input: its boundary triangles, oriented out of the cell, as global point ids.
struct CellInput {
    Label cell = 0;
    std::vector<std::array<Label, 3>> triangles;
};

// What TetGen made of one cell: the points it added inside (3 doubles each) and 4 ids per tet,
// local (the cell's distinct boundary points first, in order of appearance, then the new ones).
struct TetgenResult {
    int nPoints = 0;
    std::vector<double> points;
    std::vector<int> tets;
};

// The cell's distinct boundary points, in order of appearance.
std::vector<Label> boundaryPoints(const CellInput& c) {
    std::vector<Label> global;
    std::unordered_map<Label, int> local;
    for (const auto& t : c.triangles)
        for (const Label v : t)
            if (local.emplace(v, int(global.size())).second) global.push_back(v);
    return global;
}

bool writeAll(int fd, const void* data, std::size_t n) {
    const char* p = static_cast<const char*>(data);
    while (n > 0) {
        const ssize_t w = ::write(fd, p, n);
        if (w <= 0) return false;
        p += w, n -= std::size_t(w);
    }
    return true;
}

bool readAll(int fd, void* data, std::size_t n) {
    char* p = static_cast<char*>(data);
    while (n > 0) {
        const ssize_t r = ::read(fd, p, n);
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) return false;
        p += r, n -= std::size_t(r);
    }
    return true;
}

// TetGen ("pYQ") on one cell, in the child: the result on the pipe as a header {nPoints, nTets,
// corners} and the data. False when TetGen gave up: the child must then leave at once, since
// TetGen 1.5's library build frees its mesh twice after giving up (terminatetetgen, then the
// destructor).
bool tetrahedralizeInChild(const CellInput& c, std::span<const Vec3> points, int fd) {
    const std::vector<Label> global = boundaryPoints(c);
    std::unordered_map<Label, int> local;
    for (std::size_t i = 0; i < global.size(); ++i)
        local.emplace(global[i], int(i));
    tetgenio in;
    in.firstnumber = 0;
    in.numberofpoints = int(global.size());
    in.pointlist = new REAL[3 * global.size()];
    for (std::size_t i = 0; i < global.size(); ++i) {
        const Vec3& p = points[std::size_t(global[i])];
        in.pointlist[3 * i] = p.x, in.pointlist[3 * i + 1] = p.y, in.pointlist[3 * i + 2] = p.z;
    }
    in.numberoffacets = int(c.triangles.size());
    in.facetlist = new tetgenio::facet[c.triangles.size()];
    for (std::size_t i = 0; i < c.triangles.size(); ++i) {
        tetgenio::facet& f = in.facetlist[i];
        tetgenio::init(&f);
        f.numberofpolygons = 1;
        f.polygonlist = new tetgenio::polygon[1];
        tetgenio::init(&f.polygonlist[0]);
        f.polygonlist[0].numberofvertices = 3;
        f.polygonlist[0].vertexlist = new int[3];
        for (int k = 0; k < 3; ++k)
            f.polygonlist[0].vertexlist[k] = local.at(c.triangles[i][std::size_t(k)]);
    }
    tetgenio out;
    char switches[] = "pYQ";
    try {
        tetrahedralize(switches, &in, &out);
    } catch (...) {
        return false;
    }
    const int head[3] = {out.numberofpoints, out.numberoftetrahedra, out.numberofcorners};
    return writeAll(fd, head, sizeof head) &&
           writeAll(fd, out.pointlist + 3 * std::size_t(in.numberofpoints),
                    sizeof(double) * 3 * std::size_t(std::max(0, head[0] - in.numberofpoints))) &&
           writeAll(fd, out.tetrahedronlist,
                    sizeof(int) * std::size_t(std::max(0, head[2])) *
                        std::size_t(std::max(0, head[1])));
}

// TetGen on cells [from, end) in one child process, which reports each cell as it finishes (its
// result; a refused cell as a header of zero points). A refused cell ends the child (see above),
// and so does a crash: the results of the cells before come back in `results`, and the index of
// the cell after the last one tried is returned; results[i] stays empty for a refused cell.
std::size_t runChild(std::span<const CellInput> cells, std::size_t from,
                     std::span<const Vec3> points, std::span<std::optional<TetgenResult>> results) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("TetGen: cannot create a pipe");
    const pid_t pid = ::fork();
    if (pid < 0) {
        ::close(fds[0]), ::close(fds[1]);
        throw std::runtime_error("TetGen: cannot fork");
    }
    if (pid == 0) { // the child: leave without cleaning up, whatever happens
        // Only its own pipe's write end stays open (as fd 3): another thread's pipe inherited
        // here would keep that thread's reader waiting for this child to end.
        if (::dup2(fds[1], 3) < 0) ::_exit(3);
        // (glibc's report of TetGen's double free is no message for the user: the cell is
        // reported as refused)
        if (const int null = ::open("/dev/null", O_WRONLY); null >= 0) ::dup2(null, 2);
        ::close_range(4, ~0U, 0);
        const int out = 3;
        for (std::size_t i = from; i < cells.size(); ++i)
            if (!tetrahedralizeInChild(cells[i], points, out)) {
                const int refused = 0;
                writeAll(out, &refused, sizeof refused);
                ::_exit(2);
            }
        ::_exit(0);
    }
    ::close(fds[1]);
    std::size_t next = from;
    for (; next < cells.size(); ++next) {
        int head[3];
        if (!readAll(fds[0], &head[0], sizeof(int)) || head[0] == 0) {
            ++next; // refused, or the child crashed in TetGen: this cell has no result
            break;
        }
        if (!readAll(fds[0], &head[1], 2 * sizeof(int))) {
            ++next;
            break;
        }
        const std::size_t nIn = boundaryPoints(cells[next]).size();
        const std::size_t newPoints = std::size_t(std::max<long>(0, long(head[0]) - long(nIn)));
        const std::size_t nTets = std::size_t(std::max(0, head[1]));
        TetgenResult r;
        r.nPoints = head[0];
        r.points.resize(3 * newPoints);
        r.tets.resize(std::size_t(std::max(0, head[2])) * nTets);
        if (!readAll(fds[0], r.points.data(), r.points.size() * sizeof(double)) ||
            !readAll(fds[0], r.tets.data(), r.tets.size() * sizeof(int))) {
            ++next;
            break;
        }
        if (head[2] == 4) results[next] = std::move(r);
    }
    ::close(fds[0]);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    return next;
}

// Appends TetGen's result for one cell to `out` (its new points as CellInterior points of the
// cell), each tet oriented positively with exact predicates.
void appendCellTets(const CellInput& c, const TetgenResult& r, TetMesh& out) {
    std::vector<Label> global = boundaryPoints(c);
    const int nIn = int(global.size());
    if (r.nPoints < nIn)
        throw TetrahedralizationError(c.cell, "TetGen changed the boundary of cell " +
                                                  std::to_string(c.cell));
    // TetGen keeps the input points first ("Y": none added on the boundary); the rest are inside.
    for (int i = nIn; i < r.nPoints; ++i) {
        const double* q = &r.points[3 * std::size_t(i - nIn)];
        global.push_back(out.addPoint({q[0], q[1], q[2]}, {AddedPointKind::CellInterior, c.cell}));
    }
    const auto at = [&](Label v) {
        const Vec3& p = out.points[std::size_t(v)];
        return Kernel::Point_3(p.x, p.y, p.z);
    };
    for (std::size_t t = 0; t < r.tets.size() / 4; ++t) {
        std::array<Label, 4> tet{};
        for (std::size_t k = 0; k < 4; ++k) {
            const int v = r.tets[4 * t + k];
            if (v < 0 || v >= r.nPoints)
                throw TetrahedralizationError(c.cell, "TetGen returned a bad point id for cell " +
                                                          std::to_string(c.cell));
            tet[k] = global[std::size_t(v)];
        }
        // orient it positively (exactly), whatever TetGen's convention
        if (CGAL::orientation(at(tet[0]), at(tet[1]), at(tet[2]), at(tet[3])) == CGAL::NEGATIVE)
            std::swap(tet[1], tet[2]);
        out.tets.push_back(tet);
        out.tetCell.push_back(c.cell);
    }
}

} // namespace

std::vector<Label> retetrahedralizeCells(const PolyMesh& mesh,
                                         const FaceTriangulation& triangulation,
                                         std::span<const Label> fanCentroid,
                                         std::span<const Label> cells, TetMesh& tets) {
    std::vector<Label> refused;
    if (cells.empty()) return refused;
    const CellFaces cellFaces = buildCellFaces(mesh);
    std::vector<CellInput> inputs(cells.size());
    std::vector<std::array<Label, 3>> faceTriangles;
    for (std::size_t i = 0; i < cells.size(); ++i) {
        inputs[i].cell = cells[i];
        for (const Label f : cellFaces.of(cells[i])) {
            faceTriangles.clear();
            appendFaceTriangles(mesh, triangulation, f, fanCentroid[std::size_t(f)], faceTriangles);
            const bool owned = mesh.owner[std::size_t(f)] == cells[i];
            for (std::array<Label, 3> t : faceTriangles) {
                if (!owned) std::swap(t[1], t[2]); // out of this cell
                inputs[i].triangles.push_back(t);
            }
        }
    }
    // A child per core, each for its share of the cells, and another after each cell TetGen
    // refuses. (The children only read the parent's memory and write to their pipe.)
    std::vector<std::optional<TetgenResult>> results(cells.size());
    const std::size_t nThreads = std::clamp<std::size_t>(
        std::thread::hardware_concurrency(), 1, std::max<std::size_t>(1, cells.size() / 64));
    std::vector<std::thread> threads;
    std::vector<std::exception_ptr> failed(nThreads);
    for (std::size_t k = 0; k < nThreads; ++k) {
        const std::size_t b = cells.size() * k / nThreads, e = cells.size() * (k + 1) / nThreads;
        threads.emplace_back([&, k, b, e] {
            try {
                const std::span<const CellInput> mine(inputs.data() + b, e - b);
                const std::span<std::optional<TetgenResult>> out(results.data() + b, e - b);
                for (std::size_t from = 0; from < mine.size();)
                    from = std::max(from + 1, runChild(mine, from, tets.points, out));
            } catch (...) {
                failed[k] = std::current_exception();
            }
        });
    }
    for (std::thread& t : threads)
        t.join();
    for (const std::exception_ptr& e : failed)
        if (e) std::rethrow_exception(e);

    // TetGen's tets for each cell it took (their new points go into tets.points at once), the
    // replaced cells' own tets out
    TetMesh made;
    made.points = std::move(tets.points);
    made.added = std::move(tets.added);
    std::vector<Label> replaced;
    for (std::size_t i = 0; i < cells.size(); ++i) {
        if (results[i]) {
            appendCellTets(inputs[i], *results[i], made);
            replaced.push_back(cells[i]);
        } else {
            refused.push_back(cells[i]);
        }
    }
    tets.points = std::move(made.points);
    tets.added = std::move(made.added);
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
