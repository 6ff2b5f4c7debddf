#include "engine/scene/scene.h"

#include <algorithm>
#include <cmath>

#include <fmt/core.h>

#include "engine/scene/geometry.h"
#include "engine/scene/loaders.h"
#include "util/config.h"

namespace skelgi {

std::size_t Scene::triangle_count() const {
    std::size_t n = 0;
    for (const Mesh& m : meshes) n += m.triangle_count();
    return n;
}

Aabb Scene::bounds() const {
    Aabb box{glm::dvec3(INFINITY), glm::dvec3(-INFINITY)};
    const auto grow = [&](glm::vec3 p) {
        box.min = glm::min(box.min, glm::dvec3(p));
        box.max = glm::max(box.max, glm::dvec3(p));
    };
    for (const Mesh& m : meshes)
        for (const glm::vec3& p : m.positions) grow(p);
    return box;
}

const Camera* find_camera(const Scene& scene, std::string_view name) {
    for (const Camera& c : scene.cameras)
        if (c.name == name) return &c;
    return nullptr;
}

namespace {

bool finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

std::string lower_extension(const std::filesystem::path& p) {
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

// Loaders add fallback materials (per file, per JSON mesh) that may end up unused; drop them so material
// lists show what is drawn.
void remove_unused_materials(Scene& scene) {
    std::vector<std::uint32_t> remap(scene.materials.size(), ~0u);
    for (const Mesh& m : scene.meshes) remap[m.material] = 0;
    std::vector<Material> kept;
    for (std::size_t i = 0; i < scene.materials.size(); ++i) {
        if (remap[i] == ~0u) continue;
        remap[i] = std::uint32_t(kept.size());
        kept.push_back(std::move(scene.materials[i]));
    }
    scene.materials = std::move(kept);
    for (Mesh& m : scene.meshes) m.material = remap[m.material];
}

}  // namespace

Status finalize_scene(Scene& scene, const LoadOptions& options, const std::string& subject) {
    if (scene.materials.empty()) scene.materials.push_back(Material{"default", glm::vec3(config::kDefaultAlbedo), -1, {}});
    std::size_t total = 0;
    for (Mesh& m : scene.meshes) {
        const std::string where = m.name.empty() ? std::string() : fmt::format(" (mesh '{}')", m.name);
        if (m.indices.size() % 3 != 0)
            return make_error(fmt::format("{}: index count {} is not a multiple of 3{}", subject, m.indices.size(), where));
        for (const glm::vec3& p : m.positions)
            if (!finite(p)) return make_error(fmt::format("{}: vertex position is NaN or infinite{}", subject, where));
        const std::size_t count = m.positions.size();
        for (std::uint32_t i : m.indices)
            if (i >= count)
                return make_error(fmt::format("{}: index {} out of range ({} vertices){}", subject, i, count, where));
        if (m.material >= scene.materials.size())
            return make_error(fmt::format("{}: material index {} out of range{}", subject, m.material, where));
        if (!m.uvs.empty() && m.uvs.size() != count)
            return make_error(fmt::format("{}: {} texture coordinates for {} vertices{}", subject, m.uvs.size(), count, where));
        for (const glm::vec2& uv : m.uvs)
            if (!std::isfinite(uv.x) || !std::isfinite(uv.y))
                return make_error(fmt::format("{}: texture coordinate is NaN or infinite{}", subject, where));
        bool normals_usable = m.normals.size() == count;
        for (std::size_t i = 0; normals_usable && i < m.normals.size(); ++i) {
            const glm::vec3 n = m.normals[i];
            const float len = glm::length(n);
            if (!finite(n) || !(len > 1e-20f)) {
                normals_usable = false;
            } else {
                m.normals[i] = n / len;
            }
        }
        if (normals_usable) {
            orient_to_normals(m);
        } else {
            make_flat_normals(m);
        }
        total += m.triangle_count();
        if (total > options.max_triangles)
            return make_error(fmt::format("{}: more than {} triangles (max_triangles)", subject, options.max_triangles));
    }
    if (total == 0) return make_error(fmt::format("{}: scene has no triangles", subject));
    for (const Material& m : scene.materials)
        if (!std::isfinite(m.alpha) || m.alpha < 0.0f || m.alpha > 1.0f || !std::isfinite(m.alpha_cutoff) || m.alpha_cutoff < 0.0f)
            return make_error(fmt::format("{}: material '{}' has an alpha outside [0, 1] or a negative cutoff", subject, m.name));
    remove_unused_materials(scene);
    for (const Light& l : scene.lights) {
        if (l.type == LightType::Area) {
            if (l.mesh >= scene.meshes.size())
                return make_error(fmt::format("{}: area light '{}' refers to a missing mesh", subject, l.name));
        } else if (!finite(l.position) || !finite(l.intensity) || !finite(l.direction) || !std::isfinite(l.angular_radius)) {
            return make_error(fmt::format("{}: light '{}' has a NaN or infinite value", subject, l.name));
        }
        if (l.type == LightType::Directional) {
            if (!(glm::length(l.direction) > 0.0f))
                return make_error(fmt::format("{}: directional light '{}' has a zero direction", subject, l.name));
            if (!(l.angular_radius >= 0.0f && l.angular_radius <= config::kMaxSunAngularRadius))
                return make_error(fmt::format("{}: directional light '{}': angular radius {} outside [0, {}] radians",
                                              subject, l.name, l.angular_radius, config::kMaxSunAngularRadius));
        }
        if (l.intensity.x < 0 || l.intensity.y < 0 || l.intensity.z < 0)
            return make_error(fmt::format("{}: light '{}' has a negative intensity", subject, l.name));
    }
    for (const Material& mat : scene.materials) {
        if (!finite(mat.albedo) || !finite(mat.emission) || glm::any(glm::lessThan(mat.albedo, glm::vec3(0.0f))) ||
            glm::any(glm::lessThan(mat.emission, glm::vec3(0.0f))))
            return make_error(fmt::format("{}: material '{}' has a negative, NaN or infinite colour", subject, mat.name));
        if (mat.albedo_texture >= int(scene.textures.size()))
            return make_error(fmt::format("{}: material '{}' refers to a missing texture", subject, mat.name));
    }
    for (const Camera& c : scene.cameras) {
        if (!finite(c.eye) || !finite(c.target) || !finite(c.up) || !std::isfinite(c.fov_y_deg))
            return make_error(fmt::format("{}: camera '{}' has a NaN or infinite value", subject, c.name));
        if (!(c.fov_y_deg > 0.0f && c.fov_y_deg < 180.0f))
            return make_error(fmt::format("{}: camera '{}' field of view {} is not in (0, 180) degrees", subject, c.name, c.fov_y_deg));
        if (c.eye == c.target)
            return make_error(fmt::format("{}: camera '{}' has eye == target", subject, c.name));
    }
    return Ok{};
}

Result<Scene> load_scene(const std::string& spec, const LoadOptions& options) {
    if (spec.rfind("builtin:", 0) == 0) {
        Result<Scene> s = load_builtin(spec);
        if (!s) return s;
        if (Status st = finalize_scene(*s, options, spec); !st) return st.error();
        return s;
    }
    const std::filesystem::path file(spec);
    std::error_code ec;
    if (!std::filesystem::exists(file, ec)) return make_error(fmt::format("{}: no such file", spec));
    if (!std::filesystem::is_regular_file(file, ec)) return make_error(fmt::format("{}: not a regular file", spec));
    const std::string ext = lower_extension(file);
    Result<Scene> s = make_error(std::string());
    if (ext == ".obj") {
        s = load_obj(file, options);
    } else if (ext == ".gltf" || ext == ".glb") {
        s = load_gltf(file, options);
    } else if (ext == ".json") {
        s = load_json_scene(file, options);
    } else {
        return make_error(fmt::format("{}: unknown scene format '{}' (expected .gltf, .glb, .obj or .json)", spec, ext));
    }
    if (!s) return s;
    s->source = spec;
    if (Status st = finalize_scene(*s, options, spec); !st) return st.error();
    return s;
}

}  // namespace skelgi
