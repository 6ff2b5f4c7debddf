#include "tools/skelgi/scene_setup.h"

#include <cmath>
#include <sstream>
#include <utility>

#include <fmt/core.h>

#include "engine/scene/defaults.h"
#include "reference/surface_rays.h"
#include "tools/skelgi/commands.h"

namespace skelgi::cli {

namespace {

Result<glm::vec3> parse_vec3(const std::string& option, const std::string& text) {
    std::istringstream in(text);
    glm::vec3 v;
    char c1 = 0, c2 = 0;
    if (!(in >> v.x >> c1 >> v.y >> c2 >> v.z) || c1 != ',' || c2 != ',' || !(in >> std::ws).eof() ||
        !std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
        return make_error(fmt::format("{} {}: expected three finite numbers x,y,z", option, text));
    return v;
}

}  // namespace

void print_scene_warnings(const Scene& scene) {
    for (const std::string& w : scene.warnings) fmt::print(stderr, "skelgi: warning: {}\n", w);
}

void warn_no_lights(const Scene& scene, std::string_view consequence) {
    if (scene.lights.empty()) fmt::print(stderr, "skelgi: warning: {}: no lights: {}\n", scene.source, consequence);
}

int fail_no_lights(const Scene& scene, std::string_view why) {
    return fail(fmt::format("{}: no lights: {}; add a light to the scene (a KHR_lights_punctual light or an emissive "
                            "material in glTF, Ke in an MTL, \"lights\" in a skelgi JSON scene), or look at it with "
                            "`skelgi render`, which adds a default one",
                            scene.source, why));
}

Result<Camera> choose_camera(const Scene& scene, const std::string& name, const std::string& eye, const std::string& target,
                             float fov) {
    if (!eye.empty()) {
        Result<glm::vec3> e = parse_vec3("--eye", eye), t = parse_vec3("--target", target);
        if (!e) return e.error();
        if (!t) return t.error();
        Camera camera;
        camera.name = "command line";
        camera.eye = *e;
        camera.target = *t;
        camera.fov_y_deg = fov;
        // Keep "up" usable when looking straight up or down.
        const glm::vec3 forward = camera.target - camera.eye;
        if (glm::length(glm::cross(forward, camera.up)) < 1e-6f * glm::length(forward)) camera.up = {0.0f, 0.0f, -1.0f};
        return camera;
    }
    if (!name.empty()) {
        if (const Camera* c = find_camera(scene, name)) return *c;
        if (scene.cameras.empty())
            return make_error(fmt::format("{}: no camera named '{}' (the scene has no cameras: leave out --camera for the "
                                          "default one, or pass --eye/--target)", scene.source, name));
        std::string names;
        for (const Camera& c : scene.cameras) names += (names.empty() ? "" : ", ") + c.name;
        return make_error(fmt::format("{}: no camera named '{}' (it has: {})", scene.source, name, names));
    }
    if (!scene.cameras.empty()) return scene.cameras.front();
    const Camera c = default_camera(scene);
    fmt::print(stderr, "skelgi: warning: {}: no camera: using the default one at ({:.4g}, {:.4g}, {:.4g}) looking at the "
                       "bounds' centre ({:.4g}, {:.4g}, {:.4g}) (docs/scenes.md); --eye/--target choose another\n",
               scene.source, c.eye.x, c.eye.y, c.eye.z, c.target.x, c.target.y, c.target.z);
    return c;
}

void light_dark_scene(Scene& scene, const Camera& camera, bool no_default_light) {
    if (!scene.lights.empty()) return;
    if (no_default_light) {
        warn_no_lights(scene, "rendering it unlit (--no-default-light)");
        return;
    }
    const Light l = default_light(scene, camera);
    warn_no_lights(scene, fmt::format("added a white point light at the camera ({:.4g}, {:.4g}, {:.4g}), {:.4g} W/sr "
                                      "(docs/scenes.md); --no-default-light renders it unlit",
                                      l.position.x, l.position.y, l.position.z, l.intensity.x));
    scene.lights.push_back(l);
}

VoxelizeFn reuse_trial_grid(std::optional<VoxelGrid>& trial, int res, VoxelizeFn otherwise) {
    return [&trial, res, otherwise = std::move(otherwise)](const Scene& s, int r) -> Result<VoxelGrid> {
        if (!trial || r != res) return otherwise(s, r);
        VoxelGrid g = std::move(*trial);
        trial.reset();
        return g;
    };
}

const TransportSetup& embree_transport() {
    static const TransportSetup setup = [] {
        TransportSetup s;
        s.rays = reference::make_surface_rays;
        return s;
    }();
    return setup;
}

}  // namespace skelgi::cli
