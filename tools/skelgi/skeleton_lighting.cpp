#include "skeleton_lighting.h"

#include <chrono>

#include "scene_grid.h"
#include "scene_lights.h"

namespace skelgi {

std::vector<const NodeIrradiance*> SceneSkeleton::irradiance() const {
    std::vector<const NodeIrradiance*> out;
    for (const LitLight& l : lights) out.push_back(&l.irradiance);
    return out;
}

Result<std::unique_ptr<SceneSkeleton>> build_scene_skeleton(const Scene& scene, int res, Heuristic heuristic) {
    const auto t0 = std::chrono::steady_clock::now();
    auto out = std::make_unique<SceneSkeleton>();
    Result<VoxelGrid> grid = voxelize_scene(scene, res);
    if (!grid) return grid.error();
    out->grid = std::move(*grid);
    Result<Skeleton> skeleton = build_skeleton(out->grid);
    if (!skeleton) return skeleton.error();
    out->skeleton = std::move(*skeleton);
    const SkeletonGraph& graph = out->skeleton.graph;
    if (heuristic == Heuristic::Reflective)
        out->reflectivity = scene_reflectivity(scene, out->grid, out->skeleton.map, graph.node_count());
    HeuristicSettings settings;
    settings.heuristic = heuristic;
    settings.reflectivity = &out->reflectivity;
    for (const LightSource& source : light_sources(scene)) {
        Result<LitLight> lit = light_skeleton(graph, out->grid, out->skeleton.map, source, settings);
        if (!lit) return lit.error();
        if (!lit->table.warning.empty()) out->warnings.push_back(lit->table.warning);
        out->lights.push_back(std::move(*lit));
    }
    out->build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

}  // namespace skelgi
