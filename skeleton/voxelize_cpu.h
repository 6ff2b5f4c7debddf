// docs/method.md step 1: the reference (CPU) conservative voxelizer and the grid fitted around a scene.
// The GPU voxelizer (engine/) must reproduce these bits exactly: the rule below is the contract.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>

#include <glm/glm.hpp>

#include "skeleton/grid.h"
#include "util/result.h"

namespace skelgi {

// Grid fitting. `scene_bounds` covers the geometry (Scene::bounds: not the lights). The voxel size is
//     voxel_size = L / (res - 3),  L = the longest side of scene_bounds,
// and each axis gets dims = floor(extent / voxel_size) + 3 voxels (res along the longest one), centred on
// the bounds. This leaves strictly more than one voxel of void margin on every side, so no triangle can
// touch the outermost voxel layer: the void always wraps around the scene and the grid border is never a
// wall (open scenes stay open). An axis of zero extent gets 3 voxels.
// Errors (one line): empty or non-finite bounds, zero size, res < 4, more than 2^31 voxels, or
// estimated_build_bytes(dims) over memory_budget_bytes (the message names the bytes needed).
Result<VoxelGrid> make_grid(const Aabb& scene_bounds, int res, std::size_t memory_budget_bytes);

// Peak bytes build_skeleton needs for a grid of these dimensions (distance, opening, complex, map).
std::size_t estimated_build_bytes(glm::ivec3 dims);

// Conservative voxelization: marks solid every voxel whose CLOSED box [v, v+1] (grid units) intersects
// the closed triangle. Touching counts: a triangle lying exactly on a voxel face marks the voxels on both
// sides, one through an edge or corner marks all voxels sharing it. Closed boxes make the solid set
// 26-separating, so a closed surface always separates the void inside from the void outside.
//
// Arithmetic (IEEE double, no fused multiply-add, in this order; a GPU port must match it bit for bit):
//   p_i = (double(position_i) - origin) / voxel_size          per vertex, per axis
//   e_0 = p_1 - p_0, e_1 = p_2 - p_1, e_2 = p_0 - p_2
//   n = cross(e_0, p_2 - p_0)  as (a.y*b.z - a.z*b.y, a.z*b.x - a.x*b.z, a.x*b.y - a.y*b.x)
//   candidate voxels: for each axis, from ceil(min p) - 1 to floor(max p), clamped to the grid
//   per voxel (x,y,z): c = (x + 0.5, y + 0.5, z + 0.5), q_i = p_i - c, h = 0.5; separated (not solid) if
//     1. box axes: min_i q_i.a > h or max_i q_i.a < -h for a = x, y, z;
//     2. the plane: |dot(n, q_0)| > h * (|n.x| + |n.y| + |n.z|), dot as (n.x*q.x + n.y*q.y) + n.z*q.z;
//     3. the 9 axes e_j x u_a: projections of the three q_i (e.g. for u_x: e.z*q.y - e.y*q.z; u_y:
//        e.x*q.z - e.z*q.x; u_z: e.y*q.x - e.x*q.y), radius h*(|e.b| + |e.c|) over the two other axes;
//        separated if min > r or max < -r.
//   A zero axis (degenerate triangle: repeated or collinear vertices) never separates, so a segment or a
//   point is voxelized exactly as the segment or point. Triangles with a non-finite coordinate and
//   indices out of range are skipped (voxelize_triangles_counted returns how many).
// Cost: the bits are those of testing every voxel of each triangle's bounding box. A box whose longest
// side spans 8 voxels or more is walked in rows along that side, and per row each axis whose projections
// move along the row (the plane, the edge axes) bounds the voxels that could pass it and those that
// surely pass it, with a margin far above the rounding of either side; the voxels between the two take
// the test, the ones surely passing take one test for all (every axis left gives them the same value),
// the rest none. So a big triangle costs about its rows and its rim, not its box.
void voxelize_triangles(VoxelGrid& grid, std::span<const glm::vec3> positions,
                               std::span<const std::uint32_t> indices);
// bound_rows = false tests every voxel of every box (the bits are the same; the tests compare the two).
std::size_t voxelize_triangles_counted(VoxelGrid& grid, std::span<const glm::vec3> positions,
                                       std::span<const std::uint32_t> indices, bool bound_rows = true);

}  // namespace skelgi
