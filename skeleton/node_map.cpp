// docs/method.md step 6: the voxel -> node map (node_map.h).
#include "skeleton/node_map.h"

#include <algorithm>
#include <cmath>

namespace skelgi {

namespace {

// Per voxel, the node whose seeds its breadth-first wave reached first; kNoNode on solid and unreached void.
std::vector<std::uint32_t> nearest_node_labels(const VoxelGrid& grid, const std::vector<glm::ivec3>& lattice_coord,
                                               const std::vector<std::uint32_t>& lattice_node,
                                               const std::vector<std::uint32_t>& merged_id) {
    const glm::ivec3 dims = grid.dims;
    std::vector<std::uint32_t> label(grid.voxel_count(), kNoNode);
    std::vector<std::uint32_t> frontier, next;
    for (std::uint32_t i = 0; i < lattice_node.size(); ++i) {
        std::uint32_t node = lattice_node[i];
        if (node == kNoNode) continue;
        if (!merged_id.empty()) node = merged_id[node];
        for (int k = 0; k < 8; ++k) {
            const glm::ivec3 v = lattice_coord[i] - glm::ivec3(k & 1, (k >> 1) & 1, (k >> 2) & 1);
            if (!grid.inside(v)) continue;
            const std::size_t j = grid.index(v.x, v.y, v.z);
            if (grid.solid(j) || label[j] != kNoNode) continue;
            label[j] = node;
            frontier.push_back(std::uint32_t(j));
        }
    }
    // The 27 offsets of the neighbourhood in visiting order (z, then y, then x): interior voxels use them
    // directly, voxels on the grid's outer layer test each neighbour's coordinates.
    std::ptrdiff_t offset[27];
    for (int k = 0; k < 27; ++k)
        offset[k] = std::ptrdiff_t(k % 3 - 1) +
                    std::ptrdiff_t(dims.x) * (std::ptrdiff_t(k / 3 % 3 - 1) + std::ptrdiff_t(dims.y) * std::ptrdiff_t(k / 9 - 1));
    const std::uint32_t sx = std::uint32_t(dims.x), sxy = std::uint32_t(dims.x) * std::uint32_t(dims.y);
    while (!frontier.empty()) {
        next.clear();
        for (std::uint32_t q : frontier) {
            const int x = int(q % sx), y = int((q / sx) % std::uint32_t(dims.y)), z = int(q / sxy);
            const bool interior = x > 0 && y > 0 && z > 0 && x + 1 < dims.x && y + 1 < dims.y && z + 1 < dims.z;
            const std::uint32_t node = label[q];
            if (interior) {
                for (int k = 0; k < 27; ++k) {
                    const std::size_t j = std::size_t(std::ptrdiff_t(q) + offset[k]);
                    if (label[j] != kNoNode || grid.solid(j)) continue;
                    label[j] = node;
                    next.push_back(std::uint32_t(j));
                }
                continue;
            }
            for (int k = 0; k < 27; ++k) {
                if (!grid.inside(glm::ivec3(x + k % 3 - 1, y + k / 3 % 3 - 1, z + k / 9 - 1))) continue;
                const std::size_t j = std::size_t(std::ptrdiff_t(q) + offset[k]);
                if (label[j] != kNoNode || grid.solid(j)) continue;
                label[j] = node;
                next.push_back(std::uint32_t(j));
            }
        }
        frontier.swap(next);
    }
    return label;
}

}  // namespace

VoxelNodeMap palette_map(const VoxelGrid& grid, const std::vector<std::uint32_t>& label,
                         std::size_t* unmapped_void_voxels) {
    const glm::ivec3 dims = grid.dims;
    const std::size_t n = grid.voxel_count();
    VoxelNodeMap map;
    map.dims = dims;
    map.block_dims = (dims + VoxelNodeMap::kBlock - 1) / VoxelNodeMap::kBlock;
    map.palette_index.assign(n, VoxelNodeMap::kNoPaletteEntry);
    const std::size_t blocks = std::size_t(map.block_dims.x) * std::size_t(map.block_dims.y) * std::size_t(map.block_dims.z);
    map.palette_offset.assign(blocks + 1, 0);
    std::size_t unmapped = 0;
    std::vector<std::uint32_t> local;
    std::size_t b = 0;
    for (int bz = 0; bz < map.block_dims.z; ++bz)
        for (int by = 0; by < map.block_dims.y; ++by)
            for (int bx = 0; bx < map.block_dims.x; ++bx, ++b) {
                map.palette_offset[b] = std::uint32_t(map.palette.size());
                local.clear();
                for (int z = bz * 4; z < std::min(dims.z, bz * 4 + 4); ++z)
                    for (int y = by * 4; y < std::min(dims.y, by * 4 + 4); ++y)
                        for (int x = bx * 4; x < std::min(dims.x, bx * 4 + 4); ++x) {
                            const std::size_t i = grid.index(x, y, z);
                            const std::uint32_t node = label[i];
                            if (node == kNoNode) {
                                if (!grid.solid(i)) ++unmapped;
                                continue;
                            }
                            auto it = std::find(local.begin(), local.end(), node);
                            if (it == local.end()) {
                                local.push_back(node);
                                it = local.end() - 1;
                            }
                            map.palette_index[i] = std::uint8_t(it - local.begin());
                        }
                map.palette.insert(map.palette.end(), local.begin(), local.end());
            }
    map.palette_offset[blocks] = std::uint32_t(map.palette.size());
    if (unmapped_void_voxels) *unmapped_void_voxels = unmapped;
    return map;
}

NodeMapBuild build_node_map(const VoxelGrid& grid, const std::vector<glm::ivec3>& lattice_coord,
                            const std::vector<std::uint32_t>& lattice_node,
                            const std::vector<std::uint32_t>& merged_id) {
    NodeMapBuild out;
    out.map = palette_map(grid, nearest_node_labels(grid, lattice_coord, lattice_node, merged_id), &out.unmapped_void_voxels);
    return out;
}

std::uint32_t node_for_surface_point(const VoxelGrid& grid, const VoxelNodeMap& map, glm::dvec3 p, glm::dvec3 n) {
    if (map.palette_index.empty() || grid.voxel_size <= 0.0) return kNoNode;
    const double len = glm::length(n);
    const glm::dvec3 dir = (len > 0.0 && std::isfinite(len)) ? n / len : glm::dvec3(0.0);
    auto lookup = [&](glm::ivec3 v) -> std::uint32_t {
        if (!grid.inside(v)) return kNoNode;
        const std::size_t i = grid.index(v.x, v.y, v.z);
        return grid.solid(i) ? kNoNode : map.node_at(v.x, v.y, v.z);
    };
    for (int k = 0; k <= 16; ++k) {
        const std::uint32_t node = lookup(grid.voxel_of(p + dir * (0.25 * double(k) * grid.voxel_size)));
        if (node != kNoNode) return node;
    }
    // Fallback (grazing normals, thick walls): nearest voxel centre with a node within 3 voxels, on the
    // normal's side of the surface.
    const glm::ivec3 c = grid.voxel_of(p);
    std::uint32_t best = kNoNode;
    double best_d = 1e300;
    for (int dz = -3; dz <= 3; ++dz)
        for (int dy = -3; dy <= 3; ++dy)
            for (int dx = -3; dx <= 3; ++dx) {
                const glm::ivec3 v = c + glm::ivec3(dx, dy, dz);
                const glm::dvec3 w = grid.voxel_center(v) - p;
                if (glm::dot(w, dir) < 0.0) continue;
                const std::uint32_t node = lookup(v);
                if (node == kNoNode) continue;
                const double d = glm::dot(w, w);
                if (d < best_d) best_d = d, best = node;
            }
    return best;
}

}  // namespace skelgi
