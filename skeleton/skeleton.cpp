// docs/method.md steps 2-6 in order, each a call into its own file; this one keeps only the glue
// between them (layouts, what is freed when, timings and the working-set estimate).
#include "skeleton/skeleton.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "skeleton/complex.h"
#include "skeleton/distance.h"
#include "skeleton/merge.h"
#include "skeleton/node_surfaces.h"
#include "util/parallel.h"
#include "util/timing.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace skelgi {

namespace {

using Clock = std::chrono::steady_clock;

// The grid's solid voxel count, or why the grid or the options cannot be skeletonized.
Result<std::size_t> checked_solid_count(const VoxelGrid& grid, const SkeletonOptions& options) {
    const glm::ivec3 dims = grid.dims;
    if (dims.x < 1 || dims.y < 1 || dims.z < 1 || grid.solid_bits.size() != (grid.voxel_count() + 63) / 64 ||
        !(grid.voxel_size > 0.0) || !std::isfinite(grid.voxel_size))
        return make_error("skeleton: the voxel grid is malformed (dimensions, voxel size or bit storage)");
    const PaddedLayout layout(dims);
    if (layout.size() * 8 >= (std::size_t(1) << 32))
        return make_error("skeleton: grid of " + std::to_string(grid.voxel_count()) +
                          " voxels is too large for 32-bit face ids");
    if (!(options.lifespan_scale >= 0.0) || !(options.node_spacing >= 0.0) || !std::isfinite(options.lifespan_scale) ||
        !std::isfinite(options.node_spacing))
        return make_error("skeleton: lifespan_scale and node_spacing must be finite and >= 0");
    if (options.threads < 0) return make_error("skeleton: threads must be >= 0 (0: all hardware threads)");
    if (!(options.merge_fraction >= 0.0) || !std::isfinite(options.merge_fraction))
        return make_error("skeleton: merge_fraction must be finite and >= 0 (0: no merging)");
    std::size_t solid = 0;
    for (std::uint64_t w : grid.solid_bits) solid += std::size_t(std::popcount(w));
    // bits past the last voxel are never set by the voxelizer; count only real voxels
    if (solid == 0) return make_error("skeleton: the grid has no solid voxel (no geometry inside it)");
    if (solid >= grid.voxel_count()) return make_error("skeleton: the grid has no void voxel (every voxel is solid)");
    return solid;
}

// Step 2 in the 16-bit fixed point and padded layout the collapse reads. The exact squared map is kept
// too: step 3 takes its maximal balls from it.
struct DistanceMaps {
    std::vector<std::uint32_t> d2;
    std::uint32_t max_d2 = 0;
    std::vector<std::uint16_t> dist;
};

Result<DistanceMaps> distance_maps(const VoxelGrid& grid, const PaddedLayout& layout, const std::atomic<bool>* cancel,
                                   int threads) {
    const glm::ivec3 dims = grid.dims;
    DistanceMaps m;
    m.dist.assign(layout.size(), 0);
    m.d2 = squared_distance_map(grid, cancel, threads);
    if (cancel && cancel->load(std::memory_order_relaxed)) return m;
    std::uint32_t& max_d2 = m.max_d2;
    for (std::uint32_t v : m.d2) max_d2 = std::max(max_d2, v);
    if (std::sqrt(double(max_d2)) * kDistanceScale > 65535.0)
        return make_error("skeleton: distances over 2047 voxels do not fit the 16-bit maps (grid too large)");
    // round(sqrt(d2) * scale) per voxel, from a table of every squared distance up to the largest while
    // it is smaller than the grid (the same expression, evaluated once per value instead of per voxel).
    auto fixed = [](std::uint32_t v) { return std::uint16_t(std::lround(std::sqrt(double(v)) * kDistanceScale)); };
    std::vector<std::uint16_t> table(std::size_t(max_d2) < grid.voxel_count() ? std::size_t(max_d2) + 1 : 0);
    for (std::size_t v = 0; v < table.size(); ++v) table[v] = fixed(std::uint32_t(v));
    parallel_for(std::size_t(dims.z), threads, nullptr, [&](std::size_t zz) {
        const int z = int(zz);
        for (int y = 0; y < dims.y; ++y) {
            const std::size_t row = grid.index(0, y, z), prow = layout.index(0, y, z);
            for (int x = 0; x < dims.x; ++x) {
                const std::uint32_t v = m.d2[row + std::size_t(x)];
                m.dist[prow + std::size_t(x)] = table.empty() ? fixed(v) : table[v];
            }
        }
    });
    return m;
}

// Step 3, same layout: two linear-time lower bounds of the opening, the larger kept: the power-diagram
// ball and the flood of maximal balls (skeleton/distance.h). Frees the squared map as soon as the centres
// carry the squared radii the rest needs; peak: the largest working set, in bytes.
std::vector<std::uint16_t> opening_maps(const VoxelGrid& grid, const PaddedLayout& layout,
                                        std::vector<std::uint32_t>&& d2, std::uint32_t max_d2,
                                        const std::vector<std::uint16_t>& dist, double pass_through,
                                        std::size_t& peak, const std::atomic<bool>* cancel, int threads) {
    auto cancelled = [&] { return cancel && cancel->load(std::memory_order_relaxed); };
    const glm::ivec3 dims = grid.dims;
    const std::size_t n = grid.voxel_count();
    BallCentres centres = maximal_ball_centres(grid, d2);
    peak = std::max(peak, 4 * n + 2 * layout.size() + 4 * centres.size());
    std::vector<std::uint32_t>().swap(d2);
    if (cancelled()) return {};
    std::vector<std::uint16_t> power;
    power_opening(grid, centres, power, cancel, threads);
    if (cancelled()) return {};
    peak = std::max(peak, 2 * layout.size() + (max_d2 <= 0xFFFFu ? 4 : 6) * n + 4 * centres.size());
    for (std::uint32_t& i : centres.index) {  // voxel indices -> padded layout
        const int x = int(i % std::uint32_t(dims.x)), y = int((i / std::uint32_t(dims.x)) % std::uint32_t(dims.y)),
                  z = int(i / (std::uint32_t(dims.x) * std::uint32_t(dims.y)));
        i = std::uint32_t(layout.index(x, y, z));
    }
    VoxelGrid padded;  // opening_map floods in whatever layout its grid argument describes
    padded.dims = layout.dims;
    std::vector<std::uint16_t> open = opening_map(padded, dist, centres, pass_through, cancel);
    if (cancelled()) return {};
    peak = std::max(peak, 2 * n + 4 * layout.size() + 4 * centres.size() + (pass_through > 0 ? 2 * layout.size() : 0));
    parallel_for(std::size_t(dims.z), threads, nullptr, [&](std::size_t zz) {
        const int z = int(zz);
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) {
                std::uint16_t& o = open[layout.index(x, y, z)];
                o = std::max(o, power[grid.index(x, y, z)]);
            }
    });
    return open;
}

