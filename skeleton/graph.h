// The curvilinear skeleton as a graph, and the map from void voxels to their nearest node (the outputs
// of docs/method.md steps 5 and 6).
// Plain data handed from the skeleton builder to light tables, heuristics and the renderer.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace skelgi {

inline constexpr std::uint32_t kNoNode = 0xFFFFFFFFu;

struct SkeletonGraph {
    // Per node.
    std::vector<glm::dvec3> position;  // world units
    std::vector<double> maxball;       // maximal-ball radius, world units, > 0
    // Undirected edges, each stored once (a < b), Euclidean length in world units.
    struct Edge {
        std::uint32_t a, b;
        double length;
    };
    std::vector<Edge> edges;
    // Adjacency in CSR form, derived from edges (both directions): neighbours of n are
    // adjacency[offset[n] .. offset[n+1]), with the index of the edge in adjacency_edge.
    std::vector<std::uint32_t> adjacency_offset;
    std::vector<std::uint32_t> adjacency;
    std::vector<std::uint32_t> adjacency_edge;

    std::uint32_t node_count() const { return std::uint32_t(position.size()); }
};

// For each voxel of the grid (same linear index as VoxelGrid), the nearest node reachable through the
// void, or kNoNode for solid voxels and for void that reaches no node (sealed interiors).
// Storage: the grid is cut into 4x4x4 blocks; each block keeps the distinct nodes its voxels map to (a
// palette) and each voxel one byte, its position in that palette (kNoPaletteEntry for none). At 256^3
// that is ~17 MB instead of 67 MB for a plain uint32 per voxel (the resident budget is ~2 bytes/voxel).
// Other modules use only node_of() / node_at().
struct VoxelNodeMap {
    static constexpr int kBlock = 4;
    static constexpr std::uint8_t kNoPaletteEntry = 0xFF;
    glm::ivec3 dims{0};
    glm::ivec3 block_dims{0};                   // ceil(dims / kBlock)
    std::vector<std::uint8_t> palette_index;    // per voxel, linear voxel index
    std::vector<std::uint32_t> palette_offset;  // per block (+1 sentinel): start of its palette
    std::vector<std::uint32_t> palette;         // node ids, all blocks' palettes back to back

    std::uint32_t node_at(int x, int y, int z) const {
        const std::size_t i =
            std::size_t(x) + std::size_t(dims.x) * (std::size_t(y) + std::size_t(dims.y) * std::size_t(z));
        const std::uint8_t k = palette_index[i];
        if (k == kNoPaletteEntry) return kNoNode;
        const std::size_t b = std::size_t(x / kBlock) +
                              std::size_t(block_dims.x) *
                                  (std::size_t(y / kBlock) + std::size_t(block_dims.y) * std::size_t(z / kBlock));
        return palette[palette_offset[b] + k];
    }
    std::uint32_t node_of(std::size_t voxel_index) const {
        const std::size_t wx = std::size_t(dims.x), wy = std::size_t(dims.y);
        return node_at(int(voxel_index % wx), int((voxel_index / wx) % wy), int(voxel_index / (wx * wy)));
    }
    std::size_t memory_bytes() const {
        return palette_index.size() + 4 * (palette_offset.size() + palette.size());
    }
};

}  // namespace skelgi
