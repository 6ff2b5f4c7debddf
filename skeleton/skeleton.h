// The skeleton builder (docs/method.md steps 2-6): distance map, opening map, distance-ordered collapse of the
// void's cubical complex with a lifespan filter, the graph, and the voxel -> node map.
#pragma once
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "skeleton/graph.h"
#include "skeleton/grid.h"
#include "skeleton/node_surfaces.h"
#include "util/result.h"
// The steps' own headers: callers of void_topology, build_adjacency and node_for_surface_point include
// only this one.
#include "skeleton/graph_build.h"
#include "skeleton/node_map.h"
#include "skeleton/topology.h"

namespace skelgi {

struct SkeletonOptions {
    // Lifespan filter (docs/skeleton.md): a curve edge born at time b is kept for good once it has lived
    // longer than lifespan_scale * (O_e - D_e + b), times in voxels of fire-front distance. 1 is the
    // authors' rule; larger keeps fewer, longer branches. Res-independent: every term scales with res.
    // Measured (docs/skeleton.md): with 1, one-voxel wall bumps add no endpoint; loops are always kept.
    double lifespan_scale = 1.0;
    // A closed 2-D sheet left around a floating object (a cavity of the void) cannot become a curve
    // without changing topology; when true, each such sheet is punched once (one square removed) and the
    // collapse goes on, so the graph stays 1-D. Each punch lowers the void's b2 by exactly one.
    bool punch_cavities = true;
    // Chains of degree-2 lattice points are resampled so that consecutive nodes are about
    // node_spacing * maxball apart (at least 2 voxels); edges are straight chords with Euclidean lengths,
    // which removes the L1 staircase overestimate of lattice paths. 0 keeps every lattice point.
    double node_spacing = 1.0;
    // Opening map accuracy/cost (skeleton/distance.h): a ball's flood crosses voxels claimed by balls up
    // to this many voxels larger. 0 is linear time; larger values approach the exact opening at a cost
    // that grows with the cube of room sizes (docs/benchmarks.md).
    double opening_pass_through = 0.0;
    // Keep the distance and opening maps in the result (for grid.vti and tests); they cost 4 bytes/voxel.
    bool keep_fields = false;
    // Merge nodes whose maximal balls overlap (skeleton/merge.h, docs/skeleton.md "Merging"): contract an
    // edge when its nodes are closer than merge_fraction x the larger maximal ball, keeping components
    // and cycles; the voxel -> node map follows. 0 (the default) is off: the output is unchanged.
    double merge_fraction = 0.0;
    // Cancellation: when set and *cancel becomes true, build_skeleton stops soon after and returns the
    // error kSkeletonCancelled. It is read between the steps and every 2^16 collapse steps; while it stays
    // false the result is exactly that of a build without it (it is never written here).
    const std::atomic<bool>* cancel = nullptr;
    // Threads of the line-separable steps (distance map, power opening, the layout conversions); 0: all
    // hardware threads. The collapse, the opening flood and the map stay on the calling thread. Every
    // step's result is independent of the count (tests/skeleton/determinism_test.cpp builds at 1, 2, 8).
    int threads = 1;
    // Keep the collapse's history (Skeleton::history: its steps in order, 8 bytes each, about 5.6 per void
    // voxel) so that rebuild_skeleton can start an edit from it. Off: the same skeleton, without it.
    bool keep_history = false;
    // Bytes the kept history may take (estimated before the collapse from the void's voxel count); over it
    // none is kept (SkeletonStats::history_refused says so). 128 MiB: about 2.8 M void voxels.
    std::size_t history_budget = std::size_t(128) << 20;
};
inline constexpr const char* kSkeletonCancelled = "skeleton: cancelled";

// How rebuild_skeleton made a skeleton (docs/skeleton.md, "Edits").
struct SkeletonRebuild {
    bool incremental = false;   // the previous collapse was replayed where it held; false: a whole build
    VoxelBox changed;           // voxels whose solid bit differs from the previous grid's
    VoxelBox recollapsed;       // lattice points of the faces collapsed anew (the whole grid when not incremental)
    std::size_t replayed = 0;   // the previous collapse's steps taken as they were
    std::size_t live_faces = 0; // faces collapsed anew
    std::string fallback;       // why the whole grid was collapsed instead (empty when incremental)
};

struct CollapseHistory;  // skeleton/complex.h

struct SkeletonStats {
    std::size_t void_voxels = 0;
    Topology void_topology;      // of the void before the collapse
    Topology complex_topology;   // of the collapsed complex (before graph resampling)
    std::size_t punched = 0;     // cavity sheets punched (complex b2 = void b2 - punched)
    std::size_t remaining_squares = 0;  // 2-D leftovers the collapse could not remove (0 unless stuck)
    std::size_t protected_edges = 0;
    std::size_t lattice_nodes = 0;  // graph nodes before resampling
    std::size_t merged_nodes = 0;   // nodes removed by merge_fraction (0 when off)
    std::size_t endpoints = 0;      // graph nodes of degree 1
    std::size_t graph_components = 0;
    std::int64_t graph_cycles = 0;  // E - V + C
    std::size_t unmapped_void_voxels = 0;  // void voxels whose region holds no node
    SkeletonRebuild rebuild;               // rebuild_skeleton only
    std::string history_refused;           // keep_history asked for, and why none was kept
};

struct SkeletonTimings {  // milliseconds
    double distance = 0, opening = 0, collapse = 0, graph = 0, mapping = 0, total = 0;
};

struct SkeletonMemory {  // bytes
    std::size_t grid = 0;      // solid bits
    std::size_t skeleton = 0;  // graph + voxel->node map (resident after the build)
    std::size_t history = 0;   // the kept collapse history (SkeletonOptions::keep_history), else 0
    std::size_t peak_estimate = 0;  // largest working set the build allocated at once
};

struct Skeleton {
    SkeletonGraph graph;
    VoxelNodeMap map;
    // Where each node's surfaces lie (node_surfaces of the final graph and map): made once here and shared
    // by every light table of this skeleton.
    std::shared_ptr<const NodeSurfaces> surfaces;
    SkeletonStats stats;
    SkeletonTimings timings;
    SkeletonMemory memory;
    // Only with SkeletonOptions::keep_fields: per voxel, in voxels (0 on solid voxels).
    std::vector<float> distance;  // Euclidean distance from the voxel centre to the nearest solid voxel centre
    std::vector<float> opening;   // radius of the largest void ball (of the distance map) covering the voxel
    // Only with SkeletonOptions::keep_history: the collapse's steps in order (skeleton/complex.h), which
    // rebuild_skeleton replays wherever they still hold after an edit.
    std::shared_ptr<const CollapseHistory> history;
};

// Errors: a grid without void or without any solid voxel, inconsistent grid storage, bad options.
Result<Skeleton> build_skeleton(const VoxelGrid& grid, const SkeletonOptions& options = {});

// The skeleton of `grid`, an edit of `before_grid` (same dims, origin and voxel size) whose skeleton
// `before` kept its collapse history: the distance and opening maps, the graph and the map are made
// whole, but the collapse replays `before`'s steps wherever they still hold and collapses anew only the
// faces of the changed voxels and those whose step no longer holds (skeleton/complex.h, collapse_edited).
// The result is accepted when its complex has the void's components and tunnels and no cavity left (as a
// whole build leaves them), otherwise the whole grid is collapsed; stats.rebuild says which. It keeps its
// own history when the options ask for it. Without a kept history or with another grid geometry it is
// build_skeleton. Errors: build_skeleton's.
Result<Skeleton> rebuild_skeleton(const Skeleton& before, const VoxelGrid& before_grid, const VoxelGrid& grid,
                                  const SkeletonOptions& options = {});

}  // namespace skelgi