// SkeletonOptions::keep_fields: the maps of steps 2-3 back in the voxel layout and in voxels.
void copy_fields(const VoxelGrid& grid, const PaddedLayout& layout, const std::vector<std::uint16_t>& dist,
                 const std::vector<std::uint16_t>& open, Skeleton& sk) {
    const glm::ivec3 dims = grid.dims;
    const std::size_t n = grid.voxel_count();
    sk.distance.assign(n, 0.f);
    sk.opening.assign(n, 0.f);
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) {
                const std::size_t p = layout.index(x, y, z), i = grid.index(x, y, z);
                sk.distance[i] = float(double(dist[p]) / kDistanceScale);
                sk.opening[i] = float(double(open[p]) / kDistanceScale);
            }
}

std::string fmt_topology_mismatch(const Topology& got, const Topology& want) {
    return "the replayed collapse left b0 " + std::to_string(got.components) + " b1 " + std::to_string(got.tunnels) +
           " b2 " + std::to_string(got.cavities) + " where the void has b0 " + std::to_string(want.components) +
           " b1 " + std::to_string(want.tunnels);
}

// What rebuild_skeleton brings to the build: the previous collapse's history and the voxels that changed.
struct Edit {
    const CollapseHistory* before = nullptr;
    VoxelBox changed;
    std::string fallback;  // set: collapse the whole grid, for this reason
};

// The box of the voxels whose solid bit differs between two grids of one geometry (empty: none).
VoxelBox changed_voxels(const VoxelGrid& a, const VoxelGrid& b) {
    VoxelBox box{glm::ivec3(std::numeric_limits<int>::max()), glm::ivec3(std::numeric_limits<int>::min())};
    const std::size_t n = a.voxel_count();
    for (std::size_t w = 0; w < a.solid_bits.size(); ++w) {
        std::uint64_t diff = a.solid_bits[w] ^ b.solid_bits[w];
        while (diff) {
            const std::size_t i = w * 64 + std::size_t(std::countr_zero(diff));
            diff &= diff - 1;
            if (i >= n) break;
            const int x = int(i % std::size_t(a.dims.x)), y = int((i / std::size_t(a.dims.x)) % std::size_t(a.dims.y)),
                      z = int(i / (std::size_t(a.dims.x) * std::size_t(a.dims.y)));
            box.lo = glm::min(box.lo, glm::ivec3(x, y, z));
            box.hi = glm::max(box.hi, glm::ivec3(x, y, z));
        }
    }
    return box.empty() ? VoxelBox{} : box;
}

