// glTF 2.0 (.gltf, .glb) through tinygltf. tinygltf trusts its input in places (GLB chunk lengths, URIs,
// node graphs), so the file is checked first: the GLB container, every URI (confined to the file's folder,
// data URIs base64), the node graph (indices in range, one parent per node, no cycles). Then every
// accessor is bounds-checked with overflow-safe arithmetic before anything is read or allocated.
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include <fmt/core.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "engine/scene/geometry.h"
#include "engine/scene/io.h"
#include "engine/scene/loaders.h"

namespace skelgi {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kMaxNodeDepth = 1024;  // far deeper than real scene graphs; bounds the traversal

std::uint32_t read_u32(const std::string& b, std::size_t at) {
    std::uint32_t v = 0;
    std::memcpy(&v, b.data() + at, 4);  // GLB is little-endian, like every machine we build for
    return v;
}

// Returns the JSON chunk of a GLB after checking the container's lengths with 64-bit arithmetic.
Result<std::string> glb_json_chunk(const std::string& bytes, const std::string& subject) {
    if (bytes.size() < 20) return make_error(subject + ": GLB file is truncated (shorter than its header)");
    if (bytes.compare(0, 4, "glTF") != 0) return make_error(subject + ": not a GLB file (wrong magic)");
    if (read_u32(bytes, 4) != 2) return make_error(fmt::format("{}: GLB version {} (expected 2)", subject, read_u32(bytes, 4)));
    const std::uint64_t total = read_u32(bytes, 8);
    if (total > bytes.size()) return make_error(fmt::format("{}: GLB header says {} bytes, file has {}", subject, total, bytes.size()));
    const std::uint64_t json_len = read_u32(bytes, 12);
    if (read_u32(bytes, 16) != 0x4E4F534Au) return make_error(subject + ": GLB first chunk is not JSON");
    if (json_len == 0 || 20 + json_len > total) return make_error(subject + ": GLB JSON chunk runs past the end of the file");
    const std::uint64_t bin_at = 20 + ((json_len + 3) & ~std::uint64_t(3));
    if (bin_at + 8 <= total) {
        const std::uint64_t bin_len = read_u32(bytes, std::size_t(bin_at));
        if (read_u32(bytes, std::size_t(bin_at + 4)) != 0x004E4942u) return make_error(subject + ": GLB second chunk is not BIN");
        if (bin_at + 8 + bin_len > total) return make_error(subject + ": GLB BIN chunk runs past the end of the file");
    }
    return bytes.substr(20, std::size_t(json_len));
}

std::string percent_decode(const std::string& s) {
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
            std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
            out += char(std::stoi(s.substr(i + 1, 2), nullptr, 16));
            i += 2;
        } else {
            out += s[i];
        }
    }
    return out;
}

// tinygltf converts "extras" and "extensions" recursively: a deeply nested value overflows the stack.
constexpr std::size_t kMaxJsonDepth = 256;  // real glTF files nest about 10 levels

bool nested_deeper_than(const json& root, std::size_t limit) {
    std::vector<std::pair<const json*, std::size_t>> stack{{&root, 1}};
    while (!stack.empty()) {
        const auto [node, depth] = stack.back();
        stack.pop_back();
        if (depth > limit) return true;
        if (node->is_structured())
            for (const json& child : *node) stack.push_back({&child, depth + 1});
    }
    return false;
}

