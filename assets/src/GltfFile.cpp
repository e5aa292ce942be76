#include "GltfFile.hpp"

#include "AtomicWrite.hpp"
#include "OpenMeshSurface.hpp"

#include <algorithm>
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
                std::vector<double> min = {}, std::vector<double> max = {}) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = componentType;
    a.type = type;
    a.count = count;
    a.minValues = std::move(min);
    a.maxValues = std::move(max);
    model.accessors.push_back(a);
    return static_cast<int>(model.accessors.size()) - 1;
}

constexpr const char* kDraco = "KHR_draco_mesh_compression";

// One primitive's arrays, as stored: float32 positions (relative) and normals, uint32 indices.
struct PrimitiveData {
    std::vector<float> positions, normals;
    std::vector<std::uint32_t> indices;
    [[nodiscard]] std::size_t points() const { return positions.size() / 3; }
};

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
    auto addAttribute = [&](draco::GeometryAttribute::Type type, const std::vector<float>& xyz) {
        draco::GeometryAttribute a;
        a.Init(type, nullptr, 3, draco::DT_FLOAT32, false, 3 * sizeof(float), 0);
        const int id = mesh.AddAttribute(a, true, static_cast<std::uint32_t>(d.points()));
        for (std::size_t v = 0; v < d.points(); ++v)
            mesh.attribute(id)->SetAttributeValue(
                draco::AttributeValueIndex(static_cast<std::uint32_t>(v)), &xyz[3 * v]);
        return mesh.attribute(id)->unique_id();
    };
    const std::uint32_t posId = addAttribute(draco::GeometryAttribute::POSITION, d.positions);
    const std::uint32_t nrmId = addAttribute(draco::GeometryAttribute::NORMAL, d.normals);
    draco::Encoder encoder;
    encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, o.positionBits);
    encoder.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, o.normalBits);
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
    const draco::PointAttribute* pos = back.GetAttributeByUniqueId(posId);
    std::vector<float> decodedPositions(3 * back.num_points());
    for (draco::PointIndex p(0); p < back.num_points(); ++p)
        pos->GetMappedValue(p, &decodedPositions[3 * p.value()]);
    const auto [lo, hi] = bounds(decodedPositions);
    prim.attributes["POSITION"] = addAccessor(model, -1, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                              TINYGLTF_TYPE_VEC3, back.num_points(), lo, hi);
    prim.attributes["NORMAL"] = addAccessor(model, -1, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                            TINYGLTF_TYPE_VEC3, back.num_points());
    prim.indices = addAccessor(model, -1, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                               TINYGLTF_TYPE_SCALAR, 3 * back.num_faces());
    const int view = addView(model, bytes.data(), bytes.size(), 0);
    prim.extensions[kDraco] = tinygltf::Value(tinygltf::Value::Object{
        {"bufferView", tinygltf::Value(view)},
        {"attributes",
         tinygltf::Value(tinygltf::Value::Object{{"POSITION", tinygltf::Value(int(posId))},
                                                 {"NORMAL", tinygltf::Value(int(nrmId))}})}});
}

} // namespace

void writeGltf(std::span<const SurfacePatch> patches, const std::filesystem::path& file,
               const SurfaceFileOptions& options) {
    constexpr int kMax = SurfaceFileOptions::kMaxQuantizationBits;
    if (options.positionBits < 1 || options.positionBits > kMax || options.normalBits < 1 ||
        options.normalBits > kMax)
        throw std::invalid_argument("Draco quantisation bits must be in 1.." +
                                    std::to_string(kMax));
    // The lowest corner of every point: positions are stored relative to it in float32, the
    // nodes translate by it in double.
    Vec3 origin{0, 0, 0};
    bool any = false;
    for (const SurfacePatch& s : patches)
        for (const Vec3& p : s.points)
            origin = any ? min(origin, p) : p, any = true;

    tinygltf::Model model;
    model.asset.version = "2.0";
    model.asset.generator = options.generator;
    tinygltf::Value::Array names;
    for (const SurfacePatch& s : patches)
        names.emplace_back(s.name);
    model.asset.extras = tinygltf::Value(tinygltf::Value::Object{
        {"source", tinygltf::Value(options.source)}, {"patches", tinygltf::Value(names)}});
    model.buffers.emplace_back();
    tinygltf::Scene scene;
    for (const SurfacePatch& s : patches) {
        const TriMesh mesh = toTriMesh(std::span(&s, 1), true);
        PrimitiveData d;
        for (const auto& v : mesh.vertices()) {
            const auto& p = mesh.point(v);
            const auto& n = mesh.normal(v);
            d.positions.insert(d.positions.end(), {static_cast<float>(p[0] - origin.x),
                                                   static_cast<float>(p[1] - origin.y),
                                                   static_cast<float>(p[2] - origin.z)});
            d.normals.insert(d.normals.end(), {static_cast<float>(n[0]), static_cast<float>(n[1]),
                                               static_cast<float>(n[2])});
        }
        for (const auto& f : mesh.faces())
            for (const auto& v : f.vertices())
                d.indices.push_back(static_cast<std::uint32_t>(v.idx()));
        tinygltf::Node node;
        node.name = s.name;
        if (d.points() > 0) { // (an empty patch, as OpenFOAM's often are, is a node alone)
            tinygltf::Primitive prim;
            prim.mode = TINYGLTF_MODE_TRIANGLES;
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
