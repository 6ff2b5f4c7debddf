// The skelgi JSON scene file (docs/scenes.md): mesh files with transforms, material overrides by name,
// lights and named cameras. Unknown keys are errors, so a typo never silently drops a light.
#include <cmath>
#include <map>
#include <optional>
#include <set>

#include <fmt/core.h>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "engine/scene/geometry.h"
#include "engine/scene/io.h"
#include "engine/scene/loaders.h"

#ifndef SKELGI_DEFAULT_SHARED_SCENES
#define SKELGI_DEFAULT_SHARED_SCENES ""
#endif

namespace skelgi {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Reads typed values out of the document; the first problem is kept with the JSON path it occurred at.
struct Reader {
    std::string subject;
    std::string error;

    bool fail(const std::string& where, const std::string& problem) {
        if (error.empty()) error = fmt::format("{}: {}: {}", subject, where, problem);
        return false;
    }
    bool keys(const json& obj, const std::string& where, std::initializer_list<const char*> allowed) {
        if (!obj.is_object()) return fail(where, "expected an object");
        for (const auto& item : obj.items()) {
            bool known = false;
            for (const char* k : allowed) known = known || item.key() == k;
            if (!known) return fail(where, fmt::format("unknown key '{}'", item.key()));
        }
        return true;
    }
    bool number(const json& v, const std::string& where, double& out) {
        if (!v.is_number()) return fail(where, "expected a number");
        out = v.get<double>();
        if (!std::isfinite(out)) return fail(where, "number is not finite");
        return true;
    }
    bool number(const json& obj, const char* key, const std::string& where, float& out) {
        if (!obj.contains(key)) return true;  // optional: keep the default
        double d = 0.0;
        if (!number(obj[key], where + "." + key, d)) return false;
        out = float(d);
        return true;
    }
    bool vec3(const json& v, const std::string& where, glm::vec3& out) {
        if (!v.is_array() || v.size() != 3) return fail(where, "expected an array of 3 numbers");
        for (int i = 0; i < 3; ++i) {
            double d = 0.0;
            if (!number(v[std::size_t(i)], where, d)) return false;
            out[i] = float(d);
        }
        return true;
    }
    // Colours may be written as one number (grey) or three.
    bool colour(const json& v, const std::string& where, glm::vec3& out) {
        if (v.is_number()) {
            double d = 0.0;
            if (!number(v, where, d)) return false;
            out = glm::vec3(float(d));
        } else if (!vec3(v, where, out)) {
            return false;
        }
        if (glm::any(glm::lessThan(out, glm::vec3(0.0f)))) return fail(where, "colour is negative");
        return true;
    }
    bool required_vec3(const json& obj, const char* key, const std::string& where, glm::vec3& out) {
        if (!obj.contains(key)) return fail(where, fmt::format("missing '{}'", key));
        return vec3(obj[key], where + "." + key, out);
    }
    bool string(const json& obj, const char* key, const std::string& where, std::string& out) {
        if (!obj.contains(key)) return true;
        if (!obj[key].is_string()) return fail(where + "." + key, "expected a string");
        out = obj[key].get<std::string>();
        return true;
    }
};

// One transform step: {"matrix": [16 numbers, row-major]} or any of translate / rotate / scale, which
// combine as translate * rotate * scale (scale first).
bool read_transform_step(Reader& r, const json& t, const std::string& where, glm::dmat4& out) {
    if (!r.keys(t, where, {"matrix", "translate", "rotate", "scale"})) return false;
    if (t.contains("matrix")) {
        if (t.size() != 1) return r.fail(where, "'matrix' cannot be combined with translate/rotate/scale");
        const json& m = t["matrix"];
        if (!m.is_array() || m.size() != 16) return r.fail(where + ".matrix", "expected 16 numbers (row-major)");
        glm::dmat4 mat(1.0);
        for (int row = 0; row < 4; ++row)
            for (int col = 0; col < 4; ++col)
                if (!r.number(m[std::size_t(row * 4 + col)], where + ".matrix", mat[col][row])) return false;
        if (mat[0][3] != 0.0 || mat[1][3] != 0.0 || mat[2][3] != 0.0 || mat[3][3] != 1.0)
            return r.fail(where + ".matrix", "last row must be 0 0 0 1 (affine)");
        out = mat;
        return true;
    }
    glm::dmat4 m(1.0);
    if (t.contains("translate")) {
        glm::vec3 v;
        if (!r.vec3(t["translate"], where + ".translate", v)) return false;
        m = glm::translate(m, glm::dvec3(v));
    }
    if (t.contains("rotate")) {
        const json& rot = t["rotate"];
        const std::string w = where + ".rotate";
        if (!r.keys(rot, w, {"axis", "degrees"})) return false;
        glm::vec3 axis;
        double degrees = 0.0;
        if (!r.required_vec3(rot, "axis", w, axis)) return false;
        if (!rot.contains("degrees")) return r.fail(w, "missing 'degrees'");
        if (!r.number(rot["degrees"], w + ".degrees", degrees)) return false;
        if (!(glm::length(axis) > 0.0f)) return r.fail(w + ".axis", "axis is zero");
        m = glm::rotate(m, glm::radians(degrees), glm::normalize(glm::dvec3(axis)));
    }
    if (t.contains("scale")) {
        glm::vec3 s;
        if (t["scale"].is_number()) {
            double d = 0.0;
            if (!r.number(t["scale"], where + ".scale", d)) return false;
            s = glm::vec3(float(d));
        } else if (!r.vec3(t["scale"], where + ".scale", s)) {
            return false;
        }
        m = glm::scale(m, glm::dvec3(s));
    }
    out = m;
    return true;
}

// A transform is one step or an array of steps applied in order (the first applies first).
bool read_transform(Reader& r, const json& t, const std::string& where, glm::dmat4& out) {
    out = glm::dmat4(1.0);
    if (t.is_array()) {
        for (std::size_t i = 0; i < t.size(); ++i) {
            glm::dmat4 step;
            if (!read_transform_step(r, t[i], fmt::format("{}[{}]", where, i), step)) return false;
            out = step * out;
        }
    } else if (!read_transform_step(r, t, where, out)) {
        return false;
    }
    const double det = glm::determinant(glm::dmat3(out));
    if (!(std::abs(det) > 1e-30) || !std::isfinite(det)) return r.fail(where, "transform is singular");
    return true;
}

void transform_mesh(Mesh& m, const glm::dmat4& xf) {
    const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(glm::dmat3(xf)));
    for (glm::vec3& p : m.positions) p = glm::vec3(xf * glm::dvec4(glm::dvec3(p), 1.0));
    for (glm::vec3& n : m.normals) {
        const glm::dvec3 t = normal_matrix * glm::dvec3(n);
        const double len = glm::length(t);
        n = len > 0.0 ? glm::vec3(t / len) : n;
    }
    // A mirroring transform reverses the winding; swap it back so the front stays the normals' side.
    if (glm::determinant(glm::dmat3(xf)) < 0.0)
        for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) std::swap(m.indices[t + 1], m.indices[t + 2]);
}

