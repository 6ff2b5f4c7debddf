// docs/method.md step 6: the voxel -> node map. Every void voxel is mapped to the node it reaches first
// through the void, so that a shading point finds its node in one lookup and never one behind a wall.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "skeleton/graph.h"
#include "skeleton/grid.h"

namespace skelgi {

struct NodeMapBuild {
    VoxelNodeMap map;
    std::size_t unmapped_void_voxels = 0;  // void voxels whose region holds no node
};

// Multi-source breadth-first search through the void (26-adjacency) from the void voxels around every
// lattice point of step 5 (graph_build.h), then the per-block palettes. merged_id: input node -> merged
// node, or empty when the graph was not merged.
NodeMapBuild build_node_map(const VoxelGrid& grid, const std::vector<glm::ivec3>& lattice_coord,
                            const std::vector<std::uint32_t>& lattice_node,
                            const std::vector<std::uint32_t>& merged_id);

// The palette storage of a plain label per voxel (kNoNode: none); counts the void voxels left without one.
VoxelNodeMap palette_map(const VoxelGrid& grid, const std::vector<std::uint32_t>& label,
                         std::size_t* unmapped_void_voxels = nullptr);

// The node for a surface point: the first void voxel with a node met stepping from p along the unit
// normal n (quarter-voxel steps, up to 4 voxels), else the nearest such voxel around p on the normal's
// side; kNoNode when there is none (point outside the grid, sealed void).
std::uint32_t node_for_surface_point(const VoxelGrid& grid, const VoxelNodeMap& map, glm::dvec3 p, glm::dvec3 n);

}  // namespace skelgi
