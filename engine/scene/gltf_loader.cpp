// glTF 2.0 (.gltf, .glb) through tinygltf. tinygltf trusts its input in places (GLB chunk lengths, URIs,
// node graphs), so the file is checked first: the GLB container, every URI (confined to the file's folder,
// data URIs base64), the node graph (indices in range, one parent per node, no cycles). Then every
// accessor is bounds-checked with overflow-safe arithmetic before anything is read or allocated.
// What is valid but unsupported is dropped with one warning instead: an image that is missing, remote or
// undecodable (its materials keep their colour factor), a buffer no view reads. Images are read here, not by
// tinygltf, so that each of those cases has its own message.
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <string_view>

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
// An accessor without a buffer view costs no file bytes: this bounds what a few bytes of JSON can allocate.
constexpr std::uint64_t kMaxMaterializedBytes = std::uint64_t(256) << 20;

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

// JSON has one number type: 1024.0 is the integer 1024 (glTF's schema checks "integer" by value), but
// tinygltf and the size checks below read only numbers written without a fraction. Every float with an exact
// integer value becomes an integer; to every reader of a float field the value is unchanged.
void normalize_integers(json& root) {
    std::vector<json*> stack{&root};
    while (!stack.empty()) {
        json* node = stack.back();
        stack.pop_back();
        if (node->is_structured()) {
            for (json& child : *node) stack.push_back(&child);
        } else if (node->is_number_float()) {
            const double v = node->get<double>();
            if (v == std::floor(v) && v >= -9.2e18 && v <= 1.8e19) {
                if (v >= 0) *node = std::uint64_t(v);
                else *node = std::int64_t(v);
            }
        }
    }
}

