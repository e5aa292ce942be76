#include "tsfsl/viewer/VsBufferRaster.hpp"

#include "CellCullingTree.hpp"
#include "GlCheck.hpp"
#include "tsfsl/viewer/ShaderProgram.hpp"
#include "tsfsl/viewer/Shaders.hpp"
#include "tsfsl/viewer/StorageBuffer.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <epoxy/gl.h>
#include <optional>
#include <stdexcept>
#include <string>

namespace tsfsl::viewer {

namespace {

using V3 = std::array<double, 3>;
double dot3(const V3& a, const V3& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// The bindings of VsBufferCompare.comp (its layout qualifiers).
constexpr GLuint kBelowUnit = 0, kAboveUnit = 1, kCountsBinding = 0, kListsBinding = 1;

// The interval of the linear function g . (p - eye) over a box (lo, hi).
std::array<double, 2> boxInterval(const std::array<double, 6>& b, const V3& g, const V3& eye) {
    double c = 0, r = 0;
    for (int k = 0; k < 3; ++k) {
        c += g[k] * (0.5 * (b[k] + b[3 + k]) - eye[k]);
        r += std::abs(g[k]) * 0.5 * (b[3 + k] - b[k]);
    }
    return {c - r, c + r};
}

// A box's view-depth interval and, in perspective, its slope (y / z) interval; the slopes are
// unbounded where the box reaches nearer than zNear.
struct BoxView {
    double z0, z1, y0, y1;
};
BoxView boxView(const std::array<double, 6>& b, const GpuView& v, double zNear) {
    const auto z = boxInterval(b, v.direction, v.eye), y = boxInterval(b, v.up, v.eye);
    if (!v.perspective) return {z[0], z[1], y[0], y[1]};
    if (z[0] < zNear) return {z[0], z[1], -HUGE_VAL, HUGE_VAL};
    double s0 = HUGE_VAL, s1 = -HUGE_VAL;
    for (int corner = 0; corner < 8; ++corner) {
        const V3 p{b[corner & 1 ? 3 : 0], b[corner & 2 ? 4 : 1], b[corner & 4 ? 5 : 2]};
        const V3 d{p[0] - v.eye[0], p[1] - v.eye[1], p[2] - v.eye[2]};
        const double s = dot3(v.up, d) / dot3(v.direction, d);
        s0 = std::min(s0, s), s1 = std::max(s1, s);
    }
    return {z[0], z[1], s0, s1};
}

} // namespace

struct VsBufferRaster::Impl {
    VsBufferGeometry geometry;
    std::size_t triangles = 0, cells = 0, bytes = 0;
    std::optional<ShaderProgram> pass, compare;
    GLuint vao = 0, corners = 0, cellIds = 0, elements = 0;
    GLuint fbo[2]{}, texture[2]{}, depth = 0;
    int targetWidth = 0, targetHeight = 0;
    std::optional<CellCullingTree> tree; // built on first use, again for another depth
    int treeDepthAsked = 0;

    void makeTargets(int w, int h);
};

VsBufferRaster::VsBufferRaster(VsBufferGeometry g) : impl_(std::make_unique<Impl>()) {
    Impl& m = *impl_;
    m.triangles = g.corners.size() / 9;
    m.cells = g.cellTriangles.empty() ? 0 : g.cellTriangles.size() - 1;
    if (g.corners.size() != 9 * m.triangles || g.normals.size() != 3 * m.triangles ||
        g.cellBoxes.size() != 6 * m.cells || (m.cells && g.cellTriangles.back() != m.triangles))
        throw std::invalid_argument("VsBufferGeometry: inconsistent sizes");
    if (3 * m.triangles > std::size_t(INT32_MAX))
        throw std::invalid_argument("VsBufferGeometry: more than 2^31 corners");
    std::vector<std::uint32_t> ids(3 * m.triangles);
    for (std::size_t c = 0; c < m.cells; ++c)
        for (std::uint32_t t = g.cellTriangles[c]; t < g.cellTriangles[c + 1]; ++t)
            ids[3 * t] = ids[3 * t + 1] = ids[3 * t + 2] = std::uint32_t(c);

    const ShaderSource vs[] = {shaders::kVsBufferPassVert}, fs[] = {shaders::kVsBufferPassFrag};
    m.pass.emplace("VsBufferPass", std::initializer_list<ShaderStageSources>{
                                       {ShaderStage::Vertex, vs}, {ShaderStage::Fragment, fs}});
    const ShaderSource cs[] = {shaders::kVsBufferCompare};
    m.compare.emplace(ShaderProgram::compute("VsBufferCompare", cs));

    glGenVertexArrays(1, &m.vao);
    glBindVertexArray(m.vao);
    glGenBuffers(1, &m.corners);
    glBindBuffer(GL_ARRAY_BUFFER, m.corners);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(4 * g.corners.size()), g.corners.data(),
                 GL_STATIC_DRAW);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(0);
    glGenBuffers(1, &m.cellIds);
    glBindBuffer(GL_ARRAY_BUFFER, m.cellIds);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(4 * ids.size()), ids.data(), GL_STATIC_DRAW);
    glVertexAttribIPointer(1, 1, GL_UNSIGNED_INT, 0, nullptr);
    glEnableVertexAttribArray(1);
    glGenBuffers(1, &m.elements);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.elements);
    glBindVertexArray(0);
    glGenFramebuffers(2, m.fbo);
    checkGl("uploading the VSBUFFER's triangles");
    m.bytes = 4 * (g.corners.size() + ids.size());
    m.geometry = std::move(g);
}

