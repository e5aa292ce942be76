#include "ExactChord.hpp"

#include "tsfsl/builder/FaceTriangulation.hpp"
#include "tsfsl/formats/TsfslTraversal.hpp"

#include <CGAL/Interval_nt.h>
#include <CGAL/Mpzf.h>
#include <CGAL/Simple_cartesian.h>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <utility>

namespace tsfsl::test {

// ---- boxes -------------------------------------------------------------------------------------

bool lineMeetsBox(const Box3& box, double pad, const Vec3& o, const Vec3& d, double tMin,
                  double tMax) {
    double t0 = tMin, t1 = tMax;
    for (int a = 0; a < 3; ++a) {
        const double lo = box.lo[a] - pad, hi = box.hi[a] + pad;
        const double inv = 1.0 / d[a];
        if (!std::isfinite(inv)) { // parallel to the slab (or practically so)
            if (o[a] < lo || o[a] > hi) return false;
            continue;
        }
        double ta = (lo - o[a]) * inv, tb = (hi - o[a]) * inv;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 > t1) return false;
    }
    return true;
}

BoxTree::BoxTree(std::vector<Box3> boxes) : boxes_(std::move(boxes)) {
    if (boxes_.size() >= std::numeric_limits<std::uint32_t>::max())
        throw std::length_error("BoxTree: too many boxes");
    items_.resize(boxes_.size());
    std::iota(items_.begin(), items_.end(), 0u);
    if (!boxes_.empty()) {
        nodes_.reserve(2 * boxes_.size());
        build(0, static_cast<std::uint32_t>(boxes_.size()));
    }
}

std::uint32_t BoxTree::build(std::uint32_t first, std::uint32_t count) {
    const auto id = static_cast<std::uint32_t>(nodes_.size());
    nodes_.push_back({});
    Box3 box, centres;
    for (std::uint32_t i = first; i < first + count; ++i) {
        const Box3& b = boxes_[items_[i]];
        box.add(b);
        centres.add(0.5 * (b.lo + b.hi));
    }
    nodes_[id].box = box;
    constexpr std::uint32_t kLeaf = 4;
    if (count <= kLeaf) {
        nodes_[id].first = first;
        nodes_[id].count = count;
        return id;
    }
    const Vec3 ext = centres.hi - centres.lo;
    const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    const std::uint32_t half = count / 2;
    std::nth_element(items_.begin() + first, items_.begin() + first + half,
                     items_.begin() + first + count, [&](std::uint32_t a, std::uint32_t b) {
                         const Box3& ba = boxes_[a];
                         const Box3& bb = boxes_[b];
                         return ba.lo[axis] + ba.hi[axis] < bb.lo[axis] + bb.hi[axis];
                     });
    const std::uint32_t left = build(first, half);
    const std::uint32_t right = build(first + half, count - half);
    nodes_[id].left = left;
    nodes_[id].right = right;
    return id;
}

void BoxTree::onLine(const Vec3& o, const Vec3& d, double tMin, double tMax, double pad,
                     std::vector<std::uint32_t>& out) const {
    if (nodes_.empty()) return;
    std::uint32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const Node& n = nodes_[stack[--top]];
        if (!lineMeetsBox(n.box, pad, o, d, tMin, tMax)) continue;
        if (n.count > 0) {
            for (std::uint32_t i = n.first; i < n.first + n.count; ++i)
                if (n.count == 1 || lineMeetsBox(boxes_[items_[i]], pad, o, d, tMin, tMax))
                    out.push_back(items_[i]);
        } else {
            if (top + 2 > 128) throw std::logic_error("BoxTree: too deep");
            stack[top++] = n.left;
            stack[top++] = n.right;
        }
    }
}

// ---- the exact chord -------------------------------------------------------------------------

