#include "engine/scene/defaults.h"

#include <algorithm>
#include <cmath>

namespace skelgi {

Camera default_camera(const Scene& scene) {
    const Aabb b = scene.bounds();
    const glm::dvec3 centre = 0.5 * (glm::dvec3(b.min) + glm::dvec3(b.max));
    // A flat or point-like scene still gets a camera at a positive distance.
    const double radius = std::max(0.5 * glm::length(glm::dvec3(b.max) - glm::dvec3(b.min)), 1e-3);
    Camera c;
    c.name = "default (frames the bounds)";
    c.fov_y_deg = config::kDefaultCameraFovDeg;
    const double half_fov = 0.5 * double(c.fov_y_deg) * 3.14159265358979323846 / 180.0;
    const double distance = radius / std::sin(half_fov);
    const glm::dvec3 direction = glm::normalize(glm::dvec3(config::kDefaultCameraDirection[0], config::kDefaultCameraDirection[1],
                                                           config::kDefaultCameraDirection[2]));
    c.eye = glm::vec3(centre + distance * direction);
    c.target = glm::vec3(centre);
    c.up = {0.0f, 1.0f, 0.0f};
    return c;
}

Light default_light(const Scene& scene, const Camera& camera) {
    const Aabb b = scene.bounds();
    const glm::dvec3 centre = 0.5 * (glm::dvec3(b.min) + glm::dvec3(b.max));
    const double d = std::max(glm::length(glm::dvec3(camera.eye) - centre), 1e-3);
    Light l;
    l.name = "default (at the camera)";
    l.type = LightType::Point;
    l.position = camera.eye;
    l.intensity = glm::vec3(float(config::kDefaultLightIrradiance * d * d));
    return l;
}

}  // namespace skelgi