// The collapse of an edit: the previous history replayed wherever it holds, live elsewhere
// (collapse_edited); accepted when the complex has the topology a whole collapse leaves (the void's
// components and tunnels, no cavity when punching), else the whole grid's collapse. `want`: the void's.
struct EditResult {
    CubicalComplex complex;
    CollapseResult result;
    Topology topology;  // of `complex`
};
EditResult edited_collapse(const VoxelGrid& grid, const Edit& edit, const std::vector<std::uint16_t>& dist,
                           const std::vector<std::uint16_t>& open, const SkeletonOptions& options, const Topology& want,
                           SkeletonRebuild& info, CollapseHistory* history) {
    info.changed = edit.changed;
    EditResult out;
    if (edit.fallback.empty()) {
        out.complex = void_complex(grid);
        CollapseHistory record;
        const EditedCollapse ec =
            collapse_edited(out.complex, dist, open, options, *edit.before, edit.changed, history ? &record : nullptr);
        out.result = ec.result;
        info.replayed = ec.replayed;
        info.live_faces = ec.live_faces;
        info.recollapsed = ec.live_box;
        if (out.result.cancelled) return out;
        out.topology = complex_topology(out.complex);
        if (out.topology.components == want.components && out.topology.tunnels == want.tunnels &&
            out.topology.cavities == (options.punch_cavities ? 0 : want.cavities)) {
            if (history) *history = std::move(record);
            info.incremental = true;
            return out;
        }
        info.fallback = fmt_topology_mismatch(out.topology, want);
    } else {
        info.fallback = edit.fallback;
    }
    out.complex = void_complex(grid);
    if (history) *history = CollapseHistory{};
    out.result = collapse(out.complex, dist, open, options, history);
    out.topology = complex_topology(out.complex);
    info.recollapsed = VoxelBox{glm::ivec3(0), grid.dims - 1};
    return out;
}

