#include "tsfsl/parallel/SortLastCompositing.hpp"

#include "MpiExchange.hpp"
#include "tsfsl/formats/KdOrder.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace tsfsl::parallel {
namespace {

using namespace detail;

double costOf(std::span<const format::KdNode> nodes, std::uint32_t n, std::span<const double> cost,
              std::vector<double>& memo) {
    if (memo[n] >= 0) return memo[n];
    const format::KdNode& k = nodes[n];
    return memo[n] = k.axis == format::KdNode::kLeaf
                         ? cost[k.low]
                         : costOf(nodes, k.low, cost, memo) + costOf(nodes, k.high, cost, memo);
}

void assign(std::span<const format::KdNode> nodes, std::uint32_t n, int first, int k,
            std::span<const double> cost, std::vector<double>& memo, std::vector<int>& out) {
    const format::KdNode& node = nodes[n];
    if (node.axis == format::KdNode::kLeaf) {
        out[node.low] = first;
        return;
    }
    if (k <= 1) {
        assign(nodes, node.low, first, 1, cost, memo, out);
        assign(nodes, node.high, first, 1, cost, memo, out);
        return;
    }
    const double low = costOf(nodes, node.low, cost, memo);
    const double high = costOf(nodes, node.high, cost, memo);
    const double share = low + high > 0 ? low / (low + high) : 0.5;
    const int kLow = std::clamp(static_cast<int>(std::lround(share * k)), 1, k - 1);
    assign(nodes, node.low, first, kLow, cost, memo, out);
    assign(nodes, node.high, first + kLow, k - kLow, cost, memo, out);
}

// Rows [from, to) of `image` as bytes.
Bytes rows(const render::FloatImage& image, int from, int to) {
    Bytes b;
    const std::size_t row = static_cast<std::size_t>(image.width) * image.channels;
    putSpan<float>(b, std::span<const float>(image.pixels.data() + row * from,
                                             row * static_cast<std::size_t>(to - from)));
    return b;
}

int rowOf(int slice, int height, int n) {
    return static_cast<int>(static_cast<std::int64_t>(height) * slice / n);
}

} // namespace

std::vector<int> shareBricks(std::span<const format::KdNode> nodes, std::span<const double> cost,
                             int nRanks) {
    if (nRanks < 1) throw std::invalid_argument("at least one rank");
    std::vector<int> out(cost.size(), 0);
    if (nodes.empty()) return out;
    std::vector<double> memo(nodes.size(), -1);
    assign(nodes, 0, 0, nRanks, cost, memo, out);
    return out;
}

std::vector<int> ranksFrontToBack(std::span<const format::KdNode> nodes,
                                  std::span<const int> rankOfBrick, const render::Camera& camera,
                                  int nRanks) {
    const std::vector<std::uint32_t> bricks =
        camera.projection == render::Projection::Perspective
            ? format::bricksFrontToBackFromEye(nodes, {camera.eye.x, camera.eye.y, camera.eye.z})
            : format::bricksFrontToBack(
                  nodes, {camera.direction.x, camera.direction.y, camera.direction.z});
    std::vector<int> order;
    std::vector<char> seen(static_cast<std::size_t>(nRanks), 0);
    for (const std::uint32_t b : bricks) {
        const int r = rankOfBrick[b];
        if (!seen[static_cast<std::size_t>(r)])
            seen[static_cast<std::size_t>(r)] = 1, order.push_back(r);
    }
    for (int r = 0; r < nRanks; ++r)
        if (!seen[static_cast<std::size_t>(r)]) order.push_back(r);
    return order;
}