namespace {

// Exact arithmetic: a CGAL kernel over CGAL::Mpzf, the exact multiprecision float CGAL's own
// exact predicates fall back on (sums and products of doubles exactly, the limbs kept inline up to
// 8 words: no heap allocation here, which matters under ASan). Everything exact below is a sign
// of a polynomial in the input doubles (orientations, and parameters compared by cross
// multiplication), so no division is needed. An interval kernel filters first.
using EK = CGAL::Simple_cartesian<CGAL::Mpzf>;
using ET = EK::FT;
using IK = CGAL::Simple_cartesian<CGAL::Interval_nt_advanced>; // needs Protect_FPU_rounding
using IT = IK::FT;

IK::Vector_3 iv(const Vec3& p) {
    return {p.x, p.y, p.z};
}
EK::Vector_3 ev(const Vec3& p) {
    return {ET(p.x), ET(p.y), ET(p.z)};
}

int signOf(const ET& x) {
    const CGAL::Sign s = CGAL::sign(x);
    return s == CGAL::POSITIVE ? 1 : (s == CGAL::NEGATIVE ? -1 : 0);
}
// +1 / -1 when the interval is certain, 0 when it holds zero.
int certainSign(const IT& x) {
    return x.inf() > 0 ? 1 : (x.sup() < 0 ? -1 : 0);
}

// Fixed, generic, linearly independent perturbation directions (eps, eps^2, eps^3).
constexpr Vec3 kPerturb[3] = {{0.31415926535897931, 0.27182818284590452, 0.14142135623730950},
                              {-0.17320508075688772, 0.22360679774997897, 0.33166247903554000},
                              {0.26457513110645906, -0.36055512754639893, 0.12247448713915890}};

struct Line {
    Vec3 o, d;
    IK::Vector_3 io, id;
};

// The sign of det(d, a - o, b - o) exactly (0 when it is zero).
int plueckerSign(const Line& l, const Vec3& a, const Vec3& b) {
    const IT s = CGAL::determinant(l.id, iv(a) - l.io, iv(b) - l.io);
    if (const int c = certainSign(s)) return c;
    const EK::Vector_3 eo = ev(l.o);
    return signOf(CGAL::determinant(ev(l.d), ev(a) - eo, ev(b) - eo));
}

// The side of edge (a, b) the perturbed line passes when the unperturbed one meets its line:
// the sign of -det(d, p, b - a) for the first perturbation direction p where it is nonzero; 0
// only for an edge parallel to d.
int perturbedSign(const Line& l, const Vec3& a, const Vec3& b) {
    const IK::Vector_3 ie = iv(b) - iv(a);
    for (const Vec3& p : kPerturb) {
        const IT c = -CGAL::determinant(l.id, iv(p), ie);
        if (const int s = certainSign(c)) return s;
        const int s = -signOf(CGAL::determinant(ev(l.d), ev(p), ev(b) - ev(a)));
        if (s != 0) return s;
    }
    return 0;
}

// A crossing at t = num / den (num = (a - o).n, den = d.n, n the triangle's normal).
struct Crossing {
    IT t;
    std::optional<std::pair<ET, ET>> exact; // num, den
    double value = 0;
    int sign = 0;
    std::uint32_t triangle = 0;
};

} // namespace

