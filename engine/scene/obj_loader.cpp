// Wavefront OBJ + MTL through tinyobjloader. tinyobjloader parses; we triangulate (ear clipping: its own
// triangulation is a fan, wrong for the corridor's non-convex 12-gons), confine MTL and texture paths to
// the scene's folder, give materials that a file names but does not define the default albedo, and read MTL
// dissolve (d, Tr, map_d) as a cut-out (apply_dissolve).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>
#include <string_view>

#include <fmt/core.h>
#include <tiny_obj_loader.h>

#include "engine/scene/geometry.h"
#include "engine/scene/io.h"
#include "engine/scene/loaders.h"

namespace skelgi {
namespace {

namespace fs = std::filesystem;

// Reads MTL files for tinyobjloader: only inside the scene's folder, and afterwards adds a default
// material for every `usemtl` name no MTL defined, so the name survives (JSON overrides select by name).
class ConfinedMtlReader : public tinyobj::MaterialReader {
public:
    ConfinedMtlReader(fs::path folder, const LoadOptions& options, std::string subject, std::vector<std::string> used)
        : folder_(std::move(folder)), options_(options), subject_(std::move(subject)), used_(std::move(used)) {}

    bool operator()(const std::string& mat_id, std::vector<tinyobj::material_t>* materials,
                    std::map<std::string, int>* mat_map, std::string* warn, std::string*) override {
        bool loaded = false;
        if (mat_id != kNoMtl) {
            Result<fs::path> path = resolve_path(folder_, folder_, mat_id, options_.allow_outside_paths, subject_);
            if (!path) {
                if (fatal.empty()) fatal = path.error().message;
            } else {
                Result<std::string> text = read_file(*path, subject_);
                if (text) {
                    std::istringstream in(*text);
                    std::string mtl_warn, mtl_err;
                    tinyobj::LoadMtl(mat_map, materials, &in, &mtl_warn, &mtl_err);
                    loaded = true;
                } else if (warn) {
                    *warn += "missing MTL '" + mat_id + "'\n";
                }
            }
        }
        for (const std::string& name : used_) {
            if (mat_map->count(name)) continue;
            tinyobj::material_t m{};  // value-initialised: the struct has no constructor
            m.name = name;
            for (int c = 0; c < 3; ++c) m.diffuse[c] = config::kDefaultAlbedo;
            m.dissolve = 1.0;  // opaque (value-initialised it would read d = 0: cut out whole)
            (*mat_map)[name] = int(materials->size());
            materials->push_back(m);
        }
        return loaded;
    }

