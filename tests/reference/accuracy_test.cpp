// Probe-grid baseline and accuracy bookkeeping: the numbers the compare reports rest on these.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "engine/scene/scene.h"
#include "reference/accuracy.h"
#include "reference/probe_grid.h"

namespace skelgi::reference {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Sh, UniformRadianceGivesPiL) {
    // Project a constant radiance L = 2 with many Fibonacci directions, as the probes do.
    std::array<glm::vec3, 9> sh{};
    const int n = 4096;
    for (int k = 0; k < n; ++k) {
        const double z = 1.0 - (2.0 * k + 1.0) / n, r = std::sqrt(1 - z * z), phi = 2 * kPi * std::fmod(k * 0.618034, 1.0);
        const auto y = sh_basis({r * std::cos(phi), r * std::sin(phi), z});
        for (std::size_t j = 0; j < 9; ++j) sh[j] += glm::vec3(float(2.0 * y[j] * 4 * kPi / n));
    }
    for (glm::dvec3 nrm : {glm::dvec3(0, 0, 1), glm::dvec3(1, 0, 0), glm::normalize(glm::dvec3(1, -2, 3))})
        EXPECT_NEAR(sh_irradiance(sh, nrm).x, 2.0 * kPi, 1e-3);
}

TEST(Sh, CosineLobeIsExactAtOrderTwo) {
    // Radiance L(d) = max(0, d.z) has irradiance at normal +z of 2 pi / 3; order-2 SH captures the
    // clamped cosine's irradiance to within a few percent (Ramamoorthi and Hanrahan's error bound).
    std::array<glm::vec3, 9> sh{};
    const int n = 20000;
    for (int k = 0; k < n; ++k) {
        const double z = 1.0 - (2.0 * k + 1.0) / n, r = std::sqrt(1 - z * z), phi = 2 * kPi * std::fmod(k * 0.618034, 1.0);
        const auto y = sh_basis({r * std::cos(phi), r * std::sin(phi), z});
        for (std::size_t j = 0; j < 9; ++j) sh[j] += glm::vec3(float(std::max(0.0, z) * y[j] * 4 * kPi / n));
    }
    EXPECT_NEAR(sh_irradiance(sh, {0, 0, 1}).x, 2 * kPi / 3, 0.03 * 2 * kPi / 3);
    EXPECT_LT(sh_irradiance(sh, {0, 0, -1}).x, 0.05);
}

