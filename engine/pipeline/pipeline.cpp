#include "engine/pipeline/pipeline.h"

#include <chrono>

#include <fmt/core.h>

#include "engine/pipeline/scene_grid.h"
#include "engine/pipeline/scene_lights.h"
#include "util/timing.h"

namespace skelgi {

Result<VoxelGrid> voxelize_geometry(const Scene& scene, const GeometryOptions& options) {
    return options.voxelize ? options.voxelize(scene, options.res)
                            : voxelize_scene(scene, options.res, options.memory_budget);
}

Result<Skeleton> skeletonize_geometry(const Scene& scene, const VoxelGrid& grid, const GeometryOptions& options) {
    Result<Skeleton> skeleton =
        options.edit_of_grid && options.edit_of_skeleton
            ? rebuild_skeleton(*options.edit_of_skeleton, *options.edit_of_grid, grid, options.skeleton)
            : build_skeleton(grid, options.skeleton);
    if (!skeleton) return make_error(fmt::format("{}: res {}: {}", scene.source, options.res, skeleton.error().message));
    return skeleton;
}

Result<SceneGeometry> build_geometry(const Scene& scene, const GeometryOptions& options) {
    SceneGeometry out;
    auto t0 = std::chrono::steady_clock::now();
    Result<VoxelGrid> grid = voxelize_geometry(scene, options);
    if (!grid) return grid.error();
    out.grid = std::move(*grid);
    out.voxelize_ms = ms_since(t0);
    t0 = std::chrono::steady_clock::now();
    Result<Skeleton> skeleton = skeletonize_geometry(scene, out.grid, options);
    if (!skeleton) return skeleton.error();
    out.skeleton = std::move(*skeleton);
    out.skeleton_ms = ms_since(t0);
    return out;
}

std::vector<const NodeIrradiance*> SceneLighting::indirect() const {
    std::vector<const NodeIrradiance*> out;
    for (const LitLight& l : lights) out.push_back(&l.indirect);
    return out;
}

Result<SceneLighting> light_scene(const Scene& scene, const VoxelGrid& grid, const Skeleton& skeleton,
                                  const HeuristicSettings& settings) {
    SceneLighting out;
    HeuristicSettings s = settings;
    // Per geometry, not per light: made here only when the caller brings none (several heuristics on one
    // skeleton share them).
    const auto t0 = std::chrono::steady_clock::now();
    if (s.reflectivity == nullptr) {
        out.reflectivity = scene_reflectivity(scene, grid, skeleton.map, skeleton.graph.node_count());
        s.reflectivity = &out.reflectivity;
    }
    if (s.bounce == nullptr) {
        out.bounce = bounce_gather(skeleton.graph, grid, *s.reflectivity);
        s.bounce = &out.bounce;
    }
    out.reflectivity_ms = ms_since(t0);
    for (const LightSource& source : light_sources(scene)) {
        Result<LitLight> lit = light_skeleton(skeleton, grid, source, s);
        if (!lit) return lit.error();
        out.tables_ms += lit->table_ms;
        out.heuristic_ms += lit->heuristic_ms;
        if (!lit->table.warning.empty()) out.warnings.push_back(lit->table.warning);
        out.lights.push_back(std::move(*lit));
    }
    return out;
}

Result<std::unique_ptr<SceneSkeleton>> build_scene_skeleton(const Scene& scene, const GeometryOptions& geometry,
                                                            const HeuristicSettings& settings,
                                                            const TransportSetup* transport) {
    const auto t0 = std::chrono::steady_clock::now();
    Result<SceneGeometry> g = build_geometry(scene, geometry);
    if (!g) return g.error();
    auto out = std::make_unique<SceneSkeleton>();
    out->grid = std::move(g->grid);
    out->skeleton = std::move(g->skeleton);
    HeuristicSettings s = settings;
    if (s.heuristic == Heuristic::Transport && !s.transport) {
        if (transport == nullptr) return make_error("transport: no ray tracer given to build the region transfers with");
        Result<SceneTransport> t = build_scene_transport(scene, out->grid, out->skeleton, *transport);
        if (!t) return t.error();
        out->transport = std::move(*t);
        s.transport = out->transport.step();
    }
    Result<SceneLighting> lighting = light_scene(scene, out->grid, out->skeleton, s);
    if (!lighting) return lighting.error();
    out->lighting = std::move(*lighting);
    out->build_ms = ms_since(t0);
    return out;
}

Result<std::unique_ptr<SceneSkeleton>> build_scene_skeleton(const Scene& scene, int res, Heuristic heuristic,
                                                            const TransportSetup* transport) {
    GeometryOptions geometry;
    geometry.res = res;
    HeuristicSettings settings;
    settings.heuristic = heuristic;
    return build_scene_skeleton(scene, geometry, settings, transport);
}

}  // namespace skelgi
