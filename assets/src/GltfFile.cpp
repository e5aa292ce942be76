#include "GltfFile.hpp"

#include "AtomicWrite.hpp"
#include "OpenMeshSurface.hpp"
#include "tsfsl/math/ColorMaps.hpp"

#include <algorithm>
#include <cmath>
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>
#include <limits>
#include <stdexcept>
#include <string>
#include <tiny_gltf.h>

namespace tsfsl::detail {

namespace {

// Appends `bytes` to buffer 0 as a new buffer view (4-byte aligned, as accessors need) and
// returns its index.
int addView(tinygltf::Model& model, const void* bytes, std::size_t size, int target) {
    std::vector<unsigned char>& data = model.buffers[0].data;
    data.resize((data.size() + 3) & ~std::size_t{3}, 0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = data.size();
    view.byteLength = size;
    view.target = target;
    const auto* b = static_cast<const unsigned char*>(bytes);
    data.insert(data.end(), b, b + size);
    model.bufferViews.push_back(view);
    return static_cast<int>(model.bufferViews.size()) - 1;
}

int addAccessor(tinygltf::Model& model, int view, int componentType, int type, std::size_t count,
                std::vector<double> min = {}, std::vector<double> max = {},
                bool normalized = false) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.normalized = normalized;
    a.componentType = componentType;
    a.type = type;
    a.count = count;
    a.minValues = std::move(min);
    a.maxValues = std::move(max);
    model.accessors.push_back(a);
    return static_cast<int>(model.accessors.size()) - 1;
}

constexpr const char* kDraco = "KHR_draco_mesh_compression";

// A field as a custom attribute: "_NAME", float32 SCALAR or VEC3.
struct FieldAttribute {
    std::string name; // the attribute's, "_" + the field's
    int components = 1;
    std::vector<float> values;
};

// One primitive's arrays, as stored: float32 positions (relative) and normals, uint32 indices,
// RGBA colours (unsigned 16-bit normalised) where a field is shown, the fields.
struct PrimitiveData {
    std::vector<float> positions, normals;
    std::vector<std::uint16_t> colors;
    std::vector<FieldAttribute> fields;
    std::vector<std::uint32_t> indices;
    [[nodiscard]] std::size_t points() const { return positions.size() / 3; }
};

int vectorType(int components) {
    return components == 1 ? TINYGLTF_TYPE_SCALAR : TINYGLTF_TYPE_VEC3;
}

// The bounds of float triples, as accessors want them.
std::pair<std::vector<double>, std::vector<double>> bounds(const std::vector<float>& xyz) {
    std::vector<double> lo(3, std::numeric_limits<double>::infinity()),
        hi(3, -std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < xyz.size(); ++i) {
        lo[i % 3] = std::min(lo[i % 3], double(xyz[i]));
        hi[i % 3] = std::max(hi[i % 3], double(xyz[i]));
    }
    return {lo, hi};
}

// The primitive's attributes and indices as plain buffer views.
void storePlain(tinygltf::Model& model, tinygltf::Primitive& prim, const PrimitiveData& d) {
    const auto [lo, hi] = bounds(d.positions);
    prim.attributes["POSITION"] =
        addAccessor(model,
                    addView(model, d.positions.data(), d.positions.size() * sizeof(float),
                            TINYGLTF_TARGET_ARRAY_BUFFER),
                    TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, d.points(), lo, hi);
    prim.attributes["NORMAL"] =
        addAccessor(model,
                    addView(model, d.normals.data(), d.normals.size() * sizeof(float),
                            TINYGLTF_TARGET_ARRAY_BUFFER),
                    TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, d.points());
    if (!d.colors.empty())
        prim.attributes["COLOR_0"] = addAccessor(
            model,
            addView(model, d.colors.data(), d.colors.size() * sizeof(std::uint16_t),
                    TINYGLTF_TARGET_ARRAY_BUFFER),
            TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, d.points(), {}, {}, true);
    for (const FieldAttribute& f : d.fields)
        prim.attributes[f.name] =
            addAccessor(model,
                        addView(model, f.values.data(), f.values.size() * sizeof(float),
                                TINYGLTF_TARGET_ARRAY_BUFFER),
                        TINYGLTF_COMPONENT_TYPE_FLOAT, vectorType(f.components), d.points());
    prim.indices =
        addAccessor(model,
                    addView(model, d.indices.data(), d.indices.size() * sizeof(std::uint32_t),
                            TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                    TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, d.indices.size());
}

// The primitive compressed by Draco (KHR_draco_mesh_compression): one buffer view of Draco's
// bytes; the accessors keep type, count and bounds but no buffer view, their counts and the
// position bounds those of the mesh Draco decodes (decoded here once for them).
void storeDraco(tinygltf::Model& model, tinygltf::Primitive& prim, const PrimitiveData& d,
                const SurfaceFileOptions& o) {
    draco::Mesh mesh;
    mesh.set_num_points(static_cast<draco::PointIndex::ValueType>(d.points()));
    mesh.SetNumFaces(d.indices.size() / 3);
    for (std::size_t f = 0; f < d.indices.size() / 3; ++f)
        mesh.SetFace(draco::FaceIndex(static_cast<std::uint32_t>(f)),
                     {draco::PointIndex(d.indices[3 * f]), draco::PointIndex(d.indices[3 * f + 1]),
                      draco::PointIndex(d.indices[3 * f + 2])});
    auto addAttribute = [&](draco::GeometryAttribute::Type type, int components,
                            draco::DataType dataType, bool normalized, const auto* values) {
        const std::size_t stride = static_cast<std::size_t>(components) * sizeof(*values);
        draco::GeometryAttribute a;
        a.Init(type, nullptr, static_cast<std::uint8_t>(components), dataType, normalized,
               static_cast<std::int64_t>(stride), 0);
        const int id = mesh.AddAttribute(a, true, static_cast<std::uint32_t>(d.points()));
        for (std::size_t v = 0; v < d.points(); ++v)
            mesh.attribute(id)->SetAttributeValue(
                draco::AttributeValueIndex(static_cast<std::uint32_t>(v)),
                values + static_cast<std::size_t>(components) * v);
        return static_cast<int>(mesh.attribute(id)->unique_id());
    };
    tinygltf::Value::Object ids;
    const int posId = addAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32, false,
                                   d.positions.data());
    ids["POSITION"] = tinygltf::Value(posId);
    ids["NORMAL"] = tinygltf::Value(addAttribute(draco::GeometryAttribute::NORMAL, 3,
                                                 draco::DT_FLOAT32, false, d.normals.data()));
    if (!d.colors.empty())
        ids["COLOR_0"] = tinygltf::Value(addAttribute(draco::GeometryAttribute::COLOR, 4,
                                                      draco::DT_UINT16, true, d.colors.data()));
    for (const FieldAttribute& f : d.fields)
        ids[f.name] = tinygltf::Value(addAttribute(draco::GeometryAttribute::GENERIC, f.components,
                                                   draco::DT_FLOAT32, false, f.values.data()));
    draco::Encoder encoder;
    encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, o.positionBits);
    encoder.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, o.normalBits);
    if (o.fieldBits > 0)
        encoder.SetAttributeQuantization(draco::GeometryAttribute::GENERIC, o.fieldBits);
    draco::EncoderBuffer bytes;
    if (const draco::Status st = encoder.EncodeMeshToBuffer(mesh, &bytes); !st.ok())
        throw std::runtime_error(std::string("Draco cannot encode a patch: ") +
                                 st.error_msg_string());
    draco::DecoderBuffer in;
    in.Init(bytes.data(), bytes.size());
    draco::Decoder decoder;
    auto decoded = decoder.DecodeMeshFromBuffer(&in);
    if (!decoded.ok())
        throw std::runtime_error(std::string("Draco cannot decode its own patch: ") +
                                 decoded.status().error_msg_string());
    const draco::Mesh& back = *decoded.value();
    const draco::PointAttribute* pos =
        back.GetAttributeByUniqueId(static_cast<std::uint32_t>(posId));
    std::vector<float> decodedPositions(3 * back.num_points());
    for (draco::PointIndex p(0); p < back.num_points(); ++p)
        pos->GetMappedValue(p, &decodedPositions[3 * p.value()]);
    const auto [lo, hi] = bounds(decodedPositions);
    prim.attributes["POSITION"] = addAccessor(model, -1, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                              TINYGLTF_TYPE_VEC3, back.num_points(), lo, hi);
    prim.attributes["NORMAL"] = addAccessor(model, -1, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                            TINYGLTF_TYPE_VEC3, back.num_points());
    if (!d.colors.empty())
        prim.attributes["COLOR_0"] =
            addAccessor(model, -1, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4,
                        back.num_points(), {}, {}, true);
    for (const FieldAttribute& f : d.fields)
        prim.attributes[f.name] = addAccessor(model, -1, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                              vectorType(f.components), back.num_points());
    prim.indices = addAccessor(model, -1, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                               TINYGLTF_TYPE_SCALAR, 3 * back.num_faces());
    const int view = addView(model, bytes.data(), bytes.size(), 0);
    prim.extensions[kDraco] = tinygltf::Value(tinygltf::Value::Object{
        {"bufferView", tinygltf::Value(view)}, {"attributes", tinygltf::Value(ids)}});
}

