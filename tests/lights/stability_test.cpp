// Numerical stability at the extremes: every output finite, exact zeros where no light goes,
// exact scaling laws.
#include <cmath>

#include <gtest/gtest.h>

#include "skeleton/heuristics.h"
#include "tests/lights/fixtures.h"

namespace skelgi {
namespace {

using namespace test;

struct AllHeuristics {
    LightTable table;
    NodeIrradiance backward, forward, reflective;
};

AllHeuristics run_all(const World& w, const LightSource& light) {
    AllHeuristics r;
    auto t = build_light_table(w.graph, w.grid, w.map, light);
    EXPECT_TRUE(t) << (t ? "" : t.error().message);
    if (!t) return r;
    r.table = std::move(*t);
    const BackwardChain chain = backward_chain(w.graph, w.grid, r.table);
    NodeReflectivity refl = make_node_reflectivity(w.graph.node_count());
    for (std::uint32_t n = 0; n < w.graph.node_count(); ++n) add_surface_sample(refl, n, {0, 1, 0}, glm::dvec3(0.6), 1.0);
    r.backward = backward_irradiance(w.graph, r.table, light, chain);
    r.forward = forward_irradiance(w.graph, w.grid, r.table, light);
    r.reflective = reflective_irradiance(w.graph, r.table, light, chain, refl);
    return r;
}

void expect_finite(const NodeIrradiance& out) {
    for (std::size_t i = 0; i < out.irradiance.size(); ++i) {
        const glm::vec3 e = out.irradiance[i], d = out.direction[i];
        ASSERT_TRUE(std::isfinite(e.x) && std::isfinite(e.y) && std::isfinite(e.z)) << "node " << i;
        ASSERT_TRUE(e.x >= 0.f && e.y >= 0.f && e.z >= 0.f) << "node " << i;
        ASSERT_TRUE(std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z)) << "node " << i;
        const float len = glm::length(d);
        ASSERT_TRUE(len == 0.f || std::abs(len - 1.f) < 1e-5f) << "node " << i;
    }
}

TEST(Stability, LightExactlyOnANodeIsBoundedByItsMaxball) {
    World w = corridor(20);
    const LightSource light = point_light(w.graph.position[7], 5.0);
    const AllHeuristics r = run_all(w, light);
    EXPECT_EQ(r.table.light_to_node, 0.0);
    for (const NodeIrradiance* out : {&r.backward, &r.forward, &r.reflective}) {
        expect_finite(*out);
        EXPECT_FLOAT_EQ(out->irradiance[7].x, float(5.0 / (1.5 * 1.5)));
        EXPECT_EQ(out->direction[7], glm::vec3(0.0f));  // undefined, so zero, never NaN
    }
}

TEST(Stability, SealedRoomLightsNothingElseExactlyZero) {
    World w;
    w.grid = make_grid({30, 5, 5}, true);
    fill(w.grid, {1, 1, 1}, {10, 4, 4}, false);   // sealed room with the light
    fill(w.grid, {11, 1, 1}, {29, 4, 4}, false);  // the rest, behind a one-voxel wall
    const auto lit = add_chain(w.graph, {1.5, 2.5, 2.5}, {9.5, 2.5, 2.5}, 9, 1.5);
    const auto dark = add_chain(w.graph, {11.5, 2.5, 2.5}, {28.5, 2.5, 2.5}, 18, 1.5);
    finish_adjacency(w.graph);
    w.map = map_by_flood(w.grid, w.graph);
    const AllHeuristics r = run_all(w, point_light({5.5, 2.5, 2.5}, 1e3));
    for (const NodeIrradiance* out : {&r.backward, &r.forward, &r.reflective}) {
        expect_finite(*out);
        for (auto n : dark) {
            EXPECT_EQ(out->irradiance[n], glm::vec3(0.0f));
            EXPECT_EQ(out->direction[n], glm::vec3(0.0f));
        }
        for (auto n : lit) EXPECT_GT(out->irradiance[n].x, 0.f);
    }
}

TEST(Stability, TwoLightsAtOnePositionGiveIdenticalTables) {
    std::uint32_t corner = 0;
    World w = l_corridor(corner);
    const AllHeuristics a = run_all(w, point_light({20.5, 2.5, 2.5}, 1.0));
    const AllHeuristics b = run_all(w, point_light({20.5, 2.5, 2.5}, 1.0));
    EXPECT_EQ(a.table.distance, b.table.distance);
    EXPECT_EQ(a.table.predecessor, b.table.predecessor);
    EXPECT_EQ(a.backward.irradiance, b.backward.irradiance);
    EXPECT_EQ(a.forward.irradiance, b.forward.irradiance);
    EXPECT_EQ(a.reflective.irradiance, b.reflective.irradiance);
}

TEST(Stability, IntensityZeroAndHugeStayFiniteAndLinear) {
    std::uint32_t corner = 0;
    World w = l_corridor(corner);
    const AllHeuristics zero = run_all(w, point_light({20.5, 2.5, 2.5}, 0.0));
    const AllHeuristics one = run_all(w, point_light({20.5, 2.5, 2.5}, 1.0));
    const AllHeuristics huge = run_all(w, point_light({20.5, 2.5, 2.5}, 1e12));
    for (const AllHeuristics* r : {&zero, &one, &huge}) {
        expect_finite(r->backward);
        expect_finite(r->forward);
        expect_finite(r->reflective);
    }
    for (std::uint32_t n = 0; n < w.graph.node_count(); ++n) {
        EXPECT_EQ(zero.backward.irradiance[n], glm::vec3(0.0f));
        EXPECT_EQ(zero.forward.irradiance[n], glm::vec3(0.0f));
        EXPECT_EQ(zero.backward.direction[n], glm::vec3(0.0f));
        EXPECT_NEAR(huge.backward.irradiance[n].x / one.backward.irradiance[n].x, 1e12f, 1e12f * 1e-6f);
        EXPECT_NEAR(huge.forward.irradiance[n].x / one.forward.irradiance[n].x, 1e12f, 1e12f * 1e-6f);
    }
}

TEST(Stability, SceneScaleChangesIrradianceExactlyAsOneOverScaleSquared) {
    for (double scale : {1e-4, 1e5}) {
        const World unit = corridor(30, 1.0);
        const World scaled = corridor(30, scale);
        // The same corridor with a wall across it at x = 16 would not change the law; use a bend instead:
        // the light sits off-axis so directions and visibility are exercised.
        const AllHeuristics a = run_all(unit, point_light({3.2, 2.1, 2.9}, 1.0));
        const AllHeuristics b = run_all(scaled, point_light(glm::dvec3(3.2, 2.1, 2.9) * scale, 1.0));
        const double s2 = scale * scale;
        for (std::uint32_t n = 0; n < unit.graph.node_count(); ++n) {
            EXPECT_NEAR(double(b.backward.irradiance[n].x) * s2, a.backward.irradiance[n].x, 1e-5 * a.backward.irradiance[n].x);
            EXPECT_NEAR(double(b.forward.irradiance[n].x) * s2, a.forward.irradiance[n].x, 1e-5 * a.forward.irradiance[n].x);
            EXPECT_NEAR(double(b.reflective.irradiance[n].x) * s2, a.reflective.irradiance[n].x, 1e-5 * a.reflective.irradiance[n].x);
            EXPECT_NEAR(glm::dot(b.backward.direction[n], a.backward.direction[n]), 1.0f, 1e-5f);
        }
    }
}

TEST(Stability, OneNodeGraph) {
    World w;
    w.grid = make_grid({4, 4, 4}, false);
    add_node(w.graph, {2, 2, 2}, 1.5);
    finish_adjacency(w.graph);
    w.map = map_by_flood(w.grid, w.graph);
    const AllHeuristics r = run_all(w, point_light({3.5, 2, 2}, 2.0));
    ASSERT_EQ(r.backward.irradiance.size(), 1u);
    EXPECT_FLOAT_EQ(r.backward.irradiance[0].x, float(2.0 / (1.5 * 1.5)));
    EXPECT_FLOAT_EQ(r.forward.irradiance[0].x, float(2.0 / (1.5 * 1.5)));
    EXPECT_EQ(r.backward.direction[0], glm::vec3(1, 0, 0));
}

TEST(Stability, FloatOutputOverAHundredThousandNodesMatchesDouble) {
    // 1e5 nodes along a line with edges of 0.01 (not exact in binary): distances are accumulated in double,
    // so the float outputs must match a double-precision evaluation to float rounding.
    const int n = 100000;
    World w;
    w.grid = make_grid({1010, 3, 3}, false, 1.0, glm::dvec3(-5.0, -1.5, -1.5));
    for (int i = 0; i < n; ++i) {
        add_node(w.graph, {0.01 * i, 0.0, 0.0}, 0.005);
        if (i > 0) add_edge(w.graph, std::uint32_t(i - 1), std::uint32_t(i));
    }
    finish_adjacency(w.graph);
    w.map = map_by_flood(w.grid, w.graph);
    const LightSource light = point_light({0.0, 0.0, 0.0}, 1.0);
    auto t = build_light_table(w.graph, w.grid, w.map, light);
    ASSERT_TRUE(t);
    const NodeIrradiance f = forward_irradiance(w.graph, w.grid, *t, light);
    long double path = 0.0L;
    double worst = 0.0;
    for (int i = 1; i < n; ++i) {
        path += (long double)(w.graph.edges[std::size_t(i - 1)].length);
        const double exact = double(1.0L / (path * path));
        worst = std::max(worst, std::abs(double(f.irradiance[std::size_t(i)].x) - exact) / exact);
    }
    EXPECT_LT(worst, 2e-7);
}

}  // namespace
}  // namespace skelgi