// "http" of "http://host/x.png"; empty for data URIs and relative paths. One letter before the colon is a
// Windows drive, which resolve_path refuses as an absolute path.
std::string uri_scheme(const std::string& uri) {
    if (uri.rfind("data:", 0) == 0) return {};
    const std::size_t colon = uri.find(':');
    if (colon != std::string::npos && uri.find('/') > colon && colon > 1) return uri.substr(0, colon);
    return {};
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
            if (!uri_scheme(uri).empty()) continue;  // not a file: prepare_buffers and read_image decide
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
    // tinygltf reads the sparse fields as int, so a negative or huge value would wrap.
    if (doc.contains("accessors"))
        for (std::size_t i = 0; i < doc["accessors"].size(); ++i) {
            const json& a = doc["accessors"][i];
            if (!a.contains("sparse")) continue;
            const json& sp = a["sparse"];
            const auto field_ok = [](const json& o, const char* part, const char* field) {
                const json* at = part ? (o.contains(part) && o[part].is_object() ? &o[part] : nullptr) : &o;
                if (!at) return false;
                if (!at->contains(field)) return std::strcmp(field, "byteOffset") == 0;
                return (*at)[field].is_number_unsigned() && (*at)[field].get<std::uint64_t>() <= 0x7fffffffu;
            };
            const std::pair<const char*, const char*> fields[] = {{nullptr, "count"},          {"indices", "bufferView"},
                                                                  {"indices", "byteOffset"},   {"indices", "componentType"},
                                                                  {"values", "bufferView"},    {"values", "byteOffset"}};
            if (!sp.is_object()) return make_error(fmt::format("{}: accessors[{}].sparse is not an object", subject, i));
            for (const auto& [part, field] : fields)
                if (!field_ok(sp, part, field))
                    return make_error(fmt::format("{}: accessors[{}].sparse{}{}.{} is missing or not a non-negative integer", subject,
                                                  i, part ? "." : "", part ? part : "", field));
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

// Buffers that are valid but cannot or need not be read: one that no buffer view uses is replaced by one
// zero byte (a warning when it could not have been read: no uri outside a .glb's first buffer, or a remote
// URI); one that a view uses but that has no uri or a remote URI is refused.
Status prepare_buffers(json& doc, bool binary, std::vector<std::string>& warnings, const std::string& subject) {
    if (!doc.contains("buffers")) return Ok{};
    json& buffers = doc["buffers"];
    std::vector<int> user(buffers.size(), -1);  // a buffer view that reads each buffer
    if (doc.contains("bufferViews"))
        for (std::size_t v = doc["bufferViews"].size(); v-- > 0;) {
            const json& view = doc["bufferViews"][v];
            if (view.contains("buffer") && view["buffer"].get<std::uint64_t>() < buffers.size())
                user[std::size_t(view["buffer"].get<std::uint64_t>())] = int(v);
        }
    for (std::size_t i = 0; i < buffers.size(); ++i) {
        json& b = buffers[i];
        const bool glb_chunk = binary && i == 0 && !b.contains("uri");
        if (glb_chunk) continue;
        const std::string uri = b.contains("uri") ? b["uri"].get<std::string>() : std::string();
        const std::string scheme = uri_scheme(uri);
        std::string unreadable;
        if (!b.contains("uri")) unreadable = binary ? "has no uri (only the first buffer of a .glb may leave it out)" : "has no uri";
        else if (!scheme.empty()) unreadable = fmt::format("has a URI of scheme '{}', which is not supported", scheme);
        if (user[i] >= 0) {
            if (!unreadable.empty())
                return make_error(fmt::format("{}: buffers[{}] {}, and bufferViews[{}] reads it", subject, i, unreadable, user[i]));
            continue;
        }
        if (!unreadable.empty()) warnings.push_back(fmt::format("{}: buffers[{}] {}; no buffer view reads it, so it is ignored", subject, i, unreadable));
        b = json{{"byteLength", 1}, {"uri", "data:application/octet-stream;base64,AA=="}};
    }
    return Ok{};
}

// Standard base64 (RFC 4648, '=' padding optional); nullopt on any other character.
std::optional<std::vector<unsigned char>> decode_base64(std::string_view text) {
    std::vector<unsigned char> out;
    out.reserve(text.size() / 4 * 3);
    std::uint32_t acc = 0;
    int bits = 0;
    std::size_t pad = 0;
    for (const char ch : text) {
        int v = -1;
        if (ch >= 'A' && ch <= 'Z') v = ch - 'A';
        else if (ch >= 'a' && ch <= 'z') v = ch - 'a' + 26;
        else if (ch >= '0' && ch <= '9') v = ch - '0' + 52;
        else if (ch == '+') v = 62;
        else if (ch == '/') v = 63;
        else if (ch == '=') { ++pad; continue; }
        if (v < 0 || pad > 0) return std::nullopt;
        acc = (acc << 6) | std::uint32_t(v);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out.push_back(static_cast<unsigned char>((acc >> bits) & 0xFFu));
        }
    }
    if (pad > 2) return std::nullopt;
    return out;
}

// An accessor's elements, bounds-checked: element i starts at data + i * stride. An accessor without a buffer
// view (all zeros) or with sparse substitutions is materialised, tightly packed, in `owned`.
struct View {
    const unsigned char* data = nullptr;
    std::size_t count = 0, stride = 0;
    int component_type = 0, components = 0;
    bool normalized = false;
    std::shared_ptr<std::vector<unsigned char>> owned;
};

// Bytes [offset, offset + length) of buffer view `index`, checked against the view and its buffer.
Result<const unsigned char*> view_bytes(const tinygltf::Model& model, int index, std::uint64_t offset, std::uint64_t length,
                                        const std::string& where) {
    if (index < 0 || std::size_t(index) >= model.bufferViews.size())
        return make_error(fmt::format("{}: buffer view {} out of range", where, index));
    const tinygltf::BufferView& bv = model.bufferViews[std::size_t(index)];
    if (bv.buffer < 0 || std::size_t(bv.buffer) >= model.buffers.size())
        return make_error(where + ": buffer view refers to a missing buffer");
    const tinygltf::Buffer& buf = model.buffers[std::size_t(bv.buffer)];
    std::uint64_t view_end = 0, end = 0;
    if (__builtin_add_overflow(std::uint64_t(bv.byteOffset), std::uint64_t(bv.byteLength), &view_end) || view_end > buf.data.size())
        return make_error(fmt::format("{}: buffer view {} runs past the end of its buffer ({} bytes)", where, index, buf.data.size()));
    if (__builtin_add_overflow(offset, length, &end) || end > bv.byteLength)
        return make_error(fmt::format("{}: {} bytes at offset {} run past the end of buffer view {} ({} bytes)", where, length, offset,
                                      index, bv.byteLength));
    return buf.data.data() + bv.byteOffset + offset;
}

// Applies an accessor's sparse substitutions to its tightly packed elements in `dense`.
Status apply_sparse(const tinygltf::Model& model, const tinygltf::Accessor& a, std::uint64_t elem, std::vector<unsigned char>& dense,
                    const std::string& where) {
    const auto& sp = a.sparse;
    const std::uint64_t n = std::uint64_t(sp.count);
    if (n == 0 || n > a.count) return make_error(fmt::format("{}: sparse count {} is not in [1, count {}]", where, sp.count, a.count));
    const int isize = tinygltf::GetComponentSizeInBytes(std::uint32_t(sp.indices.componentType));
    if (sp.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && sp.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        sp.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        return make_error(where + ": sparse indices must be unsigned byte, short or int");
    Result<const unsigned char*> idx = view_bytes(model, sp.indices.bufferView, std::uint64_t(sp.indices.byteOffset), n * std::uint64_t(isize), where + " sparse indices");
    if (!idx) return idx.error();
    Result<const unsigned char*> val = view_bytes(model, sp.values.bufferView, std::uint64_t(sp.values.byteOffset), n * elem, where + " sparse values");
    if (!val) return val.error();
    std::uint64_t previous = 0;
    for (std::uint64_t k = 0; k < n; ++k) {
        std::uint64_t at = 0;
        const unsigned char* p = *idx + k * std::uint64_t(isize);
        if (isize == 1) at = p[0];
        else if (isize == 2) { std::uint16_t v; std::memcpy(&v, p, 2); at = v; }
        else { std::uint32_t v; std::memcpy(&v, p, 4); at = v; }
        if (at >= a.count || (k > 0 && at <= previous))
            return make_error(fmt::format("{}: sparse index {} is out of range or not increasing", where, at));
        previous = at;
        std::memcpy(dense.data() + at * elem, *val + k * elem, std::size_t(elem));
    }
    return Ok{};
}

Result<View> accessor_view(const tinygltf::Model& model, int index, std::size_t max_count, const std::string& subject) {
    if (index < 0 || std::size_t(index) >= model.accessors.size())
        return make_error(fmt::format("{}: accessor index {} out of range", subject, index));
    const tinygltf::Accessor& a = model.accessors[std::size_t(index)];
    const std::string where = fmt::format("{}: accessors[{}]", subject, index);
    const int comp_size = tinygltf::GetComponentSizeInBytes(std::uint32_t(a.componentType));
    const int comps = tinygltf::GetNumComponentsInType(std::uint32_t(a.type));
    if (comp_size <= 0 || comps <= 0) return make_error(where + ": unknown component type or element type");
    const std::uint64_t elem = std::uint64_t(comp_size) * std::uint64_t(comps);
    if (a.count == 0) return make_error(where + ": count is 0");
    if (a.count > max_count) return make_error(fmt::format("{}: count {} exceeds the limit {} (from max_triangles)", where, a.count, max_count));
    View v;
    v.count = a.count;
    v.component_type = a.componentType;
    v.components = comps;
    v.normalized = a.normalized;
    if (a.bufferView >= 0) {
        if (std::size_t(a.bufferView) >= model.bufferViews.size()) return make_error(where + ": bufferView out of range");
        const tinygltf::BufferView& bv = model.bufferViews[std::size_t(a.bufferView)];
        const std::uint64_t stride = bv.byteStride ? std::uint64_t(bv.byteStride) : elem;
        if (stride < elem || stride > 252) return make_error(fmt::format("{}: byte stride {} is invalid for {}-byte elements", where, stride, elem));
        // stride * (count - 1) + elem bytes from byteOffset, without overflow.
        std::uint64_t span = 0;
        if (__builtin_mul_overflow(stride, std::uint64_t(a.count - 1), &span) || __builtin_add_overflow(span, elem, &span))
            return make_error(fmt::format("{}: {} elements run past the end of buffer view {}", where, a.count, a.bufferView));
        Result<const unsigned char*> bytes = view_bytes(model, a.bufferView, std::uint64_t(a.byteOffset), span, where);
        if (!bytes) return bytes.error();
        v.data = *bytes;
        v.stride = std::size_t(stride);
        if (!a.sparse.isSparse) return v;
    }
    // No buffer view: every element is zero (glTF 2.0, 3.6.2.3), then the sparse values replace some.
    if (a.bufferView < 0 && elem * a.count > kMaxMaterializedBytes)
        return make_error(fmt::format("{}: {} elements without a buffer view would take {} bytes (more than {})", where, a.count,
                                      elem * a.count, kMaxMaterializedBytes));
    v.owned = std::make_shared<std::vector<unsigned char>>(std::size_t(elem * a.count), static_cast<unsigned char>(0));
    if (v.data)
        for (std::size_t i = 0; i < a.count; ++i) std::memcpy(v.owned->data() + i * elem, v.data + i * v.stride, std::size_t(elem));
    if (a.sparse.isSparse)
        if (Status st = apply_sparse(model, a, elem, *v.owned, where); !st) return st.error();
    v.data = v.owned->data();
    v.stride = std::size_t(elem);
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

// The images materials use, read on first use (tinygltf is given the document without them). A missing,
// remote or undecodable image is dropped with one warning and reads as -1 (the material keeps its colour
// factor); a malformed one (a bad buffer view, neither uri nor bufferView) or one over max_texture_size is
// an error.
class ImageReader {
public:
    ImageReader(const json& images, const tinygltf::Model& model, const fs::path& folder, const LoadOptions& options,
                const std::string& subject, Scene& scene)
        : images_(images), model_(model), folder_(folder), options_(options), subject_(subject), scene_(scene),
          texture_(images.is_array() ? images.size() : 0, kNotRead) {}

    std::size_t size() const { return texture_.size(); }

    // Index into scene.textures, or -1 when the image was dropped.
    Result<int> texture(std::size_t i) {
        if (texture_[i] == kNotRead) {
            Result<int> t = read(i);
            if (!t) return t;
            texture_[i] = *t;
        }
        return texture_[i];
    }

private:
    static constexpr int kNotRead = -2;

    int drop(const std::string& why) {
        scene_.warnings.push_back(why + "; materials using it keep their colour factor");
        return -1;
    }

    Result<int> read(std::size_t i) {
        const json& image = images_[i];
        const std::string where = fmt::format("{}: images[{}]", subject_, i);
        if (!image.is_object()) return make_error(where + " is not an object");
        const std::string uri = image.contains("uri") && image["uri"].is_string() ? image["uri"].get<std::string>() : "";
        const std::string mime = image.contains("mimeType") && image["mimeType"].is_string() ? image["mimeType"].get<std::string>() : "";
        std::string name = image.contains("name") && image["name"].is_string() ? image["name"].get<std::string>() : "";
        if (name.empty()) name = !uri.empty() && uri.rfind("data:", 0) != 0 ? uri : fmt::format("images[{}]", i);
        std::vector<unsigned char> owned;
        std::span<const unsigned char> bytes;
        if (image.contains("uri") && image.contains("bufferView")) return make_error(where + " has both uri and bufferView");
        if (image.contains("bufferView")) {
            if (!image["bufferView"].is_number_unsigned()) return make_error(where + ".bufferView is not a non-negative integer");
            const std::uint64_t v = image["bufferView"].get<std::uint64_t>();
            if (v >= model_.bufferViews.size()) return make_error(fmt::format("{}: buffer view {} out of range", where, v));
            Result<const unsigned char*> at = view_bytes(model_, int(v), 0, model_.bufferViews[std::size_t(v)].byteLength, where);
            if (!at) return at.error();
            bytes = std::span(*at, model_.bufferViews[std::size_t(v)].byteLength);
        } else if (!image.contains("uri")) {
            return make_error(where + " has neither uri nor bufferView");
        } else if (uri.rfind("data:", 0) == 0) {
            const std::size_t comma = uri.find(";base64,");  // check_document refused data URIs without it
            std::optional<std::vector<unsigned char>> decoded = decode_base64(std::string_view(uri).substr(comma + 8));
            if (!decoded) return drop(fmt::format("{} ('{}'): data URI is not valid base64", where, name));
            owned = std::move(*decoded);
            bytes = owned;
        } else if (const std::string scheme = uri_scheme(uri); !scheme.empty()) {
            return drop(fmt::format("{} ('{}'): URI scheme '{}' not supported", where, uri.substr(0, 80), scheme));
        } else {
            Result<fs::path> path = resolve_path(folder_, folder_, percent_decode(uri), options_.allow_outside_paths, where);
            if (!path) return path.error();  // check_document already refused paths that leave the folder
            Result<std::string> file = read_file(*path, where);
            if (!file) return drop(file.error().message);
            owned.assign(file->begin(), file->end());
            bytes = owned;
        }
        bool over_limit = false;
        Result<Texture> t = decode_image(bytes, name, options_.max_texture_size, subject_, &over_limit);
        if (!t) {
            if (over_limit) return t.error();
            return drop(mime.empty() ? t.error().message : fmt::format("{} (mimeType {})", t.error().message, mime));
        }
        scene_.textures.push_back(std::move(*t));
        return int(scene_.textures.size() - 1);
    }

    const json& images_;
    const tinygltf::Model& model_;
    fs::path folder_;
    const LoadOptions& options_;
    const std::string& subject_;
    Scene& scene_;
    std::vector<int> texture_;
};

// The GLB container again with a new JSON chunk and the original BIN chunk (glb_json_chunk checked it).
std::string rebuild_glb(const std::string& original, const std::string& json_text) {
    const std::uint64_t json_len = read_u32(original, 12);
    const std::size_t bin_at = std::size_t(20 + ((json_len + 3) & ~std::uint64_t(3)));
    const std::size_t total = read_u32(original, 8);
    std::string padded = json_text;
    padded.append((4 - padded.size() % 4) % 4, ' ');
    const std::string rest = bin_at < total ? original.substr(bin_at, total - bin_at) : std::string();
    std::string out = original.substr(0, 12);
    const auto put = [&out](std::size_t at, std::uint32_t v) { std::memcpy(out.data() + at, &v, 4); };
    out.resize(20);
    put(8, std::uint32_t(20 + padded.size() + rest.size()));
    put(12, std::uint32_t(padded.size()));
    put(16, 0x4E4F534Au);
    out += padded;
    out += rest;
    return out;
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
    std::vector<std::string> warnings;
    json images;
    try {
        json doc = json::parse(json_text);
        normalize_integers(doc);
        if (Status st = check_document(doc, folder, options, subject); !st) return st.error();
        if (Status st = prepare_buffers(doc, binary, warnings, subject); !st) return st.error();
        if (doc.contains("images")) {
            images = std::move(doc["images"]);
            doc.erase("images");
        }
        json_text = doc.dump();
    } catch (const json::exception& e) {
        const std::string what = e.what();
        return make_error(fmt::format("{}: invalid glTF JSON ({})", subject, what.substr(0, what.find('\n'))));
    }
    if (binary) *bytes = rebuild_glb(*bytes, json_text);

    tinygltf::TinyGLTF loader;
    FsContext fs_ctx{folder, &options, subject, {}};
    loader.SetFsCallbacks(tinygltf::FsCallbacks{&fs_exists, &fs_expand, &fs_read, &fs_write, &fs_ctx});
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
    if (!ok) {
        std::string first = err.substr(0, err.find('\n'));
        while (!first.empty() && (first.back() == '\r' || first.back() == ' ')) first.pop_back();
        if (first.size() > 200) first = first.substr(0, 200) + "...";  // tinygltf quotes whole data URIs
        return make_error(fmt::format("{}: cannot load glTF ({})", subject, first.empty() ? "unknown error" : first));
    }

    Scene scene;
    scene.warnings = std::move(warnings);
    ImageReader image_reader(images, model, folder, options, subject, scene);
    std::vector<bool> texture_warned(model.textures.size(), false);
    for (std::size_t i = 0; i < model.materials.size(); ++i) {
        const tinygltf::Material& gm = model.materials[i];
        Material m;
        m.name = gm.name.empty() ? fmt::format("material{}", i) : gm.name;
        const auto& f = gm.pbrMetallicRoughness.baseColorFactor;
        if (f.size() >= 3) m.albedo = glm::vec3(float(f[0]), float(f[1]), float(f[2]));
        if (f.size() >= 4) m.alpha = float(f[3]);
        if (!std::isfinite(m.alpha) || m.alpha < 0.0f || m.alpha > 1.0f)
            return make_error(fmt::format("{}: materials[{}] baseColorFactor alpha {} is not in [0, 1]", subject, i, m.alpha));
        if (gm.alphaMode == "MASK") m.alpha_mode = AlphaMode::Mask;
        else if (gm.alphaMode == "BLEND") m.alpha_mode = AlphaMode::Blend;
        else if (gm.alphaMode != "OPAQUE")
            return make_error(fmt::format("{}: materials[{}] alphaMode \"{}\" is not OPAQUE, MASK or BLEND", subject, i,
                                          gm.alphaMode.substr(0, 40)));
        m.alpha_cutoff = float(gm.alphaCutoff);
        if (!std::isfinite(m.alpha_cutoff) || m.alpha_cutoff < 0.0f)
            return make_error(fmt::format("{}: materials[{}] alphaCutoff {} is negative or not finite", subject, i, gm.alphaCutoff));
        const int tex = gm.pbrMetallicRoughness.baseColorTexture.index;
        if (tex >= 0) {
            if (std::size_t(tex) >= model.textures.size() ||
                (model.textures[std::size_t(tex)].source >= 0 && std::size_t(model.textures[std::size_t(tex)].source) >= image_reader.size()))
                return make_error(fmt::format("{}: materials[{}] refers to a missing texture or image", subject, i));
            const tinygltf::Texture& gt = model.textures[std::size_t(tex)];
            if (gt.source < 0) {
                // No core image: only an extension's (EXT_texture_webp, KHR_texture_basisu), which is not read here.
                if (!texture_warned[std::size_t(tex)]) {
                    std::string extensions;
                    for (const auto& [name, value] : gt.extensions) extensions += (extensions.empty() ? "" : ", ") + name;
                    scene.warnings.push_back(fmt::format("{}: textures[{}] has no image in a supported format{}; materials using it "
                                                         "keep their colour factor", subject, tex,
                                                         extensions.empty() ? "" : " (only " + extensions + ")"));
                    texture_warned[std::size_t(tex)] = true;
                }
            } else {
                Result<int> t = image_reader.texture(std::size_t(gt.source));
                if (!t) return t.error();
                m.albedo_texture = *t;
            }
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
            if (gl.type != "point" && gl.type != "spot" && gl.type != "directional") {
                scene.warnings.push_back(fmt::format("{}: light {} of type '{}' is not supported; skipped", subject, index, gl.type));
            } else {
                Light l;
                l.name = gl.name.empty() ? fmt::format("light{}", index) : gl.name;
                l.type = gl.type == "spot" ? LightType::Spot : gl.type == "directional" ? LightType::Directional : LightType::Point;
                const glm::vec3 colour = gl.color.size() == 3 ? glm::vec3(float(gl.color[0]), float(gl.color[1]), float(gl.color[2])) : glm::vec3(1.0f);
                // 1 cd read as 1 W/sr, and a directional light's 1 lx as 1 W/m^2 (docs/units.md).
                l.intensity = colour * float(gl.intensity);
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