Mesh inward_box(glm::vec3 lo, glm::vec3 hi) {
    Mesh m;
    m.name = "box";
    const glm::vec3 c[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                            {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
    m.positions.assign(c, c + 8);
    // Counter-clockwise seen from inside.
    m.indices = {0, 1, 2, 0, 2, 3, 4, 6, 5, 4, 7, 6, 0, 4, 5, 0, 5, 1, 3, 2, 6, 3, 6, 7, 0, 3, 7, 0, 7, 4, 1, 5, 6, 1, 6, 2};
    m.normals.assign(8, glm::vec3(0.0f));
    return m;
}

TEST(ProbeGrid, FurnaceBoxIsUniform) {
    Scene s;
    s.materials.push_back(Material{"furnace", glm::vec3(0.5f), -1, glm::vec3(1.0f)});
    s.meshes.push_back(inward_box({0, 0, 0}, {2, 1, 1}));
    auto tracer = Tracer::create(s);
    ASSERT_TRUE(tracer.ok()) << tracer.error().message;
    ProbeOptions o;
    o.target_probes = 32;
    o.rays_per_probe = 256;
    const ProbeGrid g = build_probe_grid(*tracer, Aabb{{0, 0, 0}, {2, 1, 1}}, o);
    EXPECT_GE(g.count(), 16u);
    EXPECT_LE(g.count(), 64u);
    const double aspect = std::max({g.spacing.x, g.spacing.y, g.spacing.z}) / std::min({g.spacing.x, g.spacing.y, g.spacing.z});
    EXPECT_LT(aspect, 1.5) << "cells as cubic as the box allows";
    for (glm::dvec3 p : {glm::dvec3(0.5, 0.5, 0.5), glm::dvec3(1.9, 0.01, 0.3)}) {
        const glm::dvec3 e = probe_irradiance(g, *tracer, p, {0, 1, 0}, false);
        EXPECT_NEAR(e.x, kPi * 1.0 / (1 - 0.5), 0.05 * 2 * kPi);
        // Without the emission seen directly: only the reflected part, pi Le a / (1 - a).
        const glm::dvec3 ind = probe_irradiance(g, *tracer, p, {0, 1, 0}, true);
        EXPECT_NEAR(ind.x, kPi * 0.5 / (1 - 0.5), 0.05 * kPi);
    }
}

TEST(ProbeGrid, HiddenProbesDoNotLeakThroughAWall) {
    // Two closed rooms side by side: the left one glows, the right one is dark. A point in the right room
    // next to the shared wall must not read the bright probes behind it.
    Scene s;
    s.materials.push_back(Material{"glow", glm::vec3(0.5f), -1, glm::vec3(1.0f)});
    s.materials.push_back(Material{"dark", glm::vec3(0.5f), -1, glm::vec3(0.0f)});
    s.meshes.push_back(inward_box({0, 0, 0}, {1, 1, 1}));
    Mesh right = inward_box({1, 0, 0}, {2, 1, 1});
    right.material = 1;
    s.meshes.push_back(right);
    auto tracer = Tracer::create(s);
    ASSERT_TRUE(tracer.ok());
    ProbeOptions o;
    o.target_probes = 16;
    o.rays_per_probe = 32;
    const ProbeGrid g = build_probe_grid(*tracer, Aabb{{0, 0, 0}, {2, 1, 1}}, o);
    EXPECT_EQ(probe_irradiance(g, *tracer, {1.01, 0.5, 0.5}, {1, 0, 0}, false).x, 0.0);
    EXPECT_GT(probe_irradiance(g, *tracer, {0.99, 0.5, 0.5}, {-1, 0, 0}, false).x, 1.0);
}

TEST(Accuracy, FactorAndQuantiles) {
    EXPECT_EQ(factor_error(2.0, 1.0), 2.0);
    EXPECT_EQ(factor_error(0.5, 1.0), 2.0);
    EXPECT_EQ(factor_error(0.0, 0.0), 1.0);
    EXPECT_TRUE(std::isinf(factor_error(0.0, 1.0)));
    EXPECT_EQ(quantile({3, 1, 2}, 0.5), 2.0);
    EXPECT_DOUBLE_EQ(quantile({1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}, 0.9), 10.0);
    const std::vector<double> f = {1.0, 1.5, 3.0, std::numeric_limits<double>::infinity()};
    const std::vector<std::uint8_t> over = {1, 0, 1, 1};
    const FactorSummary s = summarize(f, over);
    EXPECT_DOUBLE_EQ(s.median, 2.25);
    EXPECT_TRUE(std::isinf(s.p90));
    EXPECT_DOUBLE_EQ(s.within_2x, 0.5);
    EXPECT_DOUBLE_EQ(s.upper_bound, 0.75);
}

TEST(Accuracy, ClassesFollowDirectShare) {
    PointIrradiance lit{{10, 10, 10}, {}, {6, 6, 6}, 1};
    PointIrradiance bounce{{1, 1, 1}, {}, {0.1, 0.1, 0.1}, 1};
    PointIrradiance dark{{0.05, 0.05, 0.05}, {}, {0, 0, 0}, 1};
    EXPECT_EQ(classify(lit, 10.0), PointClass::Direct);
    EXPECT_EQ(classify(bounce, 10.0), PointClass::Indirect);
    EXPECT_EQ(classify(dark, 10.0), PointClass::Dark);
}

TEST(Accuracy, SurfacePointsAreStratifiedAndFaceTheInside) {
    Scene s;
    s.materials.push_back(Material{"wall", glm::vec3(0.5f), -1, glm::vec3(0.0f)});
    Mesh box = inward_box({0, 0, 0}, {1, 1, 1});
    // Wind it outward: no side sees front faces, so the sampler falls back to rays that stay inside.
    for (std::size_t t = 0; t < box.indices.size(); t += 3) std::swap(box.indices[t + 1], box.indices[t + 2]);
    s.meshes.push_back(box);
    auto tracer = Tracer::create(s);
    ASSERT_TRUE(tracer.ok());
    const auto pts = sample_surface_points(s, *tracer, 600, 3);
    ASSERT_GE(pts.size(), 600u);
    int per_face[6] = {};
    for (const QueryPoint& q : pts) {
        EXPECT_GT(glm::dot(q.n, glm::dvec3(0.5) - q.p), 0.0) << "normal must face the box's inside";
        for (int a = 0; a < 3; ++a) {
            if (std::abs(q.p[a]) < 1e-6) ++per_face[2 * a];
            if (std::abs(q.p[a] - 1.0) < 1e-6) ++per_face[2 * a + 1];
        }
    }
    for (int f = 0; f < 6; ++f) EXPECT_NEAR(per_face[f], 100, 2) << "stratified by area: face " << f;
}

TEST(Accuracy, SurfacePointsSkipTheInsideOfSolidsAndTheOutside) {
    // A room (wound inward) holding a solid block (wound outward, like a wall box).
    Scene s;
    s.materials.push_back(Material{"wall", glm::vec3(0.5f), -1, glm::vec3(0.0f)});
    s.meshes.push_back(inward_box({0, 0, 0}, {4, 2, 4}));
    Mesh block = inward_box({1, 0.5f, 1}, {2, 1.5f, 2});
    for (std::size_t t = 0; t < block.indices.size(); t += 3) std::swap(block.indices[t + 1], block.indices[t + 2]);
    s.meshes.push_back(block);
    auto tracer = Tracer::create(s);
    ASSERT_TRUE(tracer.ok());
    const auto pts = sample_surface_points(s, *tracer, 400, 5);
    EXPECT_EQ(pts.size(), 400u) << "exactly n: the refinement rounds make up for the dropped points";
    for (const QueryPoint& q : pts) {
        const bool on_block = q.p.x >= 1 - 1e-6 && q.p.x <= 2 + 1e-6 && q.p.y >= 0.5 - 1e-6 && q.p.y <= 1.5 + 1e-6 &&
                              q.p.z >= 1 - 1e-6 && q.p.z <= 2 + 1e-6;
        if (on_block)
            EXPECT_LT(glm::dot(q.n, glm::dvec3(1.5, 1.0, 1.5) - q.p), 0.0) << "faces the room, not the block's inside";
        else
            EXPECT_GT(glm::dot(q.n, glm::dvec3(2.0, 1.0, 2.0) - q.p), 0.0) << "faces into the room";
    }
}

}  // namespace
}  // namespace skelgi::reference

