#include "GltfFile.hpp"

#include "AtomicWrite.hpp"
#include "OpenMeshSurface.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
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

} // namespace

void writeGltf(std::span<const SurfacePatch> patches, const std::filesystem::path& file,
               const SurfaceFileInfo& info) {
    // The lowest corner of every point: positions are stored relative to it in float32, the
    // nodes translate by it in double.
    Vec3 origin{0, 0, 0};
    bool any = false;
    for (const SurfacePatch& s : patches)
        for (const Vec3& p : s.points)
            origin = any ? min(origin, p) : p, any = true;

    tinygltf::Model model;
    model.asset.version = "2.0";
    model.asset.generator = info.generator;
    tinygltf::Value::Array names;
    for (const SurfacePatch& s : patches)
        names.emplace_back(s.name);
    model.asset.extras = tinygltf::Value(tinygltf::Value::Object{
        {"source", tinygltf::Value(info.source)}, {"patches", tinygltf::Value(names)}});
    model.buffers.emplace_back();
    tinygltf::Scene scene;
    for (const SurfacePatch& s : patches) {
        const TriMesh mesh = toTriMesh(std::span(&s, 1), true);
        std::vector<float> positions, normals;
        std::vector<double> lo(3, std::numeric_limits<double>::infinity()),
            hi(3, -std::numeric_limits<double>::infinity());
        for (const auto& v : mesh.vertices()) {
            const auto& p = mesh.point(v);
            const auto& n = mesh.normal(v);
            const double rel[3] = {p[0] - origin.x, p[1] - origin.y, p[2] - origin.z};
            for (int k = 0; k < 3; ++k) {
                const float f = static_cast<float>(rel[k]);
                positions.push_back(f);
                normals.push_back(static_cast<float>(n[k]));
                // (the accessor's bounds are those of the stored floats, as validators check)
                lo[static_cast<std::size_t>(k)] =
                    std::min(lo[static_cast<std::size_t>(k)], double(f));
                hi[static_cast<std::size_t>(k)] =
                    std::max(hi[static_cast<std::size_t>(k)], double(f));
            }
        }
        std::vector<std::uint32_t> indices;
        for (const auto& f : mesh.faces())
            for (const auto& v : f.vertices())
                indices.push_back(static_cast<std::uint32_t>(v.idx()));
        tinygltf::Primitive prim;
        prim.mode = TINYGLTF_MODE_TRIANGLES;
        const std::size_t nv = mesh.n_vertices();
        if (nv > 0) {
            prim.attributes["POSITION"] =
                addAccessor(model,
                            addView(model, positions.data(), positions.size() * sizeof(float),
                                    TINYGLTF_TARGET_ARRAY_BUFFER),
                            TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv, lo, hi);
            prim.attributes["NORMAL"] =
                addAccessor(model,
                            addView(model, normals.data(), normals.size() * sizeof(float),
                                    TINYGLTF_TARGET_ARRAY_BUFFER),
                            TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv);
            prim.indices = addAccessor(
                model,
                addView(model, indices.data(), indices.size() * sizeof(std::uint32_t),
                        TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, indices.size());
        }
        tinygltf::Mesh m;
        m.name = s.name;
        m.primitives.push_back(prim);
        model.meshes.push_back(m);
        tinygltf::Node node;
        node.name = s.name;
        node.mesh = static_cast<int>(model.meshes.size()) - 1;
        node.translation = {origin.x, origin.y, origin.z};
        model.nodes.push_back(node);
        scene.nodes.push_back(static_cast<int>(model.nodes.size()) - 1);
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
