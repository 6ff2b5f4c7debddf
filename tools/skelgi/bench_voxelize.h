// `skelgi bench`, voxelize section: the GPU voxelizer against the CPU reference in the same run.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "engine/scene/scene.h"
#include "engine/vk/context.h"
#include "engine/vk/voxelizer.h"

namespace skelgi::cli {

// One scene at one resolution: one GPU warm-up run, then `runs` CPU and GPU voxelizations interleaved (both
// see the same machine load: on lavapipe they share the cores). Keys: scene, res, dims, triangles, runs,
// voxelize_cpu_ms (median), voxelize_gpu_ms {timestamp (dispatches, GPU clock; -1 without timestamps),
// wall_excluding_upload, wall_including_upload, prepare, upload} (medians), gpu_tiles, gpu_memory_path,
// cpu_over_gpu_wall (voxelize_cpu_ms / wall_including_upload: > 1 means the GPU path is faster),
// identical (every GPU grid equal to the CPU grid bit for bit), device; {"error": ...} on failure.
nlohmann::json bench_voxelize_case(const vk::Context& ctx, const vk::GpuVoxelizer& gpu, const Scene& scene,
                                   const std::string& name, int res, int runs);

}  // namespace skelgi::cli