// A value's range, non-finite values left out.
struct Range {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    void add(double v) {
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    }
    [[nodiscard]] bool empty() const { return lo > hi; }
    [[nodiscard]] tinygltf::Value json() const {
        return tinygltf::Value(tinygltf::Value::Array{tinygltf::Value(lo), tinygltf::Value(hi)});
    }
};

// A field over every patch written: what asset.extras says of it.
struct FieldSummary {
    const SurfaceField* first = nullptr; // (name, units, centring, components)
    std::vector<Range> components;
    Range shown; // the value, or the magnitude of a vector
};

std::vector<FieldSummary> summarise(std::span<const SurfacePatch> patches) {
    std::vector<FieldSummary> out;
    if (patches.empty()) return out;
    for (const SurfaceField& f : patches.front().fields)
        out.push_back({&f, std::vector<Range>(static_cast<std::size_t>(f.components)), {}});
    for (const SurfacePatch& s : patches) {
        if (s.fields.size() != out.size())
            throw std::invalid_argument("patch '" + s.name + "' carries other fields than '" +
                                        patches.front().name + "'");
        for (std::size_t k = 0; k < out.size(); ++k) {
            const SurfaceField& f = s.fields[k];
            if (f.name != out[k].first->name || f.components != out[k].first->components ||
                f.values.size() != s.points.size() * static_cast<std::size_t>(f.components))
                throw std::invalid_argument("patch '" + s.name + "': field '" + f.name +
                                            "' does not match its points or the other patches");
            for (std::size_t i = 0; i < s.points.size(); ++i) {
                for (std::size_t c = 0; c < out[k].components.size(); ++c)
                    out[k].components[c].add(f.values[out[k].components.size() * i + c]);
                out[k].shown.add(shownValue(f, i));
            }
        }
    }
    return out;
}

