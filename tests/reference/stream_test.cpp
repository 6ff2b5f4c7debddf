// The batched path loop (Embree streams) against the one-ray-at-a-time loop: both must estimate the same
// irradiance. They draw the same random numbers per sample, so on a real scene they agree far inside
// their standard errors; the statistical check is the contract, the near-equality shows the mechanism.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "engine/scene/scene.h"
#include "reference/tracer.h"

namespace skelgi::reference {
namespace {

Tracer two_rooms_tracer() {
    auto scene = load_scene("builtin:two-rooms");
    EXPECT_TRUE(scene.ok()) << (scene.ok() ? "" : scene.error().message);
    auto t = Tracer::create(*scene);
    EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().message);
    return std::move(t).value();
}

PointOptions options(bool streams, int bounces = kUnlimitedBounces) {
    PointOptions o;
    o.spp = 4096;
    o.trace.seed = 11;
    o.trace.progress = false;
    o.trace.streams = streams;
    o.trace.max_bounces = bounces;
    return o;
}

// Lit and unlit room, floor, walls and ceiling: direct, one-bounce and many-bounce light.
std::vector<QueryPoint> room_points() {
    return {{"lamp_floor", {-2, 0, 0}, {0, 1, 0}},    {"dark_floor", {2, 0, 0}, {0, 1, 0}},
            {"lit_wall", {-3.9, 1.5, 0.3}, {1, 0, 0}}, {"dark_wall", {3.9, 1.5, -0.7}, {-1, 0, 0}},
            {"ceiling", {-1, 2.95, 1}, {0, -1, 0}},    {"door_side", {0.2, 1, 1.2}, {1, 0, 0}}};
}

TEST(Streams, AgreeWithSingleRaysWithinStandardErrors) {
    const Tracer tracer = two_rooms_tracer();
    const std::vector<QueryPoint> pts = room_points();
    for (int bounces : {0, 1, kUnlimitedBounces}) {
        TraceStats s1, s2;
        const auto single = tracer.irradiance(pts, options(false, bounces), &s1);
        const auto stream = tracer.irradiance(pts, options(true, bounces), &s2);
        EXPECT_EQ(s1.rays, s2.rays) << "same random numbers, same rays (bounces " << bounces << ")";
        for (std::size_t i = 0; i < pts.size(); ++i) {
            const double a = luminance(single[i].E), b = luminance(stream[i].E);
            if (bounces == 0 && a == 0.0) {  // the dark room sees no light directly
                EXPECT_EQ(b, 0.0) << pts[i].name;
                continue;
            }
            ASSERT_GT(a, 0.0) << pts[i].name;
            const double se = std::hypot(single[i].stderr_luminance, stream[i].stderr_luminance);
            EXPECT_LE(std::abs(a - b), 4.0 * se) << pts[i].name << " bounces " << bounces;
            EXPECT_NEAR(a, b, 1e-3 * a) << pts[i].name << ": the same samples must give (nearly) the same sum";
            EXPECT_NEAR(luminance(single[i].E_direct), luminance(stream[i].E_direct), 1e-3 * a) << pts[i].name;
        }
    }
}

TEST(Streams, DeterministicWhateverTheThreads) {
    const Tracer tracer = two_rooms_tracer();
    const std::vector<QueryPoint> pts = room_points();
    PointOptions one = options(true), two = options(true);
    one.trace.threads = 1;
    two.trace.threads = 2;
    one.spp = two.spp = 512;
    const auto a = tracer.irradiance(pts, one), b = tracer.irradiance(pts, two);
    for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(a[i].E, b[i].E) << pts[i].name;
}

TEST(Streams, ImagesAgreeWithSingleRays) {
    const Tracer tracer = two_rooms_tracer();
    Camera cam;
    cam.name = "test";
    cam.eye = {-3.5f, 1.6f, 1.8f};
    cam.target = {1.0f, 1.0f, -0.5f};
    ImageOptions o;
    o.width = 24;
    o.height = 16;
    o.spp = 16;
    o.trace.progress = false;
    o.trace.streams = false;
    const auto single = tracer.render(cam, o);
    o.trace.streams = true;
    const auto stream = tracer.render(cam, o);
    ASSERT_TRUE(single.ok() && stream.ok());
    double sum_a = 0.0, sum_b = 0.0, max_rel = 0.0;
    for (std::size_t p = 0; p < single->irradiance.pixels.size(); ++p) {
        const double a = luminance(glm::dvec3(single->irradiance.pixels[p]));
        const double b = luminance(glm::dvec3(stream->irradiance.pixels[p]));
        sum_a += a;
        sum_b += b;
        if (a > 0.0) max_rel = std::max(max_rel, std::abs(a - b) / a);
    }
    ASSERT_GT(sum_a, 0.0);
    EXPECT_NEAR(sum_a, sum_b, 1e-3 * sum_a);
    EXPECT_LT(max_rel, 1e-2) << "per pixel, the same samples";
}

}  // namespace
}  // namespace skelgi::reference
