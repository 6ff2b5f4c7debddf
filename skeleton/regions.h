// Surface regions for the region transport (engine/pipeline/transport.h): the skeleton's node regions cut
// into pieces no wider than a cell. A node's void can be a whole room, or reach through a doorway into the
// next one; one radiosity value for all of it would light the far side of the doorway like the near side.
// So each node's void voxels are split by a grid of cells (cell_voxels voxels a side) into the connected
// pieces (6-adjacency, through that node's void only) each cell holds. A piece can still wrap round the
// edge of a door or a thin wall inside its cell; its voxels next to a surface that do not see the piece's
// core (its voxel nearest its centroid) in a straight line through the void (segment_visible) are split off
// as a region of their own. Regions are smaller than a cell, so the transport follows the light's
// variation at the cell's scale while keeping the skeleton's separation of spaces (a region belongs to one
// node).
#pragma once
#include <cstdint>
#include <vector>

#include "skeleton/graph.h"
#include "skeleton/grid.h"

namespace skelgi {

struct RegionPartition {
    // Per region: what the renderer's lookup needs in place of the skeleton's graph and map. position = the
    // centroid of its voxels, maxball = its node's (so thin components stay thin), edges = regions whose
    // voxels touch (6-adjacency), length = centroid distance.
    SkeletonGraph graph;
    VoxelNodeMap map;
    std::vector<std::uint32_t> node;  // per region, the skeleton node it belongs to

    std::uint32_t count() const { return graph.node_count(); }
};

// voxel_node: per voxel the node whose region it is in (kNoNode: none), e.g. the renderer's
// void_voxel_nodes; graph: the skeleton's (for maxball). cell_voxels >= 1.
RegionPartition partition_regions(const VoxelGrid& grid, const std::vector<std::uint32_t>& voxel_node,
                                  const SkeletonGraph& graph, int cell_voxels);

}  // namespace skelgi