render::FloatImage compositeSortLast(const render::FloatImage& partial, std::span<const int> order,
                                     render::RenderMode mode, const render::Rgb& background) {
    const int n = worldSize(), me = worldRank();
    const bool color = mode == render::RenderMode::Color;
    if (color && partial.channels != 4)
        throw std::invalid_argument(
            "a colour partial image has 4 channels (RenderOptions::partial)");
    // direct send: my rows of every slice to its rank
    std::vector<Bytes> out(static_cast<std::size_t>(n));
    for (int s = 0; s < n; ++s)
        out[static_cast<std::size_t>(s)] =
            rows(partial, rowOf(s, partial.height, n), rowOf(s + 1, partial.height, n));
    const std::vector<Bytes> in = exchange(std::move(out));
    std::vector<std::vector<float>> parts(static_cast<std::size_t>(n));
    for (int r = 0; r < n; ++r) {
        ByteReader rd(in[static_cast<std::size_t>(r)]);
        parts[static_cast<std::size_t>(r)] = rd.getVector<float>();
    }
    // my slice, composited
    const int y0 = rowOf(me, partial.height, n), y1 = rowOf(me + 1, partial.height, n);
    const std::size_t pixels = static_cast<std::size_t>(partial.width) * (y1 - y0);
    const int channels = color ? 3 : 1;
    std::vector<float> mine(pixels * static_cast<std::size_t>(channels), 0.0f);
    for (std::size_t p = 0; p < pixels; ++p) {
        if (color) {
            double r = 0, g = 0, b = 0, a = 0;
            for (const int k : order) {
                const float* q = parts[static_cast<std::size_t>(k)].data() + 4 * p;
                const double t = 1 - a;
                r += t * q[0], g += t * q[1], b += t * q[2], a += t * q[3];
            }
            mine[3 * p] = float(r + (1 - a) * background.r);
            mine[3 * p + 1] = float(g + (1 - a) * background.g);
            mine[3 * p + 2] = float(b + (1 - a) * background.b);
        } else {
            double sum = 0;
            for (const int k : order)
                sum += parts[static_cast<std::size_t>(k)][p];
            mine[p] = float(sum);
        }
    }
    Bytes slice;
    putSpan<float>(slice, mine);
    const std::vector<Bytes> all = gatherToRoot(slice);
    render::FloatImage image;
    if (me != 0) return image;
    image.width = partial.width, image.height = partial.height, image.channels = channels;
    for (const Bytes& b : all) {
        ByteReader rd(b);
        const std::vector<float> v = rd.getVector<float>();
        image.pixels.insert(image.pixels.end(), v.begin(), v.end());
    }
    return image;
}

render::RenderResult renderSortLast(const render::Scene& scene, const render::Camera& camera,
                                    render::RenderOptions options, std::span<const int> rankOfBrick,
                                    render::FrameStorage& storage) {
    const auto t0 = std::chrono::steady_clock::now();
    const int n = worldSize(), me = worldRank();
    std::vector<std::uint8_t> mine(rankOfBrick.size());
    for (std::size_t b = 0; b < mine.size(); ++b)
        mine[b] = rankOfBrick[b] == me;
    options.bricks = mine;
    options.partial = options.mode == render::RenderMode::Color;
    render::RenderResult r = render::renderFrame(scene, camera, options, storage);
    const std::vector<int> order = ranksFrontToBack(scene.file().nodes, rankOfBrick, camera, n);
    r.image = compositeSortLast(r.image, order, options.mode, options.background);
    render::RenderStats& s = r.stats;
    s.raysLost = static_cast<std::uint64_t>(sumOf(static_cast<std::int64_t>(s.raysLost)));
    s.steps = static_cast<std::uint64_t>(sumOf(static_cast<std::int64_t>(s.steps)));
    s.segments = static_cast<std::uint64_t>(sumOf(static_cast<std::int64_t>(s.segments)));
    s.meanValueSamples =
        static_cast<std::uint64_t>(sumOf(static_cast<std::int64_t>(s.meanValueSamples)));
    s.raysEntered = static_cast<std::uint64_t>(maxOf(static_cast<std::int64_t>(s.raysEntered)));
    s.seconds = maxOf(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return r;
}

} // namespace tsfsl::parallel
