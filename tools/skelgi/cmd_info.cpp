// skelgi info SCENE: what a scene file holds, as text or JSON; exit 1 with one error line on bad input.
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "engine/scene/scene.h"
#include "tools/skelgi/commands.h"
#include "tools/skelgi/scene_setup.h"

namespace skelgi::cli {
namespace {

struct InfoArgs {
    std::string scene;
    bool json = false;
    bool allow_outside_paths = false;
    std::string shared_root;
};

const char* type_name(LightType t) {
    switch (t) {
        case LightType::Point: return "point";
        case LightType::Spot: return "spot";
        case LightType::Area: return "area";
        case LightType::Directional: return "sun";
    }
    return "?";
}

nlohmann::json vec(glm::dvec3 v) { return {v.x, v.y, v.z}; }

int run_info(const InfoArgs& a) {
    LoadOptions options;
    options.allow_outside_paths = a.allow_outside_paths;
    options.shared_root = a.shared_root;
    Result<Scene> loaded = load_scene(a.scene, options);
    if (!loaded) return fail(loaded.error());
    warn_no_lights(*loaded, "render and view add a default light, compare and estimate need one (docs/scenes.md)");
    const Scene& s = *loaded;
    const Aabb b = s.bounds();
    std::size_t vertices = 0;
    for (const Mesh& m : s.meshes) vertices += m.positions.size();
    if (a.json) {
        nlohmann::json j;
        j["source"] = s.source;
        j["triangles"] = s.triangle_count();
        j["vertices"] = vertices;
        j["meshes"] = s.meshes.size();
        j["textures"] = s.textures.size();
        j["bounds"] = {{"min", vec(b.min)}, {"max", vec(b.max)}};
        j["materials"] = nlohmann::json::array();
        for (const Material& m : s.materials)
            j["materials"].push_back({{"name", m.name}, {"albedo", vec(m.albedo)}, {"emission", vec(m.emission)},
                                      {"texture", m.albedo_texture}});
        j["lights"] = nlohmann::json::array();
        for (const Light& l : s.lights) {
            nlohmann::json lj = {{"name", l.name}, {"type", type_name(l.type)}};
            if (l.type == LightType::Area) {
                lj["mesh"] = s.meshes[l.mesh].name;
                lj["radiance"] = vec(s.materials[s.meshes[l.mesh].material].emission);
            } else if (l.type == LightType::Directional) {
                lj["direction"] = vec(l.direction);
                lj["irradiance"] = vec(l.intensity);
                lj["angular_radius_deg"] = glm::degrees(double(l.angular_radius));
            } else {
                lj["position"] = vec(l.position);
                lj["intensity"] = vec(l.intensity);
            }
            j["lights"].push_back(lj);
        }
        j["cameras"] = nlohmann::json::array();
        for (const Camera& c : s.cameras)
            j["cameras"].push_back({{"name", c.name}, {"eye", vec(c.eye)}, {"target", vec(c.target)}, {"fov_y_deg", c.fov_y_deg}});
        j["warnings"] = s.warnings;
        fmt::print("{}\n", j.dump(2));
        return 0;
    }
    fmt::print("scene      {}\n", s.source);
    fmt::print("triangles  {}\nvertices   {}\nmeshes     {}\nmaterials  {}\ntextures   {}\n", s.triangle_count(), vertices,
               s.meshes.size(), s.materials.size(), s.textures.size());
    fmt::print("bounds     ({:.4g}, {:.4g}, {:.4g}) .. ({:.4g}, {:.4g}, {:.4g})\n", b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z);
    fmt::print("lights     {}\n", s.lights.size());
    for (const Light& l : s.lights) {
        if (l.type == LightType::Area) {
            const glm::vec3 e = s.materials[s.meshes[l.mesh].material].emission;
            fmt::print("  {:<6} {}  radiance ({:.4g}, {:.4g}, {:.4g}) W/(sr m^2), {} triangles\n", type_name(l.type), l.name, e.x,
                       e.y, e.z, s.meshes[l.mesh].triangle_count());
        } else if (l.type == LightType::Directional) {
            fmt::print("  {:<6} {}  towards ({:.4g}, {:.4g}, {:.4g}), irradiance ({:.4g}, {:.4g}, {:.4g}) W/m^2, disc {:.3g} deg\n",
                       type_name(l.type), l.name, l.direction.x, l.direction.y, l.direction.z, l.intensity.x, l.intensity.y,
                       l.intensity.z, glm::degrees(l.angular_radius));
        } else {
            fmt::print("  {:<6} {}  at ({:.4g}, {:.4g}, {:.4g}), intensity ({:.4g}, {:.4g}, {:.4g}) W/sr\n", type_name(l.type),
                       l.name, l.position.x, l.position.y, l.position.z, l.intensity.x, l.intensity.y, l.intensity.z);
        }
    }
    fmt::print("cameras    {}\n", s.cameras.size());
    for (const Camera& c : s.cameras)
        fmt::print("  {}  eye ({:.4g}, {:.4g}, {:.4g}) target ({:.4g}, {:.4g}, {:.4g}) fov {:.4g}\n", c.name, c.eye.x, c.eye.y,
                   c.eye.z, c.target.x, c.target.y, c.target.z, c.fov_y_deg);
    for (const std::string& w : s.warnings) fmt::print("warning    {}\n", w);
    return 0;
}

}  // namespace

Command add_info_command(CLI::App& app) {
    auto args = std::make_shared<InfoArgs>();
    CLI::App* cmd = app.add_subcommand("info", "Load a scene and print its triangles, materials, lights, cameras and bounds");
    cmd->add_option("scene", args->scene, "builtin:<name> or a .gltf, .glb, .obj or .json scene file")->required();
    cmd->add_flag("--json", args->json, "Print JSON instead of text");
    cmd->add_flag("--allow-outside-paths", args->allow_outside_paths, "Allow paths and URIs that leave the scene file's folder");
    cmd->add_option("--shared-root", args->shared_root, "Folder that shared:<path> refers to (default: ../shared/scenes)");
    return {cmd, [args]() { return run_info(*args); }};
}

}  // namespace skelgi::cli
