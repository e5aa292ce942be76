// The GPU ray caster's host side: the upload, and each frame's passes (docs/viewer.md, "The
// frame, brick by brick"). Per band of rows, per brick in kD order: kPassBeginBrick gives each ray
// its box interval; then, while rays seek an entry, the three raster passes choose each ray's
// nearest entry crossing (EntryRaster.*), kPassEnter starts the walks, and kPassWalk runs until
// no ray walks any more (each pass a bounded part of each walk). The counters read back after
// each pass say what is left to do.
#include "tsfsl/viewer/GpuRayCaster.hpp"

#include "GlCheck.hpp"
#include "tsfsl/formats/BrickScale.hpp"
#include "tsfsl/formats/KdOrder.hpp"
#include "tsfsl/formats/MeshBounds.hpp"
#include "tsfsl/formats/TsfslTraversal.hpp"
#include "tsfsl/viewer/RayCastLayout.hpp"
#include "tsfsl/viewer/Shaders.hpp"
#include "tsfsl/viewer/StorageBuffer.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <epoxy/gl.h>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

namespace tsfsl::viewer {

namespace rc = raycast;

namespace {

// The words of any trivially copyable values, for the word buffers.
template <class T> void appendWords(std::vector<std::uint32_t>& out, std::span<const T> values) {
    const std::size_t at = out.size();
    out.resize(at + (values.size_bytes() + 3) / 4);
    if (!values.empty()) std::memcpy(out.data() + at, values.data(), values.size_bytes());
}
void padTo(std::vector<std::uint32_t>& out, std::size_t alignWords) {
    out.resize((out.size() + alignWords - 1) / alignWords * alignWords);
}

struct Range {
    std::size_t first = 0, count = 0; // words
};

struct BrickUpload {
    Range words, positions, boundary;
    std::vector<Range> fields; // per field
    std::uint32_t nCells = 0, faceCount = 0;
    bool bits16 = true;
    double scale = 1;
};

std::vector<ShaderSource> castParts(const ShaderSource& own) {
    using namespace shaders;
    return {kFaceRecordConstants, kRayFaceConstants, kRayCastLayout, kFaceRecord,
            kRayFaceIntersection, kBrickWalk,        kRayCastState,  own};
}

// A pixel rectangle [x0, x1) x [y0, y1).
struct Rect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    [[nodiscard]] bool empty() const { return x1 <= x0 || y1 <= y0; }
};

double dot3(const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// The pixels whose rays may meet the box [lo, hi]: its corners projected as EntryRaster.vert
// projects vertices, padded by two pixels.
Rect boxRect(const GpuView& v, const std::array<double, 3>& lo, const std::array<double, 3>& hi) {
    double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
    for (int c = 0; c < 8; ++c) {
        const std::array<double, 3> p{c & 1 ? hi[0] : lo[0], c & 2 ? hi[1] : lo[1],
                                      c & 4 ? hi[2] : lo[2]};
        const std::array<double, 3> rel{p[0] - v.eye[0], p[1] - v.eye[1], p[2] - v.eye[2]};
        double x = dot3(rel, v.right), y = dot3(rel, v.up);
        if (v.perspective) {
            const double depth = dot3(rel, v.direction);
            if (!(depth > 0)) return {0, 0, v.width, v.height};
            x /= depth, y /= depth;
        }
        const double px = 0.5 * v.width + x / v.pixelWidth, py = 0.5 * v.height - y / v.pixelHeight;
        x0 = std::min(x0, px), x1 = std::max(x1, px), y0 = std::min(y0, py), y1 = std::max(y1, py);
    }
    auto clampTo = [](double a, int n) { return int(std::clamp(a, 0.0, double(n))); };
    return {clampTo(std::floor(x0) - 2, v.width), clampTo(std::floor(y0) - 2, v.height),
            clampTo(std::ceil(x1) + 2, v.width), clampTo(std::ceil(y1) + 2, v.height)};
}

} // namespace

struct GpuRayCaster::Impl {
    const format::TsfslFile* file = nullptr;
    std::vector<BrickUpload> bricks;
    std::optional<StorageBuffer> words, positions, boundary, fields;
    std::array<double, 3> boxTop{};
    std::size_t bytes = 0;
    std::optional<ShaderProgram> cast, raster;
    GLuint vao = 0, fbo = 0;
    std::size_t stateWords = 0; // one RayState, in words (std430 stride)
    // The per-frame buffers, kept while the frame size stays (every pass that reads them writes
    // them first in the frame: a window's frames reuse them instead of uploading new ones).
    struct FrameBuffers {
        std::size_t bandPixels = 0, nPixels = 0;
        int channels = 0;
        std::optional<StorageBuffer> states, select, rays, counters, pixels, pixelStats;
    } frameBuffers;
    FrameBuffers& buffersFor(std::size_t bandPixels, std::size_t nPixels, int channels);

