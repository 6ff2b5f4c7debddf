// docs/method.md step 5: the skeleton graph read off the collapsed complex. Lattice points become nodes
// with their maximal-ball radius, chains of degree-2 points are resampled by node_spacing so that edges
// are straight chords with Euclidean lengths instead of L1 staircases.
#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "skeleton/graph.h"
#include "skeleton/grid.h"

namespace skelgi {

struct CubicalComplex;  // complex.h, which includes skeleton.h and so this header

// Builds the CSR adjacency of a graph from its edges.
void build_adjacency(SkeletonGraph& graph);

// Step 6 seeds its search from the lattice points, not only from the nodes kept by the resampling, so
// that the void around a dropped point maps to the node that stands for it.
struct GraphBuild {
    SkeletonGraph graph;
    std::vector<glm::ivec3> lattice_coord;    // per lattice point of the collapsed complex's graph
    std::vector<std::uint32_t> lattice_node;  // its node (a dropped point: its chain's nearer kept end), or kNoNode
};

// collapsed and distance (16-bit fixed point, padded layout) are released as soon as they are read, so
// that the graph's arrays do not add to the collapse's peak; squares_remain: the collapse left 2-D
// faces, whose points and edges are not part of the graph.
GraphBuild build_graph(CubicalComplex&& collapsed, bool squares_remain, std::vector<std::uint16_t>&& distance,
                       const VoxelGrid& grid, double node_spacing);

}  // namespace skelgi
