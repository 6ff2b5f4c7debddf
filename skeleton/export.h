// Exports of a skeleton: summary statistics, skeleton.json, skeleton.ply, grid.vti (formats in
// docs/skeleton.md). Text and bytes only; writing files is the caller's business.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "skeleton/grid.h"
#include "skeleton/skeleton.h"

namespace skelgi {

// One JSON object: resolution, voxel_size, void_*, graph_*, endpoints, timings_ms, memory_bytes, and a
// few more (punched, complex topology, lattice nodes).
std::string skeleton_stats_json(const VoxelGrid& grid, const Skeleton& s);

// {"origin", "voxel_size", "resolution", "positions": [[x,y,z]...], "maxball": [...],
//  "edges": [[a, b, length]...]} in world units.
std::string skeleton_json(const VoxelGrid& grid, const Skeleton& s);

// ASCII PLY: vertices (x, y, z, radius) and edges (vertex1, vertex2); opens in MeshLab and ParaView.
std::string skeleton_ply(const Skeleton& s);

// VTK XML ImageData, raw appended little-endian data with UInt64 headers; cell arrays "solid" (UInt8),
// "distance" and "opening" (Float32, world units; need SkeletonOptions::keep_fields, else omitted) and
// "node" (Int32, -1 for none).
std::vector<unsigned char> grid_vti(const VoxelGrid& grid, const Skeleton& s);

}  // namespace skelgi