ExactChord::ExactChord(std::vector<Vec3> vertices,
                       std::vector<std::array<std::uint32_t, 3>> triangles)
    : vertices_(std::move(vertices)), triangles_(std::move(triangles)) {
    std::vector<Box3> boxes;
    boxes.reserve(triangles_.size());
    double maxAbs = 0;
    for (const auto& t : triangles_) {
        Box3 b;
        for (const std::uint32_t v : t) {
            if (v >= vertices_.size()) throw std::invalid_argument("ExactChord: bad vertex index");
            const Vec3& p = vertices_[v];
            b.add(p);
            maxAbs = std::max({maxAbs, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
        }
        bounds_.add(b);
        boxes.push_back(b);
    }
    pad_ = 1e-9 * bounds_.diagonal() + 1e-13 * maxAbs;
    tree_ = BoxTree(std::move(boxes));
}

ExactChord ExactChord::ofMesh(const PolyMesh& mesh) {
    const FaceTriangulation tri = triangulateFaces(mesh);
    std::vector<Vec3> vertices = mesh.points;
    std::vector<std::array<Label, 3>> tris;
    for (Label f = mesh.nInternalFaces; f < mesh.nFaces(); ++f) {
        const FaceSplit split = tri.split[static_cast<std::size_t>(f)];
        Label centroid = -1;
        if (split == FaceSplit::Fan || split == FaceSplit::Unresolved) {
            // where the builder puts a fan's centroid vertex (before the float rounding)
            centroid = static_cast<Label>(vertices.size());
            vertices.push_back(faceFan(mesh.points, mesh.face(f)).centroid);
        }
        appendFaceTriangles(mesh, tri, f, centroid, tris);
    }
    std::vector<std::array<std::uint32_t, 3>> out(tris.size());
    for (std::size_t i = 0; i < tris.size(); ++i)
        for (int k = 0; k < 3; ++k)
            out[i][static_cast<std::size_t>(k)] =
                static_cast<std::uint32_t>(tris[i][static_cast<std::size_t>(k)]);
    return ExactChord(std::move(vertices), std::move(out));
}

ExactChord ExactChord::ofBrick(const format::Brick& brick) {
    const format::BrickWalker walker(brick);
    std::vector<Vec3> vertices(brick.nVertices);
    for (std::size_t v = 0; v < vertices.size(); ++v)
        vertices[v] = {brick.positions[3 * v], brick.positions[3 * v + 1],
                       brick.positions[3 * v + 2]};
    std::vector<std::array<std::uint32_t, 3>> tris, faceTris;
    for (const std::uint32_t f : brick.boundaryFaces) {
        walker.triangles(f, faceTris);
        tris.insert(tris.end(), faceTris.begin(), faceTris.end());
    }
    return ExactChord(std::move(vertices), std::move(tris));
}

ChordResult ExactChord::chord(const Vec3& o, const Vec3& d, double tMin, double tMax) const {
    ChordResult r;
    const double oAbs = std::max({std::abs(o.x), std::abs(o.y), std::abs(o.z)});
    std::vector<std::uint32_t> candidates;
    tree_.onLine(o, d, -std::numeric_limits<double>::infinity(),
                 std::numeric_limits<double>::infinity(), pad_ + 1e-13 * oAbs, candidates);
    std::sort(candidates.begin(), candidates.end()); // deterministic order

    std::vector<Crossing> xs;
    auto exactT = [&](Crossing& x) -> const std::pair<ET, ET>& {
        if (!x.exact) {
            const auto& tv = triangles_[x.triangle];
            const EK::Vector_3 a = ev(vertices_[tv[0]]);
            const EK::Vector_3 n =
                CGAL::cross_product(ev(vertices_[tv[1]]) - a, ev(vertices_[tv[2]]) - a);
            x.exact.emplace((a - ev(o)) * n, ev(d) * n);
        }
        return *x.exact;
    };
    {
        CGAL::Protect_FPU_rounding<true> upward; // for the interval filter
        const Line l{o, d, iv(o), iv(d)};
        for (const std::uint32_t ti : candidates) {
            const auto& tv = triangles_[ti];
            const Vec3* p[3] = {&vertices_[tv[0]], &vertices_[tv[1]], &vertices_[tv[2]]};
            int s[3];
            bool conflict = false;
            int pos = 0, neg = 0;
            for (int e = 0; e < 3 && !conflict; ++e) {
                s[e] = plueckerSign(l, *p[e], *p[(e + 1) % 3]);
                pos += s[e] > 0, neg += s[e] < 0;
                conflict = pos > 0 && neg > 0;
            }
            if (conflict) continue;
            if (pos == 0 && neg == 0) {
                // the line lies in the triangle's plane (or the triangle is degenerate)
                const EK::Vector_3 n =
                    CGAL::cross_product(ev(*p[1]) - ev(*p[0]), ev(*p[2]) - ev(*p[0]));
                if (n == CGAL::NULL_VECTOR) continue;
                int side[3];
                for (int k = 0; k < 3; ++k)
                    side[k] = signOf(CGAL::cross_product(ev(d), ev(*p[k]) - ev(o)) * n);
                const bool allPos = side[0] > 0 && side[1] > 0 && side[2] > 0;
                const bool allNeg = side[0] < 0 && side[1] < 0 && side[2] < 0;
                if (!allPos && !allNeg) r.ambiguous = true;
                continue;
            }
            for (int e = 0; e < 3; ++e)
                if (s[e] == 0) {
                    ++r.perturbed;
                    s[e] = perturbedSign(l, *p[e], *p[(e + 1) % 3]);
                }
            if (!(s[0] == s[1] && s[1] == s[2]) || s[0] == 0) continue;
            // crossed: t = (a - o).n / d.n, with d.n of the common sign (nonzero: the sum of
            // the unperturbed products, not all zero)
            Crossing x;
            x.sign = s[0];
            x.triangle = ti;
            const IK::Vector_3 in =
                CGAL::cross_product(iv(*p[1]) - iv(*p[0]), iv(*p[2]) - iv(*p[0]));
            const IT den = l.id * in;
            if (certainSign(den) != 0) {
                x.t = ((iv(*p[0]) - l.io) * in) / den;
            } else {
                const auto& [num, den2] = exactT(x);
                x.t = IT(CGAL::to_interval(num)) / IT(CGAL::to_interval(den2));
            }
            xs.push_back(std::move(x));
        }
    }
    r.crossings = static_cast<int>(xs.size());

    // order by parameter: by interval midpoint, then exactly within runs of overlapping
    // intervals (t_a < t_b iff num_a den_b < num_b den_a, for positive denominators)
    auto mid = [](const IT& t) { return 0.5 * t.inf() + 0.5 * t.sup(); };
    std::sort(xs.begin(), xs.end(),
              [&](const Crossing& a, const Crossing& b) { return mid(a.t) < mid(b.t); });
    for (std::size_t i = 0; i < xs.size();) {
        std::size_t j = i + 1;
        double reach = xs[i].t.sup();
        while (j < xs.size() && xs[j].t.inf() <= reach) {
            reach = std::max(reach, xs[j].t.sup());
            ++j;
        }
        if (j - i > 1) {
            for (std::size_t k = i; k < j; ++k) {
                exactT(xs[k]);
                auto& e = *xs[k].exact;
                if (signOf(e.second) < 0) e.first = -e.first, e.second = -e.second;
            }
            std::sort(xs.begin() + static_cast<std::ptrdiff_t>(i),
                      xs.begin() + static_cast<std::ptrdiff_t>(j),
                      [](const Crossing& a, const Crossing& b) {
                          return signOf(a.exact->first * b.exact->second -
                                        b.exact->first * a.exact->second) < 0;
                      });
        }
        i = j;
    }
    for (Crossing& x : xs)
        x.value =
            x.exact ? CGAL::to_double(x.exact->first) / CGAL::to_double(x.exact->second) : mid(x.t);

    int winding = 0;
    for (std::size_t i = 0; i < xs.size(); ++i) {
        winding += xs[i].sign;
        if (winding == 0) continue;
        if (i + 1 == xs.size()) break;
        const double a = std::max(xs[i].value, tMin), b = std::min(xs[i + 1].value, tMax);
        if (!(a < b)) continue;
        if (!r.inside.empty() && r.inside.back()[1] >= a)
            r.inside.back()[1] = std::max(r.inside.back()[1], b);
        else
            r.inside.push_back({a, b});
    }
    if (winding != 0) { // not a closed surface, or an inconsistent crossing
        r.length = std::numeric_limits<double>::quiet_NaN();
        return r;
    }
    double measure = 0;
    for (const auto& iv2 : r.inside)
        measure += iv2[1] - iv2[0];
    r.length = measure * norm(d);
    return r;
}

} // namespace tsfsl::test
