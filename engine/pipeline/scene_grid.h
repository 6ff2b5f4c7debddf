// From a loaded scene to a voxel grid (lives outside skeleton/, which never sees the engine's Scene).
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "engine/scene/scene.h"
#include "skeleton/grid.h"
#include "skeleton/skeleton.h"
#include "util/config.h"
#include "util/result.h"

namespace skelgi {


// make_grid around the scene's bounds (the geometry: lights outside it stay outside the grid), then voxel_surfaces(scene, voxel_size) voxelized
// (engine/scene/alpha.h: cut-out parts left out, the same list voxelize_scene_gpu voxelizes).
Result<VoxelGrid> voxelize_scene(const Scene& scene, int res, std::size_t memory_budget = config::kGridMemoryBudget);

struct ResolutionTrial {
    int res = 0;
    Topology topology;
    int in_solid = 0;  // point/spot lights and cameras whose voxel is solid at this resolution
    double voxelize_ms = 0.0, topology_ms = 0.0;  // wall: voxelize_scene; the lit void and its counts
};
struct ResolutionChoice {
    int res = 0;
    std::string reason;                  // one line: why this resolution
    std::vector<ResolutionTrial> trials;  // the resolutions voxelized to decide (topology of the lit void)
    bool lit = false;                     // the trials compared the lit void, not the whole void
    // The grid at `res`, voxelize_scene(scene, res, memory_budget) bit for bit: the trial's own, handed
    // over so that the caller builds on it instead of voxelizing the scene again.
    VoxelGrid grid;
};

// --res auto: the coarsest resolution r in 16, 32, 64, ... whose lit void has the same components and
// tunnels as at 2r and at 4r (where 4r <= max_res; a doorway that only 4r resolves is closed at r and 2r
// alike). The lit void: the void components holding a light or a camera, a light outside the grid
// seeding the border voxel nearest it (the border layer is always void) (sealed wall interiors, which
// appear as resolution grows, and rooms neither reaches do not count); the whole void when the scene has
// no light or camera in it. A resolution whose walls swallow a point light, a spot light or a camera
// (its voxel solid) is passed over. Cavities are not compared: they are punched. Falls back to max_res
// when none agrees. The returned grid is the chosen resolution's trial grid (max_res's when none agrees,
// voxelized if no trial made it). Each trial is one CPU voxelization and run-based counts
// (reached_void_topology: runs along x, 64 lattice points a word); their cost against one
// build at the chosen resolution: docs/benchmarks.md, "--res auto".
Result<ResolutionChoice> choose_resolution(const Scene& scene, int max_res = 256,
                                           std::size_t memory_budget = config::kGridMemoryBudget);

}  // namespace skelgi
