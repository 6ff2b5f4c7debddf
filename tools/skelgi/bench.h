// skelgi bench: one function per section, each filling its part of the JSON report from a shared context.
// To add a section: declare `nlohmann::json bench_<name>(BenchContext&)` here, define it in your own
// bench_<name>.cpp, and add one line at the //@bench-sections marker in cmd_bench.cpp.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/pipeline/transport.h"
#include "engine/scene/scene.h"
#include "skeleton/grid.h"
#include "skeleton/skeleton.h"

namespace skelgi::cli {

struct BenchContext {
    const Scene* scene = nullptr;
    int res = 128;
    int runs = 5;
    std::size_t memory_budget = 0;
    VoxelGrid grid;                  // the scene voxelized on the CPU at `res`
    SkeletonOptions options;
    std::optional<Skeleton> skeleton;  // built by bench_skeleton (sections after it may use it)
    int frames = 0;                          // bench_frames: frames per phase (0: section skipped)
    std::uint32_t width = 1280, height = 720;  // bench_frames: image size
    int transport_cell = TransportOptions{}.cell_voxels;  // lights: the region transport's cells (voxels a side)
    int transport_coarse = TransportOptions{}.coarse_cell_voxels;  // lights: its coarse level's cells (0: none)
    int transport_light_rays = TransportOptions{}.light_rays;  // lights: its rays from each light per light change
};

// Median of a sample (the middle value; the mean of the two middle ones for an even count).
double median(std::vector<double> v);

// Skeleton build timings (medians over runs), distance-map throughput, peak and resident memory, and
// the skeleton statistics keys of `skelgi skeleton --json`.
nlohmann::json bench_skeleton(BenchContext& ctx);

// builtin:two-rooms only ({"skipped": why} otherwise): its door closed and opened again on the same grid,
// each edit by rebuild_skeleton and by build_skeleton, interleaved (tools/skelgi/bench_edit.cpp): door_edit_ms
// {incremental, full} (medians over both edits), door_edit_same_topology, door_edit_incremental.
nlohmann::json bench_door_edit(BenchContext& ctx);

// GPU voxelizer against the CPU reference on ctx.scene at ctx.res (tools/skelgi/bench_voxelize.h has the
// keys); {"skipped": why} when no Vulkan device can run it.
nlohmann::json bench_voxelize(BenchContext& ctx);

// The renderer's frame loop offscreen while the skeleton job rebuilds (tools/skelgi/bench_frames.cpp has
// the keys): direct_p50, final_p50, p99_idle, p99_rebuild, light_update_latency_ms.
nlohmann::json bench_frames(BenchContext& ctx);

}  // namespace skelgi::cli
