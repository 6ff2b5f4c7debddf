// What a viewer does with a scene that lacks a camera or a light: a camera that frames the bounds, and a
// point light at a camera, bright enough to see at the scene's size. The rules are in docs/scenes.md.
#pragma once
#include "engine/scene/scene.h"

namespace skelgi {

// Looks at the bounds' centre from the direction config::kDefaultCameraDirection (front, a little above and
// to the right), at the distance where the bounding sphere just fits the vertical field of view.
Camera default_camera(const Scene& scene);

// A white point light at `camera.eye` whose intensity gives the irradiance config::kDefaultLightIrradiance
// at the bounds' centre (intensity = that irradiance times the squared distance).
Light default_light(const Scene& scene, const Camera& camera);

}  // namespace skelgi
