#include "skeleton/regions.h"

#include <algorithm>
#include <numeric>

#include "skeleton/graph_build.h"
#include "skeleton/node_map.h"
#include "skeleton/visibility.h"

namespace skelgi {
namespace {

std::uint32_t find(std::vector<std::uint32_t>& parent, std::uint32_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
}

}  // namespace

RegionPartition partition_regions(const VoxelGrid& grid, const std::vector<std::uint32_t>& voxel_node,
                                  const SkeletonGraph& graph, int cell_voxels) {
    RegionPartition out;
    const int C = std::max(1, cell_voxels);
    const glm::ivec3 d = grid.dims;
    const std::size_t n = grid.voxel_count();
    // Union-find over voxels: a voxel joins its +x, +y, +z neighbour of the same node in the same cell.
    std::vector<std::uint32_t> parent(n);
    std::iota(parent.begin(), parent.end(), 0u);
    for (int z = 0; z < d.z; ++z)
        for (int y = 0; y < d.y; ++y)
            for (int x = 0; x < d.x; ++x) {
                const std::size_t i = grid.index(x, y, z);
                const std::uint32_t node = voxel_node[i];
                if (node == kNoNode) continue;
                const glm::ivec3 v(x, y, z);
                for (int axis = 0; axis < 3; ++axis) {
                    glm::ivec3 u = v;
                    ++u[axis];
                    if (u[axis] >= d[axis] || u[axis] % C == 0) continue;  // outside, or the next cell
                    const std::size_t j = grid.index(u.x, u.y, u.z);
                    if (voxel_node[j] != node) continue;
                    const std::uint32_t a = find(parent, std::uint32_t(i)), b = find(parent, std::uint32_t(j));
                    if (a != b) parent[std::max(a, b)] = std::min(a, b);
                }
            }
    // Pieces numbered in voxel order of their first voxel (deterministic).
    std::vector<std::uint32_t> piece(n, kNoNode), piece_of_root(n, kNoNode), piece_node;
    std::vector<glm::dvec3> piece_sum;
    std::vector<double> piece_count;
    auto coord = [&](std::size_t i) {
        return glm::ivec3(int(i % std::size_t(d.x)), int((i / std::size_t(d.x)) % std::size_t(d.y)),
                          int(i / (std::size_t(d.x) * std::size_t(d.y))));
    };
    for (std::size_t i = 0; i < n; ++i) {
        if (voxel_node[i] == kNoNode) continue;
        const std::uint32_t r = find(parent, std::uint32_t(i));
        if (piece_of_root[r] == kNoNode) {
            piece_of_root[r] = std::uint32_t(piece_node.size());
            piece_node.push_back(voxel_node[i]);
            piece_sum.emplace_back(0.0);
            piece_count.push_back(0.0);
        }
        piece[i] = piece_of_root[r];
        piece_sum[piece[i]] += glm::dvec3(coord(i));
        piece_count[piece[i]] += 1.0;
    }
    // Each piece's core: its voxel nearest its centroid.
    const std::size_t pieces = piece_node.size();
    std::vector<std::size_t> core(pieces, 0);
    std::vector<double> core_d2(pieces, 1e300);
    for (std::size_t i = 0; i < n; ++i) {
        if (piece[i] == kNoNode) continue;
        const std::uint32_t k = piece[i];
        const glm::dvec3 off = glm::dvec3(coord(i)) - piece_sum[k] / piece_count[k];
        const double d2 = glm::dot(off, off);
        if (d2 < core_d2[k]) core_d2[k] = d2, core[k] = i;
    }
    // A piece can wrap round the edge of a thin wall or a door inside its cell (its void joins through the
    // gap): the surfaces on the far side must not share its value. Voxels next to a surface (a solid
    // 6-neighbour) that do not see the core in a straight line through the void form a piece of their own.
    std::vector<std::uint8_t> hidden(n, 0);
    for (int z = 0; z < d.z; ++z)
        for (int y = 0; y < d.y; ++y)
            for (int x = 0; x < d.x; ++x) {
                const std::size_t i = grid.index(x, y, z);
                if (piece[i] == kNoNode || i == core[piece[i]]) continue;
                bool shell = false;
                for (int axis = 0; axis < 3 && !shell; ++axis)
                    for (int step : {-1, 1}) {
                        glm::ivec3 u(x, y, z);
                        u[axis] += step;
                        if (grid.inside(u) && grid.solid(grid.index(u.x, u.y, u.z))) shell = true;
                    }
                if (!shell) continue;
                hidden[i] = segment_visible(grid, grid.voxel_center({x, y, z}), grid.voxel_center(coord(core[piece[i]]))) ? 0 : 1;
            }
    // Regions: (piece, hidden), numbered in voxel order.
    std::vector<std::uint32_t> label(n, kNoNode), region_of(2 * pieces, kNoNode);
    std::vector<glm::dvec3> sum;
    std::vector<double> count;
    for (std::size_t i = 0; i < n; ++i) {
        if (piece[i] == kNoNode) continue;
        const std::size_t key = 2 * std::size_t(piece[i]) + hidden[i];
        if (region_of[key] == kNoNode) {
            region_of[key] = std::uint32_t(out.node.size());
            out.node.push_back(piece_node[piece[i]]);
            sum.emplace_back(0.0);
            count.push_back(0.0);
        }
        const std::uint32_t k = region_of[key];
        label[i] = k;
        sum[k] += grid.voxel_center(coord(i));
        count[k] += 1.0;
    }
    const std::size_t regions = out.node.size();
    out.graph.position.resize(regions);
    out.graph.maxball.resize(regions);
    for (std::size_t k = 0; k < regions; ++k) {
        out.graph.position[k] = sum[k] / count[k];
        const std::uint32_t node = out.node[k];
        out.graph.maxball[k] = node < graph.maxball.size() ? graph.maxball[node] : grid.voxel_size;
    }
    // Edges between regions whose voxels touch. A border is met at many voxels in a row: per axis, a pair
    // equal to the last one that axis found is not stored again (the sort below drops the rest).
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    std::pair<std::uint32_t, std::uint32_t> last[3] = {{kNoNode, kNoNode}, {kNoNode, kNoNode}, {kNoNode, kNoNode}};
    for (int z = 0; z < d.z; ++z)
        for (int y = 0; y < d.y; ++y)
            for (int x = 0; x < d.x; ++x) {
                const std::uint32_t a = label[grid.index(x, y, z)];
                if (a == kNoNode) continue;
                const glm::ivec3 v(x, y, z);
                for (int axis = 0; axis < 3; ++axis) {
                    glm::ivec3 u = v;
                    ++u[axis];
                    if (u[axis] >= d[axis]) continue;
                    const std::uint32_t b = label[grid.index(u.x, u.y, u.z)];
                    if (b == kNoNode || b == a) continue;
                    const std::pair<std::uint32_t, std::uint32_t> e(std::min(a, b), std::max(a, b));
                    if (e == last[axis]) continue;
                    last[axis] = e;
                    pairs.push_back(e);
                }
            }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    for (const auto& [a, b] : pairs)
        out.graph.edges.push_back({a, b, glm::length(out.graph.position[a] - out.graph.position[b])});
    build_adjacency(out.graph);
    out.map = palette_map(grid, label);
    return out;
}

}  // namespace skelgi
