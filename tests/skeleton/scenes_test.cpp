// Topology on the real scenes: the void before and the collapsed complex after must agree (b2 lowered
// only by the cavity punches), the graph carries the void's components and tunnels, and every void voxel
// reaches a node. Built-in scenes always; the shared ones when SKELGI_SHARED_SCENES is present.
#include <gtest/gtest.h>

#include <filesystem>

#include "scene/scene.h"
#include "skeleton/skeleton.h"
#include "tools/skelgi/scene_grid.h"

namespace skelgi {
namespace {

void check_scene(const std::string& spec, int res) {
    LoadOptions lo;
    lo.shared_root = SKELGI_SHARED_SCENES;
    Result<Scene> scene = load_scene(spec, lo);
    ASSERT_TRUE(scene) << scene.error().message;
    Result<VoxelGrid> grid = voxelize_scene(*scene, res);
    ASSERT_TRUE(grid) << grid.error().message;
    Result<Skeleton> s = build_skeleton(*grid);
    ASSERT_TRUE(s) << spec << ": " << s.error().message;
    const Topology& v = s->stats.void_topology;
    const Topology& c = s->stats.complex_topology;
    EXPECT_EQ(c.components, v.components) << spec << " res " << res;
    EXPECT_EQ(c.tunnels, v.tunnels) << spec << " res " << res;
    EXPECT_EQ(c.cavities, v.cavities - std::int64_t(s->stats.punched)) << spec << " res " << res;
    EXPECT_EQ(c.euler, v.euler - std::int64_t(s->stats.punched)) << spec << " res " << res;
    if (s->stats.remaining_squares == 0) {
        EXPECT_EQ(std::int64_t(s->stats.graph_components), v.components) << spec << " res " << res;
        EXPECT_EQ(s->stats.graph_cycles, v.tunnels) << spec << " res " << res;
    }
    EXPECT_EQ(s->stats.unmapped_void_voxels, 0u) << spec << " res " << res;
    std::printf("%s res %d: void b0 %lld b1 %lld b2 %lld, %zu punched, %u nodes, %zu endpoints, %.0f ms\n", spec.c_str(),
                res, (long long)v.components, (long long)v.tunnels, (long long)v.cavities, s->stats.punched,
                s->graph.node_count(), s->stats.endpoints, s->timings.total);
}

TEST(Scenes, BuiltinTopologyAt64And128) {
    for (const char* spec : {"builtin:cornell", "builtin:two-rooms", "builtin:corridor"})
        for (int res : {64, 128}) check_scene(spec, res);
}

TEST(Scenes, SharedScenesAt64And128) {
    const std::filesystem::path root(SKELGI_SHARED_SCENES);
    if (!std::filesystem::exists(root / "corridor")) GTEST_SKIP() << "shared scenes not found at " << root;
    for (const char* spec : {"tests/scenes/corridor.json", "tests/scenes/veach-door.json"}) {
        const std::filesystem::path p = std::filesystem::path(SKELGI_SOURCE_DIR) / spec;
        if (!std::filesystem::exists(p)) {
            std::printf("skipping %s: not in this checkout\n", spec);
            continue;
        }
        for (int res : {64, 128}) check_scene(p.string(), res);
    }
}

TEST(Scenes, CorridorAt256) { check_scene("builtin:corridor", 256); }

}  // namespace
}  // namespace skelgi
