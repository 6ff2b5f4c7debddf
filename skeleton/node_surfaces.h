// Per-node surface statistics (docs/method.md step 6, used by step 8): made once per skeleton, at the end of
// build_skeleton, and owned by the Skeleton; every light table of that skeleton shares them.
#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "skeleton/graph.h"
#include "skeleton/grid.h"

namespace skelgi {

// Per node, once per skeleton (independent of the lights): where the surfaces a node stands for lie. Over
// the node's surface voxels (void voxels of the voxel->node map with a solid 6-neighbour, where surface
// points look up their node): count, centroid c (world units, voxel centres) and mean squared spread
// s2 = mean |p - c|^2. Then the rms distance of those surfaces from any point L is sqrt(|c - L|^2 + s2),
// exactly. Nodes without surface voxels have count 0 (and are left as the heuristics had them).
struct NodeSurfaces {
    std::vector<std::uint32_t> count;
    std::vector<glm::dvec3> centroid;
    std::vector<double> spread2;
};

// One pass over the grid and the map (grid and map of the same dims; otherwise every count is 0).
NodeSurfaces node_surfaces(const SkeletonGraph& graph, const VoxelGrid& grid, const VoxelNodeMap& map);

}  // namespace skelgi