struct MaterialOverride {
    std::optional<glm::vec3> albedo, emission;
    std::optional<std::string> texture;  // a path as written (resolved like mesh paths)
    std::optional<AlphaMode> alpha_mode;
    std::optional<float> alpha, alpha_cutoff;
};

}  // namespace

Result<Scene> load_json_scene(const fs::path& file, const LoadOptions& options) {
    const std::string subject = file.string();
    Result<std::string> text = read_file(file, subject);
    if (!text) return text.error();
    json doc;
    try {
        doc = json::parse(*text);
    } catch (const json::exception& e) {
        std::string what = e.what();
        return make_error(fmt::format("{}: invalid JSON ({})", subject, what.substr(0, what.find('\n'))));
    }
    Reader r{subject, {}};
    const auto failed = [&]() { return make_error(r.error); };
    if (!r.keys(doc, "scene", {"meshes", "materials", "lights", "cameras", "comment"})) return failed();

    const fs::path folder = file.parent_path().empty() ? fs::path(".") : file.parent_path();
    const fs::path shared_root =
        options.shared_root.empty() ? fs::path(SKELGI_DEFAULT_SHARED_SCENES) : options.shared_root;
    // "shared:<path>" is relative to (and confined to) the shared scenes folder; anything else to the
    // JSON file's folder.
    const auto resolve = [&](const std::string& ref, const std::string& where) -> Result<fs::path> {
        const std::string where_subject = fmt::format("{}: {}", subject, where);
        if (ref.rfind("shared:", 0) == 0) {
            if (shared_root.empty()) return make_error(where_subject + ": no shared scenes folder is configured");
            return resolve_path(shared_root, shared_root, ref.substr(7), options.allow_outside_paths, where_subject);
        }
        return resolve_path(folder, folder, ref, options.allow_outside_paths, where_subject);
    };

    // Material definitions and overrides, by name.
    std::map<std::string, MaterialOverride> overrides;
    if (doc.contains("materials")) {
        const json& mats = doc["materials"];
        if (!mats.is_object()) return make_error(subject + ": materials: expected an object of name -> material");
        for (const auto& item : mats.items()) {
            const std::string where = "materials." + item.key();
            if (!r.keys(item.value(), where, {"albedo", "emission", "albedo_texture", "alpha", "alpha_mode", "alpha_cutoff"}))
                return failed();
            MaterialOverride o;
            glm::vec3 c;
            if (item.value().contains("albedo")) {
                if (!r.colour(item.value()["albedo"], where + ".albedo", c)) return failed();
                if (glm::any(glm::greaterThan(c, glm::vec3(1.0f))))
                    return make_error(fmt::format("{}: {}.albedo: reflectance above 1", subject, where));
                o.albedo = c;
            }
            if (item.value().contains("emission")) {
                if (!r.colour(item.value()["emission"], where + ".emission", c)) return failed();
                o.emission = c;
            }
            std::string tex;
            if (!r.string(item.value(), "albedo_texture", where, tex)) return failed();
            if (!tex.empty()) o.texture = tex;
            // Cut-out surfaces (engine/scene/alpha.h), as glTF's alphaMode / alphaCutoff / factor alpha.
            std::string mode;
            if (!r.string(item.value(), "alpha_mode", where, mode)) return failed();
            if (mode == "opaque") o.alpha_mode = AlphaMode::Opaque;
            else if (mode == "mask") o.alpha_mode = AlphaMode::Mask;
            else if (mode == "blend") o.alpha_mode = AlphaMode::Blend;
            else if (item.value().contains("alpha_mode"))
                return make_error(fmt::format("{}: {}.alpha_mode: '{}' (expected opaque, mask or blend)", subject, where, mode));
            for (const char* key : {"alpha", "alpha_cutoff"}) {
                if (!item.value().contains(key)) continue;
                float v = 0.0f;
                if (!r.number(item.value(), key, where, v)) return failed();
                if (v < 0.0f || v > 1.0f) return make_error(fmt::format("{}: {}.{}: expected 0..1", subject, where, key));
                (std::string(key) == "alpha" ? o.alpha : o.alpha_cutoff) = v;
            }
            overrides[item.key()] = o;
        }
    }

    Scene scene;
    std::map<std::string, std::uint32_t> assigned;  // per-mesh "material" names -> scene material
    if (!doc.contains("meshes") || !doc["meshes"].is_array() || doc["meshes"].empty())
        return make_error(subject + ": meshes: expected a non-empty array");
    std::vector<Camera> file_cameras;  // from glTF files: after the JSON's own, whose first is the default
    std::size_t triangles = 0;
    for (std::size_t i = 0; i < doc["meshes"].size(); ++i) {
        const json& entry = doc["meshes"][i];
        const std::string where = fmt::format("meshes[{}]", i);
        if (!r.keys(entry, where, {"path", "transform", "material", "name"})) return failed();
        std::string path_text, material_name, name;
        if (!r.string(entry, "path", where, path_text) || !r.string(entry, "material", where, material_name) ||
            !r.string(entry, "name", where, name))
            return failed();
        if (path_text.empty()) return make_error(fmt::format("{}: {}: missing 'path'", subject, where));
        glm::dmat4 xf(1.0);
        if (entry.contains("transform") && !read_transform(r, entry["transform"], where + ".transform", xf)) return failed();
        Result<fs::path> path = resolve(path_text, where + ".path");
        if (!path) return path.error();
        std::string ext = path->extension().string();
        for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
        LoadOptions sub_options = options;
        sub_options.max_triangles = options.max_triangles - triangles;
        Result<Scene> sub = make_error(std::string());
        if (ext == ".obj") {
            sub = load_obj(*path, sub_options);
        } else if (ext == ".gltf" || ext == ".glb") {
            sub = load_gltf(*path, sub_options);
        } else {
            return make_error(fmt::format("{}: {}.path: '{}' is not an .obj, .gltf or .glb file", subject, where, path_text));
        }
        // The mesh file's own error names the mesh file; prefix the scene file that referenced it.
        if (!sub) return make_error(fmt::format("{}: {}: {}", subject, where, sub.error().message));
        if (Status st = finalize_scene(*sub, sub_options, path->string()); !st)
            return make_error(fmt::format("{}: {}: {}", subject, where, st.error().message));
        triangles += sub->triangle_count();

        const std::uint32_t mat_base = std::uint32_t(scene.materials.size());
        const int tex_base = int(scene.textures.size());
        for (Material& m : sub->materials) {
            if (m.albedo_texture >= 0) m.albedo_texture += tex_base;
            scene.materials.push_back(std::move(m));
        }
        for (Texture& t : sub->textures) scene.textures.push_back(std::move(t));
        std::uint32_t forced = 0;
        if (!material_name.empty()) {
            if (!overrides.count(material_name))
                return make_error(fmt::format("{}: {}.material: '{}' is not defined in 'materials'", subject, where, material_name));
            auto [it, inserted] = assigned.try_emplace(material_name, std::uint32_t(scene.materials.size()));
            if (inserted) scene.materials.push_back(Material{material_name, glm::vec3(config::kDefaultAlbedo), -1, {}});
            forced = it->second;
        }
        for (Mesh& m : sub->meshes) {
            transform_mesh(m, xf);
            m.material = material_name.empty() ? m.material + mat_base : forced;
            if (!name.empty()) m.name = sub->meshes.size() > 1 ? name + ":" + m.name : name;
            scene.meshes.push_back(std::move(m));
        }
        for (Light& l : sub->lights) {
            if (l.type == LightType::Area) continue;  // re-derived below, after material overrides
            l.position = glm::vec3(xf * glm::dvec4(glm::dvec3(l.position), 1.0));
            l.direction = glm::vec3(glm::normalize(glm::dmat3(xf) * glm::dvec3(l.direction)));
            scene.lights.push_back(l);
        }
        for (Camera& c : sub->cameras) {
            c.eye = glm::vec3(xf * glm::dvec4(glm::dvec3(c.eye), 1.0));
            c.target = glm::vec3(xf * glm::dvec4(glm::dvec3(c.target), 1.0));
            c.up = glm::vec3(glm::normalize(glm::dmat3(xf) * glm::dvec3(c.up)));
            file_cameras.push_back(c);
        }
    }

    // Lights written in the file.
    if (doc.contains("lights")) {
        if (!doc["lights"].is_array()) return make_error(subject + ": lights: expected an array");
        for (std::size_t i = 0; i < doc["lights"].size(); ++i) {
            const json& e = doc["lights"][i];
            const std::string where = fmt::format("lights[{}]", i);
            std::string type;
            if (!e.is_object()) return make_error(fmt::format("{}: {}: expected an object", subject, where));
            if (!r.string(e, "type", where, type)) return failed();
            Light l;
            l.name = fmt::format("light{}", i);
            if (type == "point" || type == "spot") {
                const bool spot = type == "spot";
                if (spot ? !r.keys(e, where, {"type", "name", "position", "intensity", "direction", "inner_cone_deg", "outer_cone_deg"})
                         : !r.keys(e, where, {"type", "name", "position", "intensity"}))
                    return failed();
                l.type = spot ? LightType::Spot : LightType::Point;
                if (!r.string(e, "name", where, l.name) || !r.required_vec3(e, "position", where, l.position)) return failed();
                if (!e.contains("intensity")) return make_error(fmt::format("{}: {}: missing 'intensity'", subject, where));
                if (!r.colour(e["intensity"], where + ".intensity", l.intensity)) return failed();
                if (spot) {
                    float inner = 0.0f, outer = 45.0f;
                    if (!r.required_vec3(e, "direction", where, l.direction) ||
                        !r.number(e, "inner_cone_deg", where, inner) || !r.number(e, "outer_cone_deg", where, outer))
                        return failed();
                    if (!(glm::length(l.direction) > 0.0f))
                        return make_error(fmt::format("{}: {}.direction: zero vector", subject, where));
                    if (!(inner >= 0.0f && inner <= outer && outer > 0.0f && outer <= 90.0f))
                        return make_error(fmt::format("{}: {}: need 0 <= inner_cone_deg <= outer_cone_deg <= 90", subject, where));
                    l.direction = glm::normalize(l.direction);
                    l.inner_cone = glm::radians(inner);
                    l.outer_cone = glm::radians(outer);
                }
                scene.lights.push_back(l);
            } else if (type == "sun") {
                if (!r.keys(e, where, {"type", "name", "direction", "irradiance", "angular_radius_deg"})) return failed();
                l.type = LightType::Directional;
                float radius_deg = 0.0f;
                if (!r.string(e, "name", where, l.name) || !r.required_vec3(e, "direction", where, l.direction) ||
                    !r.number(e, "angular_radius_deg", where, radius_deg))
                    return failed();
                if (!e.contains("irradiance")) return make_error(fmt::format("{}: {}: missing 'irradiance'", subject, where));
                if (!r.colour(e["irradiance"], where + ".irradiance", l.intensity)) return failed();
                if (!(glm::length(l.direction) > 0.0f))
                    return make_error(fmt::format("{}: {}.direction: zero vector", subject, where));
                if (!(radius_deg >= 0.0f && glm::radians(radius_deg) <= config::kMaxSunAngularRadius))
                    return make_error(fmt::format("{}: {}: need 0 <= angular_radius_deg <= {:.4g}", subject, where,
                                                  glm::degrees(config::kMaxSunAngularRadius)));
                l.direction = glm::normalize(l.direction);
                l.angular_radius = glm::radians(radius_deg);
                scene.lights.push_back(l);
            } else if (type == "quad") {
                if (!r.keys(e, where, {"type", "name", "corner", "edge_u", "edge_v", "radiance", "albedo"})) return failed();
                glm::vec3 corner, eu, ev, radiance, albedo(config::kDefaultAlbedo);
                if (!r.string(e, "name", where, l.name) || !r.required_vec3(e, "corner", where, corner) ||
                    !r.required_vec3(e, "edge_u", where, eu) || !r.required_vec3(e, "edge_v", where, ev))
                    return failed();
                if (!e.contains("radiance")) return make_error(fmt::format("{}: {}: missing 'radiance'", subject, where));
                if (!r.colour(e["radiance"], where + ".radiance", radiance)) return failed();
                if (e.contains("albedo") && !r.colour(e["albedo"], where + ".albedo", albedo)) return failed();
                const glm::vec3 n = face_normal(corner, corner + eu, corner + eu + ev);
                if (n == glm::vec3(0.0f))
                    return make_error(fmt::format("{}: {}: edge_u and edge_v are parallel or zero", subject, where));
                // The quad's front (the emitting side) is cross(edge_u, edge_v).
                Mesh quad;
                quad.name = l.name;
                quad.positions = {corner, corner + eu, corner + eu + ev, corner + ev};
                quad.normals.assign(4, n);
                quad.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
                quad.indices = {0, 1, 2, 0, 2, 3};
                quad.material = std::uint32_t(scene.materials.size());
                scene.materials.push_back(Material{l.name, albedo, -1, radiance});
                scene.meshes.push_back(std::move(quad));
            } else {
                return make_error(fmt::format("{}: {}.type: '{}' (expected point, spot, sun or quad)", subject, where, type));
            }
        }
    }

    // Overrides apply to every material of that name, whichever file it came from.
    std::set<std::string> used_overrides;
    for (Material& m : scene.materials) {
        auto it = overrides.find(m.name);
        if (it == overrides.end()) continue;
        used_overrides.insert(m.name);
        if (it->second.albedo) m.albedo = *it->second.albedo;
        if (it->second.emission) m.emission = *it->second.emission;
        if (it->second.alpha_mode) m.alpha_mode = *it->second.alpha_mode;
        if (it->second.alpha) m.alpha = *it->second.alpha;
        if (it->second.alpha_cutoff) m.alpha_cutoff = *it->second.alpha_cutoff;
        if (it->second.texture) {
            Result<fs::path> p = resolve(*it->second.texture, "materials." + m.name + ".albedo_texture");
            if (!p) return p.error();
            Result<int> t = load_texture_file(scene, *p, options, subject);
            if (!t) return t.error();
            m.albedo_texture = *t;
            if (!it->second.albedo) m.albedo = glm::vec3(1.0f);  // the texture is the reflectance
        }
    }
    for (const auto& [name, o] : overrides)
        if (!used_overrides.count(name))
            return make_error(fmt::format("{}: materials.{}: no mesh uses a material of that name", subject, name));

    // One area light per emissive mesh (after overrides: an override can make a mesh emit or stop).
    add_emissive_mesh_lights(scene);

    if (doc.contains("cameras")) {
        if (!doc["cameras"].is_array()) return make_error(subject + ": cameras: expected an array");
        std::set<std::string> names;
        for (std::size_t i = 0; i < doc["cameras"].size(); ++i) {
            const json& e = doc["cameras"][i];
            const std::string where = fmt::format("cameras[{}]", i);
            if (!r.keys(e, where, {"name", "eye", "target", "up", "fov"})) return failed();
            Camera c;
            c.name = i == 0 ? "default" : fmt::format("camera{}", i);
            if (!r.string(e, "name", where, c.name) || !r.required_vec3(e, "eye", where, c.eye) ||
                !r.required_vec3(e, "target", where, c.target))
                return failed();
            if (e.contains("up") && !r.vec3(e["up"], where + ".up", c.up)) return failed();
            if (!r.number(e, "fov", where, c.fov_y_deg)) return failed();
            if (!names.insert(c.name).second)
                return make_error(fmt::format("{}: {}: duplicate camera name '{}'", subject, where, c.name));
            if (!(glm::length(glm::cross(c.target - c.eye, c.up)) > 0.0f))
                return make_error(fmt::format("{}: {}: up is zero or parallel to the view direction", subject, where));
            scene.cameras.push_back(c);
        }
    }
    for (Camera& c : file_cameras) scene.cameras.push_back(std::move(c));
    return scene;
}

}  // namespace skelgi
