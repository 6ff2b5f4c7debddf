// A loaded scene: world-space triangle meshes, diffuse materials, lights and cameras.
// Pure C++ (no Vulkan): the skeleton, the renderer and the reference path tracer all read it.
//
// Units (see docs/units.md): lengths in scene units (metres-like), point/spot intensity in W/sr (RGB),
// emitted radiance in W/(sr m^2) (RGB), irradiance in W/m^2. Albedo is linear RGB in [0, 1].
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "skeleton/grid.h"
#include "util/config.h"
#include "util/result.h"

namespace skelgi {


struct Texture {
    std::string name;
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgba8;  // sRGB-encoded, row 0 at the top (v = 0)
};

// How a material's alpha (engine/scene/alpha.h) shapes its surface. Opaque: alpha is ignored. Mask: the
// surface exists where alpha >= alpha_cutoff and is cut out elsewhere. Blend (glTF's translucency) is read
// as Mask at 0.5: a surface is either there or not, since nothing here models partial transmission.
enum class AlphaMode { Opaque, Mask, Blend };

struct Material {
    std::string name;
    glm::vec3 albedo{0.8f};     // linear diffuse reflectance (multiplied by the texture when present)
    int albedo_texture = -1;    // index into Scene::textures, or -1
    glm::vec3 emission{0.0f};   // emitted radiance W/(sr m^2), one-sided (front = counter-clockwise)
    float alpha = 1.0f;         // coverage factor (glTF baseColorFactor's alpha), times the texture's alpha
    AlphaMode alpha_mode = AlphaMode::Opaque;
    float alpha_cutoff = 0.5f;  // Mask: the least alpha that is kept
    bool emissive() const { return emission.x > 0.f || emission.y > 0.f || emission.z > 0.f; }
    bool cut_out() const { return alpha_mode != AlphaMode::Opaque; }
    // The threshold the alpha test compares with: 0 when opaque (nothing is cut), 0.5 for Blend.
    float cutoff() const {
        return alpha_mode == AlphaMode::Opaque ? 0.0f : alpha_mode == AlphaMode::Blend ? 0.5f : alpha_cutoff;
    }
};

// Triangles in world space (node transforms already applied).
struct Mesh {
    std::string name;
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;  // per vertex, unit; same size as positions (computed when absent)
    std::vector<glm::vec2> uvs;      // per vertex, or empty
    std::vector<std::uint32_t> indices;  // 3 per triangle
    std::uint32_t material = 0;      // index into Scene::materials
    std::size_t triangle_count() const { return indices.size() / 3; }
};

// Directional: the sun, a light at infinity whose rays are parallel (within its angular radius).
enum class LightType { Point, Spot, Area, Directional };

struct Light {
    std::string name;
    LightType type = LightType::Point;
    glm::vec3 position{0.0f};   // point, spot
    // Point, spot: W/sr (RGB). Directional: the irradiance (W/m^2, RGB) on a surface facing the light.
    glm::vec3 intensity{0.0f};
    // Spot: unit axis. Directional: the unit direction the light travels (from the sun into the scene).
    glm::vec3 direction{0.0f, -1.0f, 0.0f};
    float inner_cone = 0.0f;    // spot: radians, full intensity inside
    float outer_cone = 0.7853982f;  // spot: radians, zero outside
    // Directional: the sun disc's angular radius (radians; 0: a point at infinity, hard shadows). The
    // tracer samples the disc; the renderer's shadow map and the skeleton read the disc's centre.
    float angular_radius = 0.0f;
    // Area light: the emissive mesh it is made of (its material's emission is the radiance).
    std::uint32_t mesh = 0;
};

struct Camera {
    std::string name;
    glm::vec3 eye{0.0f, 0.0f, 5.0f};
    glm::vec3 target{0.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    float fov_y_deg = 45.0f;
};

struct Scene {
    std::string source;  // what was loaded ("builtin:cornell", a path)
    std::vector<Mesh> meshes;
    std::vector<Material> materials;
    std::vector<Texture> textures;
    std::vector<Light> lights;
    std::vector<Camera> cameras;
    // What a loader skipped without failing (an unsupported light type, a line primitive), one line each.
    std::vector<std::string> warnings;

    std::size_t triangle_count() const;
    // The geometry's (mesh vertices'), not the lights': the voxel grid is fitted around it, so a light
    // outside the geometry (a sun above an open roof) neither grows the grid nor coarsens its voxels.
    Aabb bounds() const;
};

struct LoadOptions {
    // Paths (glTF URIs, JSON mesh paths, MTL textures) may not leave the scene file's folder unless allowed.
    bool allow_outside_paths = false;
    // Root for "shared:..." paths in JSON scene files; empty means the project's ../shared/scenes (the
    // compile definition SKELGI_DEFAULT_SHARED_SCENES).
    std::filesystem::path shared_root;
    std::size_t max_triangles = 50'000'000;
    int max_texture_size = 16384;  // per side
};

// spec: "builtin:<name>" or a path to .gltf, .glb, .obj or .json (a skelgi scene file).
Result<Scene> load_scene(const std::string& spec, const LoadOptions& options = {});

// The camera of that name, or nullptr. cameras[0] is a scene's default camera.
const Camera* find_camera(const Scene& scene, std::string_view name);

}  // namespace skelgi
