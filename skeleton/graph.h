// The curvilinear skeleton as a graph, and the map from void voxels to their nearest node.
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
// Storage is the skeleton module's choice (the resident budget at 256^3 is ~2 bytes per voxel);
// other modules use only node_of().
struct VoxelNodeMap {
    glm::ivec3 dims{0};
    std::vector<std::uint32_t> node;  // placeholder storage, see skeleton/mapping.h
    std::uint32_t node_of(std::size_t voxel_index) const { return node[voxel_index]; }
};

}  // namespace skelgi
