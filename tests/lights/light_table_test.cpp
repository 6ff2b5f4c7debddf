#include <cmath>

#include <gtest/gtest.h>

#include "skeleton/light_table.h"
#include "tests/lights/fixtures.h"

namespace skelgi {
namespace {

using namespace test;

TEST(LightTable, DijkstraPrefersTheShorterTwoHopPath) {
    // a--c is long (5); a--b--c is 3 + 1: c's predecessor must be b, its distance 4 + light_to_node.
    World w;
    w.grid = make_grid({8, 8, 1}, false);
    const auto a = add_node(w.graph, {0.5, 0.5, 0.5}, 0.5);
    const auto b = add_node(w.graph, {3.5, 0.5, 0.5}, 0.5);
    const auto c = add_node(w.graph, {3.5, 1.5, 0.5}, 0.5);
    add_edge(w.graph, a, b);
    add_edge(w.graph, b, c);
    w.graph.edges.push_back({a, c, 5.0});
    finish_adjacency(w.graph);
    w.map = map_by_flood(w.grid, w.graph);
    auto t = build_light_table(w.graph, w.grid, w.map, point_light({0.5, 0.5, 0.25}));
    ASSERT_TRUE(t) << t.error().message;
    EXPECT_EQ(t->light_node, a);
    EXPECT_DOUBLE_EQ(t->light_to_node, 0.25);
    EXPECT_DOUBLE_EQ(t->distance[b], 3.25);
    EXPECT_DOUBLE_EQ(t->distance[c], 4.25);
    EXPECT_EQ(t->predecessor[c], b);
    EXPECT_EQ(t->predecessor[a], kNoNode);
    ASSERT_EQ(t->order.size(), 3u);
    EXPECT_EQ(t->order[0], a);
    EXPECT_TRUE(t->warning.empty());
}

TEST(LightTable, LightNodeIsTheNodeItsVoxelMapsTo) {
    World w = corridor(20);
    auto t = build_light_table(w.graph, w.grid, w.map, point_light({10.2, 2.0, 3.0}));
    ASSERT_TRUE(t) << t.error().message;
    EXPECT_EQ(w.graph.position[t->light_node], glm::dvec3(10.5, 2.5, 2.5));
    EXPECT_NEAR(t->light_to_node, glm::length(glm::dvec3(0.3, 0.5, 0.5)), 1e-12);
    // Every node is on the one chain: distance = light_to_node + |x - 10.5|.
    for (std::uint32_t n = 0; n < w.graph.node_count(); ++n)
        EXPECT_NEAR(t->distance[n], t->light_to_node + std::abs(w.graph.position[n].x - 10.5), 1e-12);
}

TEST(LightTable, LightInsideSolidIsMovedWithAWarningOrRefused) {
    World w = corridor(20);
    const LightSource in_wall = point_light({5.5, 0.5, 2.5});  // in the wall below voxel (5, 1, 2)
    auto t = build_light_table(w.graph, w.grid, w.map, in_wall);
    ASSERT_TRUE(t) << t.error().message;
    EXPECT_FALSE(t->warning.empty());
    EXPECT_NE(t->warning.find("inside a solid voxel"), std::string::npos) << t->warning;
    EXPECT_EQ(t->light_position, glm::dvec3(5.5, 1.5, 2.5));
    LightTableOptions strict;
    strict.move_out_of_solid = false;
    auto refused = build_light_table(w.graph, w.grid, w.map, in_wall, strict);
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.error().message.find("light 'test'"), std::string::npos) << refused.error().message;
}

// The grid covers the geometry, not the lights: a light outside it stays where it is (no warning), enters
// through the nearest void voxel with a node, and its distances include the way to that node; moving is
// not what happens, so move_out_of_solid = false does not refuse it.
TEST(LightTable, LightOutsideTheGridEntersAtTheNearestNode) {
    World w = corridor(20);
    const glm::dvec3 far(-100.0, 2.5, 2.5);
    for (bool move : {true, false}) {
        LightTableOptions o;
        o.move_out_of_solid = move;
        auto t = build_light_table(w.graph, w.grid, w.map, point_light(far), o);
        ASSERT_TRUE(t) << t.error().message;
        EXPECT_TRUE(t->warning.empty()) << t->warning;
        EXPECT_EQ(t->light_position, far);
        EXPECT_EQ(t->light_node, 0u);
        EXPECT_NEAR(t->light_to_node, glm::length(far - w.graph.position[0]), 1e-9);
        EXPECT_GT(t->light_to_node, 100.0);
        for (std::uint32_t n = 0; n < w.graph.node_count(); ++n)
            EXPECT_NEAR(t->distance[n], t->light_to_node + std::abs(w.graph.position[n].x - w.graph.position[0].x), 1e-9);
    }
}

TEST(LightTable, LightInAVoidThatReachesNoNodeIsRefused) {
    World w = corridor(10);
    // A hollow interior: a void pocket inside the solid, with no node, so the map leaves it unmapped.
    w.grid = make_grid({12, 9, 5}, true);
    fill(w.grid, {1, 1, 1}, {11, 4, 4}, false);
    fill(w.grid, {5, 6, 2}, {6, 7, 3}, false);
    w.map = map_by_flood(w.grid, w.graph);
    auto t = build_light_table(w.graph, w.grid, w.map, point_light({5.5, 6.5, 2.5}));
    ASSERT_FALSE(t);
    EXPECT_NE(t.error().message.find("reaches no skeleton node"), std::string::npos) << t.error().message;
}

TEST(LightTable, InvalidInputIsRefusedWithAMessage) {
    World w = corridor(5);
    EXPECT_FALSE(build_light_table(w.graph, w.grid, w.map, point_light({NAN, 2.5, 2.5})));
    EXPECT_FALSE(build_light_table(w.graph, w.grid, w.map, point_light({2.5, 2.5, 2.5}, -1.0)));
    LightSource spot = point_light({2.5, 2.5, 2.5});
    spot.kind = LightKind::Spot;
    spot.spot_axis = {0, 0, 0};
    EXPECT_FALSE(build_light_table(w.graph, w.grid, w.map, spot));
    SkeletonGraph empty;
    empty.adjacency_offset = {0};
    auto e = build_light_table(empty, w.grid, w.map, point_light({2.5, 2.5, 2.5}));
    ASSERT_FALSE(e);
    EXPECT_NE(e.error().message.find("no nodes"), std::string::npos);
    SkeletonGraph bad = w.graph;
    bad.maxball[2] = 0.0;
    EXPECT_FALSE(build_light_table(bad, w.grid, w.map, point_light({2.5, 2.5, 2.5})));
}

TEST(LightTable, DisconnectedComponentsStayUnreachable) {
    // Two sealed rooms side by side, one chain each; the light's room only is reached.
    World w;
    w.grid = make_grid({20, 5, 5}, true);
    fill(w.grid, {1, 1, 1}, {9, 4, 4}, false);
    fill(w.grid, {11, 1, 1}, {19, 4, 4}, false);
    const auto left = add_chain(w.graph, {1.5, 2.5, 2.5}, {8.5, 2.5, 2.5}, 8, 1.5);
    const auto right = add_chain(w.graph, {11.5, 2.5, 2.5}, {18.5, 2.5, 2.5}, 8, 1.5);
    finish_adjacency(w.graph);
    w.map = map_by_flood(w.grid, w.graph);
    auto t = build_light_table(w.graph, w.grid, w.map, point_light({3.5, 2.5, 2.5}));
    ASSERT_TRUE(t);
    for (auto n : right) {
        EXPECT_EQ(t->distance[n], kUnreachable);
        EXPECT_EQ(t->predecessor[n], kNoNode);
    }
    for (auto n : left) EXPECT_LT(t->distance[n], 10.0);
    EXPECT_EQ(t->order.size(), left.size());
}

TEST(LightTable, SpotAndAreaIntensityAndFlux) {
    LightSource spot = point_light({0, 0, 0}, 2.0);
    spot.kind = LightKind::Spot;
    spot.spot_axis = {0, -1, 0};
    spot.spot_inner = 0.3;
    spot.spot_outer = 0.6;
    EXPECT_EQ(intensity_toward(spot, {0, -1, 0}), glm::dvec3(2.0));
    EXPECT_EQ(intensity_toward(spot, {0, 1, 0}), glm::dvec3(0.0));
    EXPECT_EQ(intensity_toward(spot, {0, 0, 0}), glm::dvec3(2.0));  // undefined direction: the axis
    // The closed-form flux against a midpoint-rule integral over the sphere.
    double integral = 0.0;
    const int steps = 200000;
    for (int i = 0; i < steps; ++i) {
        const double theta = 3.14159265358979323846 * (i + 0.5) / steps;
        const glm::dvec3 dir{std::sin(theta), -std::cos(theta), 0.0};
        integral += intensity_toward(spot, dir).x * 2.0 * 3.14159265358979323846 * std::sin(theta) *
                    (3.14159265358979323846 / steps);
    }
    EXPECT_NEAR(emitted_flux(spot).x, integral, 1e-6 * integral);
    EXPECT_NEAR(emitted_flux(point_light({0, 0, 0}, 1.0)).x, 4.0 * 3.14159265358979323846, 1e-12);

    LightSource area;
    area.kind = LightKind::Area;
    area.normal = {0, -1, 0};
    area.area = 0.5;
    area.radiance = glm::dvec3(4.0);
    EXPECT_NEAR(intensity_toward(area, {0, -1, 0}).x, 2.0, 1e-12);
    EXPECT_NEAR(intensity_toward(area, glm::normalize(glm::dvec3(1, -1, 0))).x, 2.0 / std::sqrt(2.0), 1e-12);
    EXPECT_EQ(intensity_toward(area, {0, 1, 0}).x, 0.0);
    EXPECT_NEAR(emitted_flux(area).x, 3.14159265358979323846 * 2.0, 1e-12);
}

TEST(LightTable, AreaLightLeavesFromTheVoidInFrontOfItsEmitter) {
    // The emitter lies in the corridor's ceiling (solid voxel row z = 4); it faces down into the void.
    World w = corridor(20);
    LightSource area;
    area.name = "panel";
    area.kind = LightKind::Area;
    area.position = {10.5, 2.5, 4.1};
    area.normal = {0, 0, -1};
    area.area = 1.0;
    area.radiance = glm::dvec3(1.0);
    auto t = build_light_table(w.graph, w.grid, w.map, area);
    ASSERT_TRUE(t) << t.error().message;
    EXPECT_TRUE(t->warning.empty()) << t->warning;
    EXPECT_NEAR(t->light_position.z, 4.1 - 1.5, 1e-12);
    EXPECT_EQ(w.graph.position[t->light_node].x, 10.5);
}

}  // namespace
}  // namespace skelgi
