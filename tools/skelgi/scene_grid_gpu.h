// The scene's voxel grid from the GPU voxelizer, or the CPU one on request: the same bits either way
// (engine/vk/voxelizer.h), so the choice only changes how long it takes.
#pragma once
#include <cstddef>
#include <string>

#include "engine/scene/scene.h"
#include "skeleton/grid.h"
#include "util/result.h"

namespace skelgi::cli {

struct SceneGridChoice {
    bool cpu = false;       // --cpu-voxelizer: skip Vulkan entirely
    std::string used;       // filled: "gpu (<device>)" or "cpu" or "cpu (<why the GPU path was not available>)"
};

// make_grid + voxelize on the GPU through a Vulkan context made for the call (on lavapipe that costs about
// 0.1-0.2 s, more than the CPU voxelizer needs for small grids); falls back to voxelize_scene when no device
// can run the GPU voxelizer, saying why in `used`. Grid errors are those of voxelize_scene.
Result<VoxelGrid> voxelize_scene_with(const Scene& scene, int res, std::size_t memory_budget, SceneGridChoice& choice);

}  // namespace skelgi::cli
