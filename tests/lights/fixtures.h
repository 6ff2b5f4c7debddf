// Hand-built voxel grids, skeleton graphs and voxel->node maps for the light-table and heuristic tests,
// independent of the skeleton builder so the heuristics are checked against values worked out by hand.
#pragma once
#include <cstdint>
#include <deque>
#include <vector>

#include <glm/glm.hpp>

#include "skeleton/graph.h"
#include "skeleton/grid.h"
#include "skeleton/light_table.h"

namespace skelgi::test {

inline VoxelGrid make_grid(glm::ivec3 dims, bool solid, double voxel_size = 1.0, glm::dvec3 origin = glm::dvec3(0.0)) {
    VoxelGrid g;
    g.dims = dims;
    g.voxel_size = voxel_size;
    g.origin = origin;
    g.solid_bits.assign((g.voxel_count() + 63) / 64, solid ? ~std::uint64_t(0) : 0);
    return g;
}

// Sets voxels of [lo, hi) (voxel indices) to void or solid.
inline void fill(VoxelGrid& g, glm::ivec3 lo, glm::ivec3 hi, bool solid) {
    for (int z = lo.z; z < hi.z; ++z)
        for (int y = lo.y; y < hi.y; ++y)
            for (int x = lo.x; x < hi.x; ++x) {
                const std::size_t i = g.index(x, y, z);
                if (solid)
                    g.solid_bits[i >> 6] |= std::uint64_t(1) << (i & 63);
                else
                    g.solid_bits[i >> 6] &= ~(std::uint64_t(1) << (i & 63));
            }
}

// The palette storage of VoxelNodeMap from a plain node id per voxel.
inline VoxelNodeMap make_map(glm::ivec3 dims, const std::vector<std::uint32_t>& node_per_voxel) {
    VoxelNodeMap m;
    const int B = VoxelNodeMap::kBlock;
    m.dims = dims;
    m.block_dims = (dims + (B - 1)) / B;
    m.palette_index.assign(node_per_voxel.size(), VoxelNodeMap::kNoPaletteEntry);
    m.palette_offset.push_back(0);
    for (int bz = 0; bz < m.block_dims.z; ++bz)
        for (int by = 0; by < m.block_dims.y; ++by)
            for (int bx = 0; bx < m.block_dims.x; ++bx) {
                const std::size_t start = m.palette.size();
                for (int z = bz * B; z < std::min(dims.z, bz * B + B); ++z)
                    for (int y = by * B; y < std::min(dims.y, by * B + B); ++y)
                        for (int x = bx * B; x < std::min(dims.x, bx * B + B); ++x) {
                            const std::size_t i = std::size_t(x) + std::size_t(dims.x) * (std::size_t(y) + std::size_t(dims.y) * std::size_t(z));
                            const std::uint32_t node = node_per_voxel[i];
                            if (node == kNoNode) continue;
                            std::size_t k = start;
                            while (k < m.palette.size() && m.palette[k] != node) ++k;
                            if (k == m.palette.size()) m.palette.push_back(node);
                            m.palette_index[i] = std::uint8_t(k - start);
                        }
                m.palette_offset.push_back(std::uint32_t(m.palette.size()));
            }
    return m;
}

// Every void voxel gets the node whose voxel a 6-connected breadth-first search through the void reaches
// first (ties by node order): a stand-in for the skeleton module's mapping.
inline VoxelNodeMap map_by_flood(const VoxelGrid& g, const SkeletonGraph& graph) {
    std::vector<std::uint32_t> node(g.voxel_count(), kNoNode);
    std::deque<glm::ivec3> queue;
    for (std::uint32_t n = 0; n < graph.node_count(); ++n) {
        const glm::ivec3 v = g.voxel_of(graph.position[n]);
        if (!g.inside(v) || g.solid(v.x, v.y, v.z) || node[g.index(v.x, v.y, v.z)] != kNoNode) continue;
        node[g.index(v.x, v.y, v.z)] = n;
        queue.push_back(v);
    }
    const glm::ivec3 steps[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    while (!queue.empty()) {
        const glm::ivec3 v = queue.front();
        queue.pop_front();
        for (const glm::ivec3& s : steps) {
            const glm::ivec3 w = v + s;
            if (!g.inside(w) || g.solid(w.x, w.y, w.z) || node[g.index(w.x, w.y, w.z)] != kNoNode) continue;
            node[g.index(w.x, w.y, w.z)] = node[g.index(v.x, v.y, v.z)];
            queue.push_back(w);
        }
    }
    return make_map(g.dims, node);
}

inline void add_edge(SkeletonGraph& g, std::uint32_t a, std::uint32_t b) {
    g.edges.push_back({std::min(a, b), std::max(a, b), glm::length(g.position[a] - g.position[b])});
}

inline std::uint32_t add_node(SkeletonGraph& g, glm::dvec3 p, double maxball) {
    g.position.push_back(p);
    g.maxball.push_back(maxball);
    return g.node_count() - 1;
}

inline void finish_adjacency(SkeletonGraph& g) {
    const std::uint32_t n = g.node_count();
    g.adjacency_offset.assign(n + 1, 0);
    for (const auto& e : g.edges) {
        ++g.adjacency_offset[e.a + 1];
        ++g.adjacency_offset[e.b + 1];
    }
    for (std::uint32_t i = 0; i < n; ++i) g.adjacency_offset[i + 1] += g.adjacency_offset[i];
    g.adjacency.resize(g.adjacency_offset[n]);
    g.adjacency_edge.resize(g.adjacency_offset[n]);
    std::vector<std::uint32_t> fill_at(g.adjacency_offset.begin(), g.adjacency_offset.end() - 1);
    for (std::uint32_t k = 0; k < g.edges.size(); ++k) {
        const auto& e = g.edges[k];
        g.adjacency[fill_at[e.a]] = e.b;
        g.adjacency_edge[fill_at[e.a]++] = k;
        g.adjacency[fill_at[e.b]] = e.a;
        g.adjacency_edge[fill_at[e.b]++] = k;
    }
}

// A polyline of nodes from a to b (inclusive), `count` nodes, each joined to the previous; returns the ids.
inline std::vector<std::uint32_t> add_chain(SkeletonGraph& g, glm::dvec3 a, glm::dvec3 b, int count, double maxball,
                                            std::uint32_t attach_to = kNoNode) {
    std::vector<std::uint32_t> ids;
    for (int i = 0; i < count; ++i) {
        const double t = count == 1 ? 0.0 : double(i) / double(count - 1);
        ids.push_back(add_node(g, a + (b - a) * t, maxball));
        if (i > 0) add_edge(g, ids[i - 1], ids[i]);
    }
    if (attach_to != kNoNode && !ids.empty()) add_edge(g, attach_to, ids.front());
    return ids;
}

struct World {
    VoxelGrid grid;
    SkeletonGraph graph;
    VoxelNodeMap map;
};

// A straight corridor along x: void voxels x in [1, len+1), y, z in [1, 4) inside solid walls; nodes on the
// centre line at every voxel centre (maxball 1.5, the half-width).
inline World corridor(int len, double scale = 1.0) {
    World w;
    w.grid = make_grid({len + 2, 5, 5}, true, scale);
    fill(w.grid, {1, 1, 1}, {len + 1, 4, 4}, false);
    add_chain(w.graph, glm::dvec3(1.5, 2.5, 2.5) * scale, glm::dvec3(len + 0.5, 2.5, 2.5) * scale, len, 1.5 * scale);
    finish_adjacency(w.graph);
    w.map = map_by_flood(w.grid, w.graph);
    return w;
}

// An L: leg A along x (x in [1, 29), y, z in [1, 4)), leg B along y from the corner (x in [1, 4),
// y in [1, 29)). Nodes on both centre lines, the corner node shared. Returns the corner node id in `corner`.
inline World l_corridor(std::uint32_t& corner) {
    World w;
    w.grid = make_grid({30, 30, 5}, true);
    fill(w.grid, {1, 1, 1}, {29, 4, 4}, false);
    fill(w.grid, {1, 1, 1}, {4, 29, 4}, false);
    const auto leg_a = add_chain(w.graph, {2.5, 2.5, 2.5}, {28.5, 2.5, 2.5}, 27, 1.5);
    corner = leg_a.front();
    add_chain(w.graph, {2.5, 3.5, 2.5}, {2.5, 28.5, 2.5}, 26, 1.5, corner);
    finish_adjacency(w.graph);
    w.map = map_by_flood(w.grid, w.graph);
    return w;
}

inline LightSource point_light(glm::dvec3 p, double intensity = 1.0) {
    LightSource l;
    l.name = "test";
    l.kind = LightKind::Point;
    l.position = p;
    l.intensity = glm::dvec3(intensity);
    return l;
}

}  // namespace skelgi::test
