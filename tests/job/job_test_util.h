// Helpers shared by the skeleton-job tests: a synchronous reference build and bit-for-bit comparisons.
#pragma once
#include <chrono>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>

#include "engine/pipeline/scene_grid.h"
#include "engine/pipeline/scene_lights.h"
#include "engine/pipeline/skeleton_job.h"
#include "engine/scene/scene.h"
#include "skeleton/heuristics_lights.h"
#include "skeleton/skeleton.h"

namespace skelgi::jobtest {

// Generous: a wait that passes it means the job is stuck, not slow (ThreadSanitizer runs ~10x slower).
inline constexpr std::chrono::milliseconds kTimeout{120'000};

inline Scene load(const std::string& spec) {
    Result<Scene> s = load_scene(spec);
    EXPECT_TRUE(s) << (s ? "" : s.error().message);
    return s ? std::move(*s) : Scene{};
}

inline LightSource point_light(std::string name, glm::dvec3 p, glm::dvec3 intensity) {
    LightSource l;
    l.name = std::move(name);
    l.kind = LightKind::Point;
    l.position = p;
    l.intensity = intensity;
    return l;
}

inline LightSource spot_light(std::string name, glm::dvec3 p, glm::dvec3 axis, glm::dvec3 intensity) {
    LightSource l = point_light(std::move(name), p, intensity);
    l.kind = LightKind::Spot;
    l.spot_axis = glm::normalize(axis);
    l.spot_inner = 0.3;
    l.spot_outer = 0.8;
    return l;
}

// The scene's own lights plus a few more in its void (both rooms of two-rooms, every leg of the corridor).
inline std::vector<LightSource> test_lights(const std::string& spec, const Scene& scene) {
    std::vector<LightSource> out = light_sources(scene);
    if (spec.rfind("builtin:two-rooms", 0) == 0) {
        out.push_back(point_light("lit_low", {-3.0, 1.0, -1.0}, {5, 6, 7}));
        out.push_back(point_light("dark_room", {2.0, 1.5, 1.0}, {8, 8, 8}));
        out.push_back(spot_light("dark_spot", {1.5, 2.5, -1.0}, {0.2, -1, 0}, {30, 20, 10}));
    } else if (spec == "builtin:corridor") {
        out.push_back(point_light("leg2", {5.0, 1.5, 4.6}, {10, 10, 10}));
        out.push_back(spot_light("leg3", {8.0, 2.5, 7.7}, {-1, -1, 0}, {40, 40, 40}));
    }
    return out;
}

// What the job computes, done synchronously on the calling thread with the skeleton library's own calls.
struct SyncBuild {
    VoxelGrid grid;
    Skeleton skeleton;
};
inline SyncBuild sync_build(const Scene& scene, const JobOptions& options) {
    SyncBuild b;
    Result<VoxelGrid> g = voxelize_scene(scene, options.res, options.memory_budget);
    EXPECT_TRUE(g) << (g ? "" : g.error().message);
    if (!g) return b;
    b.grid = std::move(*g);
    Result<Skeleton> s = build_skeleton(b.grid, options.skeleton);
    EXPECT_TRUE(s) << (s ? "" : s.error().message);
    if (s) b.skeleton = std::move(*s);
    return b;
}

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
    static_assert(std::is_trivially_copyable_v<T>);
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
inline bool same_bytes(const glm::dvec3& a, const glm::dvec3& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

inline void expect_same_grid(const VoxelGrid& a, const VoxelGrid& b) {
    EXPECT_EQ(a.dims, b.dims);
    EXPECT_TRUE(same_bytes(a.origin, b.origin));
    EXPECT_EQ(std::memcmp(&a.voxel_size, &b.voxel_size, sizeof(double)), 0);
    EXPECT_TRUE(same_bytes(a.solid_bits, b.solid_bits));
}

inline void expect_same_skeleton(const Skeleton& a, const Skeleton& b) {
    EXPECT_TRUE(same_bytes(a.graph.position, b.graph.position));
    EXPECT_TRUE(same_bytes(a.graph.maxball, b.graph.maxball));
    EXPECT_TRUE(same_bytes(a.graph.edges, b.graph.edges));
    EXPECT_TRUE(same_bytes(a.graph.adjacency_offset, b.graph.adjacency_offset));
    EXPECT_TRUE(same_bytes(a.graph.adjacency, b.graph.adjacency));
    EXPECT_TRUE(same_bytes(a.graph.adjacency_edge, b.graph.adjacency_edge));
    EXPECT_EQ(a.map.dims, b.map.dims);
    EXPECT_TRUE(same_bytes(a.map.palette_index, b.map.palette_index));
    EXPECT_TRUE(same_bytes(a.map.palette_offset, b.map.palette_offset));
    EXPECT_TRUE(same_bytes(a.map.palette, b.map.palette));
}

inline void expect_same_table(const LightTable& a, const LightTable& b) {
    EXPECT_EQ(a.light_node, b.light_node);
    EXPECT_TRUE(same_bytes(a.light_position, b.light_position));
    EXPECT_EQ(std::memcmp(&a.light_to_node, &b.light_to_node, sizeof(double)), 0);
    EXPECT_EQ(a.warning, b.warning);
    EXPECT_TRUE(same_bytes(a.distance, b.distance));
    EXPECT_TRUE(same_bytes(a.predecessor, b.predecessor));
    EXPECT_TRUE(same_bytes(a.order, b.order));
}

inline void expect_same_irradiance(const NodeIrradiance& a, const NodeIrradiance& b) {
    EXPECT_TRUE(same_bytes(a.irradiance, b.irradiance));
    EXPECT_TRUE(same_bytes(a.direction, b.direction));
}

// Every light of `snap` equals light_skeleton() on `sync` for the snapshot's own light source, bit for bit.
inline void expect_snapshot_matches(const SkeletonSnapshot& snap, const Scene& scene, const SyncBuild& sync,
                                    const JobOptions& options) {
    ASSERT_TRUE(snap.grid && snap.skeleton);
    expect_same_grid(*snap.grid, sync.grid);
    expect_same_skeleton(*snap.skeleton, sync.skeleton);
    NodeReflectivity reflectivity;
    if (snap.heuristic.heuristic == Heuristic::Reflective)
        reflectivity = scene_reflectivity(scene, sync.grid, sync.skeleton.map, sync.skeleton.graph.node_count());
    HeuristicSettings settings;
    settings.heuristic = snap.heuristic.heuristic;
    settings.forward = snap.heuristic.forward;
    settings.placement = options.placement;
    settings.reflectivity = &reflectivity;
    for (const SnapshotLight& l : snap.lights) {
        SCOPED_TRACE(l.source.name);
        Result<LitLight> lit = light_skeleton(sync.skeleton.graph, sync.grid, sync.skeleton.map, l.source, settings);
        ASSERT_TRUE(lit) << lit.error().message;
        ASSERT_TRUE(l.table && l.irradiance) << l.error;
        expect_same_table(*l.table, lit->table);
        expect_same_irradiance(*l.irradiance, lit->irradiance);
    }
}

}  // namespace skelgi::jobtest
