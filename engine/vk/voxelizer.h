// The GPU conservative voxelizer: the same solid bits as skeleton/voxelize_cpu.h, bit for bit.
//
// How it stays exact: the CPU turns every vertex into grid units, p = (double(v) - origin) / voxel_size,
// because Vulkan only promises 2.5 ULP for a double division while it promises correctly rounded
// add, subtract and multiply. Everything after that (edges, normal, the 13 separating-axis tests per
// voxel) runs in a compute shader in doubles, every operation `precise` (no fused multiply-add) and in
// the order of the contract. The CPU also skips what the contract skips (indices out of range,
// non-finite p) and cuts each triangle's candidate box into tiles, one shader invocation per tile, so one
// huge triangle spreads over many invocations instead of serialising on one.
//
// Limits: buffers are bound in windows no larger than maxStorageBufferRange (the solid bits in z-slabs,
// triangles and tiles in batches), and dispatches stay within maxComputeWorkGroupCount, so any grid
// make_grid accepts works; everything is uploaded at once, so device memory must hold the triangles in
// grid units (72 bytes each), their tiles (20 bytes each) and the bits.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>

#include <glm/glm.hpp>

#include "engine/vk/context.h"
#include "skeleton/grid.h"
#include "util/result.h"

namespace skelgi {
struct Mesh;
struct Scene;
}

namespace skelgi::vk {

// One indexed triangle list (a mesh's positions and indices).
struct TriangleSoup {
    std::span<const glm::vec3> positions;
    std::span<const std::uint32_t> indices;
};

// What one voxelization did and how long each part took. Wall times are host clocks (steady_clock).
struct VoxelizeGpuStats {
    std::size_t triangles = 0;  // in the input
    std::size_t skipped = 0;    // indices out of range or a non-finite coordinate (as the CPU counts them)
    std::size_t tiles = 0;      // shader invocations
    std::size_t culled_blocks = 0;  // blocks of tiles the CPU proved empty (see tile culling in voxelizer.cpp)
    std::size_t batches = 0;    // descriptor windows
    std::size_t dispatches = 0;
    bool direct = false;        // unified memory: buffers written and read by the host, no staging copies
    double prepare_ms = 0.0;    // CPU: grid units, candidate boxes, tiles
    double upload_ms = 0.0;     // buffers, staging copies, waiting for them
    double gpu_ms = -1.0;       // timestamp queries around the dispatches (-1 when the queue has none)
    double run_ms = 0.0;        // wall: submit the dispatches, wait, read the bits back (upload excluded)
    double total_ms = 0.0;      // wall: the whole call, preparation and upload included
};

// Knobs for tests: smaller windows and dispatches than the device allows force the chunked paths.
struct GpuVoxelizeOptions {
    std::uint64_t max_window_bytes = 0;        // 0: maxStorageBufferRange
    std::uint32_t max_groups_per_dispatch = 0;  // 0: maxComputeWorkGroupCount[0]
    bool force_staging = false;  // take the discrete-GPU path (staging copies) even on unified memory
};

// Holds the compute pipeline, so repeated voxelizations pay for it once.
class GpuVoxelizer {
public:
    // Fails when the device lacks shaderFloat64 or the shader cannot be loaded.
    static Result<GpuVoxelizer> create(const Context& ctx);
    GpuVoxelizer(GpuVoxelizer&& o) noexcept;
    GpuVoxelizer& operator=(GpuVoxelizer&& o) noexcept;
    GpuVoxelizer(const GpuVoxelizer&) = delete;
    GpuVoxelizer& operator=(const GpuVoxelizer&) = delete;
    ~GpuVoxelizer();

    // A copy of `grid` (normally make_grid's empty grid) with every voxel that a triangle's closed box test
    // hits set solid; bits already set stay set, like voxelize_triangles. Errors: a grid whose bit vector
    // does not match its dims, a window too small for one z-layer of bits.
    Result<VoxelGrid> voxelize(const VoxelGrid& grid, std::span<const TriangleSoup> soups,
                               VoxelizeGpuStats* stats = nullptr, const GpuVoxelizeOptions& options = {}) const;

private:
    GpuVoxelizer() = default;
    void reset();
    const Context* ctx_ = nullptr;
    VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    VkPipeline pipeline_ = VK_NULL_HANDLE;
};

// make_grid around the scene's bounds, then its voxel_surfaces (cut-out parts left out) voxelized on the GPU: the grid
// voxelize_scene (tools/skelgi/scene_grid.h) makes on the CPU, with the same errors. Fits the skeleton job's
// VoxelizeFn. Thread safety: it records and submits through ctx.submit_and_wait (the context's one-time
// command pool and its queue), which have no lock; a caller on another thread (the job's worker) must keep
// every other user of that pool and queue out while it runs.
Result<VoxelGrid> voxelize_scene_gpu(const GpuVoxelizer& gpu, const Scene& scene, int res, std::size_t memory_budget,
                                     VoxelizeGpuStats* stats = nullptr);

// One-shot forms (they build the pipeline for the call). They voxelize every triangle given: the alpha
// test of cut-out materials (engine/scene/alpha.h) is voxelize_scene_gpu's.
Result<VoxelGrid> voxelize_gpu(const Context& ctx, const VoxelGrid& grid, std::span<const glm::vec3> positions,
                               std::span<const std::uint32_t> indices, VoxelizeGpuStats* stats = nullptr);
Result<VoxelGrid> voxelize_gpu(const Context& ctx, const VoxelGrid& grid, std::span<const Mesh> meshes,
                               VoxelizeGpuStats* stats = nullptr);

}  // namespace skelgi::vk
