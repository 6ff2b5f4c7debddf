// A node stands for the surfaces the voxel->node map gives it, not for surfaces at the node. A
// room's one node next to its ceiling lamp must not light the floor as if the floor were one maxball away.
#include <cmath>

#include <gtest/gtest.h>

#include "skeleton/heuristics.h"
#include "skeleton/heuristics_lights.h"
#include "tests/lights/fixtures.h"

namespace skelgi {
namespace {

using namespace test;

// A closed room of void voxels [1, 11)^3 inside solid walls, one node just under the ceiling (y up), the
// whole void mapped to it (a simply connected room's skeleton is nearly a point).
World ceiling_node_room() {
    World w;
    w.grid = make_grid({12, 12, 12}, true);
    fill(w.grid, {1, 1, 1}, {11, 11, 11}, false);
    add_node(w.graph, {6.0, 10.0, 6.0}, 1.0);
    finish_adjacency(w.graph);
    w.map = map_by_flood(w.grid, w.graph);
    return w;
}

bool is_surface(const VoxelGrid& g, int x, int y, int z) {
    if (g.solid(x, y, z)) return false;
    const glm::ivec3 s[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (const glm::ivec3& d : s) {
        const glm::ivec3 v = glm::ivec3(x, y, z) + d;
        if (g.inside(v) && g.solid(v.x, v.y, v.z)) return true;
    }
    return false;
}

TEST(NodeSurfaces, RmsDistanceFromTheCentroidAndSpreadIsExact) {
    const World w = ceiling_node_room();
    const NodeSurfaces s = node_surfaces(w.graph, w.grid, w.map);
    ASSERT_EQ(s.count.size(), 1u);
    // The room's surface voxels: the 10^3 void minus its 8^3 interior.
    EXPECT_EQ(s.count[0], 1000u - 512u);
    EXPECT_NEAR(s.centroid[0].x, 6.0, 1e-12);
    EXPECT_NEAR(s.centroid[0].y, 6.0, 1e-12);
    const glm::dvec3 L(6.0, 10.2, 6.0);
    double sum = 0.0;
    int n = 0;
    for (int z = 0; z < 12; ++z)
        for (int y = 0; y < 12; ++y)
            for (int x = 0; x < 12; ++x)
                if (is_surface(w.grid, x, y, z)) {
                    const glm::dvec3 p = w.grid.voxel_center({x, y, z}) - L;
                    sum += glm::dot(p, p);
                    ++n;
                }
    const double rms = std::sqrt(sum / n);
    EXPECT_NEAR(falloff_distance(0.2, 0, w.graph, L, &s), rms, 1e-9);
    // Without the surfaces: the old clamp, max(d, maxball).
    EXPECT_EQ(falloff_distance(0.2, 0, w.graph, L, nullptr), 1.0);
}

TEST(NodeSurfaces, CeilingLampDoesNotLightTheFloorAsIfItWereAtTheNode) {
    const World w = ceiling_node_room();
    const LightSource lamp = point_light({6.0, 10.2, 6.0}, 100.0);
    // The floor's centre (the top of the solid floor slab, y = 1) straight under the lamp.
    const double exact_floor = 100.0 / ((10.2 - 1.0) * (10.2 - 1.0));
    for (Heuristic h : {Heuristic::Backward, Heuristic::Forward}) {
        HeuristicSettings settings;
        settings.heuristic = h;
        auto lit = light_skeleton(w.graph, w.grid, w.map, lamp, settings);
        ASSERT_TRUE(lit) << lit.error().message;
        const double e = lit->irradiance.irradiance[0].x;
        // The old clamp gave I / maxball^2 = 100, 85x the floor's exact value; the room's rms
        // surface distance (7.2) gives 1.6x, as near as one value for floor, walls and ceiling together can be.
        EXPECT_LT(e / exact_floor, 2.0) << heuristic_name(h) << ": " << e << " vs " << exact_floor;
        EXPECT_GT(e / exact_floor, 1.0) << heuristic_name(h);
        // Without the table's surfaces: the old clamp, I / maxball^2.
        LightTable bare = lit->table;
        bare.surfaces.reset();
        const NodeIrradiance old = h == Heuristic::Backward ? backward_irradiance(w.graph, w.grid, bare, lamp)
                                                            : forward_irradiance(w.graph, w.grid, bare, lamp);
        EXPECT_FLOAT_EQ(old.irradiance[0].x, 100.0f);
        // Once per skeleton: every table of a Skeleton shares the skeleton's own surfaces, and reads the
        // same values as a table that computed them itself.
        Skeleton sk;
        sk.graph = w.graph;
        sk.map = w.map;
        sk.surfaces = std::make_shared<const NodeSurfaces>(node_surfaces(w.graph, w.grid, w.map));
        auto same = light_skeleton(sk, w.grid, lamp, settings);
        auto moved = light_skeleton(sk, w.grid, point_light({5.0, 9.5, 6.0}, 100.0), settings);
        ASSERT_TRUE(same && moved);
        EXPECT_EQ(same->table.surfaces.get(), sk.surfaces.get());
        EXPECT_EQ(moved->table.surfaces.get(), sk.surfaces.get());
        EXPECT_EQ(same->irradiance.irradiance, lit->irradiance.irradiance);
    }
}

TEST(NodeSurfaces, MapOfOtherDimsGivesNoSurfaces) {
    const World w = ceiling_node_room();
    VoxelGrid other = make_grid({8, 8, 8}, false);
    const NodeSurfaces s = node_surfaces(w.graph, other, w.map);
    EXPECT_EQ(s.count, std::vector<std::uint32_t>{0u});
}

}  // namespace
}  // namespace skelgi
