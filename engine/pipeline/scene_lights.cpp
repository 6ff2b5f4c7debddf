#include "engine/pipeline/scene_lights.h"

#include <algorithm>
#include <cmath>

#include "engine/scene/alpha.h"
#include "skeleton/skeleton.h"
#include "util/config.h"

namespace skelgi {
namespace {

glm::dvec3 vertex(const Mesh& m, std::uint32_t i) { return glm::dvec3(m.positions[i]); }

}  // namespace

std::vector<LightSource> light_sources(const Scene& scene) {
    std::vector<LightSource> out;
    out.reserve(scene.lights.size());
    for (const Light& l : scene.lights) {
        LightSource s;
        s.name = l.name;
        switch (l.type) {
            case LightType::Point:
            case LightType::Spot:
                s.kind = l.type == LightType::Point ? LightKind::Point : LightKind::Spot;
                s.position = glm::dvec3(l.position);
                s.intensity = glm::dvec3(l.intensity);
                s.spot_axis = glm::length(l.direction) > 0.f ? glm::normalize(glm::dvec3(l.direction)) : glm::dvec3(0.0);
                s.spot_inner = l.inner_cone;
                s.spot_outer = l.outer_cone;
                break;
            case LightType::Directional:
                s.kind = LightKind::Directional;
                s.direction = glm::length(l.direction) > 0.f ? glm::normalize(glm::dvec3(l.direction)) : glm::dvec3(0.0);
                s.irradiance = glm::dvec3(l.intensity);
                s.angular_radius = l.angular_radius;
                break;
            case LightType::Area: {
                s.kind = LightKind::Area;
                if (l.mesh >= scene.meshes.size()) break;  // validate_light reports the empty emitter
                const Mesh& m = scene.meshes[l.mesh];
                glm::dvec3 centroid(0.0), vector_area(0.0);
                double area = 0.0;
                for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
                    const glm::dvec3 a = vertex(m, m.indices[t]), b = vertex(m, m.indices[t + 1]), c = vertex(m, m.indices[t + 2]);
                    const glm::dvec3 cr = glm::cross(b - a, c - a);
                    const double ta = 0.5 * glm::length(cr);
                    if (!(ta > 0.0) || !std::isfinite(ta)) continue;
                    area += ta;
                    centroid += ta * (a + b + c) / 3.0;
                    vector_area += 0.5 * cr;
                }
                s.area = area;
                if (m.material < scene.materials.size()) s.radiance = glm::dvec3(scene.materials[m.material].emission);
                if (area > 0.0) {
                    s.position = centroid / area;
                    const double flatness = glm::length(vector_area) / area;
                    s.flat = flatness >= config::kFlatEmitter;
                    s.normal = s.flat ? vector_area / glm::length(vector_area) : glm::dvec3(0.0);
                }
                break;
            }
        }
        out.push_back(s);
    }
    return out;
}

AddedLightPower added_light_power(const Scene& scene, const std::vector<LightSource>& sources) {
    AddedLightPower out;
    for (const LightSource& l : sources)
        if (l.kind == LightKind::Point || l.kind == LightKind::Spot) {
            out.intensity = glm::vec3(l.intensity);
            out.rule = "as " + l.name;
            return out;
        }
    const LightSource* brightest = nullptr;
    double most = 0.0;
    for (const LightSource& l : sources) {
        const glm::dvec3 f = emitted_flux(l);
        if (f.x + f.y + f.z > most) {
            most = f.x + f.y + f.z;
            brightest = &l;
        }
    }
    if (brightest) {
        out.intensity = glm::vec3(mean_intensity(*brightest));
        out.rule = "the flux of " + brightest->name;
        return out;
    }
    const Aabb b = scene.bounds();
    const double half = b.empty() ? 1.0 : std::max(0.5 * glm::length(glm::dvec3(b.max) - glm::dvec3(b.min)), 1e-3);
    for (const LightSource& l : sources)
        if (l.kind == LightKind::Directional) {
            out.intensity = glm::vec3(l.irradiance * (half * half));
            out.rule = "the irradiance of " + l.name + " at half the scene's diagonal";
            return out;
        }
    out.intensity = glm::vec3(float(config::kDefaultLightIrradiance * half * half));
    out.rule = "the scene's size";
    return out;
}