// The colour map over the window, as glTF's COLOR_0 holds it: linear RGB (the maps' colours
// are sRGB-encoded; a viewer multiplies COLOR_0 into the base colour in linear space), alpha 1,
// unsigned 16-bit normalised (8 bits of linear light would band the dark end).
struct ColorScale {
    std::vector<ColorPoint> map;
    double lo = 0, hi = 1;

    [[nodiscard]] std::array<std::uint16_t, 4> operator()(double v) const {
        double x = hi > lo ? (v - lo) / (hi - lo) : 0.5;
        x = std::isnan(x) ? 0.0 : std::clamp(x, 0.0, 1.0); // (outside: the end colours)
        const std::array<double, 3> srgb = colorAt(map, x);
        std::array<std::uint16_t, 4> rgba{0, 0, 0, 65535};
        for (std::size_t k = 0; k < 3; ++k) {
            const double c = srgb[k];
            const double linear = c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
            rgba[k] = static_cast<std::uint16_t>(std::lround(linear * 65535.0));
        }
        return rgba;
    }
};

} // namespace

void writeGltf(std::span<const SurfacePatch> patches, const std::filesystem::path& file,
               const SurfaceFileOptions& options) {
    constexpr int kMax = SurfaceFileOptions::kMaxQuantizationBits;
    if (options.positionBits < 1 || options.positionBits > kMax || options.normalBits < 1 ||
        options.normalBits > kMax)
        throw std::invalid_argument("Draco quantisation bits must be in 1.." +
                                    std::to_string(kMax));
    if (options.fieldBits < 0 || options.fieldBits > kMax)
        throw std::invalid_argument("Draco quantisation bits for fields must be in 0.." +
                                    std::to_string(kMax) + " (0: exact)");
    // The lowest corner of every point: positions are stored relative to it in float32, the
    // nodes translate by it in double.
    Vec3 origin{0, 0, 0};
    bool any = false;
    for (const SurfacePatch& s : patches)
        for (const Vec3& p : s.points)
            origin = any ? min(origin, p) : p, any = true;

    const std::vector<FieldSummary> fields = summarise(patches);
    const FieldSummary* shown = nullptr;
    std::optional<ColorScale> colors;
    if (!options.colorField.empty()) {
        for (const FieldSummary& f : fields)
            if (f.first->name == options.colorField) shown = &f;
        if (shown == nullptr)
            throw std::invalid_argument("no field '" + options.colorField +
                                        "' on the surfaces to colour them by");
        colors = ColorScale{namedColormap(options.colormap), 0, 1};
        if (options.window) {
            colors->lo = (*options.window)[0], colors->hi = (*options.window)[1];
            if (!(std::isfinite(colors->lo) && std::isfinite(colors->hi) &&
                  colors->lo < colors->hi))
                throw std::invalid_argument("colour window [" + std::to_string(colors->lo) + ", " +
                                            std::to_string(colors->hi) +
                                            "] is not lo < hi, both finite");
        } else if (!shown->shown.empty()) {
            colors->lo = shown->shown.lo, colors->hi = shown->shown.hi;
        }
    }

    tinygltf::Model model;
    model.asset.version = "2.0";
    model.asset.generator = options.generator;
    tinygltf::Value::Array names;
    for (const SurfacePatch& s : patches)
        names.emplace_back(s.name);
    tinygltf::Value::Object extras{{"source", tinygltf::Value(options.source)},
                                   {"patches", tinygltf::Value(names)}};
    tinygltf::Value::Array fieldList;
    for (const FieldSummary& f : fields) {
        tinygltf::Value::Object o{
            {"name", tinygltf::Value(f.first->name)},
            {"attribute", tinygltf::Value("_" + f.first->name)},
            {"units", tinygltf::Value(f.first->units)},
            {"centring", tinygltf::Value(std::string(
                             f.first->centring == FieldCentring::Cell
                                 ? "cell (the surfaces hold the average of the cells at each point)"
                                 : "point"))},
            {"components", tinygltf::Value(f.first->components)}};
        if (!f.shown.empty())
            o[f.first->components == 1 ? "range" : "magnitudeRange"] = f.shown.json();
        if (f.first->components > 1) {
            tinygltf::Value::Array per;
            for (const Range& r : f.components)
                per.push_back(r.json());
            o["componentRanges"] = tinygltf::Value(per);
        }
        fieldList.emplace_back(o);
    }
    if (!fieldList.empty()) extras["fields"] = tinygltf::Value(fieldList);
    if (colors)
        extras["colors"] = tinygltf::Value(tinygltf::Value::Object{
            {"attribute", tinygltf::Value(std::string("COLOR_0"))},
            {"field", tinygltf::Value(options.colorField)},
            {"of",
             tinygltf::Value(std::string(shown->first->components == 1 ? "value" : "magnitude"))},
            {"colormap", tinygltf::Value(options.colormap)},
            {"window", Range{colors->lo, colors->hi}.json()}});
    model.asset.extras = tinygltf::Value(extras);
    model.buffers.emplace_back();
    // One material for every mesh: the colours (or white) lit diffusely, both sides.
    tinygltf::Material material;
    material.name = "tsfsl-surface";
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 1.0;
    material.doubleSided = true;
    model.materials.push_back(material);
    tinygltf::Scene scene;
    for (const SurfacePatch& s : patches) {
        std::vector<VertexOrigin> from;
        const TriMesh mesh = toTriMesh(std::span(&s, 1), true, &from);
        PrimitiveData d;
        std::size_t shownIndex = 0;
        for (std::size_t k = 0; k < s.fields.size(); ++k) {
            d.fields.push_back({"_" + s.fields[k].name, s.fields[k].components, {}});
            if (shown != nullptr && s.fields[k].name == shown->first->name) shownIndex = k;
        }
        for (const auto& v : mesh.vertices()) {
            const std::uint32_t i = from[static_cast<std::size_t>(v.idx())].point;
            for (std::size_t k = 0; k < s.fields.size(); ++k) {
                const auto c = static_cast<std::size_t>(s.fields[k].components);
                for (std::size_t j = 0; j < c; ++j)
                    d.fields[k].values.push_back(static_cast<float>(s.fields[k].values[c * i + j]));
            }
            if (colors) {
                const std::array<std::uint16_t, 4> rgba =
                    (*colors)(shownValue(s.fields[shownIndex], i));
                d.colors.insert(d.colors.end(), rgba.begin(), rgba.end());
            }
            const auto& p = mesh.point(v);
            const auto& n = mesh.normal(v);
            d.positions.insert(d.positions.end(), {static_cast<float>(p[0] - origin.x),
                                                   static_cast<float>(p[1] - origin.y),
                                                   static_cast<float>(p[2] - origin.z)});
            // A point only on triangles of no area (a degenerate face) has no normal, and glTF
            // wants a unit one: any will do, those triangles cover nothing.
            const bool unit = std::abs(n.norm() - 1) < 1e-3;
            d.normals.insert(d.normals.end(), {unit ? static_cast<float>(n[0]) : 0.0f,
                                               unit ? static_cast<float>(n[1]) : 0.0f,
                                               unit ? static_cast<float>(n[2]) : 1.0f});
        }
        for (const auto& f : mesh.faces())
            for (const auto& v : f.vertices())
                d.indices.push_back(static_cast<std::uint32_t>(v.idx()));
        tinygltf::Node node;
        node.name = s.name;
        if (d.points() > 0) { // (an empty patch, as OpenFOAM's often are, is a node alone)
            tinygltf::Primitive prim;
            prim.mode = TINYGLTF_MODE_TRIANGLES;
            prim.material = 0;
            if (options.draco)
                storeDraco(model, prim, d, options);
            else
                storePlain(model, prim, d);
            tinygltf::Mesh m;
            m.name = s.name;
            m.primitives.push_back(prim);
            model.meshes.push_back(m);
            node.mesh = static_cast<int>(model.meshes.size()) - 1;
        }
        node.translation = {origin.x, origin.y, origin.z};
        model.nodes.push_back(node);
        scene.nodes.push_back(static_cast<int>(model.nodes.size()) - 1);
    }
    if (options.draco) {
        model.extensionsUsed.push_back(kDraco);
        model.extensionsRequired.push_back(kDraco);
    }
    model.scenes.push_back(scene);
    model.defaultScene = 0;
    const bool binary = file.extension() == ".glb";
    writeBeside(
        file,
        [&](const std::filesystem::path& tmp) {
            tinygltf::TinyGLTF gltf;
            return gltf.WriteGltfSceneToFile(&model, tmp.string(), true, true, !binary, binary);
        },
        "tinygltf's writer");
}

} // namespace tsfsl::detail