// Checks what tinygltf would otherwise trust: nesting depth, URIs, sizes and the node graph.
Status check_document(const json& doc, const fs::path& folder, const LoadOptions& options, const std::string& subject) {
    if (!doc.is_object()) return make_error(subject + ": glTF root is not a JSON object");
    if (nested_deeper_than(doc, kMaxJsonDepth))
        return make_error(fmt::format("{}: JSON nested deeper than {} levels", subject, kMaxJsonDepth));
    for (const char* kind : {"buffers", "images"}) {
        if (!doc.contains(kind)) continue;
        if (!doc[kind].is_array()) return make_error(fmt::format("{}: '{}' is not an array", subject, kind));
        for (std::size_t i = 0; i < doc[kind].size(); ++i) {
            const json& item = doc[kind][i];
            if (!item.is_object() || !item.contains("uri")) continue;
            if (!item["uri"].is_string()) return make_error(fmt::format("{}: {}[{}].uri is not a string", subject, kind, i));
            const std::string uri = item["uri"].get<std::string>();
            const std::string where = fmt::format("{}: {}[{}]", subject, kind, i);
            if (uri.rfind("data:", 0) == 0) {
                if (uri.find(";base64,") == std::string::npos)
                    return make_error(where + ": data URI is not base64-encoded");
                continue;
            }
            const std::size_t colon = uri.find(':');
            if (colon != std::string::npos && uri.find('/') > colon && colon > 1)
                return make_error(fmt::format("{}: URI scheme '{}' not supported", where, uri.substr(0, colon)));
            Result<fs::path> p = resolve_path(folder, folder, percent_decode(uri), options.allow_outside_paths, where);
            if (!p) return p.error();
        }
    }
    // tinygltf skips an optional size it cannot read as unsigned (a negative byteStride becomes "tightly
    // packed"), so sizes and offsets are checked here.
    struct SizeFields {
        const char* kind;
        std::array<const char*, 4> fields;
    };
    static constexpr SizeFields kSizeFields[] = {{"bufferViews", {"byteOffset", "byteLength", "byteStride", "buffer"}},
                                                 {"accessors", {"byteOffset", "count", "bufferView", "componentType"}},
                                                 {"buffers", {"byteLength", nullptr, nullptr, nullptr}}};
    for (const auto& [kind, fields] : kSizeFields) {
        if (!doc.contains(kind)) continue;
        if (!doc[kind].is_array()) return make_error(fmt::format("{}: '{}' is not an array", subject, kind));
        for (std::size_t i = 0; i < doc[kind].size(); ++i) {
            const json& item = doc[kind][i];
            if (!item.is_object()) return make_error(fmt::format("{}: {}[{}] is not an object", subject, kind, i));
            for (const char* field : fields)
                if (field && item.contains(field) && !item[field].is_number_unsigned())
                    return make_error(fmt::format("{}: {}[{}].{} is not a non-negative integer", subject, kind, i, field));
            if (item.contains("byteStride")) {
                const std::uint64_t stride = item["byteStride"].get<std::uint64_t>();
                if (stride < 4 || stride > 252 || stride % 4 != 0)
                    return make_error(fmt::format("{}: {}[{}].byteStride {} is not a multiple of 4 in [4, 252]", subject, kind, i, stride));
            }
        }
    }
    if (doc.contains("nodes")) {
        const json& nodes = doc["nodes"];
        if (!nodes.is_array()) return make_error(subject + ": 'nodes' is not an array");
        std::vector<int> parent(nodes.size(), -1);
        for (std::size_t i = 0; i < nodes.size(); ++i) {
            if (!nodes[i].is_object() || !nodes[i].contains("children")) continue;
            const json& children = nodes[i]["children"];
            if (!children.is_array()) return make_error(fmt::format("{}: nodes[{}].children is not an array", subject, i));
            for (const json& c : children) {
                if (!c.is_number_integer() || c.get<long long>() < 0 || c.get<long long>() >= (long long)nodes.size())
                    return make_error(fmt::format("{}: nodes[{}] has a child index out of range", subject, i));
                const std::size_t ci = c.get<std::size_t>();
                if (parent[ci] != -1 || ci == i)
                    return make_error(fmt::format("{}: node {} has more than one parent or is its own child (the hierarchy must be a tree)", subject, ci));
                parent[ci] = int(i);
            }
        }
        // With one parent each, a cycle is a loop of parent links: walk up from each node, bounded.
        for (std::size_t i = 0; i < nodes.size(); ++i) {
            int p = parent[i];
            for (int depth = 0; p != -1; ++depth) {
                if (p == int(i)) return make_error(fmt::format("{}: node hierarchy has a cycle through node {}", subject, i));
                if (depth > kMaxNodeDepth)
                    return make_error(fmt::format("{}: node hierarchy deeper than {} levels", subject, kMaxNodeDepth));
                p = parent[std::size_t(p)];
            }
        }
    }
    return Ok{};
}