    // An OBJ that uses materials without any mtllib still needs the defaults: it is given this name.
    static constexpr const char* kNoMtl = "<skelgi:no-mtllib>";
    std::string fatal;  // a refused path: the load fails even though tinyobjloader carries on

private:
    fs::path folder_;
    const LoadOptions& options_;
    std::string subject_;
    std::vector<std::string> used_;
};

struct ObjDirectives {
    std::vector<std::string> used_materials;
    bool has_mtllib = false;
    long long vertices = 0, normals = 0, texcoords = 0;  // seen so far (relative indices count back from here)
    std::string error;  // the first malformed line
};

// tinyobjloader converts face indices with atoi (overflow is undefined, 4294967295 becomes -1, a valid
// relative index): check each one against the counts seen so far.
void check_face(const std::string& line, std::size_t from, std::size_t line_no, ObjDirectives& d) {
    std::size_t pos = from;
    while (d.error.empty()) {
        pos = line.find_first_not_of(" \t\r", pos);
        if (pos == std::string::npos) return;
        const std::size_t end = std::min(line.find_first_of(" \t\r", pos), line.size());
        std::size_t part_start = pos;
        for (int part = 0; part < 3 && part_start <= end; ++part) {
            std::size_t part_end = std::min(line.find('/', part_start), end);
            if (part_end > part_start) {
                long long index = 0;
                const auto [ptr, ec] = std::from_chars(line.data() + part_start, line.data() + part_end, index);
                const long long count = part == 0 ? d.vertices : part == 1 ? d.texcoords : d.normals;
                const char* what = part == 0 ? "vertex" : part == 1 ? "texture-coordinate" : "normal";
                if (ec != std::errc() || ptr != line.data() + part_end) {
                    d.error = fmt::format("line {}: face {} index '{}' is not an integer", line_no, what,
                                          line.substr(part_start, std::min<std::size_t>(part_end - part_start, 40)));
                    return;
                }
                if (index == 0 || index > count || index < -count) {
                    d.error = fmt::format("line {}: face {} index {} out of range ({} defined)", line_no, what, index, count);
                    return;
                }
            } else if (part == 0) {
                d.error = fmt::format("line {}: face corner without a vertex index", line_no);
                return;
            }
            part_start = part_end + 1;
        }
        pos = end;
    }
}

bool starts_with_keyword(const std::string& line, std::size_t i, std::string_view keyword) {
    return line.compare(i, keyword.size(), keyword) == 0 && i + keyword.size() < line.size() &&
           (line[i + keyword.size()] == ' ' || line[i + keyword.size()] == '\t');
}

// tinyobjloader reads a malformed or non-finite number as 0 without a word, so vertex data is checked
// here first; this pass also collects the material names and whether an mtllib line exists.
ObjDirectives scan_directives(const std::string& text) {
    ObjDirectives d;
    std::size_t line_start = 0;
    for (std::size_t line_no = 1; line_start < text.size(); ++line_no) {
        std::size_t line_end = text.find('\n', line_start);
        if (line_end == std::string::npos) line_end = text.size();
        const std::string line = text.substr(line_start, line_end - line_start);
        line_start = line_end + 1;
        const std::size_t i = line.find_first_not_of(" \t");
        if (i == std::string::npos) continue;
        if (starts_with_keyword(line, i, "mtllib")) d.has_mtllib = true;
        if (starts_with_keyword(line, i, "usemtl")) {
            const std::size_t a = line.find_first_not_of(" \t", i + 6);
            const std::size_t b = line.find_last_not_of(" \t\r");
            if (a != std::string::npos) d.used_materials.push_back(line.substr(a, b - a + 1));
        }
        if (!d.error.empty()) continue;
        if (starts_with_keyword(line, i, "f")) {
            check_face(line, i + 1, line_no, d);
            continue;
        }
        const bool v = starts_with_keyword(line, i, "v"), vn = starts_with_keyword(line, i, "vn"),
                   vt = starts_with_keyword(line, i, "vt");
        if (!v && !vn && !vt) continue;
        (v ? d.vertices : vn ? d.normals : d.texcoords) += 1;
        std::size_t pos = line.find_first_of(" \t", i);
        int numbers = 0;
        while (true) {
            pos = line.find_first_not_of(" \t\r", pos);
            if (pos == std::string::npos) break;
            const std::size_t end = std::min(line.find_first_of(" \t\r", pos), line.size());
            double value = 0.0;
            const auto [ptr, ec] = std::from_chars(line.data() + pos, line.data() + end, value);
            if (ec == std::errc::result_out_of_range) {
                d.error = fmt::format("line {}: vertex coordinate is NaN or infinite", line_no);
                break;
            }
            if (ec != std::errc() || ptr != line.data() + end) {
                d.error = fmt::format("line {}: '{}' is not a number", line_no, line.substr(pos, std::min<std::size_t>(end - pos, 40)));
                break;
            }
            if (!std::isfinite(value) || std::abs(value) > 3.4e38) {
                d.error = fmt::format("line {}: vertex coordinate is NaN or infinite", line_no);
                break;
            }
            ++numbers;
            pos = end;
        }
        if (d.error.empty() && numbers < (vt ? 1 : 3)) d.error = fmt::format("line {}: too few coordinates", line_no);
    }
    return d;
}

struct VertexKey {
    int v, vt, vn;
    bool operator==(const VertexKey&) const = default;
};
// Open addressing with linear probing: the node-based std::unordered_map spent a quarter of a 1M-triangle
// load in allocation and cache misses.
class VertexTable {
public:
    // The value stored for `key`, inserting `fresh` when absent; .second tells whether it was inserted.
    std::pair<std::uint32_t, bool> find_or_insert(VertexKey key, std::uint32_t fresh) {
        if (2 * (size_ + 1) > keys_.size()) grow();
        std::size_t i = hash(key) & (keys_.size() - 1);
        while (keys_[i].v != kEmpty) {
            if (keys_[i] == key) return {values_[i], false};
            i = (i + 1) & (keys_.size() - 1);
        }
        keys_[i] = key;
        values_[i] = fresh;
        ++size_;
        return {fresh, true};
    }

private:
    static constexpr int kEmpty = -1;  // never a vertex index (checked non-negative before lookup)
    static std::size_t hash(const VertexKey& k) {
        std::uint64_t h = std::uint64_t(std::uint32_t(k.v)) * 0x9E3779B97F4A7C15ull;
        h ^= std::uint64_t(std::uint32_t(k.vt)) * 0xC2B2AE3D27D4EB4Full;
        h ^= std::uint64_t(std::uint32_t(k.vn)) * 0x165667B19E3779F9ull;
        return std::size_t(h ^ (h >> 32));
    }
    void grow() {
        std::vector<VertexKey> old_keys = std::move(keys_);
        std::vector<std::uint32_t> old_values = std::move(values_);
        keys_.assign(std::max<std::size_t>(64, 2 * old_keys.size()), VertexKey{kEmpty, 0, 0});
        values_.assign(keys_.size(), 0);
        size_ = 0;
        for (std::size_t i = 0; i < old_keys.size(); ++i)
            if (old_keys[i].v != kEmpty) find_or_insert(old_keys[i], old_values[i]);
    }
    std::vector<VertexKey> keys_;
    std::vector<std::uint32_t> values_;
    std::size_t size_ = 0;
};

// One output mesh per (OBJ group, material): a mesh has one material, and a group may switch mid-way.
struct MeshBuilder {
    Mesh mesh;
    VertexTable vertices;
    bool all_normals = true, all_uvs = true;
};

// MTL dissolve (docs/scenes.md "OBJ + MTL"): a material with d < 1 (tinyobjloader reads `Tr` as 1 - d
// when no `d` is given) or a map_d becomes a cut-out, masked at 0.5 with alpha = d times map_d's value, as
// glTF's BLEND is read. map_d is folded into the alpha channel of the material's one texture (alpha.h).
//
// The mask images map_d names, decoded once per resolved path (nullopt: missing or undecodable, warned once).
using AlphaMaps = std::map<std::string, std::optional<Texture>>;

// A map_d texel's value in [0, 255]: the channel -imfchan names (r, g, b, l for luminance); by default
// (tinyobjloader's 'm') the image's alpha channel when it has one that is not all opaque (an RGBA map_d,
// often the map_Kd file itself, as Blender writes it), else its luminance (a grey mask, as most MTL files
// carry).
std::vector<std::uint8_t> mask_values(const Texture& t, char channel) {
    const std::size_t n = std::size_t(t.width) * std::size_t(t.height);
    bool has_alpha = false;
    for (std::size_t i = 0; i < n && !has_alpha; ++i) has_alpha = t.rgba8[4 * i + 3] != 255;
    std::vector<std::uint8_t> out(n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint8_t* p = &t.rgba8[4 * i];
        if (channel == 'r' || channel == 'g' || channel == 'b') {
            out[i] = p[channel == 'r' ? 0 : channel == 'g' ? 1 : 2];
        } else if (channel != 'l' && has_alpha) {
            out[i] = p[3];
        } else {
            out[i] = std::uint8_t(std::lround(0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]));
        }
    }
    return out;
}

// The material's texture with `mask` as its alpha (or opaque alpha when there is no mask), so that a
// map_Kd's own alpha never cuts: the size is the larger of the two per axis, each image read at the
// nearest texel to a texel centre (exact when each side is a multiple of the other's, as with powers of two).
Texture masked_texture(const Texture* colour, const std::vector<std::uint8_t>* mask, int mask_w, int mask_h,
                       std::string name) {
    Texture t;
    t.name = std::move(name);
    t.width = std::max(colour ? colour->width : 1, mask ? mask_w : 1);
    t.height = std::max(colour ? colour->height : 1, mask ? mask_h : 1);
    t.rgba8.resize(4 * std::size_t(t.width) * std::size_t(t.height));
    const auto at = [&](int x, int y, int w, int h) {
        const int sx = std::min(w - 1, int((std::int64_t(2 * x + 1) * w) / (2 * std::int64_t(t.width))));
        const int sy = std::min(h - 1, int((std::int64_t(2 * y + 1) * h) / (2 * std::int64_t(t.height))));
        return std::size_t(sy) * std::size_t(w) + std::size_t(sx);
    };
    for (int y = 0; y < t.height; ++y)
        for (int x = 0; x < t.width; ++x) {
            std::uint8_t* p = &t.rgba8[4 * (std::size_t(y) * std::size_t(t.width) + std::size_t(x))];
            if (colour) {
                const std::uint8_t* c = &colour->rgba8[4 * at(x, y, colour->width, colour->height)];
                p[0] = c[0], p[1] = c[1], p[2] = c[2];
            } else {
                p[0] = p[1] = p[2] = 255;  // white: the albedo is Kd
            }
            p[3] = mask ? (*mask)[at(x, y, mask_w, mask_h)] : 255;
        }
    return t;
}

Status apply_dissolve(Scene& scene, Material& mat, const tinyobj::material_t& m, const fs::path& folder,
                      const LoadOptions& options, const std::string& subject, AlphaMaps& maps) {
    const float d = float(m.dissolve);
    if (!std::isfinite(d) || d < 0.0f || d > 1.0f)
        return make_error(fmt::format("{}: material '{}' has dissolve {} outside [0, 1] (d, or 1 - Tr)", subject, m.name, d));
    const Texture* mask = nullptr;
    if (!m.alpha_texname.empty()) {
        Result<fs::path> path = resolve_path(folder, folder, m.alpha_texname, options.allow_outside_paths, subject);
        if (!path) return path.error();  // a path out of the scene's folder is refused, as for map_Kd
        const std::string key = path->string();
        auto it = maps.find(key);
        if (it == maps.end()) {
            std::optional<Texture> image;
            std::string why;
            Result<std::string> bytes = read_file(*path, subject);
            if (bytes) {
                bool over_limit = false;
                Result<Texture> t = decode_image(std::span(reinterpret_cast<const unsigned char*>(bytes->data()), bytes->size()),
                                                 key, options.max_texture_size, subject, &over_limit);
                if (!t && over_limit) return t.error();
                if (t) image = std::move(*t);
                else why = t.error().message;
            } else {
                why = bytes.error().message;
            }
            if (why.starts_with(subject + ": ")) why.erase(0, subject.size() + 2);
            if (!image)
                scene.warnings.push_back(fmt::format("{}: map_d '{}' is not read ({}); materials using it are cut out by d alone",
                                                     subject, m.alpha_texname, why));
            it = maps.emplace(key, std::move(image)).first;
        }
        if (it->second) mask = &*it->second;
    }
    if (d >= 1.0f && !mask) return Ok{};  // opaque
    mat.alpha_mode = AlphaMode::Mask;
    mat.alpha_cutoff = 0.5f;
    mat.alpha = d;
    if (d < 0.5f)
        scene.warnings.push_back(fmt::format("{}: material '{}' has dissolve {} (d, or 1 - Tr) below the cutoff 0.5: it is "
                                             "cut out whole", subject, m.name, d));
    if (!mask && mat.albedo_texture < 0) return Ok{};
    // One texture carries colour and alpha: combine (or strip map_Kd's own alpha when there is no map_d).
    const Texture* colour = mat.albedo_texture >= 0 ? &scene.textures[std::size_t(mat.albedo_texture)] : nullptr;
    const std::vector<std::uint8_t> values = mask ? mask_values(*mask, m.alpha_texopt.imfchan) : std::vector<std::uint8_t>{};
    const std::string name = fmt::format("{} with alpha {}:{}", colour ? colour->name : std::string("white"),
                                         mask ? mask->name : std::string("opaque"), mask ? m.alpha_texopt.imfchan : '-');
    for (std::size_t i = 0; i < scene.textures.size(); ++i)
        if (scene.textures[i].name == name) {
            mat.albedo_texture = int(i);
            return Ok{};
        }
    Texture t = masked_texture(colour, mask ? &values : nullptr, mask ? mask->width : 1, mask ? mask->height : 1, name);
    if (t.width > options.max_texture_size || t.height > options.max_texture_size)
        return make_error(fmt::format("{}: texture '{}' is {}x{} (max_texture_size is {} per side)", subject, name, t.width,
                                      t.height, options.max_texture_size));
    scene.textures.push_back(std::move(t));
    mat.albedo_texture = int(scene.textures.size() - 1);
    return Ok{};
}

}  // namespace

