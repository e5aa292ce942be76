#include "tsfsl/math/ColorMaps.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>

namespace tsfsl {

namespace {

// matplotlib's viridis and inferno (CC0, Smith & van der Walt): every fifth row of the published
// 256-entry tables, evenly spaced over [0, 1]. Linear interpolation between them stays within
// 0.72/255 of the full table (16 or 18 rows would be 5-7/255 off).
// viridis: rows 0, 5, ..., 255 of matplotlib's _viridis_data
constexpr std::array<Rgb, 52> kViridis{{
    {0.267004f, 0.004874f, 0.329415f}, {0.273809f, 0.031497f, 0.358853f},
    {0.278791f, 0.062145f, 0.386592f}, {0.281924f, 0.089666f, 0.412415f},
    {0.283197f, 0.115680f, 0.436115f}, {0.282623f, 0.140926f, 0.457517f},
    {0.280255f, 0.165693f, 0.476498f}, {0.276194f, 0.190074f, 0.493001f},
    {0.270595f, 0.214069f, 0.507052f}, {0.263663f, 0.237631f, 0.518762f},
    {0.255645f, 0.260703f, 0.528312f}, {0.246811f, 0.283237f, 0.535941f},
    {0.237441f, 0.305202f, 0.541921f}, {0.227802f, 0.326594f, 0.546532f},
    {0.218130f, 0.347432f, 0.550038f}, {0.208623f, 0.367752f, 0.552675f},
    {0.199430f, 0.387607f, 0.554642f}, {0.190631f, 0.407061f, 0.556089f},
    {0.182256f, 0.426184f, 0.557120f}, {0.174274f, 0.445044f, 0.557792f},
    {0.166617f, 0.463708f, 0.558119f}, {0.159194f, 0.482237f, 0.558073f},
    {0.151918f, 0.500685f, 0.557587f}, {0.144759f, 0.519093f, 0.556572f},
    {0.137770f, 0.537492f, 0.554906f}, {0.131172f, 0.555899f, 0.552459f},
    {0.125394f, 0.574318f, 0.549086f}, {0.121148f, 0.592739f, 0.544641f},
    {0.119423f, 0.611141f, 0.538982f}, {0.121380f, 0.629492f, 0.531973f},
    {0.128087f, 0.647749f, 0.523491f}, {0.140210f, 0.665859f, 0.513427f},
    {0.157851f, 0.683765f, 0.501686f}, {0.180653f, 0.701402f, 0.488189f},
    {0.208030f, 0.718701f, 0.472873f}, {0.239374f, 0.735588f, 0.455688f},
    {0.274149f, 0.751988f, 0.436601f}, {0.311925f, 0.767822f, 0.415586f},
    {0.352360f, 0.783011f, 0.392636f}, {0.395174f, 0.797475f, 0.367757f},
    {0.440137f, 0.811138f, 0.340967f}, {0.487026f, 0.823929f, 0.312321f},
    {0.535621f, 0.835785f, 0.281908f}, {0.585678f, 0.846661f, 0.249897f},
    {0.636902f, 0.856542f, 0.216620f}, {0.688944f, 0.865448f, 0.182725f},
    {0.741388f, 0.873449f, 0.149561f}, {0.793760f, 0.880678f, 0.120005f},
    {0.845561f, 0.887322f, 0.099702f}, {0.896320f, 0.893616f, 0.096335f},
    {0.945636f, 0.899815f, 0.112838f}, {0.993248f, 0.906157f, 0.143936f},
}};
// inferno: rows 0, 5, ..., 255 of matplotlib's _inferno_data
constexpr std::array<Rgb, 52> kInferno{{
    {0.001462f, 0.000466f, 0.013866f}, {0.007676f, 0.006136f, 0.046836f},
    {0.019373f, 0.015133f, 0.088767f}, {0.037668f, 0.025921f, 0.132232f},
    {0.061340f, 0.036590f, 0.177642f}, {0.087411f, 0.044556f, 0.224813f},
    {0.116656f, 0.047574f, 0.272321f}, {0.149073f, 0.045468f, 0.317085f},
    {0.183429f, 0.040329f, 0.354971f}, {0.217949f, 0.036615f, 0.383522f},
    {0.251620f, 0.037705f, 0.403378f}, {0.284321f, 0.043933f, 0.416608f},
    {0.316282f, 0.053490f, 0.425116f}, {0.347771f, 0.064616f, 0.430217f},
    {0.379001f, 0.076253f, 0.432719f}, {0.410113f, 0.087896f, 0.433098f},
    {0.441207f, 0.099338f, 0.431594f}, {0.472328f, 0.110547f, 0.428334f},
    {0.503493f, 0.121575f, 0.423356f}, {0.534683f, 0.132534f, 0.416667f},
    {0.565854f, 0.143567f, 0.408258f}, {0.596940f, 0.154848f, 0.398125f},
    {0.627847f, 0.166575f, 0.386276f}, {0.658463f, 0.178962f, 0.372748f},
    {0.688653f, 0.192239f, 0.357603f}, {0.718264f, 0.206636f, 0.340931f},
    {0.747127f, 0.222378f, 0.322856f}, {0.775059f, 0.239667f, 0.303526f},
    {0.801871f, 0.258674f, 0.283099f}, {0.827372f, 0.279517f, 0.261750f},
    {0.851384f, 0.302260f, 0.239636f}, {0.873741f, 0.326906f, 0.216886f},
    {0.894305f, 0.353399f, 0.193584f}, {0.912966f, 0.381636f, 0.169755f},
    {0.929644f, 0.411479f, 0.145367f}, {0.944285f, 0.442772f, 0.120354f},
    {0.956852f, 0.475356f, 0.094695f}, {0.967322f, 0.509078f, 0.068659f},
    {0.975677f, 0.543798f, 0.043618f}, {0.981895f, 0.579392f, 0.026250f},
    {0.985952f, 0.615750f, 0.025592f}, {0.987819f, 0.652773f, 0.045581f},
    {0.987464f, 0.690366f, 0.079990f}, {0.984865f, 0.728427f, 0.120785f},
    {0.980032f, 0.766837f, 0.166353f}, {0.973088f, 0.805409f, 0.216877f},
    {0.964394f, 0.843848f, 0.273391f}, {0.954997f, 0.881569f, 0.337475f},
    {0.947594f, 0.917399f, 0.410665f}, {0.947937f, 0.949318f, 0.491426f},
    {0.961812f, 0.975924f, 0.571925f}, {0.988362f, 0.998364f, 0.644924f},
}};

// Moreland's cool-warm diverging map ("Diverging Color Maps for Scientific Visualization", 2009,
// Table 1): 33 control points at x = i / 32, 8-bit sRGB.
constexpr std::array<std::array<unsigned char, 3>, 33> kCoolWarm{{
    {59, 76, 192},   {68, 90, 204},   {77, 104, 215},  {87, 117, 225},  {98, 130, 234},
    {108, 142, 241}, {119, 154, 247}, {130, 165, 251}, {141, 176, 254}, {152, 185, 255},
    {163, 194, 255}, {174, 201, 253}, {184, 208, 249}, {194, 213, 244}, {204, 217, 238},
    {213, 219, 230}, {221, 221, 221}, {229, 216, 209}, {236, 211, 197}, {241, 204, 185},
    {245, 196, 173}, {247, 187, 160}, {247, 177, 148}, {247, 166, 135}, {244, 154, 123},
    {241, 141, 111}, {236, 127, 99},  {229, 112, 88},  {222, 96, 77},   {213, 80, 66},
    {203, 62, 56},   {192, 40, 47},   {180, 4, 38},
}};

// matplotlib's jet, defined per channel by its breakpoints (x, value).
struct Knot {
    double x, v;
};
constexpr std::array<Knot, 5> kJetRed{{{0, 0}, {0.35, 0}, {0.66, 1}, {0.89, 1}, {1, 0.5}}};
constexpr std::array<Knot, 6> kJetGreen{
    {{0, 0}, {0.125, 0}, {0.375, 1}, {0.64, 1}, {0.91, 0}, {1, 0}}};
constexpr std::array<Knot, 5> kJetBlue{{{0, 0.5}, {0.11, 1}, {0.34, 1}, {0.65, 0}, {1, 0}}};

double knotValue(std::span<const Knot> knots, double x) {
    for (std::size_t i = 1; i < knots.size(); ++i)
        if (x <= knots[i].x) {
            const Knot& a = knots[i - 1];
            const Knot& b = knots[i];
            return a.v + (x - a.x) / (b.x - a.x) * (b.v - a.v);
        }
    return knots.back().v;
}

std::vector<ColorPoint> evenlySpaced(std::span<const Rgb> colors) {
    std::vector<ColorPoint> out;
    const double last = static_cast<double>(colors.size() - 1);
    for (std::size_t i = 0; i < colors.size(); ++i)
        out.push_back({static_cast<double>(i) / last, colors[i]});
    return out;
}

std::vector<ColorPoint> coolWarm() {
    std::vector<Rgb> c;
    for (const auto& p : kCoolWarm)
        c.push_back({p[0] / 255.0f, p[1] / 255.0f, p[2] / 255.0f});
    return evenlySpaced(c);
}

// The union of the three channels' breakpoints, so the piecewise-linear map is jet exactly.
std::vector<ColorPoint> jet() {
    std::vector<double> xs;
    for (std::span<const Knot> k :
         {std::span<const Knot>(kJetRed), std::span<const Knot>(kJetGreen),
          std::span<const Knot>(kJetBlue)})
        for (const Knot& p : k)
            xs.push_back(p.x);
    std::sort(xs.begin(), xs.end());
    xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
    std::vector<ColorPoint> out;
    for (double x : xs)
        out.push_back({x,
                       {static_cast<float>(knotValue(kJetRed, x)),
                        static_cast<float>(knotValue(kJetGreen, x)),
                        static_cast<float>(knotValue(kJetBlue, x))}});
    return out;
}

} // namespace

std::vector<std::string> colormapNames() {
    return {"viridis", "inferno", "cool-warm", "grayscale", "jet"};
}

std::vector<ColorPoint> namedColormap(std::string_view name) {
    if (name == "viridis") return evenlySpaced(kViridis);
    if (name == "inferno") return evenlySpaced(kInferno);
    if (name == "cool-warm") return coolWarm();
    if (name == "grayscale") return {{0, {0, 0, 0}}, {1, {1, 1, 1}}};
    if (name == "jet") return jet();
    std::string known;
    for (const std::string& n : colormapNames())
        known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown colour map \"" + std::string(name) +
                                "\" (known: " + known + ")");
}

std::array<double, 3> colorAt(std::span<const ColorPoint> points, double x) {
    const auto b = std::upper_bound(points.begin(), points.end(), x,
                                    [](double v, const ColorPoint& p) { return v < p.x; });
    const auto channels = [](const ColorPoint& p) {
        return std::array<double, 3>{p.color.r, p.color.g, p.color.b};
    };
    if (b == points.begin()) return channels(points.front());
    if (b == points.end()) return channels(points.back());
    const ColorPoint& a = *(b - 1);
    const double w = (x - a.x) / (b->x - a.x); // a.x <= x < b.x
    const std::array<double, 3> ca = channels(a), cb = channels(*b);
    return {ca[0] + w * (cb[0] - ca[0]), ca[1] + w * (cb[1] - ca[1]), ca[2] + w * (cb[2] - ca[2])};
}

} // namespace tsfsl
