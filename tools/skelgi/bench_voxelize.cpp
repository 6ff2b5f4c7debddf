#include "tools/skelgi/bench_voxelize.h"

#include <memory>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/scene/alpha.h"
#include "skeleton/voxelize_cpu.h"
#include "tools/skelgi/bench.h"

namespace skelgi::cli {

nlohmann::json bench_voxelize_case(const vk::Context& ctx, const vk::GpuVoxelizer& gpu, const Scene& scene,
                                   const std::string& name, int res, int runs) {
    using Clock = std::chrono::steady_clock;
    nlohmann::json j;
    j["scene"] = name;
    j["res"] = res;
    j["triangles"] = scene.triangle_count();
    Result<VoxelGrid> empty = make_grid(scene.bounds(), res, std::size_t(1) << 34);
    if (!empty) {
        j["error"] = empty.error().message;
        return j;
    }
    j["dims"] = {empty->dims.x, empty->dims.y, empty->dims.z};
    const VoxelSurfaces surfaces = voxel_surfaces(scene, empty->voxel_size);  // cut-out parts left out
    std::vector<vk::TriangleSoup> soups;
    for (const VoxelSurfaces::Soup& s : surfaces.soups) soups.push_back({s.positions, s.indices});

    std::vector<double> cpu_ms, gpu_ts, gpu_run, gpu_total, gpu_prepare, gpu_upload;
    bool identical = true;
    std::size_t tiles = 0;
    bool direct = false;
    Result<VoxelGrid> warm = gpu.voxelize(*empty, soups);  // pipeline compile and first-touch costs
    if (!warm) {
        j["error"] = warm.error().message;
        return j;
    }
    for (int r = 0; r < runs; ++r) {
        VoxelGrid cpu = *empty;
        const Clock::time_point t0 = Clock::now();
        for (const VoxelSurfaces::Soup& s : surfaces.soups) voxelize_triangles(cpu, s.positions, s.indices);
        cpu_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        vk::VoxelizeGpuStats st;
        Result<VoxelGrid> g = gpu.voxelize(*empty, soups, &st);
        if (!g) {
            j["error"] = g.error().message;
            return j;
        }
        identical = identical && g->solid_bits == cpu.solid_bits;
        gpu_ts.push_back(st.gpu_ms);
        gpu_run.push_back(st.run_ms);
        gpu_total.push_back(st.total_ms);
        gpu_prepare.push_back(st.prepare_ms);
        gpu_upload.push_back(st.upload_ms);
        tiles = st.tiles;
        direct = st.direct;
    }
    const double cpu = median(cpu_ms), total = median(gpu_total);
    j["runs"] = runs;
    j["voxelize_cpu_ms"] = cpu;
    j["voxelize_gpu_ms"] = {
        {"timestamp", ctx.timestamps ? median(gpu_ts) : -1.0},  // the dispatches alone, GPU clock
        {"wall_excluding_upload", median(gpu_run)},           // submit, wait, read back
        {"wall_including_upload", total},                     // the whole call: prepare, upload, run
        {"prepare", median(gpu_prepare)},
        {"upload", median(gpu_upload)},
    };
    j["gpu_tiles"] = tiles;
    j["gpu_memory_path"] = direct ? "unified" : "staging";
    j["device"] = ctx.properties.deviceName;
    j["cpu_over_gpu_wall"] = total > 0.0 ? cpu / total : 0.0;  // > 1: the GPU path is faster, upload included
    j["identical"] = identical;
    return j;
}

nlohmann::json bench_voxelize(BenchContext& ctx) {
    // Its own context: validation off unless SKELGI_VALIDATION=1 (it would dominate the timings).
    Result<std::unique_ptr<vk::Context>> vk_ctx = vk::Context::create();
    if (!vk_ctx) return {{"skipped", vk_ctx.error().message}};
    Result<vk::GpuVoxelizer> gpu = vk::GpuVoxelizer::create(**vk_ctx);
    if (!gpu) return {{"skipped", gpu.error().message}};
    return bench_voxelize_case(**vk_ctx, *gpu, *ctx.scene, ctx.scene->source, ctx.res, ctx.runs);
}

}  // namespace skelgi::cli
