// Small scenes built in code that several test programs light: a 4 x 4 x 2 m box with 0.1 m walls and
// albedo 0.5, open to the sky (or closed by a lid), alone or under a sun straight down.
#pragma once
#include "engine/scene/geometry.h"
#include "engine/scene/scene.h"

namespace skelgi::test {

inline Scene box_open_to_sky(bool lid = false) {
    Scene s;
    s.source = lid ? "test:closed-box" : "test:open-box";
    s.materials.push_back(Material{"white", glm::vec3(0.5f), -1, {}});
    Mesh m;
    m.name = "box";
    add_box_minmax(m, {-2.1f, -0.1f, -2.1f}, {2.1f, 0.0f, 2.1f});
    add_box_minmax(m, {-2.1f, -0.1f, -2.1f}, {-2.0f, 2.0f, 2.1f});
    add_box_minmax(m, {2.0f, -0.1f, -2.1f}, {2.1f, 2.0f, 2.1f});
    add_box_minmax(m, {-2.1f, -0.1f, -2.1f}, {2.1f, 2.0f, -2.0f});
    add_box_minmax(m, {-2.1f, -0.1f, 2.0f}, {2.1f, 2.0f, 2.1f});
    if (lid) add_box_minmax(m, {-2.1f, 2.0f, -2.1f}, {2.1f, 2.1f, 2.1f});
    s.meshes.push_back(m);
    return s;
}

// The box under a sun of 6 W/m^2 travelling straight down.
inline Scene box_under_sun(bool lid) {
    Scene s = box_open_to_sky(lid);
    Light sun;
    sun.name = "sun";
    sun.type = LightType::Directional;
    sun.direction = {0.0f, -1.0f, 0.0f};
    sun.intensity = glm::vec3(6.0f);
    s.lights.push_back(sun);
    return s;
}

}  // namespace skelgi::test