VsBufferRaster::~VsBufferRaster() {
    Impl& m = *impl_;
    glDeleteFramebuffers(2, m.fbo);
    glDeleteTextures(2, m.texture);
    glDeleteRenderbuffers(1, &m.depth);
    glDeleteBuffers(1, &m.corners);
    glDeleteBuffers(1, &m.cellIds);
    glDeleteBuffers(1, &m.elements);
    glDeleteVertexArrays(1, &m.vao);
}

std::size_t VsBufferRaster::uploadedBytes() const {
    return impl_->bytes;
}

std::size_t VsBufferRaster::cellCount() const {
    return impl_->cells;
}

void VsBufferRaster::Impl::makeTargets(int w, int h) {
    if (w == targetWidth && h == targetHeight) return;
    glDeleteTextures(2, texture);
    glDeleteRenderbuffers(1, &depth);
    glGenTextures(2, texture);
    glGenRenderbuffers(1, &depth);
    glBindRenderbuffer(GL_RENDERBUFFER, depth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, w, h);
    for (int k = 0; k < 2; ++k) {
        glBindTexture(GL_TEXTURE_2D, texture[k]);
        glTexStorage2D(GL_TEXTURE_2D, 1, GL_R32UI, w, h);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glBindFramebuffer(GL_FRAMEBUFFER, fbo[k]);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texture[k], 0);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
        if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
            throw GlError("the VSBUFFER's " + std::to_string(w) + " x " + std::to_string(h) +
                          " integer render target is incomplete");
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    checkGl("making the VSBUFFER's render targets");
    targetWidth = w, targetHeight = h;
}

