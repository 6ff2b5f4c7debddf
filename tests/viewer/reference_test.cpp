// The walkthrough's reference view (tools/skelgi/viewer_reference.h): traced in the background, cached
// per key, and coloured exactly as `skelgi render --view reference` colours the same irradiance.
#include <gtest/gtest.h>

#include "tools/walkthrough/viewer_reference.h"

namespace skelgi::walkthrough {
namespace {

TEST(ViewerReference, UpscalingKeepsTheRenderViewsColours) {
    reference::Image irr;
    irr.width = 4;
    irr.height = 3;
    for (int i = 0; i < 12; ++i) irr.pixels.push_back(glm::vec3(std::pow(10.0f, float(i) / 3.0f - 2.0f)));
    // Same size: exactly reference::irradiance_view_rgba8.
    EXPECT_EQ(upscaled_irradiance_view(irr, 4, 3), reference::irradiance_view_rgba8(irr, {}));
    // 2 x 32 times larger: each source pixel covers a 2 x 32 block; the legend is drawn at the full size.
    reference::Image expected;
    expected.width = 8;
    expected.height = 96;
    for (int y = 0; y < 96; ++y)
        for (int x = 0; x < 8; ++x) expected.pixels.push_back(irr.pixels[std::size_t(y / 32) * 4 + std::size_t(x / 2)]);
    EXPECT_EQ(upscaled_irradiance_view(irr, 8, 96), reference::irradiance_view_rgba8(expected, {}));
}

TEST(ViewerReference, TracesInTheBackgroundAndCachesPerKey) {
    Result<Scene> scene = load_scene("builtin:cornell");
    ASSERT_TRUE(scene) << scene.error().message;
    BackgroundReference bg(2, 4);
    ReferenceKey key;
    key.camera = scene->cameras.front();
    key.width = 32;
    key.height = 24;
    key.scene = std::make_shared<const Scene>(*scene);
    key.id = reference_id(key.camera, key.width, key.height, key.scene.get(), scene->lights);
    EXPECT_EQ(bg.get(key, false), nullptr);  // not asked for: nothing traced
    ASSERT_TRUE(bg.wait(key)) << bg.status();
    const auto image = bg.get(key, false);
    ASSERT_NE(image, nullptr);
    EXPECT_EQ(image->size(), std::size_t(32) * 24 * 4);
    EXPECT_EQ(bg.get(key, true), image) << "a second request traced again instead of using the cache";
    EXPECT_NE(bg.status().find("8x6 at 2 spp"), std::string::npos) << bg.status();
    // Another light position is another image.
    std::vector<Light> moved = scene->lights;
    moved.front().position.x += 0.1f;
    ReferenceKey other = key;
    other.id = reference_id(key.camera, key.width, key.height, key.scene.get(), moved);
    EXPECT_NE(other.id, key.id);
    EXPECT_EQ(bg.get(other, false), nullptr);
}

}  // namespace
}  // namespace skelgi::walkthrough
