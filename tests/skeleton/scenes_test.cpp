// Topology on the real scenes: the void before and the collapsed complex after must agree (b2 lowered
// only by the cavity punches), the graph carries the void's components and tunnels, and every void voxel
// reaches a node. Every built-in scene, the corridor and the Veach door at res 64, 128 and 256;
// the last two skip, saying so, when SKELGI_SHARED_SCENES is absent.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "engine/pipeline/scene_grid.h"
#include "engine/scene/geometry.h"
#include "engine/scene/scene.h"
#include "skeleton/skeleton.h"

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
    EXPECT_EQ(void_topology(*grid), v) << spec << " res " << res;  // chi from the bits, as --res auto counts it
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

class SceneTopology : public ::testing::TestWithParam<SceneRes> {};

TEST_P(SceneTopology, VoidBeforeMatchesComplexAfter) {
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

INSTANTIATE_TEST_SUITE_P(Scenes, SceneTopology, ::testing::ValuesIn(all_scenes()), case_name);

// --res auto (tools/skelgi/scene_grid.h). A 10 x 3 x 4 m box of thin walls split at x = 5 by a wall
// with a full-height slot `door` metres wide.
Scene slot_rooms(float door) {
    Scene s;
    s.source = "slot rooms";
    Mesh m;
    const float t = 0.02f;
    add_box_minmax(m, {0, 0, 0}, {10, t, 4});
    add_box_minmax(m, {0, 3 - t, 0}, {10, 3, 4});
    add_box_minmax(m, {0, 0, 0}, {t, 3, 4});
    add_box_minmax(m, {10 - t, 0, 0}, {10, 3, 4});
    add_box_minmax(m, {0, 0, 0}, {10, 3, t});
    add_box_minmax(m, {0, 0, 4 - t}, {10, 3, 4});
    add_box_minmax(m, {5 - t, 0, 0}, {5 + t, 3, 2 - door / 2});
    add_box_minmax(m, {5 - t, 0, 2 + door / 2}, {5 + t, 3, 4});
    s.meshes.push_back(std::move(m));
    return s;
}

TEST(ResolutionAuto, NeedsTheTopologyOfTwoDoublings) {
    // A 0.45 m slot is closed at res 16 and 32 (voxels of 0.77 and 0.34 m) and open from 64 on: one
    // doubling agrees at 16 on two sealed rooms; the rule wants 4r too and picks 64, the door open.
    Result<ResolutionChoice> c = choose_resolution(slot_rooms(0.45f));
    ASSERT_TRUE(c) << c.error().message;
    std::map<int, Topology> t;
    for (const ResolutionTrial& k : c->trials) t[k.res] = k.topology;
    for (const auto& [res, topo] : t) std::printf("res %d: void b0 %lld b1 %lld\n", res, (long long)topo.components, (long long)topo.tunnels);
    std::printf("%s\n", c->reason.c_str());
    ASSERT_TRUE(t.count(16) && t.count(32) && t.count(64));
    EXPECT_EQ(t[16].components, 3);  // outside, two sealed rooms: the precondition that makes this a test
    EXPECT_EQ(t[32].components, 3);
    EXPECT_EQ(t[64].components, 2);  // outside, the rooms joined
    EXPECT_EQ(c->res, 64);
}

TEST(ResolutionAuto, TwoRoomsKeepsItsDoorItsCamerasAndANodePerRoom) {
    // builtin:two-rooms: at 16 (0.63 m voxels) the one-doubling rule was satisfied, but the cameras, 0.4 m
    // from the end walls, fall in wall voxels; the rule passes over such resolutions and picks 32, where
    // the doorway is open (the rooms one lit component, one fewer than ?door=closed) and each room has a
    // node.
    LoadOptions lo;
    Result<Scene> scene = load_scene("builtin:two-rooms", lo);
    ASSERT_TRUE(scene) << scene.error().message;
    Result<ResolutionChoice> c = choose_resolution(*scene);
    ASSERT_TRUE(c) << c.error().message;
    std::printf("%s\n", c->reason.c_str());
    for (const ResolutionTrial& t : c->trials)
        std::printf("res %d: lit void b0 %lld b1 %lld, %d lights/cameras in solid voxels\n", t.res,
                    (long long)t.topology.components, (long long)t.topology.tunnels, t.in_solid);
    EXPECT_TRUE(c->lit);
    ASSERT_FALSE(c->trials.empty());
    EXPECT_EQ(c->trials.front().res, 16);
    EXPECT_GT(c->trials.front().in_solid, 0);
    EXPECT_EQ(c->res, 32);
    Result<Scene> closed_scene = load_scene("builtin:two-rooms?door=closed", lo);
    ASSERT_TRUE(closed_scene);
    Result<ResolutionChoice> closed = choose_resolution(*closed_scene);
    ASSERT_TRUE(closed);
    auto lit_components = [](const ResolutionChoice& k, int res) {
        for (const ResolutionTrial& t : k.trials)
            if (t.res == res) return t.topology.components;
        return std::int64_t(-1);
    };
    EXPECT_EQ(lit_components(*c, c->res), 1);        // door open: the rooms are one lit component
    EXPECT_EQ(lit_components(*closed, c->res), 2);   // door closed: the light's room, the other camera's
    Result<VoxelGrid> grid = voxelize_scene(*scene, c->res);
    ASSERT_TRUE(grid);
    Result<Skeleton> s = build_skeleton(*grid);
    ASSERT_TRUE(s) << s.error().message;
    int left = 0, right = 0;  // rooms: x in (-4, 0) and (0, 4), y in (0, 3), z in (-2, 2)
    for (const glm::dvec3& p : s->graph.position) {
        if (p.y <= 0 || p.y >= 3 || std::abs(p.z) >= 2) continue;
        left += p.x > -4 && p.x < -0.1;
        right += p.x > 0.1 && p.x < 4;
    }
    EXPECT_GE(left, 1);
    EXPECT_GE(right, 1);
}

TEST(ResolutionAuto, SealedWallInteriorsDoNotCount) {
    // builtin:cornell's whole void has 4 components at 16 and 32 and 30 from 64 on (the insides of its
    // wall slabs, once two voxels thick); its lit void is one component at every resolution.
    LoadOptions lo;
    Result<Scene> scene = load_scene("builtin:cornell", lo);
    ASSERT_TRUE(scene);
    Result<ResolutionChoice> c = choose_resolution(*scene);
    ASSERT_TRUE(c) << c.error().message;
    std::printf("%s\n", c->reason.c_str());
    EXPECT_TRUE(c->lit);
    for (const ResolutionTrial& t : c->trials) {
        if (t.in_solid == 0) {
            EXPECT_EQ(t.topology.components, 1) << t.res;
        }
        if (t.res == 64) {
            Result<VoxelGrid> g = voxelize_scene(*scene, 64);
            ASSERT_TRUE(g);
            EXPECT_GT(void_topology(*g).components, 1);  // the sealed interiors the lit void leaves out
        }
    }
    EXPECT_LE(c->res, 64);
}

TEST(ResolutionAuto, HandsBackTheChosenGridBitForBit) {
    // The caller builds on the trial's grid instead of voxelizing again: it must be the grid voxelize_scene
    // makes at the chosen resolution (layout and bits), whichever resolution was chosen.
    LoadOptions lo;
    for (const char* spec : {"builtin:cornell", "builtin:two-rooms", "builtin:two-rooms?door=closed", "builtin:corridor",
                             "builtin:atrium"}) {
        Result<Scene> scene = load_scene(spec, lo);
        ASSERT_TRUE(scene) << scene.error().message;
        Result<ResolutionChoice> c = choose_resolution(*scene);
        ASSERT_TRUE(c) << c.error().message;
        Result<VoxelGrid> g = voxelize_scene(*scene, c->res);
        ASSERT_TRUE(g) << g.error().message;
        EXPECT_EQ(c->grid.dims, g->dims) << spec;
        EXPECT_EQ(c->grid.origin, g->origin) << spec;
        EXPECT_EQ(c->grid.voxel_size, g->voxel_size) << spec;
        EXPECT_EQ(c->grid.solid_bits, g->solid_bits) << spec << " res " << c->res;
    }
    // The fallback: a 1.2 m slot closed at 16 and open at 32 leaves no agreement below max_res 40, and 40,
    // which no trial voxelized, comes back voxelized.
    const Scene slot = slot_rooms(1.2f);
    Result<ResolutionChoice> c = choose_resolution(slot, 40);
    ASSERT_TRUE(c) << c.error().message;
    ASSERT_EQ(c->trials.size(), 2u);
    EXPECT_NE(c->trials[0].topology.components, c->trials[1].topology.components);  // the precondition
    EXPECT_EQ(c->res, 40);
    Result<VoxelGrid> g = voxelize_scene(slot, 40);
    ASSERT_TRUE(g);
    EXPECT_EQ(c->grid.dims, g->dims);
    EXPECT_EQ(c->grid.solid_bits, g->solid_bits);
}

}  // namespace
}  // namespace skelgi
