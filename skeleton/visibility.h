// Straight-line visibility through the voxel grid (a 3-D DDA), used by the backward heuristic and by the
// exact direct term of point queries.
#pragma once
#include <glm/glm.hpp>

#include "skeleton/grid.h"

namespace skelgi {

// True when the segment a-b touches no solid voxel. Conservative about grazing: a segment running exactly
// along a voxel face, edge or corner must find every voxel it touches void. Parts of the segment outside
// the grid count as void (the grid border is not a wall: docs/method.md step 2 on open scenes).
bool segment_visible(const VoxelGrid& grid, glm::dvec3 a, glm::dvec3 b);

// A length that takes a segment from any point of the grid past its far side (the sun's rays, the sky
// fraction's rays): twice the grid's diagonal, plus a voxel.
inline double past_grid(const VoxelGrid& grid) {
    return 2.0 * grid.voxel_size * glm::length(glm::dvec3(grid.dims)) + grid.voxel_size;
}

}  // namespace skelgi
