// Topology counts for docs/method.md steps 4-5: the collapse must keep the void's homotopy type (less
// one cavity per punched sheet), so the builder counts the void before the collapse, the collapsed
// complex, and the graph, and reports all three instead of trusting the collapse (docs/skeleton.md).
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>

#include "skeleton/graph.h"
#include "skeleton/grid.h"

namespace skelgi {

struct CubicalComplex;  // complex.h, which includes skeleton.h and so this header

// Topology of a cubical complex or of the void of a grid: b1 = b0 + b2 - chi.
struct Topology {
    std::int64_t euler = 0;
    std::int64_t components = 0;  // b0
    std::int64_t tunnels = 0;     // b1
    std::int64_t cavities = 0;    // b2
    bool operator==(const Topology&) const = default;
};

// Topology of the void of a grid: components with 26-adjacency (closed cubes touching at a corner
// touch), cavities = components of the solid (6-adjacency) not touching the grid border.
Topology void_topology(const VoxelGrid& grid);

// chi of the void of a grid, the union of its closed void cubes: equals
// euler_characteristic(void_complex(grid)), counted from the solid bits 64 lattice points at a time
// instead of through that complex (a byte per lattice point).
std::int64_t void_euler(const VoxelGrid& grid);

// The grid with every void component (26-adjacency) that holds none of `seeds` made solid: the void
// reached from the seeds. Seeds are voxel indices (each < grid.voxel_count()); a solid seed reaches
// nothing. The components come from runs along x joined by union-find, as void_topology counts them.
VoxelGrid void_reached_from(const VoxelGrid& grid, std::span<const std::size_t> seeds);
// void_topology(void_reached_from(grid, seeds)), the components counted by the union-find that finds
// them instead of a second pass.
Topology reached_void_topology(const VoxelGrid& grid, std::span<const std::size_t> seeds);

// void_topology with chi already known: the builder takes chi from the void complex it is about to
// collapse instead of building that complex a second time.
Topology void_topology_with_euler(const VoxelGrid& grid, std::int64_t euler);

// Counts of faces by dimension and chi = points - edges + squares - cubes.
std::int64_t euler_characteristic(const CubicalComplex& c);

// b0 from the points joined by edges; b2 = bounded components of the complement in R^3 (Alexander
// duality, flood over the open cells of a doubled lattice); b1 = b0 + b2 - chi.
Topology complex_topology(const CubicalComplex& c);

// Of a skeleton graph: cycles = E - V + C is its b1, to compare with the void's tunnels.
struct GraphTopology {
    std::size_t components = 0;
    std::int64_t cycles = 0;
    std::size_t endpoints = 0;  // nodes of degree 1
};
GraphTopology graph_topology(const SkeletonGraph& graph);

}  // namespace skelgi
