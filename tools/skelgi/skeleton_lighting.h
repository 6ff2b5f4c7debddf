// A skeleton built synchronously for the renderer (`skelgi render`, the headless viewer, the engine tests):
// the same pieces and calls as `skelgi estimate` (voxelize_scene, build_skeleton, light_skeleton per light),
// so the renderer's indirect light and the point estimates read the same node values.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "engine/scene/scene.h"
#include "skeleton/grid.h"
#include "skeleton/heuristics.h"
#include "skeleton/heuristics_lights.h"
#include "skeleton/reflectivity.h"
#include "skeleton/result.h"
#include "skeleton/skeleton.h"

namespace skelgi {

struct SceneSkeleton {
    VoxelGrid grid;
    Skeleton skeleton;
    NodeReflectivity reflectivity;  // filled for Heuristic::Reflective only
    std::vector<LitLight> lights;   // scene order
    std::vector<std::string> warnings;
    double build_ms = 0.0;          // wall: voxelize + skeleton + tables + heuristic

    // The per-light node values in the renderer's form (Renderer::set_skeleton).
    std::vector<const NodeIrradiance*> irradiance() const;
};

// Errors: those of voxelize_scene, build_skeleton and light_skeleton (a light that cannot be placed).
Result<std::unique_ptr<SceneSkeleton>> build_scene_skeleton(const Scene& scene, int res, Heuristic heuristic);

}  // namespace skelgi
