// Topology on the real scenes: the void before and the collapsed complex after must agree (b2 lowered
// only by the cavity punches), the graph carries the void's components and tunnels, and every void voxel
// reaches a node. Every built-in scene, the corridor and the Veach door at res 64, 128 and 256 (issue 3's
// "Done when"); the last two skip, saying so, when SKELGI_SHARED_SCENES is absent.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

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

// One CTest case per scene and resolution (they run in parallel; the 256^3 cornell box is the longest).
struct SceneRes {
    const char* spec;
    int res;
    bool shared;  // reads its meshes from the shared scenes folder
};

void PrintTo(const SceneRes& p, std::ostream* os) { *os << p.spec << " at res " << p.res; }

class Topology : public ::testing::TestWithParam<SceneRes> {};

TEST_P(Topology, VoidBeforeMatchesComplexAfter) {
    const SceneRes& p = GetParam();
    if (p.shared) {
        const std::filesystem::path root(SKELGI_SHARED_SCENES);
        if (!std::filesystem::exists(root)) GTEST_SKIP() << "shared scenes not found at " << root << " (needed by " << p.spec << ")";
        check_scene((std::filesystem::path(SKELGI_SOURCE_DIR) / p.spec).string(), p.res);
    } else {
        check_scene(p.spec, p.res);
    }
}

std::vector<SceneRes> all_scenes() {
    std::vector<SceneRes> v;
    for (int res : {64, 128, 256}) {
        for (const char* spec : {"builtin:cornell", "builtin:two-rooms", "builtin:two-rooms?door=closed", "builtin:corridor"})
            v.push_back({spec, res, false});
        for (const char* spec : {"tests/scenes/corridor.json", "tests/scenes/veach-door.json"}) v.push_back({spec, res, true});
    }
    return v;
}

std::string case_name(const ::testing::TestParamInfo<SceneRes>& info) {
    std::string name;
    for (const char* c = info.param.spec; *c; ++c) {
        if (std::string_view(c).starts_with(".json")) break;
        name += std::isalnum(static_cast<unsigned char>(*c)) ? *c : '_';
    }
    return name + "_" + std::to_string(info.param.res);
}

INSTANTIATE_TEST_SUITE_P(Scenes, Topology, ::testing::ValuesIn(all_scenes()), case_name);

}  // namespace
}  // namespace skelgi