struct FsContext {
    fs::path folder;
    const LoadOptions* options;
    std::string subject;
    std::string error;  // the first refused read, reported instead of tinygltf's wording
};

bool fs_exists(const std::string& path, void*) {
    std::error_code ec;
    return fs::is_regular_file(path, ec);
}
// tinygltf's default expands with wordexp (shell syntax in a file name); take names literally.
std::string fs_expand(const std::string& path, void*) { return path; }
bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
    auto* ctx = static_cast<FsContext*>(user);
    // tinygltf hands over the folder joined with the URI; confine what is relative to the folder.
    const fs::path rel = fs::path(path).lexically_relative(ctx->folder);
    Result<fs::path> p = resolve_path(ctx->folder, ctx->folder, rel.empty() ? path : rel.string(),
                                      ctx->options->allow_outside_paths, ctx->subject);
    Result<std::string> bytes = p ? read_file(*p, ctx->subject) : Result<std::string>(p.error());
    if (!bytes) {
        if (ctx->error.empty()) ctx->error = bytes.error().message;
        if (err) *err += bytes.error().message;
        return false;
    }
    out->assign(bytes->begin(), bytes->end());
    return true;
}
bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err = "writing is not allowed while loading";
    return false;
}

struct ImageContext {
    int max_texture_size;
    std::string subject;
    std::string error;
};

bool load_image(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
                const unsigned char* bytes, int size, void* user) {
    auto* ctx = static_cast<ImageContext*>(user);
    const std::string name = image->name.empty() ? fmt::format("images[{}]", index) : image->name;
    Result<Texture> t = decode_image(std::span(bytes, std::size_t(std::max(size, 0))), name, ctx->max_texture_size, ctx->subject);
    if (!t) {
        if (ctx->error.empty()) ctx->error = t.error().message;
        if (err) *err += t.error().message;
        return false;
    }
    image->width = t->width;
    image->height = t->height;
    image->component = 4;
    image->bits = 8;
    image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    image->image = std::move(t->rgba8);
    return true;
}

// An accessor's elements, bounds-checked: element i starts at data + i * stride.
struct View {
    const unsigned char* data = nullptr;
    std::size_t count = 0, stride = 0;
    int component_type = 0, components = 0;
    bool normalized = false;
};

