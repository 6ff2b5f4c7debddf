// The path tracer's irradiance view: the renderer's colour map and legend on the CPU, and the disk cache.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "engine/scene/scene.h"
#include "reference/irradiance_view.h"
#include "util/legend.h"

namespace skelgi::reference {
namespace {

std::filesystem::path fresh_dir(const std::string& name) {
    const std::filesystem::path d = std::filesystem::path(testing::TempDir()) / ("skelgi-refview-" + name);
    std::filesystem::remove_all(d);
    return d;
}

TEST(ReferenceView, FalseColourMatchesTheShader) {
    EXPECT_EQ(false_colour(0.0f), glm::vec3(0, 0, 1));
    EXPECT_EQ(false_colour(0.25f), glm::vec3(0, 1, 1));
    EXPECT_EQ(false_colour(0.5f), glm::vec3(0, 1, 0));
    EXPECT_EQ(false_colour(0.75f), glm::vec3(1, 1, 0));
    EXPECT_EQ(false_colour(1.0f), glm::vec3(1, 0, 0));
    EXPECT_EQ(false_colour(-3.0f), false_colour(0.0f));
    EXPECT_EQ(false_colour(7.0f), false_colour(1.0f));
}

TEST(ReferenceView, ColourMapAndLegendStrip) {
    Image img;
    img.width = 64;
    img.height = 160;  // legend: max(8, 160 / 16) = 10 rows
    img.pixels.assign(64 * 160, glm::vec3(1.0f));  // log10 1 = 0: the middle of -2..2, green
    img.pixels[0] = glm::vec3(0.0f);               // nothing: black
    img.pixels[1] = glm::vec3(1e6f);               // above the range: red
    img.pixels[2] = glm::vec3(0.01f);              // the bottom of the range: blue
    const auto rgba = irradiance_view_rgba8(img, {});
    auto px = [&](int x, int y) {
        const std::size_t i = (std::size_t(y) * 64 + std::size_t(x)) * 4;
        return glm::ivec4(rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]);
    };
    EXPECT_EQ(px(0, 0), glm::ivec4(0, 0, 0, 255));
    EXPECT_EQ(px(1, 0), glm::ivec4(255, 0, 0, 255));
    EXPECT_EQ(px(2, 0), glm::ivec4(0, 0, 255, 255));
    EXPECT_EQ(px(5, 5), glm::ivec4(0, 255, 0, 255));
    EXPECT_EQ(px(5, 149), glm::ivec4(0, 255, 0, 255)) << "last image row above the strip";
    // Strip: t = (x + 0.5) / 64; x = 0 is blue, x = 63 nearly red; the decade 0 tick lies at x = 31.5.
    EXPECT_EQ(px(0, 150), glm::ivec4(0, 0, 0, 255)) << "tick at log10 E = -2 (half a pixel in)";
    EXPECT_EQ(px(3, 150).x, 0);
    EXPECT_EQ(px(3, 150).z, 255) << "blue end";
    EXPECT_EQ(px(31, 155), glm::ivec4(0, 0, 0, 255)) << "tick at log10 E = 0";
    EXPECT_EQ(px(32, 155), glm::ivec4(0, 0, 0, 255)) << "tick at log10 E = 0";
    EXPECT_NE(px(40, 150), glm::ivec4(0, 0, 0, 255));  // row 150 is above the labels (rows 151-157)
    EXPECT_GT(px(62, 159).x, 240);
}

// The strip's labels (util/legend.h): black 5 x 7 glyphs over the colours, each decade's just right of its
// tick, the unit at the right end; none on strips under 9 rows; the default range from percentiles.
TEST(ReferenceView, LegendNumbersAndUnit) {
    EXPECT_EQ(legend_number(0.01), "0.01");
    EXPECT_EQ(legend_number(1.0), "1");
    EXPECT_EQ(legend_number(100.0), "100");
    EXPECT_EQ(legend_number(1e-5), "1e-5");
    EXPECT_EQ(legend_number(1e6), "1e6");
    EXPECT_EQ(legend_number(0.5), "0.5");
    EXPECT_EQ(legend_number(53.2), "53");

    Image img;
    img.width = 256;
    img.height = 256;  // strip of 16 rows (240-255): glyphs at scale 2, rows 241-254
    img.pixels.assign(256 * 256, glm::vec3(1.0f));
    const auto labelled = irradiance_view_rgba8(img, {});
    auto black_in = [&](const std::vector<std::uint8_t>& rgba, int x0, int x1) {
        int n = 0;
        for (int y = 240; y < 256; ++y)
            for (int x = x0; x < x1; ++x) {
                const std::size_t i = (std::size_t(y) * 256 + std::size_t(x)) * 4;
                n += rgba[i] == 0 && rgba[i + 1] == 0 && rgba[i + 2] == 0;
            }
        return n;
    };
    // Decades -2..2 tick at x = 0, 64, 128, 192; "0.01" right of the first, "1" right of x = 128, the unit at
    // the right end (x >= 256 - 4 * 12).
    EXPECT_GT(black_in(labelled, 3, 50), 40);     // "0.01"
    EXPECT_GT(black_in(labelled, 131, 140), 15);  // "1"
    EXPECT_GT(black_in(labelled, 205, 254), 40);  // "W/m2"
    EXPECT_EQ(black_in(labelled, 150, 185), 0);   // between "1" and "10" (which the unit leaves no room for)
    // Without labels (a 128-row image: an 8-row strip) only the ticks are black.
    Image small = img;
    small.height = 128;
    small.pixels.resize(256 * 128);
    const auto plain = irradiance_view_rgba8(small, {});
    int black = 0;
    for (int y = 120; y < 128; ++y)
        for (int x = 0; x < 256; ++x) {
            const std::size_t i = (std::size_t(y) * 256 + std::size_t(x)) * 4;
            black += plain[i] == 0 && plain[i + 1] == 0 && plain[i + 2] == 0;
        }
    EXPECT_LE(black, 8 * 8);  // ticks at x = 0, 63-64, 127-128, 191-192, 255: 8 columns

    // Percentiles: 100 values 1..100 W/m^2 (one per pixel, grey) and background zeros.
    std::vector<float> v;
    for (int i = 1; i <= 100; ++i) v.insert(v.end(), {float(i), float(i), float(i)});
    v.insert(v.end(), {0.0f, 0.0f, 0.0f, -1.0f, -1.0f, -1.0f});
    const Log10Range r = percentile_range(v, 3);
    EXPECT_NEAR(r.min, std::log10(3.0f), 1e-6);   // the 2nd percentile of 1..100 (nearest rank)
    EXPECT_NEAR(r.max, std::log10(98.0f), 1e-6);
    const Log10Range flat = percentile_range(std::vector<float>(30, 4.0f), 3);
    EXPECT_NEAR(flat.min, std::log10(4.0f) - 0.5f, 1e-6);
    EXPECT_NEAR(flat.max, std::log10(4.0f) + 0.5f, 1e-6);
    const Log10Range none = percentile_range(std::vector<float>(30, 0.0f), 3);
    EXPECT_EQ(none.min, -2.0f);
    EXPECT_EQ(none.max, 2.0f);
}

TEST(ReferenceView, SecondCallReadsTheCache) {
    auto scene = load_scene("builtin:cornell");
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    ASSERT_FALSE(scene->cameras.empty());
    ReferenceViewOptions o;
    o.cache_dir = fresh_dir("cache");
    o.progress = false;
    auto first = reference_irradiance_view(*scene, scene->cameras[0], 24, 18, 4, o);
    ASSERT_TRUE(first.ok()) << first.error().message;
    EXPECT_FALSE(first->from_cache);
    ASSERT_FALSE(first->cache_file.empty());
    EXPECT_TRUE(std::filesystem::exists(first->cache_file));
    auto second = reference_irradiance_view(*scene, scene->cameras[0], 24, 18, 4, o);
    ASSERT_TRUE(second.ok());
    EXPECT_TRUE(second->from_cache);
    EXPECT_EQ(second->rgba8, first->rgba8);
    EXPECT_EQ(second->irradiance.pixels, first->irradiance.pixels);
    int lit = 0;
    for (const glm::vec3& e : first->irradiance.pixels) lit += e.x > 0.0f;
    EXPECT_GT(lit, 24 * 18 / 2) << "the camera looks into the lit box";
    // Another spp, size or camera is another key.
    auto other = reference_irradiance_view(*scene, scene->cameras[0], 24, 18, 5, o);
    ASSERT_TRUE(other.ok());
    EXPECT_FALSE(other->from_cache);
    Camera moved = scene->cameras[0];
    moved.eye.x += 0.01f;
    EXPECT_NE(reference_view_key(*scene, moved, 24, 18, 4, 1), reference_view_key(*scene, scene->cameras[0], 24, 18, 4, 1));
    Scene dimmer = *scene;
    dimmer.lights[0].intensity *= 0.5f;
    dimmer.materials[0].emission *= 0.5f;
    EXPECT_NE(reference_view_key(dimmer, scene->cameras[0], 24, 18, 4, 1),
              reference_view_key(*scene, scene->cameras[0], 24, 18, 4, 1));
    // A damaged cache file is traced again, not trusted.
    { std::ofstream(first->cache_file, std::ios::trunc) << "PF\n1 1\n"; }
    auto again = reference_irradiance_view(*scene, scene->cameras[0], 24, 18, 4, o);
    ASSERT_TRUE(again.ok());
    EXPECT_FALSE(again->from_cache);
    EXPECT_EQ(again->irradiance.pixels, first->irradiance.pixels) << "deterministic for the seed";
}

TEST(ReferenceView, BadArgumentsAreErrors) {
    auto scene = load_scene("builtin:cornell");
    ASSERT_TRUE(scene.ok());
    ReferenceViewOptions o;
    o.use_cache = false;
    o.progress = false;
    const Camera cam = scene->cameras[0];
    EXPECT_FALSE(reference_irradiance_view(*scene, cam, 0, 10, 4, o).ok());
    EXPECT_FALSE(reference_irradiance_view(*scene, cam, 10, 20000, 4, o).ok());
    EXPECT_FALSE(reference_irradiance_view(*scene, cam, 10, 10, 0, o).ok());
    Camera degenerate = cam;
    degenerate.target = degenerate.eye;
    const auto bad_cam = reference_irradiance_view(*scene, degenerate, 10, 10, 4, o);
    ASSERT_FALSE(bad_cam.ok());
    EXPECT_NE(bad_cam.error().message.find("camera"), std::string::npos);
    ReferenceViewOptions bad_range = o;
    bad_range.range = {2.0f, 2.0f};
    EXPECT_FALSE(reference_irradiance_view(*scene, cam, 10, 10, 4, bad_range).ok());
    // A cache folder that cannot be created is no error: the image comes back, uncached.
    ReferenceViewOptions unwritable;
    unwritable.progress = false;
    unwritable.cache_dir = "/proc/skelgi-no-such-dir";
    auto r = reference_irradiance_view(*scene, cam, 8, 8, 1, unwritable);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_TRUE(r->cache_file.empty());
}

}  // namespace
}  // namespace skelgi::reference
