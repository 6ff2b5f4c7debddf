#include "tools/skelgi/scene_grid_gpu.h"

#include <memory>

#include "engine/pipeline/scene_grid.h"
#include "engine/vk/context.h"
#include "engine/vk/voxelizer.h"

namespace skelgi::cli {

Result<VoxelGrid> voxelize_scene_with(const Scene& scene, int res, std::size_t memory_budget, SceneGridChoice& choice) {
    if (choice.cpu) {
        choice.used = "cpu";
        return voxelize_scene(scene, res, memory_budget);
    }
    Result<std::unique_ptr<vk::Context>> ctx = vk::Context::create();
    if (!ctx) {
        choice.used = "cpu (" + ctx.error().message + ")";
        return voxelize_scene(scene, res, memory_budget);
    }
    Result<vk::GpuVoxelizer> gpu = vk::GpuVoxelizer::create(**ctx);
    if (!gpu) {
        choice.used = "cpu (" + gpu.error().message + ")";
        return voxelize_scene(scene, res, memory_budget);
    }
    choice.used = std::string("gpu (") + (*ctx)->properties.deviceName + ")";
    return vk::voxelize_scene_gpu(*gpu, scene, res, memory_budget);
}

}  // namespace skelgi::cli
