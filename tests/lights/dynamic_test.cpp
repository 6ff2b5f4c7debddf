// Dynamic lights: each light is its own LitLight, so moving one recomputes only its entry.
#include <gtest/gtest.h>

#include "skeleton/heuristics_lights.h"
#include "tests/lights/fixtures.h"

namespace skelgi {
namespace {

using namespace test;

TEST(DynamicLights, MovingOneLightMatchesAFullRecomputeAndLeavesTheOthersUntouched) {
    std::uint32_t corner = 0;
    World w = l_corridor(corner);
    HeuristicSettings settings;
    std::vector<LitLight> lights;
    for (glm::dvec3 p : {glm::dvec3(27.5, 2.5, 2.5), glm::dvec3(2.5, 27.5, 2.5), glm::dvec3(12.5, 2.5, 2.5)}) {
        auto lit = light_skeleton(w.graph, w.grid, w.map, point_light(p), settings);
        ASSERT_TRUE(lit) << lit.error().message;
        lights.push_back(std::move(*lit));
    }
    const std::vector<LitLight> before = lights;
    auto moved = light_skeleton(w.graph, w.grid, w.map, point_light({2.5, 15.5, 2.5}), settings);
    ASSERT_TRUE(moved);
    lights[1] = std::move(*moved);
    EXPECT_EQ(lights[0].irradiance.irradiance, before[0].irradiance.irradiance);
    EXPECT_EQ(lights[2].table.distance, before[2].table.distance);
    EXPECT_NE(lights[1].table.distance, before[1].table.distance);

    // The incremental result equals computing every light again from scratch.
    std::vector<LitLight> fresh;
    for (glm::dvec3 p : {glm::dvec3(27.5, 2.5, 2.5), glm::dvec3(2.5, 15.5, 2.5), glm::dvec3(12.5, 2.5, 2.5)})
        fresh.push_back(*light_skeleton(w.graph, w.grid, w.map, point_light(p), settings));
    const NodeIrradiance a = total_irradiance(lights, w.graph.node_count());
    const NodeIrradiance b = total_irradiance(fresh, w.graph.node_count());
    EXPECT_EQ(a.irradiance, b.irradiance);
    EXPECT_EQ(a.direction, b.direction);

    // Removing a light removes exactly its share.
    lights.erase(lights.begin() + 1);
    const NodeIrradiance c = total_irradiance(lights, w.graph.node_count());
    for (std::uint32_t n = 0; n < w.graph.node_count(); ++n)
        EXPECT_NEAR(c.irradiance[n].x, before[0].irradiance.irradiance[n].x + before[2].irradiance.irradiance[n].x,
                    1e-6f * c.irradiance[n].x);
}

TEST(DynamicLights, ReflectiveNeedsReflectivity) {
    World w = corridor(10);
    HeuristicSettings settings;
    settings.heuristic = Heuristic::Reflective;
    auto lit = light_skeleton(w.graph, w.grid, w.map, point_light({3.5, 2.5, 2.5}), settings);
    ASSERT_FALSE(lit);
    EXPECT_NE(lit.error().message.find("reflectivity"), std::string::npos);
}

TEST(DynamicLights, CurvedEmitterEmitsEvenlyAndMayStartInsideAHollow) {
    // A lamp: its centre lies in a void pocket that reaches no node; it is moved, not refused.
    World w = corridor(10);
    w.grid = make_grid({12, 9, 5}, true);
    fill(w.grid, {1, 1, 1}, {11, 4, 4}, false);
    fill(w.grid, {5, 6, 2}, {6, 7, 3}, false);
    w.map = map_by_flood(w.grid, w.graph);
    LightSource lamp;
    lamp.name = "lamp";
    lamp.kind = LightKind::Area;
    lamp.flat = false;
    lamp.normal = glm::dvec3(0.0);
    lamp.position = {5.5, 6.5, 2.5};
    lamp.area = 2.0;
    lamp.radiance = glm::dvec3(3.0);
    auto lit = light_skeleton(w.graph, w.grid, w.map, lamp, {});
    ASSERT_TRUE(lit) << lit.error().message;
    EXPECT_EQ(intensity_toward(lamp, {1, 0, 0}), glm::dvec3(1.5));
    EXPECT_EQ(intensity_toward(lamp, {0, -1, 0}), glm::dvec3(1.5));
    EXPECT_GT(lit->irradiance.irradiance[5].x, 0.f);
}

}  // namespace
}  // namespace skelgi
