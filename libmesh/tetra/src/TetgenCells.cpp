#include "tsfsl/tetra/TetgenCells.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <optional>
#include <poll.h>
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

// A child process running TetGen on cells [next, end) of `cells`, which reports each cell as it
// finishes (its result; a refused cell as a header of zero points). A refused cell ends the child
// (see above), and so does a crash.
struct Child {
    pid_t pid = -1;
    int fd = -1;          // the read end of its pipe
    std::size_t next = 0; // the cell it works on
    std::size_t end = 0;
    std::vector<char> buf; // what it has sent and is not parsed yet
    std::chrono::steady_clock::time_point heard; // when it last sent anything (or started)
    int stalls = 0;                              // times its current cell was given up on
};

// A child that sends nothing for this long is killed and its cell run again in a new one: under
// ASan a child forked while another thread of the process (one of oneTBB's, or the sanitizer's
// own) held an allocator lock waits for that lock forever (one TetGen cell of a CFD mesh takes
// milliseconds). A cell given up on twice counts as refused.
constexpr std::chrono::seconds kChildStall{30};
constexpr int kMaxStalls = 2;

// Starts a child for cells [child.next, child.end). Called from one thread only, with no other
// thread of ours allocating: a child forked while another thread holds an allocator lock (ASan's)
// would wait for it forever.
void startChild(std::span<const CellInput> cells, std::span<const Vec3> points, Child& child) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("TetGen: cannot create a pipe");
    const pid_t pid = ::fork();
    if (pid < 0) {
        ::close(fds[0]), ::close(fds[1]);
        throw std::runtime_error("TetGen: cannot fork");
    }
    if (pid == 0) { // the child: leave without cleaning up, whatever happens
        // Only its own pipe's write end stays open (as fd 3): another child's pipe inherited here
        // would keep the parent waiting for this child to end.
        if (::dup2(fds[1], 3) < 0) ::_exit(3);
        // (glibc's report of TetGen's double free is no message for the user: the cell is
        // reported as refused)
        if (const int null = ::open("/dev/null", O_WRONLY); null >= 0) ::dup2(null, 2);
        ::close_range(4, ~0U, 0);
        const int out = 3;
        for (std::size_t i = child.next; i < child.end; ++i)
            if (!tetrahedralizeInChild(cells[i], points, out)) {
                const int refused = 0;
                writeAll(out, &refused, sizeof refused);
                ::_exit(2);
            }
        ::_exit(0);
    }
    ::close(fds[1]);
    child.pid = pid;
    child.fd = fds[0];
    child.buf.clear();
    child.heard = std::chrono::steady_clock::now();
}

// Takes the complete reports at the front of child.buf: each done cell's result into `results`,
// child.next past it (and past a refused one). `inputPoints[i]`: cell i's distinct boundary
// points.
void parseReports(Child& child, std::span<const std::size_t> inputPoints,
                  std::span<std::optional<TetgenResult>> results) {
    std::size_t at = 0;
    while (child.next < child.end) {
        const std::size_t left = child.buf.size() - at;
        int head[3];
        if (left < sizeof(int)) break;
        std::copy_n(child.buf.data() + at, sizeof(int), reinterpret_cast<char*>(head));
        if (head[0] == 0) { // refused: the child ends
            at += sizeof(int);
            ++child.next;
            break;
        }
        if (left < sizeof head) break;
        std::copy_n(child.buf.data() + at, sizeof head, reinterpret_cast<char*>(head));
        const std::size_t nIn = inputPoints[child.next];
        const std::size_t newPoints = std::size_t(std::max<long>(0, long(head[0]) - long(nIn)));
        const std::size_t nTets = std::size_t(std::max(0, head[1]));
        const std::size_t corners = std::size_t(std::max(0, head[2]));
        const std::size_t bytes =
            sizeof head + newPoints * 3 * sizeof(double) + corners * nTets * sizeof(int);
        if (left < bytes) break;
        const char* data = child.buf.data() + at + sizeof head;
        if (corners == 4) {
            // (std::copy_n: memcpy may not be given the null data() of an empty vector)
            TetgenResult r;
            r.nPoints = head[0];
            r.points.resize(3 * newPoints);
            r.tets.resize(4 * nTets);
            std::copy_n(data, r.points.size() * sizeof(double),
                        reinterpret_cast<char*>(r.points.data()));
            std::copy_n(data + r.points.size() * sizeof(double), r.tets.size() * sizeof(int),
                        reinterpret_cast<char*>(r.tets.data()));
            results[child.next] = std::move(r);
        }
        at += bytes;
        ++child.next;
    }
    child.buf.erase(child.buf.begin(), child.buf.begin() + std::ptrdiff_t(at));
}

// TetGen on every cell: a child per core, each for its share of the cells, and a new one after
// each cell TetGen refuses (or a crash), all run from this one thread with poll().
void runChildren(std::span<const CellInput> cells, std::span<const Vec3> points,
                 std::span<std::optional<TetgenResult>> results) {
    std::vector<std::size_t> inputPoints(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i)
        inputPoints[i] = boundaryPoints(cells[i]).size();
    const std::size_t n = std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1,
                                                  std::max<std::size_t>(1, cells.size() / 64));
    std::vector<Child> children(n);
    for (std::size_t k = 0; k < n; ++k) {
        children[k].next = cells.size() * k / n;
        children[k].end = cells.size() * (k + 1) / n;
        if (children[k].next < children[k].end) startChild(cells, points, children[k]);
    }
    char chunk[1 << 16];
    std::vector<pollfd> fds;
    for (;;) {
        fds.clear();
        for (const Child& c : children)
            if (c.fd >= 0) fds.push_back({c.fd, POLLIN, 0});
        if (fds.empty()) break;
        if (::poll(fds.data(), nfds_t(fds.size()), 1000) < 0) {
            if (errno == EINTR) continue;
            throw std::runtime_error("TetGen: poll failed");
        }
        const auto now = std::chrono::steady_clock::now();
        for (Child& c : children) {
            if (c.fd < 0) continue;
            const auto f =
                std::find_if(fds.begin(), fds.end(), [&](const pollfd& p) { return p.fd == c.fd; });
            if (f == fds.end()) continue;
            if (f->revents == 0) {
                if (now - c.heard < kChildStall) continue;
                // stalled (see kChildStall): a new child for the same cell, or past it
                ::kill(c.pid, SIGKILL);
                ::close(c.fd);
                c.fd = -1;
                while (::waitpid(c.pid, nullptr, 0) < 0 && errno == EINTR) {
                }
                if (++c.stalls >= kMaxStalls) ++c.next, c.stalls = 0;
                if (c.next < c.end) startChild(cells, points, c);
                continue;
            }
            const ssize_t r = ::read(c.fd, chunk, sizeof chunk);
            if (r < 0 && errno == EINTR) continue;
            if (r > 0) {
                c.heard = now;
                const std::size_t before = c.next;
                c.buf.insert(c.buf.end(), chunk, chunk + r);
                parseReports(c, inputPoints, results);
                if (c.next != before) c.stalls = 0;
                continue;
            }
            // the child is done, refused a cell or crashed: a crash leaves its cell unreported
            ::close(c.fd);
            c.fd = -1;
            int status = 0;
            while (::waitpid(c.pid, &status, 0) < 0 && errno == EINTR) {
            }
            if (c.next < c.end && !(WIFEXITED(status) && WEXITSTATUS(status) == 2)) ++c.next;
            if (c.next < c.end) startChild(cells, points, c);
        }
    }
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
    std::vector<std::optional<TetgenResult>> results(cells.size());
    runChildren(inputs, tets.points, results);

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