Result<Skeleton> build(const VoxelGrid& grid, const SkeletonOptions& options, const Edit* edit) {
    const auto t_total = Clock::now();
    auto cancelled = [&] { return options.cancel && options.cancel->load(std::memory_order_relaxed); };
    const Result<std::size_t> solid = checked_solid_count(grid, options);
    if (!solid) return solid.error();
    const PaddedLayout layout(grid.dims);
    const std::size_t n = grid.voxel_count();
    Skeleton sk;
    sk.stats.void_voxels = n - *solid;
    std::size_t peak = 0;

    // Distance map (docs/method.md step 2).
    auto t0 = Clock::now();
    const int threads = resolve_thread_count(options.threads);
    Result<DistanceMaps> distance = distance_maps(grid, layout, options.cancel, threads);
    if (!distance) return distance.error();
    std::vector<std::uint16_t> dist = std::move(distance->dist);
    sk.timings.distance = ms_since(t0);
    if (cancelled()) return make_error(kSkeletonCancelled);

    // Opening map (step 3).
    t0 = Clock::now();
    std::vector<std::uint16_t> open = opening_maps(grid, layout, std::move(distance->d2), distance->max_d2, dist,
                                                   options.opening_pass_through, peak, options.cancel, threads);
    sk.timings.opening = ms_since(t0);
    if (cancelled()) return make_error(kSkeletonCancelled);

    // Collapse (step 4). The void's chi is read off its complex before the collapse, so that the complex
    // is built once. An edit counts the void's topology first: it decides whether its replayed collapse
    // is accepted.
    t0 = Clock::now();
    CubicalComplex cx;
    CollapseResult cr;
    CollapseHistory history;
    // The history costs 8 bytes per event, about 5.6 events per void voxel (two-rooms at 128: 2.04 M for
    // 366 k): over the budget it is not kept, and the next edit is a whole build.
    const std::size_t history_estimate = 6 * 8 * sk.stats.void_voxels;
    const bool record = options.keep_history && history_estimate <= options.history_budget;
    if (options.keep_history && !record)
        sk.stats.history_refused = "the collapse history would take about " + std::to_string(history_estimate >> 20) +
                                   " MiB, over the budget of " + std::to_string(options.history_budget >> 20) + " MiB";
    std::optional<Topology> collapsed_topology;
    if (edit) {
        sk.stats.void_topology = void_topology_with_euler(grid, void_euler(grid));
        EditResult ec = edited_collapse(grid, *edit, dist, open, options, sk.stats.void_topology, sk.stats.rebuild,
                                            record ? &history : nullptr);
        cx = std::move(ec.complex);
        cr = ec.result;
        collapsed_topology = ec.topology;
    } else {
        cx = void_complex(grid);
        sk.stats.void_topology.euler = euler_characteristic(cx);
        if (cancelled()) return make_error(kSkeletonCancelled);
        cr = collapse(cx, dist, open, options, record ? &history : nullptr);
    }
    sk.timings.collapse = ms_since(t0);
    if (cr.cancelled || cancelled()) return make_error(kSkeletonCancelled);
    peak = std::max(peak, 4 * layout.size() + cx.bits.size() + cr.working_bytes);
    sk.stats.punched = cr.punched;
    sk.stats.remaining_squares = cr.remaining_squares;
    sk.stats.protected_edges = cr.protected_edges;
    // The collapse was the maps' last big reader: the kept fields do not add to its working set.
    if (options.keep_fields) copy_fields(grid, layout, dist, open, sk);
    std::vector<std::uint16_t>().swap(open);

    // Graph (step 5), then the optional merging of overlapping nodes (skeleton/merge.h).
    t0 = Clock::now();
    sk.stats.complex_topology = collapsed_topology ? *collapsed_topology : complex_topology(cx);
    if (record) {
        sk.memory.history = history.bytes();
        sk.history = std::make_shared<const CollapseHistory>(std::move(history));
    }
    GraphBuild gb = build_graph(std::move(cx), cr.remaining_squares > 0, std::move(dist), grid, options.node_spacing);
    sk.stats.lattice_nodes = gb.lattice_coord.size();
    SkeletonGraph& g = sk.graph;
    g = std::move(gb.graph);
    std::vector<std::uint32_t> merged_id;  // input node -> merged node, empty when not merging
    if (options.merge_fraction > 0.0) {
        const std::uint32_t before = g.node_count();
        merged_id = merge_overlapping_nodes(g, options.merge_fraction);
        sk.stats.merged_nodes = before - g.node_count();
    }
    sk.timings.graph = ms_since(t0);
    if (cancelled()) return make_error(kSkeletonCancelled);

    // Topology of the void and of the graph. The void's floods run here, once the collapse's per-point
    // arrays are gone, so their stacks add to less.
    if (!edit) sk.stats.void_topology = void_topology_with_euler(grid, sk.stats.void_topology.euler);
    const GraphTopology gt = graph_topology(g);
    sk.stats.graph_components = gt.components;
    sk.stats.endpoints = gt.endpoints;
    sk.stats.graph_cycles = gt.cycles;
    if (cancelled()) return make_error(kSkeletonCancelled);

    // Voxel -> node map (step 6).
    t0 = Clock::now();
    NodeMapBuild nm = build_node_map(grid, gb.lattice_coord, gb.lattice_node, merged_id);
    peak = std::max(peak, 4 * n + n + 8 * gb.lattice_coord.size());
    sk.map = std::move(nm.map);
    sk.stats.unmapped_void_voxels = nm.unmapped_void_voxels;
    if (cancelled()) return make_error(kSkeletonCancelled);
    // Per-node surface statistics for the heuristics' falloff (skeleton/node_surfaces.h): one more pass
    // over the grid, once per skeleton, shared by every light table.
    sk.surfaces = std::make_shared<const NodeSurfaces>(node_surfaces(g, grid, sk.map));
    sk.timings.mapping = ms_since(t0);

    sk.memory.grid = grid.solid_bits.size() * 8;
    sk.memory.skeleton = sk.map.memory_bytes() + g.position.size() * (sizeof(glm::dvec3) + sizeof(double)) +
                         g.edges.size() * sizeof(SkeletonGraph::Edge) +
                         4 * (g.adjacency_offset.size() + g.adjacency.size() + g.adjacency_edge.size()) +
                         sk.surfaces->count.size() * (sizeof(std::uint32_t) + sizeof(glm::dvec3) + sizeof(double));
    sk.memory.peak_estimate = peak + sk.memory.grid;
#if defined(__GLIBC__)
    // The phases' freed arrays sit in the C heap in pieces the allocator keeps (measured: RSS 66 MiB above
    // the 20 MiB result at 256^3); hand them back so what stays resident is the result.
    malloc_trim(0);
#endif
    sk.timings.total = ms_since(t_total);
    return sk;
}

}  // namespace

Result<Skeleton> build_skeleton(const VoxelGrid& grid, const SkeletonOptions& options) {
    return build(grid, options, nullptr);
}

Result<Skeleton> rebuild_skeleton(const Skeleton& before, const VoxelGrid& before_grid, const VoxelGrid& grid,
                                  const SkeletonOptions& options) {
    Edit edit;
    edit.before = before.history.get();
    if (!edit.before) edit.fallback = "the previous skeleton kept no collapse history";
    else if (grid.dims != before_grid.dims || grid.origin != before_grid.origin ||
             grid.voxel_size != before_grid.voxel_size || grid.solid_bits.size() != before_grid.solid_bits.size())
        edit.fallback = "the grid's dimensions, origin or voxel size changed";
    else edit.changed = changed_voxels(before_grid, grid);
    return build(grid, options, &edit);
}

}  // namespace skelgi