namespace {

glm::dvec3 turned_about_y(glm::dvec3 d, double angle) {
    const double c = std::cos(angle), s = std::sin(angle);
    return {c * d.x + s * d.z, d.y, -s * d.x + c * d.z};
}

}  // namespace

void nudge_light(LightSource& source, double distance, double reach) {
    if (source.kind == LightKind::Directional) source.direction = turned_about_y(source.direction, distance / reach);
    else source.position.x += distance;
}

void nudge_light(Light& light, double distance, double reach) {
    if (light.type == LightType::Directional)
        light.direction = glm::vec3(turned_about_y(glm::dvec3(light.direction), distance / reach));
    else light.position.x += float(distance);
}

NodeReflectivity scene_reflectivity(const Scene& scene, const VoxelGrid& grid, const VoxelNodeMap& map,
                                    std::uint32_t node_count, double samples_per_voxel_area) {
    NodeReflectivity r = make_node_reflectivity(node_count);
    const double voxel_area = grid.voxel_size * grid.voxel_size;
    for (const Mesh& m : scene.meshes) {
        const glm::dvec3 albedo = m.material < scene.materials.size() ? glm::dvec3(scene.materials[m.material].albedo)
                                                                      : glm::dvec3(0.0);
        // Cut-out (alpha-masked) surfaces reflect only where they exist (engine/scene/alpha.h).
        const Material* cut = m.material < scene.materials.size() && scene.materials[m.material].cut_out()
                                  ? &scene.materials[m.material] : nullptr;
        const Texture* cut_texture = cut ? alpha_texture(scene, m) : nullptr;
        if (cut && !cut_texture && !alpha_test(*cut, nullptr, {})) continue;
        for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
            if (m.indices[t] >= m.positions.size() || m.indices[t + 1] >= m.positions.size() ||
                m.indices[t + 2] >= m.positions.size())
                continue;
            const glm::dvec3 a = vertex(m, m.indices[t]), b = vertex(m, m.indices[t + 1]), c = vertex(m, m.indices[t + 2]);
            const glm::dvec3 cr = glm::cross(b - a, c - a);
            const double area = 0.5 * glm::length(cr);
            if (!(area > 0.0) || !std::isfinite(area)) continue;
            const glm::dvec3 normal = cr / (2.0 * area);
            // k x k sub-triangles, one sample at each centroid, so samples are about a voxel apart.
            const double wanted = std::clamp(area / voxel_area * samples_per_voxel_area, 1.0, 65536.0);
            const int k = int(std::ceil(std::sqrt(wanted)));
            const double sub_area = area / double(k * k);
            for (int i = 0; i < k; ++i)
                for (int j = 0; j < k - i; ++j) {
                    // Upright sub-triangle (i, j) and, where it exists, the inverted one beside it.
                    for (int flip = 0; flip < 2; ++flip) {
                        if (flip && j == k - i - 1) continue;
                        const double u = flip ? (i + 2.0 / 3.0) / k : (i + 1.0 / 3.0) / k;
                        const double v = flip ? (j + 2.0 / 3.0) / k : (j + 1.0 / 3.0) / k;
                        const glm::dvec3 p = a + (b - a) * u + (c - a) * v;
                        if (cut_texture) {
                            const glm::dvec2 ua(m.uvs[m.indices[t]]), ub(m.uvs[m.indices[t + 1]]), uc(m.uvs[m.indices[t + 2]]);
                            if (!alpha_test(*cut, cut_texture, glm::vec2(ua + (ub - ua) * u + (uc - ua) * v))) continue;
                        }
                        // A triangle may stand for a two-sided surface: each side lights the void it faces.
                        for (double side : {1.0, -1.0}) {
                            const std::uint32_t node = node_for_surface_point(grid, map, p, normal * side);
                            if (node != kNoNode) add_surface_sample(r, node, normal * side, albedo, sub_area);
                        }
                    }
                }
        }
    }
    return r;
}

}  // namespace skelgi
