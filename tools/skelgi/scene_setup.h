// What the commands do with a loaded scene before they use it: print the loader's warnings, say when it
// has no lights, and (render, view) pick a camera and light a dark scene the way a viewer would.
#pragma once
#include <optional>
#include <string>
#include <string_view>

#include "engine/pipeline/pipeline.h"
#include "engine/pipeline/transport.h"
#include "engine/scene/scene.h"
#include "util/result.h"

namespace skelgi::cli {

// The loader's warnings (a dropped texture, a skipped primitive), one "skelgi: warning:" line each on stderr.
void print_scene_warnings(const Scene& scene);

// When the scene has no lights: "skelgi: warning: <scene>: no lights: <consequence>" on stderr.
void warn_no_lights(const Scene& scene, std::string_view consequence);

// For commands that need a light: "<scene>: no lights: <why>; add one ..." as an error (exit 1).
int fail_no_lights(const Scene& scene, std::string_view why);

// The camera for render and view: --eye/--target (with fov) when eye is given, else the scene's camera
// `name`, else its first, else default_camera (with a warning line saying where it looks from).
Result<Camera> choose_camera(const Scene& scene, const std::string& name, const std::string& eye, const std::string& target,
                             float fov);

// For render and view: a scene without lights gets default_light at `camera` unless `no_default_light`;
// either way one warning line says what was done.
void light_dark_scene(Scene& scene, const Camera& camera, bool no_default_light);

// --res auto: a voxelizer that hands over `trial` (the chosen resolution's trial grid, voxelize_scene's
// bits) the first time `res` is asked for, and calls `otherwise` for anything else. `trial` must outlive it.
VoxelizeFn reuse_trial_grid(std::optional<VoxelGrid>& trial, int res, VoxelizeFn otherwise);

// The region transport's set-up for every command: traced with the reference's Embree scene.
const TransportSetup& embree_transport();

}  // namespace skelgi::cli