Result<Scene> load_obj(const fs::path& file, const LoadOptions& options) {
    const std::string subject = file.string();
    Result<std::string> text = read_file(file, subject);
    if (!text) return text.error();
    ObjDirectives directives = scan_directives(*text);
    if (!directives.error.empty()) return make_error(fmt::format("{}: {}", subject, directives.error));
    const fs::path folder = file.parent_path().empty() ? fs::path(".") : file.parent_path();

    std::string source = std::move(*text);
    if (!directives.has_mtllib && !directives.used_materials.empty())
        source = std::string("mtllib ") + ConfinedMtlReader::kNoMtl + "\n" + source;
    ConfinedMtlReader reader(folder, options, subject, directives.used_materials);
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warn, err;
    bool parsed = false;
    try {
        std::istringstream in(source);
        parsed = tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &in, &reader, /*triangulate=*/false);
    } catch (const std::exception& e) {
        return make_error(fmt::format("{}: cannot parse OBJ ({})", subject, e.what()));
    }
    if (!reader.fatal.empty()) return make_error(reader.fatal);
    if (!parsed) {
        std::string first = err.substr(0, err.find('\n'));
        return make_error(fmt::format("{}: cannot parse OBJ ({})", subject, first.empty() ? "unknown error" : first));
    }
    if (attrib.vertices.size() % 3 != 0 || attrib.normals.size() % 3 != 0 || attrib.texcoords.size() % 2 != 0)
        return make_error(fmt::format("{}: malformed vertex data", subject));
    const int nv = int(attrib.vertices.size() / 3), nn = int(attrib.normals.size() / 3),
              nt = int(attrib.texcoords.size() / 2);

    Scene scene;
    AlphaMaps alpha_maps;
    for (const tinyobj::material_t& m : materials) {
        Material mat;
        mat.name = m.name;
        mat.albedo = {m.diffuse[0], m.diffuse[1], m.diffuse[2]};
        mat.emission = {m.emission[0], m.emission[1], m.emission[2]};
        if (!m.diffuse_texname.empty()) {
            Result<fs::path> path = resolve_path(folder, folder, m.diffuse_texname, options.allow_outside_paths, subject);
            if (!path) return path.error();
            Result<int> tex = load_texture_file(scene, *path, options, subject);
            if (!tex) return tex.error();
            mat.albedo_texture = *tex;
        }
        if (Status cut = apply_dissolve(scene, mat, m, folder, options, subject, alpha_maps); !cut) return cut.error();
        scene.materials.push_back(std::move(mat));
    }
    // Faces without a material (no usemtl, or a name no MTL defined) get the default material.
    const std::uint32_t default_material = std::uint32_t(scene.materials.size());
    scene.materials.push_back(Material{"default", glm::vec3(config::kDefaultAlbedo), -1, {}});

    std::size_t triangles = 0;
    for (const tinyobj::shape_t& shape : shapes) {
        const tinyobj::mesh_t& m = shape.mesh;
        std::size_t declared = 0;
        for (unsigned char n : m.num_face_vertices) declared += n;
        // tinyobjloader stores a face's vertex count in a byte: a longer polygon leaves the lists misaligned.
        if (declared != m.indices.size() || m.material_ids.size() != m.num_face_vertices.size())
            return make_error(fmt::format("{}: a polygon in group '{}' has more than 255 vertices (unsupported)", subject, shape.name));
        std::map<std::uint32_t, MeshBuilder> builders;
        std::vector<glm::dvec3> polygon;  // reused across faces
        std::vector<std::uint32_t> corner;
        std::size_t offset = 0;
        for (std::size_t f = 0; f < m.num_face_vertices.size(); ++f) {
            const std::size_t count = m.num_face_vertices[f];
            const int mat_id = m.material_ids[f];
            const std::uint32_t material =
                mat_id >= 0 && std::size_t(mat_id) < materials.size() ? std::uint32_t(mat_id) : default_material;
            MeshBuilder& b = builders[material];
            polygon.resize(count);
            corner.resize(count);
            for (std::size_t k = 0; k < count; ++k) {
                const tinyobj::index_t idx = m.indices[offset + k];
                if (idx.vertex_index < 0 || idx.vertex_index >= nv)
                    return make_error(fmt::format("{}: face vertex index {} out of range ({} vertices)", subject,
                                                  idx.vertex_index + 1, nv));
                if (idx.normal_index >= nn || idx.texcoord_index >= nt || idx.normal_index < -1 || idx.texcoord_index < -1)
                    return make_error(fmt::format("{}: face normal or texture-coordinate index out of range", subject));
                const VertexKey key{idx.vertex_index, idx.texcoord_index, idx.normal_index};
                const auto [vertex, inserted] = b.vertices.find_or_insert(key, std::uint32_t(b.mesh.positions.size()));
                if (inserted) {
                    const float* p = &attrib.vertices[3 * std::size_t(idx.vertex_index)];
                    b.mesh.positions.push_back({p[0], p[1], p[2]});
                    if (idx.normal_index >= 0) {
                        const float* n = &attrib.normals[3 * std::size_t(idx.normal_index)];
                        b.mesh.normals.push_back({n[0], n[1], n[2]});
                    } else {
                        b.all_normals = false;
                        b.mesh.normals.push_back(glm::vec3(0.0f));
                    }
                    if (idx.texcoord_index >= 0) {
                        const float* t = &attrib.texcoords[2 * std::size_t(idx.texcoord_index)];
                        // OBJ's v runs upwards; our textures store row 0 at the top (v = 0).
                        b.mesh.uvs.push_back({t[0], 1.0f - t[1]});
                    } else {
                        b.all_uvs = false;
                        b.mesh.uvs.push_back(glm::vec2(0.0f));
                    }
                }
                corner[k] = vertex;
                polygon[k] = glm::dvec3(b.mesh.positions[vertex]);
            }
            offset += count;
            if (count < 3) continue;  // points and lines carry no surface
            for (std::uint32_t local : triangulate_polygon(polygon)) b.mesh.indices.push_back(corner[local]);
            triangles += count - 2;
            if (triangles > options.max_triangles)
                return make_error(fmt::format("{}: more than {} triangles (max_triangles)", subject, options.max_triangles));
        }
        for (auto& [material, b] : builders) {
            if (b.mesh.indices.empty()) continue;
            if (!b.all_normals) b.mesh.normals.clear();
            if (!b.all_uvs) b.mesh.uvs.clear();
            b.mesh.material = material;
            b.mesh.name = builders.size() > 1 ? shape.name + ":" + scene.materials[material].name : shape.name;
            scene.meshes.push_back(std::move(b.mesh));
        }
    }
    add_emissive_mesh_lights(scene);
    return scene;
}

}  // namespace skelgi
