#include "engine/vk/voxelizer.h"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "engine/scene/alpha.h"
#include "engine/scene/scene.h"
#include "engine/vk/check.h"
#include "engine/vk/resources.h"
#include "skeleton/voxelize_cpu.h"
#include "util/timing.h"

namespace skelgi::vk {

// VoxelGrid keeps 64-bit words, the shader 32-bit ones; they are the same bytes only on a little-endian host.
static_assert(std::endian::native == std::endian::little, "the GPU bit layout assumes a little-endian host");

namespace {

using Clock = std::chrono::steady_clock;

// Tile of a candidate box handled by one invocation. 8 along x keeps a row's hits within two 32-bit words
// (one atomic each); 8 x 4 x 4 = 128 tests balances a huge wall's many tiles against per-tile overhead.
constexpr std::array<int, 3> kTile = {8, 4, 4};
constexpr std::uint32_t kLocalSize = 64;  // voxelize.comp's local_size_x
constexpr VkDeviceSize kRecordBytes = 9 * sizeof(double);
constexpr VkDeviceSize kTileWords = 5;
constexpr VkDeviceSize kTileBytes = kTileWords * sizeof(std::uint32_t);

struct Push {
    std::uint32_t tile_base;
    std::uint32_t tile_count;
    std::uint32_t record_base;
    std::uint32_t word_base;
    std::uint32_t dims_x;
    std::uint32_t dims_y;
};

// A triangle in grid units with its candidate box (inclusive voxel bounds, already clamped to the grid).
struct Candidate {
    double p[9];
    glm::ivec3 lo, hi;
};

// A vertex in grid units, exactly as skeleton/voxelize_cpu.cpp computes it (per vertex here, per corner
// there: the same operations on the same numbers, so the same doubles, with far fewer divisions).
glm::dvec3 grid_units(const VoxelGrid& grid, glm::vec3 v) {
    glm::dvec3 p;
    for (int a = 0; a < 3; ++a) p[a] = (double(v[a]) - grid.origin[a]) / grid.voxel_size;
    return p;
}

// The contract's skip rule and candidate box. Returns false for a triangle that is skipped (counted) or
// misses the grid (not counted).
bool prepare_triangle(const VoxelGrid& grid, const glm::dvec3 p[3], Candidate& out, bool& skipped) {
    skipped = false;
    for (int k = 0; k < 3; ++k)
        for (int a = 0; a < 3; ++a) {
            if (!std::isfinite(p[k][a])) {
                skipped = true;
                return false;
            }
            out.p[3 * k + a] = p[k][a];
        }
    for (int a = 0; a < 3; ++a) {
        const double mn = std::min(out.p[a], std::min(out.p[3 + a], out.p[6 + a]));
        const double mx = std::max(out.p[a], std::max(out.p[3 + a], out.p[6 + a]));
        const double l = std::max(std::ceil(mn) - 1.0, 0.0);
        const double u = std::min(std::floor(mx), double(grid.dims[a] - 1));
        if (u < l) return false;
        out.lo[a] = int(l);
        out.hi[a] = int(u);
    }
    return true;
}

// Block culling (CPU, before upload): a block of tiles that the triangle's plane or one of its 9 edge axes
// separates by a clear margin holds no solid voxel, so its tiles are not sent. Why this cannot change a
// bit: the axes are the ones the shader tests (the same doubles, same formulas), every voxel box lies
// inside the block, so a voxel's exact gap along the axis is at least the block's; the margin (1e-9 of
// |axis| times a bound on every coordinate involved) is millions of times larger than the few roundings
// either side makes, so the shader's own test would say "separated" too. Nothing non-finite ever culls.
// The 3 box axes need no test: blocks lie in the candidate box.
//
// The 10 axes (plane normal, then e_j x u_x, e_j x u_y, e_j x u_z), each with the range of the vertices'
// projections and the margin.
struct Axes {
    glm::dvec3 axis[10];
    glm::dvec3 abs_axis[10];
    double lo[10], hi[10], margin[10];
    bool usable = true;  // false when something is not finite: then nothing is culled
};
Axes triangle_axes(const double* p, glm::ivec3 dims) {
    const glm::dvec3 v[3] = {{p[0], p[1], p[2]}, {p[3], p[4], p[5]}, {p[6], p[7], p[8]}};
    const glm::dvec3 e[3] = {v[1] - v[0], v[2] - v[1], v[0] - v[2]};
    const glm::dvec3 f = v[2] - v[0];
    Axes a;
    a.axis[0] = glm::dvec3(e[0].y * f.z - e[0].z * f.y, e[0].z * f.x - e[0].x * f.z, e[0].x * f.y - e[0].y * f.x);
    for (int j = 0; j < 3; ++j) {
        a.axis[1 + 3 * j] = {0.0, e[j].z, -e[j].y};
        a.axis[2 + 3 * j] = {-e[j].z, 0.0, e[j].x};
        a.axis[3 + 3 * j] = {e[j].y, -e[j].x, 0.0};
    }
    // Bounds every coordinate a block test meets (vertices, block centres, half-sizes) from above.
    const glm::dvec3 extent = glm::max(glm::max(glm::abs(v[0]), glm::abs(v[1])), glm::abs(v[2])) + glm::dvec3(dims) + 1.0;
    for (int k = 0; k < 10; ++k) {
        a.abs_axis[k] = glm::abs(a.axis[k]);
        const double d0 = glm::dot(a.axis[k], v[0]), d1 = glm::dot(a.axis[k], v[1]), d2 = glm::dot(a.axis[k], v[2]);
        a.lo[k] = std::min(d0, std::min(d1, d2));
        a.hi[k] = std::max(d0, std::max(d1, d2));
        a.margin[k] = 1e-9 * glm::dot(a.abs_axis[k], extent);
        if (!std::isfinite(a.lo[k]) || !std::isfinite(a.hi[k]) || !std::isfinite(a.margin[k])) a.usable = false;
    }
    return a;
}

// Is the block [lo, hi] (voxels, inclusive) separated from the triangle, with margin, along one of the axes?
bool block_misses(const Axes& a, glm::ivec3 lo, glm::ivec3 hi) {
    if (!a.usable) return false;
    const glm::dvec3 h = 0.5 * glm::dvec3(hi - lo + 1);
    const glm::dvec3 centre = glm::dvec3(lo) + h;
    for (int k = 0; k < 10; ++k) {
        const double c = glm::dot(a.axis[k], centre);
        const double r = glm::dot(a.abs_axis[k], h) + a.margin[k];
        if (a.lo[k] - c > r || a.hi[k] - c < -r) return true;
    }
    return false;
}

VkDeviceSize align_down(VkDeviceSize v, VkDeviceSize a) { return v / a * a; }
VkDeviceSize align_up(VkDeviceSize v, VkDeviceSize a) { return (v + a - 1) / a * a; }

// A z-slab of the grid whose bits fit one storage-buffer window.
struct Slab {
    int z_begin = 0, z_end = 0;
    VkDeviceSize offset = 0, range = 0;  // bytes of the bits buffer bound for it
};

// One descriptor set: some triangles' records and their tiles, all within one slab.
struct Batch {
    std::size_t slab = 0;
    std::size_t record_begin = 0, record_count = 0;  // in records
    std::size_t tile_begin = 0, tile_count = 0;      // in tiles
};

// A window [offset, offset + range) of a buffer that covers the bytes [begin, end), offset aligned.
struct Window {
    VkDeviceSize offset, range;
};
Window window(VkDeviceSize begin, VkDeviceSize end, VkDeviceSize align) {
    const VkDeviceSize offset = align_down(begin, align);
    return {offset, std::max<VkDeviceSize>(end - offset, 4)};
}

VkBufferMemoryBarrier2 buffer_barrier(const Buffer& b, VkPipelineStageFlags2 src_stage, VkAccessFlags2 src_access,
                                      VkPipelineStageFlags2 dst_stage, VkAccessFlags2 dst_access) {
    VkBufferMemoryBarrier2 m{VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER_2};
    m.srcStageMask = src_stage;
    m.srcAccessMask = src_access;
    m.dstStageMask = dst_stage;
    m.dstAccessMask = dst_access;
    m.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    m.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    m.buffer = b.buffer;
    m.offset = 0;
    m.size = VK_WHOLE_SIZE;
    return m;
}

}  // namespace

Result<GpuVoxelizer> GpuVoxelizer::create(const Context& ctx) {
    VkPhysicalDeviceFeatures supported{};
    vkGetPhysicalDeviceFeatures(ctx.physical, &supported);
    if (!supported.shaderFloat64)
        return make_error(std::string("gpu voxelizer: ") + ctx.properties.deviceName +
                          " has no shaderFloat64 (the exact test needs doubles); use the CPU voxelizer");
    Result<VkShaderModule> module = ctx.load_shader("voxelize.comp");
    if (!module) return module.error();

    GpuVoxelizer v;
    v.ctx_ = &ctx;
    VkDescriptorSetLayoutBinding bindings[3];
    for (std::uint32_t i = 0; i < 3; ++i)
        bindings[i] = {i, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo sli{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    sli.bindingCount = 3;
    sli.pBindings = bindings;
    VK_CHECK(vkCreateDescriptorSetLayout(ctx.device, &sli, nullptr, &v.set_layout_));
    const VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(Push)};
    VkPipelineLayoutCreateInfo pli{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    pli.setLayoutCount = 1;
    pli.pSetLayouts = &v.set_layout_;
    pli.pushConstantRangeCount = 1;
    pli.pPushConstantRanges = &push;
    VK_CHECK(vkCreatePipelineLayout(ctx.device, &pli, nullptr, &v.layout_));
    VkComputePipelineCreateInfo cpi{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    cpi.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    cpi.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    cpi.stage.module = module.value();
    cpi.stage.pName = "main";
    cpi.layout = v.layout_;
    const VkResult r = vkCreateComputePipelines(ctx.device, VK_NULL_HANDLE, 1, &cpi, nullptr, &v.pipeline_);
    vkDestroyShaderModule(ctx.device, module.value(), nullptr);
    if (r != VK_SUCCESS)
        return make_error(std::string("gpu voxelizer: cannot create the compute pipeline: ") + vk_result_name(r));
    return v;
}

GpuVoxelizer::GpuVoxelizer(GpuVoxelizer&& o) noexcept { *this = std::move(o); }

GpuVoxelizer& GpuVoxelizer::operator=(GpuVoxelizer&& o) noexcept {
    if (this != &o) {
        reset();
        ctx_ = std::exchange(o.ctx_, nullptr);
        set_layout_ = std::exchange(o.set_layout_, VK_NULL_HANDLE);
        layout_ = std::exchange(o.layout_, VK_NULL_HANDLE);
        pipeline_ = std::exchange(o.pipeline_, VK_NULL_HANDLE);
    }
    return *this;
}

GpuVoxelizer::~GpuVoxelizer() { reset(); }

void GpuVoxelizer::reset() {
    if (!ctx_) return;
    vkDestroyPipeline(ctx_->device, pipeline_, nullptr);
    vkDestroyPipelineLayout(ctx_->device, layout_, nullptr);
    vkDestroyDescriptorSetLayout(ctx_->device, set_layout_, nullptr);
    ctx_ = nullptr;
}

Result<VoxelGrid> GpuVoxelizer::voxelize(const VoxelGrid& grid, std::span<const TriangleSoup> soups,
                                         VoxelizeGpuStats* stats_out, const GpuVoxelizeOptions& options) const {
    const Clock::time_point t_start = Clock::now();
    const Context& ctx = *ctx_;
    VoxelizeGpuStats stats;
    if (grid.dims.x < 1 || grid.dims.y < 1 || grid.dims.z < 1 || grid.solid_bits.size() != (grid.voxel_count() + 63) / 64)
        return make_error("gpu voxelizer: the grid's bits do not match its dimensions (use make_grid)");

    const VkPhysicalDeviceLimits& limits = ctx.properties.limits;
    // Doubles in the record windows need 8-byte offsets; both are powers of two.
    const VkDeviceSize align = std::max<VkDeviceSize>(limits.minStorageBufferOffsetAlignment, 8);
    VkDeviceSize window_limit = limits.maxStorageBufferRange;
    if (options.max_window_bytes) window_limit = std::min<VkDeviceSize>(window_limit, options.max_window_bytes);
    std::uint32_t max_groups = limits.maxComputeWorkGroupCount[0];
    if (options.max_groups_per_dispatch) max_groups = std::min(max_groups, options.max_groups_per_dispatch);
    if (window_limit < 2 * align + kRecordBytes + kTileBytes)
        return make_error("gpu voxelizer: storage windows of " + std::to_string(window_limit) + " bytes are too small");

    // --- Preparation (CPU): grid units and candidate boxes, as the contract computes them.
    std::vector<Candidate> candidates;
    std::size_t input_triangles = 0;
    for (const TriangleSoup& s : soups) input_triangles += s.indices.size() / 3;
    candidates.reserve(input_triangles);
    std::vector<glm::dvec3> units;
    for (const TriangleSoup& s : soups) {
        stats.triangles += s.indices.size() / 3;
        units.resize(s.positions.size());
        for (std::size_t i = 0; i < s.positions.size(); ++i) units[i] = grid_units(grid, s.positions[i]);
        for (std::size_t t = 0; t + 2 < s.indices.size(); t += 3) {
            if (s.indices[t] >= s.positions.size() || s.indices[t + 1] >= s.positions.size() ||
                s.indices[t + 2] >= s.positions.size()) {
                ++stats.skipped;
                continue;
            }
            const glm::dvec3 p[3] = {units[s.indices[t]], units[s.indices[t + 1]], units[s.indices[t + 2]]};
            Candidate c;
            bool skipped = false;
            if (prepare_triangle(grid, p, c, skipped)) candidates.push_back(c);
            if (skipped) ++stats.skipped;
        }
    }

    // Slabs of z-layers whose bits fit a window (almost always one slab: 128 MiB is 2^30 voxels).
    const std::size_t plane = std::size_t(grid.dims.x) * std::size_t(grid.dims.y);
    auto slab_bytes = [&](int zb, int ze, Window& w) {
        const VkDeviceSize first_word = VkDeviceSize(plane * std::size_t(zb) / 32);
        const VkDeviceSize end_word = VkDeviceSize((plane * std::size_t(ze) - 1) / 32 + 1);
        w = window(first_word * 4, end_word * 4, align);
        return w.range;
    };
    std::vector<Slab> slabs;
    for (int zb = 0; zb < grid.dims.z;) {
        Window w{};
        if (slab_bytes(zb, zb + 1, w) > window_limit)
            return make_error("gpu voxelizer: one z-layer of " + std::to_string(plane) +
                              " voxels does not fit a storage window of " + std::to_string(window_limit) + " bytes");
        int ze = zb + 1;
        Window next{};
        while (ze < grid.dims.z && slab_bytes(zb, ze + 1, next) <= window_limit) {
            ++ze;
            w = next;
        }
        slabs.push_back({zb, ze, w.offset, w.range});
        zb = ze;
    }

    // Batches: records and tiles per slab, each batch's part fitting a window even after aligning it down.
    const std::size_t max_records = std::size_t((window_limit - align) / kRecordBytes);
    const std::size_t max_tiles = std::size_t((window_limit - align) / kTileBytes);
    std::vector<double> records;
    std::vector<std::uint32_t> tiles;
    records.reserve(candidates.size() * 9);  // at least one record and one tile per candidate
    tiles.reserve(candidates.size() * kTileWords);
    std::vector<Batch> batches;
    std::vector<std::pair<glm::ivec3, glm::ivec3>> block_stack;
    for (std::size_t si = 0; si < slabs.size(); ++si) {
        const Slab& slab = slabs[si];
        Batch b{si, 0, 0, 0, 0};
        auto flush = [&] {
            if (b.tile_count) batches.push_back(b);
            b = Batch{si, records.size() / 9, 0, tiles.size() / kTileWords, 0};
        };
        flush();
        auto add_record = [&](const Candidate& c) {
            if (b.record_count == max_records) flush();
            records.insert(records.end(), c.p, c.p + 9);
            ++b.record_count;
        };
        for (const Candidate& c : candidates) {
            const int z_lo = std::max(c.lo.z, slab.z_begin), z_hi = std::min(c.hi.z, slab.z_end - 1);
            if (z_hi < z_lo) continue;
            Axes axes;  // filled when the first block is tested: most triangles are one tile
            bool have_axes = false;
            bool recorded = false;
            auto emit = [&](glm::ivec3 lo, glm::ivec3 hi) {
                if (b.tile_count == max_tiles) {
                    flush();
                    recorded = false;  // the triangle's remaining tiles need its record in the new batch
                }
                if (!recorded) {
                    add_record(c);
                    recorded = true;
                }
                const glm::uvec3 size(hi - lo);
                tiles.insert(tiles.end(), {std::uint32_t(b.record_count - 1), std::uint32_t(lo.x), std::uint32_t(lo.y),
                                           std::uint32_t(lo.z), size.x | size.y << 8 | size.z << 16});
                ++b.tile_count;
            };
            // Blocks of whole tiles (anchored at the candidate box's corner), halved along their longest
            // side in tiles until one tile is left, dropping every block that clearly misses: the work
            // follows the triangle's surface, not its bounding box. The candidate box itself is not
            // tested (the box rule chose it).
            const glm::ivec3 box_lo(c.lo.x, c.lo.y, z_lo), box_hi(c.hi.x, c.hi.y, z_hi);
            if (box_hi.x - box_lo.x < kTile[0] && box_hi.y - box_lo.y < kTile[1] && box_hi.z - box_lo.z < kTile[2]) {
                emit(box_lo, box_hi);  // one tile, most triangles of a detailed mesh
                continue;
            }
            std::vector<std::pair<glm::ivec3, glm::ivec3>>& stack = block_stack;
            stack.assign(1, {box_lo, box_hi});
            bool whole = true;
            while (!stack.empty()) {
                const auto [lo, hi] = stack.back();
                stack.pop_back();
                if (!whole && !have_axes) {
                    axes = triangle_axes(c.p, grid.dims);
                    have_axes = true;
                }
                if (!whole && block_misses(axes, lo, hi)) {
                    ++stats.culled_blocks;
                    continue;
                }
                whole = false;
                int axis = -1;
                int most = 1;
                for (int a = 0; a < 3; ++a) {
                    const int n = (hi[a] - lo[a]) / kTile[a] + 1;  // tiles along a
                    if (n > most) {
                        most = n;
                        axis = a;
                    }
                }
                if (axis < 0) {
                    emit(lo, hi);
                    continue;
                }
                glm::ivec3 split_hi = hi, split_lo = lo;
                split_hi[axis] = lo[axis] + kTile[axis] * (most / 2) - 1;
                split_lo[axis] = split_hi[axis] + 1;
                stack.push_back({split_lo, hi});
                stack.push_back({lo, split_hi});
            }
        }
        flush();
    }
    stats.tiles = tiles.size() / kTileWords;
    stats.batches = batches.size();
    stats.prepare_ms = ms_since(t_start);

    // --- Upload: records then tiles in one input buffer; the bits start as the grid's.
    const Clock::time_point t_upload = Clock::now();
    const VkDeviceSize records_bytes = records.size() * sizeof(double);
    const VkDeviceSize tiles_offset = align_up(records_bytes, align);
    const VkDeviceSize input_bytes = std::max<VkDeviceSize>(tiles_offset + tiles.size() * sizeof(std::uint32_t), 16);
    const VkDeviceSize bits_bytes = grid.solid_bits.size() * sizeof(std::uint64_t);
    const bool initial_bits = std::any_of(grid.solid_bits.begin(), grid.solid_bits.end(),
                                          [](std::uint64_t w) { return w != 0; });
    // Where the first host-visible coherent memory type is also device-local and cached (lavapipe, integrated
    // GPUs), the shader can use host-written buffers directly and the host can read the bits back from
    // them: no staging copies, no upload submission. Elsewhere (discrete GPUs) staging copies.
    bool direct = !options.force_staging;
    for (std::uint32_t i = 0; direct && i < ctx.memory.memoryTypeCount; ++i) {
        const VkMemoryPropertyFlags f = ctx.memory.memoryTypes[i].propertyFlags;
        const VkMemoryPropertyFlags host = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
        if ((f & host) != host) continue;
        direct = (f & VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT) && (f & VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
        break;
    }
    stats.direct = direct;
    auto fill_input = [&](std::byte* dst) {
        // memcpy from an empty vector's null data() is undefined even for 0 bytes (no triangles).
        if (records_bytes) std::memcpy(dst, records.data(), records_bytes);
        if (!tiles.empty()) std::memcpy(dst + tiles_offset, tiles.data(), tiles.size() * sizeof(std::uint32_t));
    };
    const VkBufferUsageFlags transfer = direct ? 0 : VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
    Buffer input = create_buffer(ctx, input_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | transfer, direct);
    Buffer bits = create_buffer(ctx, bits_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | transfer, direct);
    Buffer readback;
    if (direct) {
        // Host writes before vkQueueSubmit are visible to the device without a barrier.
        fill_input(static_cast<std::byte*>(input.mapped));
        if (initial_bits)
            std::memcpy(bits.mapped, grid.solid_bits.data(), bits_bytes);
        else
            std::memset(bits.mapped, 0, bits_bytes);
    } else {
        Buffer staging = create_buffer(ctx, input_bytes + (initial_bits ? bits_bytes : 0), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
        auto* staged = static_cast<std::byte*>(staging.mapped);
        fill_input(staged);
        if (initial_bits) std::memcpy(staged + input_bytes, grid.solid_bits.data(), bits_bytes);
        readback = create_buffer(ctx, bits_bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
        ctx.submit_and_wait([&](VkCommandBuffer cmd) {
            const VkBufferCopy region{0, 0, input_bytes};
            vkCmdCopyBuffer(cmd, staging.buffer, input.buffer, 1, &region);
            if (initial_bits) {
                const VkBufferCopy bits_region{input_bytes, 0, bits_bytes};
                vkCmdCopyBuffer(cmd, staging.buffer, bits.buffer, 1, &bits_region);
            } else {
                vkCmdFillBuffer(cmd, bits.buffer, 0, VK_WHOLE_SIZE, 0);
            }
        });
    }

    // One descriptor set per batch: its records, its tiles and its slab's bits.
    VkDescriptorPool pool = VK_NULL_HANDLE;
    std::vector<VkDescriptorSet> sets(batches.size());
    std::vector<Push> pushes(batches.size());
    if (!batches.empty()) {
        const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, std::uint32_t(3 * batches.size())};
        VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
        dpi.maxSets = std::uint32_t(batches.size());
        dpi.poolSizeCount = 1;
        dpi.pPoolSizes = &size;
        VK_CHECK(vkCreateDescriptorPool(ctx.device, &dpi, nullptr, &pool));
        std::vector<VkDescriptorSetLayout> layouts(batches.size(), set_layout_);
        VkDescriptorSetAllocateInfo dai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
        dai.descriptorPool = pool;
        dai.descriptorSetCount = std::uint32_t(batches.size());
        dai.pSetLayouts = layouts.data();
        VK_CHECK(vkAllocateDescriptorSets(ctx.device, &dai, sets.data()));
        for (std::size_t i = 0; i < batches.size(); ++i) {
            const Batch& b = batches[i];
            const VkDeviceSize rec_begin = b.record_begin * kRecordBytes;
            const Window rw = window(rec_begin, rec_begin + b.record_count * kRecordBytes, align);
            const VkDeviceSize tile_begin = tiles_offset + b.tile_begin * kTileBytes;
            const Window tw = window(tile_begin, tile_begin + b.tile_count * kTileBytes, align);
            const Slab& s = slabs[b.slab];
            const VkDescriptorBufferInfo infos[3] = {{input.buffer, rw.offset, rw.range},
                                                     {input.buffer, tw.offset, tw.range},
                                                     {bits.buffer, s.offset, s.range}};
            VkWriteDescriptorSet writes[3];
            for (std::uint32_t k = 0; k < 3; ++k) {
                writes[k] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
                writes[k].dstSet = sets[i];
                writes[k].dstBinding = k;
                writes[k].descriptorCount = 1;
                writes[k].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
                writes[k].pBufferInfo = &infos[k];
            }
            vkUpdateDescriptorSets(ctx.device, 3, writes, 0, nullptr);
            pushes[i] = Push{std::uint32_t((tile_begin - tw.offset) / 4), 0,
                             std::uint32_t((rec_begin - rw.offset) / sizeof(double)), std::uint32_t(s.offset / 4),
                             std::uint32_t(grid.dims.x), std::uint32_t(grid.dims.y)};
        }
    }
    VkQueryPool queries = VK_NULL_HANDLE;
    if (ctx.timestamps) {
        VkQueryPoolCreateInfo qpi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
        qpi.queryType = VK_QUERY_TYPE_TIMESTAMP;
        qpi.queryCount = 2;
        VK_CHECK(vkCreateQueryPool(ctx.device, &qpi, nullptr, &queries));
    }
    stats.upload_ms = ms_since(t_upload);

    // --- Run: the dispatches, then the bits back to the host.
    const Clock::time_point t_run = Clock::now();
    ctx.submit_and_wait([&](VkCommandBuffer cmd) {
        if (!direct) {
            // The upload's copies and fill (an earlier submission) before the shader reads and writes.
            const VkBufferMemoryBarrier2 uploaded[2] = {
                buffer_barrier(input, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                               VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_READ_BIT),
                buffer_barrier(bits, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                               VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                               VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT)};
            pipeline_barrier(cmd, {}, uploaded);
        }
        if (queries) {
            vkCmdResetQueryPool(cmd, queries, 0, 2);
            vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, queries, 0);
        }
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
        bool first = true;
        for (std::size_t i = 0; i < batches.size(); ++i) {
            vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, 1, &sets[i], 0, nullptr);
            const std::size_t per_dispatch = std::size_t(max_groups) * kLocalSize;
            for (std::size_t done = 0; done < batches[i].tile_count; done += per_dispatch) {
                // Atomic ORs commute, but they are writes: order them after the previous dispatch's.
                if (!first) {
                    const VkBufferMemoryBarrier2 waw = buffer_barrier(
                        bits, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                        VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                        VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
                    pipeline_barrier(cmd, {}, {&waw, 1});
                }
                first = false;
                Push p = pushes[i];
                const std::size_t count = std::min(per_dispatch, batches[i].tile_count - done);
                p.tile_base += std::uint32_t(done * kTileWords);
                p.tile_count = std::uint32_t(count);
                vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof p, &p);
                vkCmdDispatch(cmd, std::uint32_t((count + kLocalSize - 1) / kLocalSize), 1, 1);
                ++stats.dispatches;
            }
        }
        if (queries) vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, queries, 1);
        if (direct) {
            // The shader's writes, made visible to the host that reads the bits from this buffer.
            const VkBufferMemoryBarrier2 to_host = buffer_barrier(bits, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                                                  VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                                                                  VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
            pipeline_barrier(cmd, {}, {&to_host, 1});
            return;
        }
        const VkBufferMemoryBarrier2 written = buffer_barrier(
            bits, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
            VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT,
            VK_ACCESS_2_TRANSFER_READ_BIT);
        pipeline_barrier(cmd, {}, {&written, 1});
        const VkBufferCopy region{0, 0, bits_bytes};
        vkCmdCopyBuffer(cmd, bits.buffer, readback.buffer, 1, &region);
        const VkBufferMemoryBarrier2 to_host = buffer_barrier(readback, VK_PIPELINE_STAGE_2_COPY_BIT,
                                                              VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                                              VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
        pipeline_barrier(cmd, {}, {&to_host, 1});
    });
    VoxelGrid out;
    out.dims = grid.dims;
    out.origin = grid.origin;
    out.voxel_size = grid.voxel_size;
    out.solid_bits.resize(grid.solid_bits.size());
    std::memcpy(out.solid_bits.data(), direct ? bits.mapped : readback.mapped, bits_bytes);
    stats.run_ms = ms_since(t_run);

    if (queries) {
        std::uint64_t ticks[2] = {0, 0};
        VK_CHECK(vkGetQueryPoolResults(ctx.device, queries, 0, 2, sizeof ticks, ticks, sizeof(std::uint64_t),
                                       VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
        stats.gpu_ms = double(ticks[1] - ticks[0]) * ctx.timestamp_period_ns * 1e-6;
        vkDestroyQueryPool(ctx.device, queries, nullptr);
    }
    if (pool) vkDestroyDescriptorPool(ctx.device, pool, nullptr);
    stats.total_ms = ms_since(t_start);
    if (stats_out) *stats_out = stats;
    return out;
}

Result<VoxelGrid> voxelize_scene_gpu(const GpuVoxelizer& gpu, const Scene& scene, int res, std::size_t memory_budget,
                                     VoxelizeGpuStats* stats) {
    if (scene.triangle_count() == 0) return make_error(scene.source + ": the scene has no triangles to voxelize");
    Result<VoxelGrid> grid = make_grid(scene.bounds(), res, memory_budget);
    if (!grid) return make_error(scene.source + ": " + grid.error().message);
    // The same surfaces voxelize_scene voxelizes: cut-out (alpha-masked) parts left out (engine/scene/alpha.h).
    const VoxelSurfaces surfaces = voxel_surfaces(scene, grid->voxel_size);
    std::vector<TriangleSoup> soups;
    soups.reserve(surfaces.soups.size());
    for (const VoxelSurfaces::Soup& s : surfaces.soups) soups.push_back({s.positions, s.indices});
    Result<VoxelGrid> g = gpu.voxelize(*grid, soups, stats);
    if (!g) return make_error(scene.source + ": " + g.error().message);
    return g;
}

Result<VoxelGrid> voxelize_gpu(const Context& ctx, const VoxelGrid& grid, std::span<const glm::vec3> positions,
                               std::span<const std::uint32_t> indices, VoxelizeGpuStats* stats) {
    Result<GpuVoxelizer> v = GpuVoxelizer::create(ctx);
    if (!v) return v.error();
    const TriangleSoup soup{positions, indices};
    return v->voxelize(grid, {&soup, 1}, stats);
}

Result<VoxelGrid> voxelize_gpu(const Context& ctx, const VoxelGrid& grid, std::span<const Mesh> meshes,
                               VoxelizeGpuStats* stats) {
    Result<GpuVoxelizer> v = GpuVoxelizer::create(ctx);
    if (!v) return v.error();
    std::vector<TriangleSoup> soups;
    soups.reserve(meshes.size());
    for (const Mesh& m : meshes) soups.push_back({m.positions, m.indices});
    return v->voxelize(grid, soups, stats);
}

}  // namespace skelgi::vk
