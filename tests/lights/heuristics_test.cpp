#include <cmath>

#include <gtest/gtest.h>

#include "skeleton/heuristics.h"
#include "skeleton/visibility.h"
#include "tests/lights/fixtures.h"

namespace skelgi {
namespace {

using namespace test;

LightTable table_for(const World& w, const LightSource& light) {
    auto t = build_light_table(w.graph, w.grid, w.map, light);
    EXPECT_TRUE(t) << (t ? "" : t.error().message);
    return t ? std::move(*t) : LightTable{};
}

// The node-distance formulas alone, without the surfaces' rms distance (tests/lights/surfaces_test.cpp):
// in a corridor a node's slab of walls lies 1-1.4 voxels around it, so with them d^2 grows by ~1.5.
LightTable bare_table_for(const World& w, const LightSource& light) {
    LightTable t = table_for(w, light);
    t.surfaces.reset();
    return t;
}

// The backward search by definition: walk the node's path toward the light, keep the last vertex seen
// before the first one hidden; the light is the path's last vertex.
std::uint32_t brute_force_farthest_visible(const World& w, const LightTable& t, std::uint32_t c) {
    std::uint32_t best = c;
    for (std::uint32_t v = t.predecessor[c]; v != kNoNode; v = t.predecessor[v]) {
        if (!segment_visible(w.grid, w.graph.position[c], w.graph.position[v])) return best == c ? v : best;
        best = v;
    }
    return segment_visible(w.grid, w.graph.position[c], t.light_position) || best == c ? kLightVertex : best;
}

TEST(Backward, NodeThatSeesAPointLightGetsExactlyIOverDSquared) {
    World w = corridor(40);
    const LightSource light = point_light({1.5, 2.5, 2.5}, 3.0);
    const LightTable t = bare_table_for(w, light);
    const NodeIrradiance out = backward_irradiance(w.graph, w.grid, t, light);
    for (std::uint32_t n = 0; n < w.graph.node_count(); ++n) {
        const double d = glm::length(w.graph.position[n] - light.position);
        if (d < w.graph.maxball[n]) continue;  // clamped near the light, tested separately
        EXPECT_FLOAT_EQ(out.irradiance[n].x, float(3.0 / (d * d))) << "node " << n;
        EXPECT_EQ(out.direction[n], glm::vec3(-1, 0, 0));
    }
}

// A panel seen by a node whose maximal ball holds it lights that node's surfaces from every side: they
// get the mean intensity Phi / (4 pi) = L A / 4, not the on-axis L A; far nodes see the lobe toward them.
TEST(Backward, APanelInsideANodesBallGivesItsMeanIntensity) {
    World w = corridor(60);
    LightSource panel;
    panel.name = "panel";
    panel.kind = LightKind::Area;
    panel.position = {2.0, 2.5, 2.5};
    panel.normal = {1.0, 0.0, 0.0};
    panel.area = 1.0;
    panel.radiance = glm::dvec3(1.0);
    const LightTable t = bare_table_for(w, panel);
    const NodeIrradiance out = backward_irradiance(w.graph, w.grid, t, panel);
    int inside = 0, far = 0;
    double last_scaled = 0.0;
    for (std::uint32_t c : t.order) {  // Dijkstra order: in front of the panel, by distance
        if (w.graph.position[c].x <= t.light_position.x) continue;
        const double d = glm::length(w.graph.position[c] - t.light_position), r = w.graph.maxball[c];
        const double scaled = out.irradiance[c].x * std::max(d, r) * std::max(d, r);  // the intensity used
        if (d <= r) {
            EXPECT_NEAR(scaled, 0.25, 1e-6) << "node " << c << ": mean intensity L A / 4";
            ++inside;
        } else {
            EXPECT_GE(scaled, last_scaled - 1e-6) << "node " << c << ": toward the lobe as the ball shrinks in view";
            if (d >= 20.0 * r) {
                EXPECT_NEAR(scaled, 1.0, 3e-3) << "node " << c << ": on axis, L A";
                ++far;
            }
        }
        last_scaled = scaled;
    }
    EXPECT_GT(inside, 0);
    EXPECT_GT(far, 0);
}

TEST(Backward, AroundACornerUsesTheFarthestVisibleNode) {
    std::uint32_t corner = 0;
    World w = l_corridor(corner);
    const LightSource light = point_light({28.5, 2.5, 2.5}, 1.0);
    const LightTable t = table_for(w, light);
    const BackwardChain chain = backward_chain(w.graph, w.grid, t);
    const NodeIrradiance out = backward_irradiance(w.graph, t, light, chain);
    int hidden = 0;
    for (std::uint32_t c = 0; c < w.graph.node_count(); ++c) {
        const std::uint32_t e = brute_force_farthest_visible(w, t, c);
        ASSERT_EQ(chain.farthest_visible[c], e) << "node " << c << " at y " << w.graph.position[c].y;
        if (e == kLightVertex) continue;
        ++hidden;
        const double d_all = t.distance[e] + glm::length(w.graph.position[e] - w.graph.position[c]);
        EXPECT_FLOAT_EQ(out.irradiance[c].x, float(1.0 / (d_all * d_all)));
        // The light arrives from n_e.
        EXPECT_NEAR(glm::dot(glm::dvec3(out.direction[c]), glm::normalize(w.graph.position[e] - w.graph.position[c])), 1.0, 1e-6);
    }
    EXPECT_GT(hidden, 15);  // most of leg B cannot see the light
    // Far up leg B the light comes down the leg from the corner region.
    const std::uint32_t far = w.graph.node_count() - 1;
    EXPECT_LT(out.direction[far].y, -0.9f);
}

TEST(Backward, ReusingThePredecessorsAnswerCostsAFewTestsPerNode) {
    // A long L: a re-walk of every path would cost ~n^2/2 tests.
    World w;
    w.grid = make_grid({404, 404, 5}, true);
    fill(w.grid, {1, 1, 1}, {403, 4, 4}, false);
    fill(w.grid, {1, 1, 1}, {4, 403, 4}, false);
    const auto a = add_chain(w.graph, {2.5, 2.5, 2.5}, {402.5, 2.5, 2.5}, 401, 1.5);
    add_chain(w.graph, {2.5, 3.5, 2.5}, {2.5, 402.5, 2.5}, 400, 1.5, a.front());
    finish_adjacency(w.graph);
    w.map = map_by_flood(w.grid, w.graph);
    const LightTable t = table_for(w, point_light({402.5, 2.5, 2.5}));
    const BackwardChain chain = backward_chain(w.graph, w.grid, t);
    EXPECT_LT(chain.visibility_tests, 4u * w.graph.node_count());
}

TEST(Forward, UniformCorridorCarriesTheFullIntensity) {
    std::uint32_t corner = 0;
    World w = l_corridor(corner);
    const LightSource light = point_light({28.5, 2.5, 2.5}, 2.0);
    const LightTable t = bare_table_for(w, light);
    const NodeIrradiance out = forward_irradiance(w.graph, w.grid, t, light);
    for (std::uint32_t c = 0; c < w.graph.node_count(); ++c) {
        const double d = std::max(t.distance[c], w.graph.maxball[c]);
        EXPECT_FLOAT_EQ(out.irradiance[c].x, float(2.0 / (d * d)));
        if (c != t.light_node) {
            const glm::dvec3 to_pred = glm::normalize(w.graph.position[t.predecessor[c]] - w.graph.position[c]);
            EXPECT_NEAR(glm::dot(glm::dvec3(out.direction[c]), to_pred), 1.0, 1e-6);
        }
    }
}

// Room (maxball R) -> doorway (r) -> room (R): past the door the flux keeps (r/R)^2 of the intensity.
World two_rooms_chain(double R, double r) {
    World w;
    w.grid = make_grid({64, 8, 8}, false);
    const auto room1 = add_chain(w.graph, {2.5, 4, 4}, {20.5, 4, 4}, 10, R);
    const auto door = add_chain(w.graph, {22.5, 4, 4}, {24.5, 4, 4}, 2, r, room1.back());
    add_chain(w.graph, {26.5, 4, 4}, {60.5, 4, 4}, 18, R, door.back());
    finish_adjacency(w.graph);
    w.map = map_by_flood(w.grid, w.graph);
    return w;
}

TEST(Forward, ADoorwayLetsThroughItsShareOfTheCrossSection) {
    const double R = 4.0, r = 1.0;
    World w = two_rooms_chain(R, r);
    const LightSource light = point_light({2.5, 4, 4}, 1.0);
    const LightTable t = table_for(w, light);
    const NodeIrradiance out = forward_irradiance(w.graph, w.grid, t, light);
    for (std::uint32_t c = 0; c < w.graph.node_count(); ++c) {
        const double d = std::max(t.distance[c], w.graph.maxball[c]);
        const double x = w.graph.position[c].x;
        // The first door node is still a narrowing in progress; the door counts once it is a passage.
        const double tau = x < 23.0 ? 1.0 : (r * r) / (R * R);
        EXPECT_FLOAT_EQ(out.irradiance[c].x, float(tau / (d * d))) << "x " << x;
    }
}

TEST(Forward, RadiusNoiseBelowAVoxelCostsNothing) {
    // A corridor whose maxball alternates 3.0 / 2.6 (quantisation noise): only the first dip narrows.
    World w;
    w.grid = make_grid({64, 8, 8}, false);
    std::uint32_t prev = kNoNode;
    for (int i = 0; i < 60; ++i) {
        const auto id = add_node(w.graph, {1.5 + i, 4, 4}, i % 2 ? 2.6 : 3.0);
        if (prev != kNoNode) add_edge(w.graph, prev, id);
        prev = id;
    }
    finish_adjacency(w.graph);
    w.map = map_by_flood(w.grid, w.graph);
    const LightSource light = point_light({1.5, 4, 4}, 1.0);
    const LightTable t = table_for(w, light);
    const NodeIrradiance out = forward_irradiance(w.graph, w.grid, t, light);
    const double d = t.distance[59];
    EXPECT_FLOAT_EQ(out.irradiance[59].x, float(1.0 / (d * d)));
    ForwardOptions no_hysteresis;
    no_hysteresis.hysteresis_voxels = 0.0;
    const NodeIrradiance noisy = forward_irradiance(w.graph, w.grid, t, light, no_hysteresis);
    EXPECT_LT(noisy.irradiance[59].x, 1e-3f * out.irradiance[59].x);  // 30 dips compound
}

TEST(Forward, ABranchSplitsTheFluxByCrossSectionWhenAsked) {
    // Stem (r = 2) from the light, then a T: branch A (r = 2) and a narrow passage B (r = 0.5).
    World w;
    w.grid = make_grid({40, 40, 8}, false);
    const auto stem = add_chain(w.graph, {2, 20, 4}, {12, 20, 4}, 6, 2.0);
    const auto a = add_chain(w.graph, {14, 22, 4}, {14, 36, 4}, 8, 2.0, stem.back());
    const auto b = add_chain(w.graph, {14, 18, 4}, {14, 4, 4}, 8, 0.5, stem.back());
    finish_adjacency(w.graph);
    w.map = map_by_flood(w.grid, w.graph);
    const LightSource light = point_light({2, 20, 4}, 1.0);
    const LightTable t = table_for(w, light);
    auto tau = [&](const NodeIrradiance& out, std::uint32_t c) {
        const double d = std::max(t.distance[c], w.graph.maxball[c]);
        return double(out.irradiance[c].x) * d * d;
    };
    ForwardOptions split;
    split.split_at_branches = true;
    const NodeIrradiance shared = forward_irradiance(w.graph, w.grid, t, light, split);
    EXPECT_NEAR(tau(shared, a.back()), 4.0 / 4.25, 1e-6);
    EXPECT_NEAR(tau(shared, b.back()), 0.25 / 4.25 / 16.0, 1e-7);  // its share, then the passage (0.5/2)^2
    const NodeIrradiance whole = forward_irradiance(w.graph, w.grid, t, light);
    EXPECT_NEAR(tau(whole, a.back()), 1.0, 1e-6);
    EXPECT_NEAR(tau(whole, b.back()), 1.0 / 16.0, 1e-7);  // the passage only
}

TEST(Forward, ANarrowingThatEndsInACornerCostsNothing) {
    // The skeleton branch into a room's corner narrows steadily to its end: no passage, no loss.
    World w;
    w.grid = make_grid({40, 8, 8}, false);
    std::uint32_t prev = kNoNode;
    for (int i = 0; i < 30; ++i) {
        const auto id = add_node(w.graph, {1.5 + i, 4, 4}, i < 10 ? 8.0 : 8.0 - 0.25 * (i - 9));
        if (prev != kNoNode) add_edge(w.graph, prev, id);
        prev = id;
    }
    finish_adjacency(w.graph);
    w.map = map_by_flood(w.grid, w.graph);
    const LightSource light = point_light({1.5, 4, 4}, 1.0);
    const LightTable t = table_for(w, light);
    const NodeIrradiance out = forward_irradiance(w.graph, w.grid, t, light);
    for (std::uint32_t c = 0; c < w.graph.node_count(); ++c) {
        const double d = std::max(t.distance[c], w.graph.maxball[c]);
        EXPECT_FLOAT_EQ(out.irradiance[c].x, float(1.0 / (d * d))) << c;
    }
}

TEST(Reflective, EachBounceIsAttenuatedByTheLitSurfacesReflectivity) {
    std::uint32_t corner = 0;
    World w = l_corridor(corner);
    const LightSource light = point_light({28.5, 2.5, 2.5}, 1.0);
    const LightTable t = table_for(w, light);
    const BackwardChain chain = backward_chain(w.graph, w.grid, t);
    NodeReflectivity refl = make_node_reflectivity(w.graph.node_count());
    // Every node is surrounded by walls of albedo 0.5 (red 0.8), whatever their orientation.
    for (std::uint32_t n = 0; n < w.graph.node_count(); ++n)
        for (glm::dvec3 normal : {glm::dvec3(1, 0, 0), glm::dvec3(-1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, -1, 0)})
            add_surface_sample(refl, n, normal, {0.8, 0.5, 0.5}, 1.0);
    const NodeIrradiance plain = backward_irradiance(w.graph, t, light, chain);
    const NodeIrradiance out = reflective_irradiance(w.graph, t, light, chain, refl);
    for (std::uint32_t c = 0; c < w.graph.node_count(); ++c) {
        int bounces = 0;
        for (std::uint32_t e = chain.farthest_visible[c]; e != kLightVertex; e = chain.farthest_visible[e]) ++bounces;
        EXPECT_FLOAT_EQ(out.irradiance[c].x, float(plain.irradiance[c].x * std::pow(0.8, bounces)));
        EXPECT_FLOAT_EQ(out.irradiance[c].y, float(plain.irradiance[c].y * std::pow(0.5, bounces)));
    }
}

TEST(Reflectivity, OrientedBinsAndFallbacks) {
    NodeReflectivity r = make_node_reflectivity(3);
    add_surface_sample(r, 0, {0, 1, 0}, {0.9, 0.9, 0.9}, 2.0);  // a white floor under node 0
    add_surface_sample(r, 0, {1, 0, 0}, {0.1, 0.1, 0.1}, 1.0);  // a dark wall facing +x
    add_surface_sample(r, kNoNode, {0, 1, 0}, {0.3, 0.3, 0.3}, 1.0);
    EXPECT_NEAR(oriented_reflectivity(r, 0, {0, 1, 0}).x, 0.9, 1e-12);
    EXPECT_NEAR(oriented_reflectivity(r, 0, {1, 0, 0}).x, 0.1, 1e-12);
    EXPECT_NEAR(oriented_reflectivity(r, 0, glm::normalize(glm::dvec3(1, 1, 0))).x, 0.5, 1e-12);
    EXPECT_NEAR(oriented_reflectivity(r, 0, {0, 0, 1}).x, (1.8 + 0.1) / 3.0, 1e-12);  // empty bin: node mean
    EXPECT_NEAR(mean_reflectivity(r, 1).x, (1.8 + 0.1 + 0.3) / 4.0, 1e-12);         // empty node: scene mean
    const NodeReflectivity none = make_node_reflectivity(1);
    EXPECT_EQ(oriented_reflectivity(none, 0, {0, 1, 0}), glm::dvec3(0.0));
    EXPECT_EQ(mean_reflectivity(none, 7), glm::dvec3(0.0));
}

TEST(Heuristics, NamesRoundTrip) {
    for (Heuristic h : {Heuristic::Backward, Heuristic::Forward, Heuristic::Reflective})
        EXPECT_EQ(parse_heuristic(heuristic_name(h)), h);
    EXPECT_FALSE(parse_heuristic("sideways"));
}

}  // namespace
}  // namespace skelgi
