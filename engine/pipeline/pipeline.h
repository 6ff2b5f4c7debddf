// The method's steps 1-8 as one sequence (docs/method.md): scene -> voxel grid -> skeleton -> per light a
// light table and node values. Everything that turns a scene into node values goes through these two
// functions: skelgi render and view, estimate, compare, sweep, icache, bench, the SkeletonJob (which calls
// them step by step so that a light change keeps the geometry) and the tests.
#pragma once
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/pipeline/transport.h"
#include "engine/scene/scene.h"
#include "skeleton/bounce.h"
#include "skeleton/grid.h"
#include "skeleton/heuristics.h"
#include "skeleton/heuristics_lights.h"
#include "skeleton/reflectivity.h"
#include "skeleton/skeleton.h"
#include "util/config.h"
#include "util/result.h"

namespace skelgi {

// Replaces the CPU voxelizer (the GPU voxelizer, a test's own grid): the scene and the resolution in, a grid out.
using VoxelizeFn = std::function<Result<VoxelGrid>(const Scene& scene, int res)>;

struct GeometryOptions {
    int res = 64;
    SkeletonOptions skeleton;
    std::size_t memory_budget = config::kGridMemoryBudget;
    VoxelizeFn voxelize;  // empty: voxelize_scene (CPU)
    // An edit of a geometry built before: its grid and its skeleton (built with skeleton.keep_history).
    // Set, the skeleton is rebuild_skeleton's (the previous collapse replayed away from the change);
    // null, build_skeleton's.
    const VoxelGrid* edit_of_grid = nullptr;
    const Skeleton* edit_of_skeleton = nullptr;
};

// Steps 1-6: the grid and the skeleton built on it (which owns its per-node surface statistics).
struct SceneGeometry {
    VoxelGrid grid;
    Skeleton skeleton;
    double voxelize_ms = 0.0, skeleton_ms = 0.0;  // wall
};

// Steps 1-6. Errors: those of the voxelizer and of build_skeleton, the latter prefixed with the scene and
// the resolution.
Result<SceneGeometry> build_geometry(const Scene& scene, const GeometryOptions& options);
// Its two halves, for a caller that already holds a grid (the job given the GPU voxelizer's output).
Result<VoxelGrid> voxelize_geometry(const Scene& scene, const GeometryOptions& options);
Result<Skeleton> skeletonize_geometry(const Scene& scene, const VoxelGrid& grid, const GeometryOptions& options);

// Steps 7-8 for every light of a scene, with each light's indirect share.
struct SceneLighting {
    // Sampled from the scene for the reflective heuristic and the indirect share, and the share's enclosures;
    // left empty when the settings brought them (HeuristicSettings::reflectivity, ::bounce).
    NodeReflectivity reflectivity;
    BounceGather bounce;
    std::vector<LitLight> lights;   // scene order
    std::vector<std::string> warnings;  // lights moved out of solid
    double reflectivity_ms = 0.0, tables_ms = 0.0, heuristic_ms = 0.0;  // wall, all lights together

    // The per-light indirect shares, in the renderer's form (Renderer::set_skeleton).
    std::vector<const NodeIrradiance*> indirect() const;
};

// Errors: a light that cannot be placed or is invalid (build_light_table). Reflectivity and enclosures come
// from the settings when given (they are per geometry: pass the first call's to the next heuristic's).
Result<SceneLighting> light_scene(const Scene& scene, const VoxelGrid& grid, const Skeleton& skeleton,
                                  const HeuristicSettings& settings);

// Both, for a synchronous caller (skelgi render, the headless viewer, the renderer tests).
struct SceneSkeleton {
    VoxelGrid grid;
    Skeleton skeleton;
    SceneLighting lighting;
    SceneTransport transport;  // Heuristic::Transport only
    double build_ms = 0.0;  // wall: voxelize + skeleton + (transport) + tables + heuristic

    std::vector<const NodeIrradiance*> indirect() const { return lighting.indirect(); }
    // What the renderer looks the indirect terms up with: the transport's regions when it ran (its terms
    // are per region), else the skeleton's nodes.
    const VoxelNodeMap& lookup_map() const { return transport.transport ? transport.transport->partition->map : skeleton.map; }
    const SkeletonGraph& lookup_graph() const {
        return transport.transport ? transport.transport->partition->graph : skeleton.graph;
    }
};

// Heuristic::Transport without settings.transport needs `transport` (its rays and options): the region
// transfers are built on the new geometry before the lights.
Result<std::unique_ptr<SceneSkeleton>> build_scene_skeleton(const Scene& scene, const GeometryOptions& geometry,
                                                            const HeuristicSettings& settings,
                                                            const TransportSetup* transport = nullptr);
Result<std::unique_ptr<SceneSkeleton>> build_scene_skeleton(const Scene& scene, int res, Heuristic heuristic,
                                                            const TransportSetup* transport = nullptr);

}  // namespace skelgi
