// The batched path loop (Embree streams) against the one-ray-at-a-time loop: both must estimate the same
// irradiance. They draw the same random numbers per sample, so on a real scene they agree far inside
// their standard errors; the statistical check is the contract, the near-equality shows the mechanism.
#include <cmath>
#include <cstdint>
#include <cstdio>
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

// The batched surface queries (what the region transport traces a light's rays and its checks with) give
// the one-ray queries' answers, in packets of nearby directions and in scattered ones: the same hits and
// visibility, the same triangle's normal and albedo, and the position within float rounding (Embree's
// packet kernels round the barycentrics of a few hits differently: 5 of 5 120 rays on two-rooms).
TEST(Streams, BatchedSurfaceQueriesAreTheSingleRays) {
    for (const char* spec : {"builtin:two-rooms", "builtin:cornell"}) {
        SCOPED_TRACE(spec);
        auto scene = load_scene(spec);
        ASSERT_TRUE(scene.ok());
        auto made = Tracer::create(*scene);
        ASSERT_TRUE(made.ok());
        const Tracer& tracer = *made;
        const glm::dvec3 lo = scene->bounds().min, hi = scene->bounds().max;
        std::vector<glm::dvec3> origins, dirs, ends;
        std::uint64_t z = 12345;
        auto next = [&] {  // splitmix64 in [0, 1)
            z += 0x9E3779B97F4A7C15ULL;
            std::uint64_t x = z;
            x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
            x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
            return double((x ^ (x >> 31)) >> 11) * 0x1p-53;
        };
        auto inside = [&] { return lo + (hi - lo) * glm::dvec3(0.05 + 0.9 * next(), 0.05 + 0.9 * next(), 0.05 + 0.9 * next()); };
        for (int o = 0; o < 4; ++o) {  // 4 points, 1024 directions each, ordered by band then angle
            const glm::dvec3 from = inside();
            for (int k = 0; k < 1024; ++k) {
                const double zc = 1.0 - 2.0 * (k + 0.5) / 1024.0, phi = 0.05 * k, r = std::sqrt(1.0 - zc * zc);
                origins.push_back(from);
                dirs.push_back({r * std::cos(phi), r * std::sin(phi), zc});
            }
        }
        for (int k = 0; k < 1024; ++k) {  // scattered rays
            origins.push_back(inside());
            dirs.push_back(glm::normalize(glm::dvec3(next() - 0.5, next() - 0.5, next() - 0.5)));
        }
        for (std::size_t i = 0; i < origins.size(); ++i) ends.push_back(inside());
        std::vector<SurfaceRays::Ray> rays;
        std::vector<SurfaceRays::Segment> segments;
        for (std::size_t i = 0; i < origins.size(); ++i) {
            rays.push_back({origins[i], dirs[i]});
            segments.push_back({origins[i], ends[i]});
        }
        std::vector<Tracer::SurfaceHit> batch(origins.size());
        tracer.surface_hits(rays, batch);
        std::vector<std::uint8_t> clear(origins.size());
        tracer.visible(segments, clear);
        std::size_t hits = 0, blocked = 0, rounded = 0;
        for (std::size_t i = 0; i < origins.size(); ++i) {
            const Tracer::SurfaceHit one = tracer.surface_hit(origins[i], dirs[i]);
            ASSERT_EQ(batch[i].hit, one.hit) << i;
            hits += one.hit;
            const double tol = 1e-6 * glm::length(hi - lo);
            EXPECT_NEAR(batch[i].distance, one.distance, tol) << i;
            EXPECT_LE(glm::length(batch[i].position - one.position), tol) << i;
            rounded += batch[i].position != one.position;
            EXPECT_EQ(batch[i].normal, one.normal) << i;
            EXPECT_EQ(batch[i].albedo, one.albedo) << i;
            const bool v = tracer.visible(origins[i], ends[i]);
            EXPECT_EQ(bool(clear[i]), v) << i;
            blocked += !v;
        }
        std::printf("%s: %zu of %zu hits, %zu positions rounded differently\n", spec, hits, origins.size(), rounded);
        EXPECT_LT(rounded, origins.size() / 100);
        EXPECT_GT(hits, origins.size() / 2);  // closed rooms: nearly every ray hits
        EXPECT_GT(blocked, 0u);
        EXPECT_LT(blocked, origins.size());
    }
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
