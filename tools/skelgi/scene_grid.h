// From a loaded scene to a voxel grid (lives outside skeleton/, which never sees the engine's Scene).
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "scene/scene.h"
#include "skeleton/grid.h"
#include "skeleton/result.h"
#include "skeleton/skeleton.h"

namespace skelgi {

// Room for a 512^3 build (about 820 MiB); 1024^3 is refused with the bytes it would need.
inline constexpr std::size_t kDefaultMemoryBudget = std::size_t(1) << 30;

// make_grid around the scene's bounds (geometry and lights), then every mesh voxelized.
Result<VoxelGrid> voxelize_scene(const Scene& scene, int res, std::size_t memory_budget = kDefaultMemoryBudget);

struct ResolutionTrial {
    int res = 0;
    Topology topology;
};
struct ResolutionChoice {
    int res = 0;
    std::string reason;                  // one line: why this resolution
    std::vector<ResolutionTrial> trials;  // the resolutions voxelized to decide
};

// --res auto: the coarsest resolution r in 16, 32, 64, ... whose void has the same components and tunnels
// as at 2r and at 4r (where 4r <= max_res; a doorway that only 4r resolves is closed at r and 2r alike).
// Cavities are not compared: they are punched. Falls back to max_res when none agrees.
Result<ResolutionChoice> choose_resolution(const Scene& scene, int max_res = 256,
                                           std::size_t memory_budget = kDefaultMemoryBudget);

}  // namespace skelgi