namespace skelgi::reference {
namespace {

TEST(Accuracy, SurfacePointsAreExactlyNAndAllLit) {
    // The door closed: the right room is sealed, no light reaches it, so no point may land there.
    auto scene = load_scene("builtin:two-rooms?door=closed");
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    auto tracer = Tracer::create(*scene);
    ASSERT_TRUE(tracer.ok());
    // 4096 samples for the light test keep this test short; the commands use the reference's 65 536.
    const auto pts = sample_surface_points(*scene, *tracer, 60, 9, 4096);
    ASSERT_EQ(pts.size(), 60u);
    PointOptions o;
    o.spp = 64;
    o.rel_error = 0.5;
    o.min_spp = 16;
    o.trace.progress = false;
    const auto r = tracer->irradiance(pts, o);
    for (std::size_t i = 0; i < pts.size(); ++i) {
        EXPECT_LE(pts[i].p.x, 0.0) << pts[i].name << ": the sealed room (x > 0) is dark";
        EXPECT_GT(luminance(r[i].E), 0.0) << pts[i].name;
    }
    EXPECT_TRUE(tracer->reaches_light({-2, 0, 0}, {0, 1, 0}, 64, 1));
    EXPECT_FALSE(tracer->reaches_light({2, 0, 0}, {0, 1, 0}, 65536, 1)) << "the sealed room";
}

}  // namespace
}  // namespace skelgi::reference