Result<View> accessor_view(const tinygltf::Model& model, int index, std::size_t max_count, const std::string& subject) {
    if (index < 0 || std::size_t(index) >= model.accessors.size())
        return make_error(fmt::format("{}: accessor index {} out of range", subject, index));
    const tinygltf::Accessor& a = model.accessors[std::size_t(index)];
    const std::string where = fmt::format("{}: accessors[{}]", subject, index);
    if (a.sparse.isSparse) return make_error(where + ": sparse accessors are not supported");
    if (a.bufferView < 0 || std::size_t(a.bufferView) >= model.bufferViews.size())
        return make_error(where + ": missing or out-of-range bufferView");
    const tinygltf::BufferView& bv = model.bufferViews[std::size_t(a.bufferView)];
    if (bv.buffer < 0 || std::size_t(bv.buffer) >= model.buffers.size())
        return make_error(where + ": buffer view refers to a missing buffer");
    const tinygltf::Buffer& buf = model.buffers[std::size_t(bv.buffer)];
    std::uint64_t view_end = 0;
    if (__builtin_add_overflow(std::uint64_t(bv.byteOffset), std::uint64_t(bv.byteLength), &view_end) || view_end > buf.data.size())
        return make_error(fmt::format("{}: buffer view {} runs past the end of its buffer ({} bytes)", where, a.bufferView, buf.data.size()));
    const int comp_size = tinygltf::GetComponentSizeInBytes(std::uint32_t(a.componentType));
    const int comps = tinygltf::GetNumComponentsInType(std::uint32_t(a.type));
    if (comp_size <= 0 || comps <= 0) return make_error(where + ": unknown component type or element type");
    const std::uint64_t elem = std::uint64_t(comp_size) * std::uint64_t(comps);
    const std::uint64_t stride = bv.byteStride ? std::uint64_t(bv.byteStride) : elem;
    if (stride < elem || stride > 252) return make_error(fmt::format("{}: byte stride {} is invalid for {}-byte elements", where, stride, elem));
    if (a.count == 0) return make_error(where + ": count is 0");
    if (a.count > max_count) return make_error(fmt::format("{}: count {} exceeds the limit {} (from max_triangles)", where, a.count, max_count));
    // byteOffset + stride * (count - 1) + elem <= byteLength, without overflow.
    std::uint64_t span = 0, end = 0;
    if (__builtin_mul_overflow(stride, std::uint64_t(a.count - 1), &span) || __builtin_add_overflow(span, elem, &span) ||
        __builtin_add_overflow(span, std::uint64_t(a.byteOffset), &end) || end > bv.byteLength)
        return make_error(fmt::format("{}: {} elements run past the end of buffer view {} ({} bytes)", where, a.count, a.bufferView, bv.byteLength));
    View v;
    v.data = buf.data.data() + bv.byteOffset + a.byteOffset;
    v.count = a.count;
    v.stride = std::size_t(stride);
    v.component_type = a.componentType;
    v.components = comps;
    v.normalized = a.normalized;
    return v;
}

template <class T>
T load_raw(const unsigned char* p) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return v;
}

// Reads component c of element i as float (normalised integers mapped to [0, 1]).
float component(const View& v, std::size_t i, int c) {
    const unsigned char* p = v.data + i * v.stride;
    switch (v.component_type) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: return load_raw<float>(p + 4 * c);
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return float(p[c]) / (v.normalized ? 255.0f : 1.0f);
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
            return float(load_raw<std::uint16_t>(p + 2 * c)) / (v.normalized ? 65535.0f : 1.0f);
        default: return 0.0f;  // refused by the callers' type checks
    }
}

Result<std::vector<glm::vec3>> read_vec3(const tinygltf::Model& model, int index, std::size_t max_count, const std::string& subject) {
    Result<View> v = accessor_view(model, index, max_count, subject);
    if (!v) return v.error();
    if (v->component_type != TINYGLTF_COMPONENT_TYPE_FLOAT || v->components != 3)
        return make_error(fmt::format("{}: accessors[{}] must be VEC3 of FLOAT", subject, index));
    std::vector<glm::vec3> out(v->count);
    for (std::size_t i = 0; i < v->count; ++i) out[i] = {component(*v, i, 0), component(*v, i, 1), component(*v, i, 2)};
    return out;
}

struct Instance {
    int node;
    glm::dmat4 world;
    int depth;
};

glm::dmat4 local_transform(const tinygltf::Node& n) {
    if (n.matrix.size() == 16) {
        glm::dmat4 m;
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) m[c][r] = n.matrix[std::size_t(c * 4 + r)];  // column-major, like glm
        return m;
    }
    glm::dmat4 m(1.0);
    if (n.translation.size() == 3) m = glm::translate(m, glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
    if (n.rotation.size() == 4)
        m *= glm::mat4_cast(glm::normalize(glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2])));
    if (n.scale.size() == 3) m = glm::scale(m, glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
    return m;
}

bool finite_matrix(const glm::dmat4& m) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!std::isfinite(m[c][r])) return false;
    return true;
}

}  // namespace