    void setBrick(const ShaderProgram& program, std::size_t i) const;
    void runCast(std::uint32_t pass, const Rect& r) const;
};

GpuRayCaster::GpuRayCaster(const format::TsfslFile& file) : impl_(std::make_unique<Impl>()) {
    Impl& m = *impl_;
    m.file = &file;
    const std::size_t align = StorageBuffer::offsetAlignmentWords();
    std::vector<std::uint32_t> words, positions, boundary, fields;
    m.boxTop = format::treeBoxTop(file);
    const std::size_t maxBinding = StorageBuffer::maxBindingWords();
    for (const format::Brick& b : file.bricks) {
        BrickUpload u;
        padTo(words, align), padTo(positions, align), padTo(boundary, align);
        u.words = {words.size(), b.words.size()};
        appendWords(words, std::span<const std::uint32_t>(b.words));
        // the float32 positions widened to double, as render's PreparedBrick holds them
        const std::vector<double> wide(b.positions.begin(), b.positions.end());
        u.positions = {positions.size(), 2 * wide.size()};
        appendWords(positions, std::span<const double>(wide));
        u.boundary = {boundary.size(), b.boundaryFaces.size()};
        appendWords(boundary, std::span<const std::uint32_t>(b.boundaryFaces));
        for (const std::vector<float>& f : b.fields) {
            padTo(fields, align);
            u.fields.push_back({fields.size(), f.size()});
            appendWords(fields, std::span<const float>(f));
        }
        u.nCells = b.nCells;
        u.faceCount = static_cast<std::uint32_t>(format::BrickWalker(b).faceCount());
        u.bits16 = b.indexBits == 16;
        u.scale = format::brickLengthScale(b);
        // (each brick's arrays are bound as ranges: each must fit one binding)
        for (const Range& r : {u.words, u.positions, u.boundary})
            if (r.count > maxBinding)
                throw GlError("brick " + std::to_string(m.bricks.size()) + " needs " +
                              std::to_string(r.count * 4 >> 20) +
                              " MiB in one shader storage binding, and this GL allows " +
                              std::to_string(maxBinding * 4 >> 20) +
                              " MiB (GL_MAX_SHADER_STORAGE_BLOCK_SIZE): build smaller bricks "
                              "(tsfsl-convert --max-brick-cells)");
        m.bricks.push_back(std::move(u));
    }
    m.words.emplace(words);
    m.positions.emplace(positions);
    m.boundary.emplace(boundary);
    m.fields.emplace(fields);
    m.bytes = 4 * (words.size() + positions.size() + boundary.size() + fields.size());

    m.cast.emplace(ShaderProgram::compute("RayCast", castParts(shaders::kRayCast)));
    const std::vector<ShaderSource> vs = castParts(shaders::kEntryRasterVert);
    const std::vector<ShaderSource> fs = castParts(shaders::kEntryRasterFrag);
    m.raster.emplace("EntryRaster", std::initializer_list<ShaderStageSources>{
                                        {ShaderStage::Vertex, vs}, {ShaderStage::Fragment, fs}});
    // The RayState stride, as the compiler lays out the std430 array.
    const GLuint var = glGetProgramResourceIndex(m.cast->id(), GL_BUFFER_VARIABLE, "states[0].tb0");
    const GLenum prop = GL_TOP_LEVEL_ARRAY_STRIDE;
    GLint stride = 0;
    if (var != GL_INVALID_INDEX)
        glGetProgramResourceiv(m.cast->id(), GL_BUFFER_VARIABLE, var, 1, &prop, 1, nullptr,
                               &stride);
    if (stride <= 0) throw GlError("the ray caster's RayState has no array stride");
    m.stateWords = std::size_t(stride) / 4;
    glGenVertexArrays(1, &m.vao);
    glGenFramebuffers(1, &m.fbo);
    checkGl("creating the ray caster's GL objects");
}

GpuRayCaster::~GpuRayCaster() {
    if (impl_->vao) glDeleteVertexArrays(1, &impl_->vao);
    if (impl_->fbo) glDeleteFramebuffers(1, &impl_->fbo);
}

std::size_t GpuRayCaster::uploadedBytes() const {
    return impl_->bytes;
}

void GpuRayCaster::Impl::setBrick(const ShaderProgram& p, std::size_t i) const {
    const BrickUpload& u = bricks[i];
    const format::Brick& b = file->bricks[i];
    const GLuint id = p.id();
    glProgramUniform1ui(id, p.uniform("uWordCount"), GLuint(u.words.count));
    glProgramUniform1ui(id, p.uniform("uCellCount"), u.nCells);
    glProgramUniform1ui(id, p.uniform("uFaceCount"), u.faceCount);
    glProgramUniform1i(id, p.uniform("uBits16"), u.bits16 ? 1 : 0);
    glProgramUniform3d(id, p.uniform("uBrickOrigin"), b.origin[0], b.origin[1], b.origin[2]);
    glProgramUniform3d(id, p.uniform("uBrickLo"), b.lo[0], b.lo[1], b.lo[2]);
    glProgramUniform3d(id, p.uniform("uBrickHi"), b.hi[0], b.hi[1], b.hi[2]);
    glProgramUniform3d(id, p.uniform("uBoxTop"), boxTop[0], boxTop[1], boxTop[2]);
    glProgramUniform1d(id, p.uniform("uBrickScale"), u.scale);
    glProgramUniform1d(id, p.uniform("uSphereSlack"), format::kSphereSlackPerScale * u.scale);
}

GpuRayCaster::Impl::FrameBuffers&
GpuRayCaster::Impl::buffersFor(std::size_t bandPixels, std::size_t nPixels, int channels) {
    FrameBuffers& b = frameBuffers;
    if (b.bandPixels != bandPixels || b.nPixels != nPixels || b.channels != channels) {
        b = FrameBuffers{};
        b.bandPixels = bandPixels, b.nPixels = nPixels, b.channels = channels;
        b.states.emplace(bandPixels * stateWords);
        b.select.emplace(3 * bandPixels);
        b.rays.emplace(12 * bandPixels);
        b.counters.emplace(std::size_t(rc::kCounterCount));
        b.pixels.emplace(nPixels * std::size_t(channels));
        b.pixelStats.emplace(nPixels * rc::kPixelStatCount);
    }
    return b;
}

void GpuRayCaster::Impl::runCast(std::uint32_t pass, const Rect& r) const {
    const GLuint id = cast->id();
    glProgramUniform1ui(id, cast->uniform("uPass"), pass);
    glProgramUniform2ui(id, cast->uniform("uRectOrigin"), GLuint(r.x0), GLuint(r.y0));
    glProgramUniform2ui(id, cast->uniform("uRectSize"), GLuint(r.x1 - r.x0), GLuint(r.y1 - r.y0));
    cast->dispatch(std::uint32_t(r.x1 - r.x0 + 7) / 8, std::uint32_t(r.y1 - r.y0 + 7) / 8);
}

GpuFrame GpuRayCaster::render(const GpuView& view, std::span<const double> rays,
                              const GpuFrameOptions& o) {
    Impl& m = *impl_;
    const auto start = std::chrono::steady_clock::now();
    const int W = view.width, H = view.height;
    if (W < 1 || H < 1) throw std::invalid_argument("the image must be at least 1 x 1");
    if (rays.size() != 6 * std::size_t(W) * std::size_t(H))
        throw std::invalid_argument("GpuRayCaster::render: 6 doubles per pixel expected");
    const format::TsfslFile& file = *m.file;
    if (o.mode == GpuMode::Color) {
        if (o.field >= file.fields.size())
            throw std::invalid_argument(file.fields.empty()
                                            ? "the file has no fields to render in color mode"
                                            : "field index out of range");
        const bool cellField = file.fields[o.field].centring == format::Centring::Cell;
        if ((o.sampling == GpuSampling::Cell) != cellField)
            throw std::invalid_argument(
                std::string(o.sampling == GpuSampling::Cell ? "cell" : "linear") +
                " sampling needs a " + (cellField ? "point" : "cell") + "-centred field; '" +
                file.fields[o.field].name + "' is " + (cellField ? "cell" : "point") + "-centred");
        if (o.transferTable.size() < 2)
            throw std::invalid_argument("color mode needs a transfer function table");
    }

    GpuFrame frame;
    frame.width = W, frame.height = H;
    frame.channels = o.mode == GpuMode::Color ? 3 : 1;
    const std::size_t nPixels = std::size_t(W) * std::size_t(H);

    // Bands of rows whose states fit one binding (and 512 MiB).
    const std::size_t limit = std::min<std::size_t>(StorageBuffer::maxBindingWords(), 128u << 20);
    const int bandRows =
        int(std::clamp<std::size_t>(limit / (m.stateWords * std::size_t(W)), 1, std::size_t(H)));
    const std::size_t bandPixels = std::size_t(bandRows) * std::size_t(W);
    Impl::FrameBuffers& fb = m.buffersFor(bandPixels, nPixels, frame.channels);
    const StorageBuffer &states = *fb.states, &select = *fb.select, &rayBuffer = *fb.rays,
                        &counters = *fb.counters, &pixels = *fb.pixels,
                        &pixelStats = *fb.pixelStats;
    std::vector<std::uint32_t> table;
    for (const auto& e : o.transferTable)
        appendWords(table, std::span<const float>(e));
    const StorageBuffer transfer(table.empty() ? std::vector<std::uint32_t>(8) : table);
    states.bind(rc::kStatesBinding);
    select.bind(rc::kSelectBinding);
    rayBuffer.bind(rc::kRaysBinding);
    counters.bind(rc::kCountersBinding);
    pixels.bind(rc::kPixelsBinding);
    pixelStats.bind(rc::kPixelStatsBinding);
    transfer.bind(rc::kTransferBinding);

    // The frame's uniforms.
    for (const ShaderProgram* p : {&*m.cast, &*m.raster}) {
        const GLuint id = p->id();
        glProgramUniform1ui(id, p->uniform("uWidth"), GLuint(W));
        glProgramUniform1ui(id, p->uniform("uHeight"), GLuint(H));
    }
    {
        const ShaderProgram& c = *m.cast;
        const GLuint id = c.id();
        glProgramUniform1ui(id, c.uniform("uMode"),
                            o.mode == GpuMode::Color       ? rc::kModeColor
                            : o.mode == GpuMode::Thickness ? rc::kModeThickness
                                                           : rc::kModeCells);
        glProgramUniform1ui(id, c.uniform("uSampling"),
                            o.sampling == GpuSampling::Cell ? rc::kSamplingCell
                                                            : rc::kSamplingLinear);
        glProgramUniform1d(id, c.uniform("uTransferLo"), o.transferLo);
        glProgramUniform1d(id, c.uniform("uTransferScale"), o.transferScale);
        glProgramUniform1d(id, c.uniform("uTransferDensity"), o.transferDensity);
        glProgramUniform3f(id, c.uniform("uBackground"), o.background[0], o.background[1],
                           o.background[2]);
        glProgramUniform1d(id, c.uniform("uTerminationOpacity"), o.terminationOpacity);
        const ShaderProgram& r = *m.raster;
        glProgramUniform1i(r.id(), r.uniform("uPerspective"), view.perspective ? 1 : 0);
        glProgramUniform3d(r.id(), r.uniform("uEye"), view.eye[0], view.eye[1], view.eye[2]);
        glProgramUniform3d(r.id(), r.uniform("uRight"), view.right[0], view.right[1],
                           view.right[2]);
        glProgramUniform3d(r.id(), r.uniform("uUp"), view.up[0], view.up[1], view.up[2]);
        glProgramUniform3d(r.id(), r.uniform("uDirection"), view.direction[0], view.direction[1],
                           view.direction[2]);
        glProgramUniform1d(r.id(), r.uniform("uPixelWidth"), view.pixelWidth);
        glProgramUniform1d(r.id(), r.uniform("uPixelHeight"), view.pixelHeight);
    }
    glBindVertexArray(m.vao);
    glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
    glFramebufferParameteri(GL_FRAMEBUFFER, GL_FRAMEBUFFER_DEFAULT_WIDTH, W);
    glFramebufferParameteri(GL_FRAMEBUFFER, GL_FRAMEBUFFER_DEFAULT_HEIGHT, H);
    glViewport(0, 0, W, H);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glEnable(GL_SCISSOR_TEST);
    checkGl("setting up the frame");

    const std::vector<std::uint32_t> order =
        view.perspective ? format::bricksFrontToBackFromEye(file.nodes, view.eye)
                         : format::bricksFrontToBack(file.nodes, view.direction);
    std::vector<Rect> rects(file.bricks.size());
    for (std::uint32_t i : order)
        rects[i] = boxRect(view, file.bricks[i].lo, file.bricks[i].hi);

    const std::array<std::uint32_t, 2> zeros{0, 0};
    for (int y0 = 0; y0 < H; y0 += bandRows) {
        const int rows = std::min(bandRows, H - y0);
        ++frame.stats.bands;
        std::vector<std::uint32_t> bandRays;
        appendWords(bandRays, rays.subspan(6 * std::size_t(y0) * std::size_t(W),
                                           6 * std::size_t(rows) * std::size_t(W)));
        rayBuffer.write(0, bandRays);
        for (const ShaderProgram* p : {&*m.cast, &*m.raster}) {
            glProgramUniform1ui(p->id(), p->uniform("uBandY0"), GLuint(y0));
            glProgramUniform1ui(p->id(), p->uniform("uBandRows"), GLuint(rows));
        }
        const Rect band{0, y0, W, y0 + rows};
        m.runCast(rc::kPassBeginBand, band);
        for (const std::uint32_t i : order) {
            const BrickUpload& u = m.bricks[i];
            Rect r = rects[i];
            r.y0 = std::max(r.y0, band.y0), r.y1 = std::min(r.y1, band.y1);
            if (r.empty() || u.boundary.count == 0) continue;
            m.setBrick(*m.cast, i);
            m.setBrick(*m.raster, i);
            m.words->bindRange(kWordsBinding, u.words.first, u.words.count);
            m.positions->bindRange(kPositionsBinding, u.positions.first, u.positions.count);
            m.boundary->bindRange(rc::kBoundaryBinding, u.boundary.first, u.boundary.count);
            if (o.mode == GpuMode::Color)
                m.fields->bindRange(rc::kFieldBinding, u.fields[o.field].first,
                                    u.fields[o.field].count);
            counters.write(0, zeros);
            m.runCast(rc::kPassBeginBrick, r);
            std::uint32_t seeking = counters.read()[rc::kCounterSeeking];
            glScissor(r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0);
            while (seeking > 0) {
                ++frame.stats.rasterRounds;
                const auto setupStart = std::chrono::steady_clock::now();
                m.raster->use();
                for (const std::uint32_t pass :
                     {rc::kRasterHighWord, rc::kRasterLowWord, rc::kRasterFace}) {
                    glProgramUniform1ui(m.raster->id(), m.raster->uniform("uRasterPass"), pass);
                    glDrawArrays(GL_TRIANGLES, 0, GLsizei(6 * u.boundary.count));
                    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
                }
                checkGl("the ray setup's raster passes");
                counters.write(0, zeros);
                m.runCast(rc::kPassEnter, r);
                std::vector<std::uint32_t> c = counters.read();
                const auto walkStart = std::chrono::steady_clock::now();
                frame.stats.setupSeconds +=
                    std::chrono::duration<double>(walkStart - setupStart).count();
                while (c[rc::kCounterWalking] > 0) {
                    ++frame.stats.walkPasses;
                    counters.write(rc::kCounterWalking, std::span(zeros).first(1));
                    m.runCast(rc::kPassWalk, r);
                    c = counters.read();
                }
                frame.stats.walkSeconds +=
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - walkStart)
                        .count();
                seeking = c[rc::kCounterSeeking];
            }
        }
        m.runCast(rc::kPassEndBand, band);
    }
    glDisable(GL_SCISSOR_TEST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);

    const std::vector<std::uint32_t> values = pixels.read();
    frame.pixels.resize(values.size());
    std::memcpy(frame.pixels.data(), values.data(), values.size() * 4);
    const std::vector<std::uint32_t> stats = pixelStats.read();
    GpuFrameStats& s = frame.stats;
    s.raysCast = nPixels;
    for (std::size_t p = 0; p < nPixels; ++p) {
        const std::uint32_t* q = &stats[p * rc::kPixelStatCount];
        s.raysEntered += q[rc::kStatEntered];
        s.raysLost += q[rc::kStatLost];
        s.steps += q[rc::kStatSteps];
        s.segments += q[rc::kStatSegments];
    }
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return frame;
}

} // namespace tsfsl::viewer