VsBufferLists VsBufferRaster::build(const GpuView& view, const VsBufferSettings& s) {
    Impl& m = *impl_;
    const auto start = std::chrono::steady_clock::now();
    const VsBufferGeometry& g = m.geometry;
    if (view.width < 1 || view.height < 1) throw std::invalid_argument("empty view");
    if (!m.tree || m.treeDepthAsked != s.treeDepth) {
        m.tree.emplace(std::span(g.cellBoxes), s.treeDepth);
        m.treeDepthAsked = s.treeDepth;
    }
    const CellCullingTree& tree = *m.tree;
    const int W = view.width, H = view.height;
    VsBufferLists out;
    out.width = W, out.height = H;
    out.offsets.assign(std::size_t(W) * H + 1, 0);
    VsBufferStats& st = out.stats;
    st.treeDepth = tree.depth, st.treeLeaves = int(tree.leafCount());

    // ---- the depth range, the rows, the largest cell's height (all from the cells' boxes) -----
    // A ray's chord through a cell longer than the rows' spacing always holds a row, and there
    // both passes see the cell: only chords shorter than the spacing can be missed.
    const std::array<double, 6>& root = tree.boxes[0];
    if (m.cells == 0 || root[0] > root[3]) {
        st.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        return out;
    }
    const auto rootZ = boxInterval(root, view.direction, view.eye);
    double zNear = rootZ[0], zFar = rootZ[1];
    if (view.perspective) zNear = std::max(zNear, 1e-6 * (zFar - zNear));
    // the depth coordinate of the rows: z, or -1/z in perspective (both increasing with depth)
    auto rowDepth = [&](double z) { return view.perspective ? -1 / z : z; };
    double thinnest = HUGE_VAL, tallest = 0;
    for (std::size_t c = 0; c < m.cells; ++c) {
        std::array<double, 6> b;
        std::copy_n(&g.cellBoxes[6 * c], 6, b.begin());
        const BoxView bv = boxView(b, view, zNear);
        if (bv.z1 <= zNear || bv.z0 >= zFar) continue;
        // the cell's size: its box's shortest side, as a depth from the box's nearest point
        const double size = std::min({b[3] - b[0], b[4] - b[1], b[5] - b[2]});
        const double z0 = std::max(bv.z0, zNear);
        thinnest = std::min(thinnest, rowDepth(z0 + size) - rowDepth(z0));
        if (std::isfinite(bv.y1 - bv.y0)) tallest = std::max(tallest, bv.y1 - bv.y0);
    }
    const double span = rowDepth(zFar) - rowDepth(zNear);
    int rows = s.rows;
    if (rows <= 0) {
        const double want = thinnest > 0 ? s.rowsPerCell * span / thinnest : s.maxRows;
        rows = int(std::clamp(std::ceil(want), 16.0, double(std::max(16, s.maxRows))));
    }
    GLint maxHeight = 0, maxWidth = 0;
    glGetIntegerv(GL_MAX_FRAMEBUFFER_HEIGHT, &maxHeight);
    glGetIntegerv(GL_MAX_FRAMEBUFFER_WIDTH, &maxWidth);
    if (W > maxWidth)
        throw GlError("the image is wider (" + std::to_string(W) +
                      ") than this GL's framebuffers (" + std::to_string(maxWidth) + ")");
    const int partRows = std::max(1, std::min({rows, s.maxBufferRows, int(maxHeight)}));
    const int parts = (rows + partRows - 1) / partRows;
    st.rows = rows, st.parts = parts;
    // (a margin over the boxes' heights: a plane through a cell's top or bottom vertex)
    const double height = std::max(tallest, 1e-30) * (1 + 1e-3);

    // ---- facing, once per frame: the triangles of each leaf, down-facing and up-facing --------
    std::vector<std::uint32_t> elements;
    elements.reserve(3 * m.triangles);
    const std::size_t leaves = tree.leafCount();
    std::vector<std::uint32_t> leafStart[2];
    for (int pass = 0; pass < 2; ++pass) {
        leafStart[pass].resize(leaves + 1);
        for (std::size_t l = 0; l < leaves; ++l) {
            leafStart[pass][l] = std::uint32_t(elements.size());
            for (std::uint32_t i = tree.leafBegin[l]; i < tree.leafBegin[l + 1]; ++i) {
                const std::uint32_t c = tree.order[i];
                for (std::uint32_t t = g.cellTriangles[c]; t < g.cellTriangles[c + 1]; ++t) {
                    const float* n = &g.normals[3 * t];
                    const double f = n[0] * view.up[0] + n[1] * view.up[1] + n[2] * view.up[2];
                    if (pass == 0 ? f < 0 : f > 0)
                        elements.insert(elements.end(), {3 * t, 3 * t + 1, 3 * t + 2});
                }
            }
        }
        leafStart[pass][leaves] = std::uint32_t(elements.size());
    }
    glBindVertexArray(m.vao);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.elements);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(4 * elements.size()), elements.data(),
                 GL_STREAM_DRAW);

    // ---- the view as float uniforms: rows of (right, up, direction), about the eye ------------
    const V3 eyeRel{view.eye[0] - g.origin[0], view.eye[1] - g.origin[1],
                    view.eye[2] - g.origin[2]};
    float toView[16]{}; // column-major
    const V3* axes[3] = {&view.right, &view.up, &view.direction};
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
            toView[4 * c + r] = float((*axes[r])[c]);
        toView[12 + r] = float(-dot3(*axes[r], eyeRel));
    }
    toView[15] = 1;
    const ShaderProgram& pass = *m.pass;
    const GLuint pid = pass.id();
    glProgramUniformMatrix4fv(pid, pass.uniform("uToView"), 1, GL_FALSE, toView);
    glProgramUniform1i(pid, pass.uniform("uPerspective"), view.perspective ? 1 : 0);
    glProgramUniform1f(pid, pass.uniform("uColumnScale"), float(2 / (W * view.pixelWidth)));
    glProgramUniform1f(pid, pass.uniform("uHeightScale"), float(2 / height));
    const ShaderProgram& cmp = *m.compare;
    glProgramUniform1i(cmp.id(), cmp.uniform("uWidth"), W);
    glProgramUniform1i(cmp.id(), cmp.uniform("uNeighbours"), s.neighbourCheck ? 1 : 0);

    m.makeTargets(W, partRows);
    glViewport(0, 0, W, partRows);
    glEnable(GL_SCISSOR_TEST);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    glEnable(GL_DEPTH_TEST);
    glActiveTexture(GL_TEXTURE0 + kBelowUnit);
    glBindTexture(GL_TEXTURE_2D, m.texture[0]);
    glActiveTexture(GL_TEXTURE0 + kAboveUnit);
    glBindTexture(GL_TEXTURE_2D, m.texture[1]);
    glActiveTexture(GL_TEXTURE0);
    checkGl("setting up the VSBUFFER passes");

    // The row map of a part: global rows [0, rows) over rowDepth [zNear, zFar]; clip y = a z + b
    // (orthographic) or, with w = z, y_ndc = a + b / z (perspective).
    auto rowMap = [&](int part) {
        const double R = double(rows) / partRows, shift = R - 2.0 * part * partRows / partRows - 1;
        if (!view.perspective) {
            const double a = 2 / (zFar - zNear), b = -1 - a * zNear;
            return std::array<float, 2>{float(a * R), float(b * R + shift)};
        }
        const double b = -2 / (1 / zNear - 1 / zFar), a = -1 - b / zNear;
        return std::array<float, 2>{float(a * R + shift), float(b * R)};
    };

    // The lists of one batch of scanlines: a count and `capacity` entries per column, the buffers
    // kept from batch to batch and made anew only when a list outgrew them.
    int capacity = 64;
    const int batch = std::max(1, std::min(s.batchScanlines, H));
    const std::vector<std::uint32_t> zeros(std::size_t(batch) * W, 0);
    StorageBuffer countBuffer(zeros.size());
    std::optional<StorageBuffer> listBuffer;
    countBuffer.bind(kCountsBinding);
    auto makeListBuffer = [&] {
        listBuffer.emplace(zeros.size() * capacity);
        listBuffer->bind(kListsBinding);
        glProgramUniform1i(cmp.id(), cmp.uniform("uCapacity"), capacity);
    };
    makeListBuffer();
    std::vector<GLsizei> counts[2];
    std::vector<const void*> firsts[2];
    for (int y0 = 0; y0 < H; y0 += batch) {
        const int n = std::min(batch, H - y0);
        std::uint64_t drawnCells = 0, drawnTriangles = 0;
        for (;;) { // (again with more room when a list overflowed)
            countBuffer.write(0, std::span(zeros).first(std::size_t(n) * W));
            drawnCells = drawnTriangles = 0;
            for (int py = y0; py < y0 + n; ++py) {
                // the sweep plane, and the leaves whose boxes it cuts
                const double yPixel = 0.5 * H - (py + 0.5);
                const double plane = yPixel * view.pixelHeight;
                V3 normal = view.up;
                if (view.perspective)
                    for (int k = 0; k < 3; ++k)
                        normal[k] -= plane * view.direction[k];
                const double offset = view.perspective ? 0 : plane;
                for (auto& v : counts)
                    v.clear();
                for (auto& v : firsts)
                    v.clear();
                double depth0 = HUGE_VAL, depth1 = -HUGE_VAL; // the drawn leaves' depths
                std::uint64_t scanCells = 0, scanTriangles = 0;
                tree.visit(
                    [&](const std::array<double, 6>& b) {
                        const auto i = boxInterval(b, normal, view.eye);
                        return i[0] <= offset && offset <= i[1];
                    },
                    [&](std::size_t l) {
                        scanCells += tree.leafBegin[l + 1] - tree.leafBegin[l];
                        const auto z =
                            boxInterval(tree.boxes[leaves - 1 + l], view.direction, view.eye);
                        depth0 = std::min(depth0, z[0]), depth1 = std::max(depth1, z[1]);
                        for (int p = 0; p < 2; ++p) {
                            const std::uint32_t b = leafStart[p][l], e = leafStart[p][l + 1];
                            if (b == e) continue;
                            scanTriangles += (e - b) / 3;
                            // (adjacent leaves: one range)
                            if (!counts[p].empty() &&
                                reinterpret_cast<std::uintptr_t>(firsts[p].back()) / 4 +
                                        std::uintptr_t(counts[p].back()) ==
                                    b) {
                                counts[p].back() += GLsizei(e - b);
                                continue;
                            }
                            counts[p].push_back(GLsizei(e - b));
                            firsts[p].push_back(
                                reinterpret_cast<const void*>(std::uintptr_t(4) * b));
                        }
                    });
                if (counts[0].empty() && counts[1].empty()) continue;
                // only the rows the drawn leaves reach are cleared, drawn and compared
                const auto rowOf = [&](double z) {
                    const double f =
                        (rowDepth(std::clamp(z, zNear, zFar)) - rowDepth(zNear)) / span;
                    return int(std::clamp(std::floor(f * rows), 0.0, double(rows)));
                };
                const int row0 = std::max(0, rowOf(depth0) - 1);
                const int row1 = std::min(rows, rowOf(depth1) + 2);
                glProgramUniform1f(pid, pass.uniform("uPlane"), float(plane));
                glProgramUniform1i(cmp.id(), cmp.uniform("uSlot"), py - y0);
                for (int part = row0 / partRows; part * partRows < row1; ++part) {
                    const int begin = std::max(row0 - part * partRows, 0);
                    const int end = std::min(row1 - part * partRows, partRows);
                    glScissor(0, begin, W, end - begin);
                    drawnCells += scanCells, drawnTriangles += scanTriangles;
                    const auto map = rowMap(part);
                    glProgramUniform2f(pid, pass.uniform("uRowMap"), map[0], map[1]);
                    for (int p = 0; p < 2; ++p) {
                        glBindFramebuffer(GL_FRAMEBUFFER, m.fbo[p]);
                        const GLuint zero[4]{};
                        glClearBufferuiv(GL_COLOR, 0, zero);
                        const GLfloat clearDepth = p == 0 ? 1.0f : 0.0f;
                        glClearBufferfv(GL_DEPTH, 0, &clearDepth);
                        if (counts[p].empty()) continue;
                        glDepthFunc(p == 0 ? GL_LESS : GL_GREATER);
                        glProgramUniform1i(pid, pass.uniform("uPass"), p);
                        pass.use();
                        glMultiDrawElements(GL_TRIANGLES, counts[p].data(), GL_UNSIGNED_INT,
                                            firsts[p].data(), GLsizei(counts[p].size()));
                    }
                    glProgramUniform2i(cmp.id(), cmp.uniform("uRows"), begin, end);
                    // (VsBufferCompare.comp: 8 x 8 invocations of 32 rows each)
                    cmp.dispatch(std::uint32_t((W + 7) / 8),
                                 std::uint32_t((end - begin + 8 * 32 - 1) / (8 * 32)));
                }
            }
            const std::vector<std::uint32_t> listCounts = countBuffer.read(0, std::size_t(n) * W);
            const std::uint32_t longest = *std::max_element(listCounts.begin(), listCounts.end());
            st.longestList = std::max(st.longestList, longest);
            if (longest > std::uint32_t(capacity)) {
                capacity = int(std::bit_ceil(longest));
                ++st.rereads;
                makeListBuffer();
                continue;
            }
            const std::vector<std::uint32_t> lists =
                listBuffer->read(0, std::size_t(n) * W * capacity);
            for (int r = 0; r < n; ++r)
                for (int x = 0; x < W; ++x) {
                    const std::size_t slot = std::size_t(r) * W + x;
                    const std::uint32_t* first = &lists[slot * capacity];
                    out.cells.insert(out.cells.end(), first, first + listCounts[slot]);
                    out.offsets[std::size_t(y0 + r) * W + x + 1] = out.cells.size();
                }
            break;
        }
        st.drawnCells += drawnCells;
        st.drawnTriangles += drawnTriangles;
    }
    st.listEntries = out.cells.size();
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_SCISSOR_TEST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glBindVertexArray(0);
    checkGl("drawing the VSBUFFER");
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

} // namespace tsfsl::viewer