Result<Scene> load_gltf(const fs::path& file, const LoadOptions& options) {
    const std::string subject = file.string();
    Result<std::string> bytes = read_file(file, subject);
    if (!bytes) return bytes.error();
    std::string ext = file.extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    const bool binary = ext == ".glb";
    std::string json_text;
    if (binary) {
        Result<std::string> chunk = glb_json_chunk(*bytes, subject);
        if (!chunk) return chunk.error();
        json_text = std::move(*chunk);
    } else {
        json_text = *bytes;
    }
    const fs::path folder = file.parent_path().empty() ? fs::path(".") : file.parent_path();
    try {
        const json doc = json::parse(json_text);
        if (Status st = check_document(doc, folder, options, subject); !st) return st.error();
    } catch (const json::exception& e) {
        const std::string what = e.what();
        return make_error(fmt::format("{}: invalid glTF JSON ({})", subject, what.substr(0, what.find('\n'))));
    }

    tinygltf::TinyGLTF loader;
    FsContext fs_ctx{folder, &options, subject, {}};
    loader.SetFsCallbacks(tinygltf::FsCallbacks{&fs_exists, &fs_expand, &fs_read, &fs_write, &fs_ctx});
    ImageContext image_ctx{options.max_texture_size, subject, {}};
    loader.SetImageLoader(&load_image, &image_ctx);
    tinygltf::Model model;
    std::string err, warn;
    bool ok = false;
    try {
        const std::string base = folder.string();
        ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes->data()),
                                                  unsigned(bytes->size()), base)
                    : loader.LoadASCIIFromString(&model, &err, &warn, json_text.data(), unsigned(json_text.size()), base);
    } catch (const std::exception& e) {
        return make_error(fmt::format("{}: cannot load glTF ({})", subject, e.what()));
    }
    if (!fs_ctx.error.empty()) return make_error(fs_ctx.error);
    if (!image_ctx.error.empty()) return make_error(image_ctx.error);
    if (!ok) {
        std::string first = err.substr(0, err.find('\n'));
        while (!first.empty() && (first.back() == '\r' || first.back() == ' ')) first.pop_back();
        if (first.size() > 200) first = first.substr(0, 200) + "...";  // tinygltf quotes whole data URIs
        return make_error(fmt::format("{}: cannot load glTF ({})", subject, first.empty() ? "unknown error" : first));
    }

    Scene scene;
    for (std::size_t i = 0; i < model.images.size(); ++i) {
        Texture t;
        t.name = model.images[i].name.empty() ? (model.images[i].uri.rfind("data:", 0) == 0 ? fmt::format("images[{}]", i) : model.images[i].uri)
                                              : model.images[i].name;
        t.width = model.images[i].width;
        t.height = model.images[i].height;
        t.rgba8 = std::move(model.images[i].image);
        if (t.rgba8.size() != std::size_t(t.width) * std::size_t(t.height) * 4)
            return make_error(fmt::format("{}: image {} ('{}') could not be loaded", subject, i,
                                          model.images[i].uri.substr(0, std::min<std::size_t>(model.images[i].uri.size(), 80))));
        scene.textures.push_back(std::move(t));
    }
    for (std::size_t i = 0; i < model.materials.size(); ++i) {
        const tinygltf::Material& gm = model.materials[i];
        Material m;
        m.name = gm.name.empty() ? fmt::format("material{}", i) : gm.name;
        const auto& f = gm.pbrMetallicRoughness.baseColorFactor;
        if (f.size() >= 3) m.albedo = glm::vec3(float(f[0]), float(f[1]), float(f[2]));
        const int tex = gm.pbrMetallicRoughness.baseColorTexture.index;
        if (tex >= 0) {
            if (std::size_t(tex) >= model.textures.size() || model.textures[std::size_t(tex)].source < 0 ||
                std::size_t(model.textures[std::size_t(tex)].source) >= scene.textures.size())
                return make_error(fmt::format("{}: materials[{}] refers to a missing texture or image", subject, i));
            m.albedo_texture = model.textures[std::size_t(tex)].source;
        }
        float strength = 1.0f;
        auto ext_it = gm.extensions.find("KHR_materials_emissive_strength");
        if (ext_it != gm.extensions.end() && ext_it->second.Has("emissiveStrength") &&
            ext_it->second.Get("emissiveStrength").IsNumber())
            strength = float(ext_it->second.Get("emissiveStrength").GetNumberAsDouble());
        if (gm.emissiveFactor.size() == 3)
            m.emission = strength * glm::vec3(float(gm.emissiveFactor[0]), float(gm.emissiveFactor[1]), float(gm.emissiveFactor[2]));
        scene.materials.push_back(std::move(m));
    }
    // glTF's default material for primitives without one.
    const std::uint32_t default_material = std::uint32_t(scene.materials.size());
    scene.materials.push_back(Material{"default", glm::vec3(config::kDefaultAlbedo), -1, {}});

    // Roots: the chosen scene's nodes, or every parentless node when the file has no scenes.
    std::vector<int> roots;
    if (!model.scenes.empty()) {
        const int si = model.defaultScene >= 0 ? model.defaultScene : 0;
        if (std::size_t(si) >= model.scenes.size()) return make_error(fmt::format("{}: default scene {} out of range", subject, si));
        roots = model.scenes[std::size_t(si)].nodes;
    } else {
        std::vector<bool> child(model.nodes.size(), false);
        for (const tinygltf::Node& n : model.nodes)
            for (int c : n.children) child[std::size_t(c)] = true;
        for (std::size_t i = 0; i < model.nodes.size(); ++i)
            if (!child[i]) roots.push_back(int(i));
    }
    std::vector<bool> visited(model.nodes.size(), false);
    std::vector<Instance> stack;
    for (auto it = roots.rbegin(); it != roots.rend(); ++it) {
        if (*it < 0 || std::size_t(*it) >= model.nodes.size()) return make_error(fmt::format("{}: scene node {} out of range", subject, *it));
        stack.push_back({*it, glm::dmat4(1.0), 0});
    }
    const std::size_t max_vertices = std::min<std::size_t>(std::numeric_limits<std::uint32_t>::max(), 3 * options.max_triangles + 3);
    std::size_t triangles = 0;
    while (!stack.empty()) {
        const Instance inst = stack.back();
        stack.pop_back();
        if (visited[std::size_t(inst.node)])
            return make_error(fmt::format("{}: node {} is reached twice (the hierarchy must be a tree)", subject, inst.node));
        visited[std::size_t(inst.node)] = true;
        if (inst.depth > kMaxNodeDepth) return make_error(fmt::format("{}: node hierarchy deeper than {} levels", subject, kMaxNodeDepth));
        const tinygltf::Node& node = model.nodes[std::size_t(inst.node)];
        const glm::dmat4 world = inst.world * local_transform(node);
        if (!finite_matrix(world)) return make_error(fmt::format("{}: node {} has a NaN or infinite transform", subject, inst.node));
        for (auto c = node.children.rbegin(); c != node.children.rend(); ++c) stack.push_back({*c, world, inst.depth + 1});

        if (node.mesh >= 0) {
            if (std::size_t(node.mesh) >= model.meshes.size()) return make_error(fmt::format("{}: node {} mesh index out of range", subject, inst.node));
            const tinygltf::Mesh& gmesh = model.meshes[std::size_t(node.mesh)];
            const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(glm::dmat3(world)));
            const bool mirrored = glm::determinant(glm::dmat3(world)) < 0.0;
            for (std::size_t pi = 0; pi < gmesh.primitives.size(); ++pi) {
                const tinygltf::Primitive& prim = gmesh.primitives[pi];
                const std::string where = fmt::format("{}: meshes[{}].primitives[{}]", subject, node.mesh, pi);
                if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
                    prim.mode != TINYGLTF_MODE_TRIANGLE_FAN) {
                    scene.warnings.push_back(fmt::format("{}: mode {} (points or lines) skipped", where, prim.mode));
                    continue;
                }
                auto pos_it = prim.attributes.find("POSITION");
                if (pos_it == prim.attributes.end()) return make_error(where + ": no POSITION attribute");
                Mesh mesh;
                mesh.name = gmesh.name.empty() ? fmt::format("mesh{}", node.mesh) : gmesh.name;
                if (gmesh.primitives.size() > 1) mesh.name += fmt::format(":{}", pi);
                Result<std::vector<glm::vec3>> pos = read_vec3(model, pos_it->second, max_vertices, subject);
                if (!pos) return pos.error();
                mesh.positions = std::move(*pos);
                auto nrm_it = prim.attributes.find("NORMAL");
                if (nrm_it != prim.attributes.end()) {
                    Result<std::vector<glm::vec3>> nrm = read_vec3(model, nrm_it->second, max_vertices, subject);
                    if (!nrm) return nrm.error();
                    if (nrm->size() != mesh.positions.size()) return make_error(where + ": NORMAL and POSITION counts differ");
                    mesh.normals = std::move(*nrm);
                }
                auto uv_it = prim.attributes.find("TEXCOORD_0");
                if (uv_it != prim.attributes.end()) {
                    Result<View> uv = accessor_view(model, uv_it->second, max_vertices, subject);
                    if (!uv) return uv.error();
                    const bool float_or_unorm = uv->component_type == TINYGLTF_COMPONENT_TYPE_FLOAT ||
                                                (uv->normalized && (uv->component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                                                                    uv->component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT));
                    if (uv->components != 2 || !float_or_unorm) return make_error(where + ": TEXCOORD_0 must be VEC2 of FLOAT or normalized integers");
                    if (uv->count != mesh.positions.size()) return make_error(where + ": TEXCOORD_0 and POSITION counts differ");
                    mesh.uvs.resize(uv->count);
                    for (std::size_t i = 0; i < uv->count; ++i) mesh.uvs[i] = {component(*uv, i, 0), component(*uv, i, 1)};
                }
                std::vector<std::uint32_t> order;
                if (prim.indices >= 0) {
                    Result<View> idx = accessor_view(model, prim.indices, 3 * options.max_triangles + 2, subject);
                    if (!idx) return idx.error();
                    if (idx->components != 1) return make_error(where + ": indices must be SCALAR");
                    order.resize(idx->count);
                    for (std::size_t i = 0; i < idx->count; ++i) {
                        const unsigned char* p = idx->data + i * idx->stride;
                        switch (idx->component_type) {
                            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: order[i] = p[0]; break;
                            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: order[i] = load_raw<std::uint16_t>(p); break;
                            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: order[i] = load_raw<std::uint32_t>(p); break;
                            default: return make_error(where + ": indices must be unsigned byte, short or int");
                        }
                        if (order[i] >= mesh.positions.size())
                            return make_error(fmt::format("{}: index {} out of range ({} vertices)", where, order[i], mesh.positions.size()));
                    }
                } else {
                    order.resize(mesh.positions.size());
                    for (std::size_t i = 0; i < order.size(); ++i) order[i] = std::uint32_t(i);
                }
                if (prim.mode == TINYGLTF_MODE_TRIANGLES) {
                    if (order.size() % 3 != 0) return make_error(fmt::format("{}: {} indices is not a multiple of 3", where, order.size()));
                    mesh.indices = std::move(order);
                } else {
                    for (std::size_t i = 2; i < order.size(); ++i) {
                        const bool fan = prim.mode == TINYGLTF_MODE_TRIANGLE_FAN;
                        const std::uint32_t a = fan ? order[0] : order[i - 2];
                        // Strips alternate winding; swapping every other triangle keeps them all facing one way.
                        const std::uint32_t b = !fan && (i % 2 == 1) ? order[i] : order[i - 1];
                        const std::uint32_t c = !fan && (i % 2 == 1) ? order[i - 1] : order[i];
                        mesh.indices.insert(mesh.indices.end(), {a, b, c});
                    }
                }
                triangles += mesh.triangle_count();
                if (triangles > options.max_triangles)
                    return make_error(fmt::format("{}: more than {} triangles (max_triangles)", subject, options.max_triangles));
                for (glm::vec3& p : mesh.positions) p = glm::vec3(world * glm::dvec4(glm::dvec3(p), 1.0));
                for (glm::vec3& n : mesh.normals) {
                    const glm::dvec3 t = normal_matrix * glm::dvec3(n);
                    const double len = glm::length(t);
                    n = len > 0.0 ? glm::vec3(t / len) : glm::vec3(0.0f);
                }
                if (mirrored)
                    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) std::swap(mesh.indices[t + 1], mesh.indices[t + 2]);
                if (prim.material >= 0 && std::size_t(prim.material) >= model.materials.size())
                    return make_error(fmt::format("{}: material index {} out of range", where, prim.material));
                mesh.material = prim.material >= 0 ? std::uint32_t(prim.material) : default_material;
                scene.meshes.push_back(std::move(mesh));
            }
        }

        if (node.camera >= 0) {
            if (std::size_t(node.camera) >= model.cameras.size()) return make_error(fmt::format("{}: node {} camera index out of range", subject, inst.node));
            const tinygltf::Camera& gc = model.cameras[std::size_t(node.camera)];
            if (gc.type != "perspective") {
                scene.warnings.push_back(fmt::format("{}: camera {} ('{}') is not perspective; skipped", subject, node.camera, gc.type));
            } else {
                Camera c;
                c.name = !gc.name.empty() ? gc.name : !node.name.empty() ? node.name : fmt::format("camera{}", node.camera);
                c.eye = glm::vec3(world * glm::dvec4(0, 0, 0, 1));
                c.target = glm::vec3(world * glm::dvec4(0, 0, -1, 1));
                c.up = glm::vec3(glm::normalize(glm::dmat3(world) * glm::dvec3(0, 1, 0)));
                c.fov_y_deg = float(glm::degrees(gc.perspective.yfov));
                scene.cameras.push_back(c);
            }
        }

        auto light_ext = node.extensions.find("KHR_lights_punctual");
        if (light_ext != node.extensions.end() && light_ext->second.Has("light")) {
            const tinygltf::Value& li = light_ext->second.Get("light");
            const int index = li.IsNumber() ? int(li.GetNumberAsDouble()) : -1;
            if (index < 0 || std::size_t(index) >= model.lights.size())
                return make_error(fmt::format("{}: node {} light index out of range", subject, inst.node));
            const tinygltf::Light& gl = model.lights[std::size_t(index)];
            if (gl.type != "point" && gl.type != "spot") {
                scene.warnings.push_back(fmt::format("{}: light {} of type '{}' is not supported; skipped", subject, index, gl.type));
            } else {
                Light l;
                l.name = gl.name.empty() ? fmt::format("light{}", index) : gl.name;
                l.type = gl.type == "spot" ? LightType::Spot : LightType::Point;
                const glm::vec3 colour = gl.color.size() == 3 ? glm::vec3(float(gl.color[0]), float(gl.color[1]), float(gl.color[2])) : glm::vec3(1.0f);
                l.intensity = colour * float(gl.intensity);  // 1 cd read as 1 W/sr (docs/units.md)
                l.position = glm::vec3(world * glm::dvec4(0, 0, 0, 1));
                const glm::dvec3 axis = glm::dmat3(world) * glm::dvec3(0, 0, -1);
                l.direction = glm::length(axis) > 0.0 ? glm::vec3(glm::normalize(axis)) : glm::vec3(0, 0, -1);
                if (l.type == LightType::Spot) {
                    l.inner_cone = float(gl.spot.innerConeAngle);
                    l.outer_cone = float(gl.spot.outerConeAngle);
                    if (!(l.inner_cone >= 0.0f && l.inner_cone < l.outer_cone && l.outer_cone <= 1.5707964f))
                        return make_error(fmt::format("{}: light {}: need 0 <= innerConeAngle < outerConeAngle <= pi/2", subject, index));
                }
                scene.lights.push_back(l);
            }
        }
    }
    add_emissive_mesh_lights(scene);
    return scene;
}

}  // namespace skelgi
