// RenderSettings::auto_exposure: the log-average luminance of the frame goes to middle grey, so a scene
// lit a million times brighter or dimmer than another looks the same, and the chosen EV is reported.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "engine/vk/renderer.h"
#include "tests/engine/engine_test.h"

namespace skelgi::vk::test {
namespace {

constexpr std::uint32_t kSize = 64;

Camera down() {
    Camera c;
    c.name = "down";
    c.eye = {0.0f, 3.0f, 0.5f};
    c.target = {0.0f, 0.0f, 0.0f};
    c.fov_y_deg = 70.0f;
    return c;
}

// Median of the green byte over the pixels that show the floor.
int median_green(const RenderedImage& img) {
    std::vector<int> g;
    for (std::size_t i = 0; i < img.rgb.size() / 3; ++i)
        if (img.rgb[3 * i + 1] > 0.0f) g.push_back(img.rgba8[4 * i + 1]);
    if (g.empty()) return -1;
    std::nth_element(g.begin(), g.begin() + std::ptrdiff_t(g.size() / 2), g.end());
    return g[g.size() / 2];
}

class Exposure : public EngineTest {};

TEST_F(Exposure, AutoExposureBringsBrightAndDimScenesToMiddleGrey) {
    int medians[2] = {0, 0};
    float evs[2] = {0.0f, 0.0f};
    const float intensities[2] = {1e4f, 1e-2f};
    for (int k = 0; k < 2; ++k) {
        Scene s = floor_scene();
        s.lights.push_back(point_light({0.3f, 1.5f, 0.0f}, glm::vec3(intensities[k])));
        Result<std::unique_ptr<Renderer>> r = Renderer::create(*ctx, s);
        ASSERT_TRUE(r) << r.error().message;
        RenderSettings fixed{kSize, kSize, View::Final, 0.0f};
        Result<RenderedImage> at_zero = (*r)->render(down(), fixed);
        ASSERT_TRUE(at_zero) << at_zero.error().message;
        EXPECT_EQ(at_zero->exposure_ev, 0.0f);
        RenderSettings automatic = fixed;
        automatic.auto_exposure = true;
        Result<RenderedImage> img = (*r)->render(down(), automatic);
        ASSERT_TRUE(img) << img.error().message;
        EXPECT_FLOAT_EQ(img->exposure_ev, auto_exposure_ev(*at_zero));
        medians[k] = median_green(*img);
        evs[k] = img->exposure_ev;
        // At 0 EV the bright one is white and the dim one black; auto-exposed both sit near the middle.
        EXPECT_EQ(median_green(*at_zero), k == 0 ? 255 : 0);
        EXPECT_GT(medians[k], 60);
        EXPECT_LT(medians[k], 200);
    }
    EXPECT_NEAR(evs[1] - evs[0], std::log2(1e4 / 1e-2), 0.01);  // EV follows the light exactly
    EXPECT_NEAR(medians[0], medians[1], 2);
}

TEST_F(Exposure, AutoExposureOfAnUnlitImageIsZeroAndDataViewsIgnoreIt) {
    Scene s = floor_scene();  // no light
    Result<std::unique_ptr<Renderer>> r = Renderer::create(*ctx, s);
    ASSERT_TRUE(r) << r.error().message;
    RenderSettings settings{kSize, kSize, View::Final, 3.0f};
    settings.auto_exposure = true;
    Result<RenderedImage> img = (*r)->render(down(), settings);
    ASSERT_TRUE(img) << img.error().message;
    EXPECT_EQ(img->exposure_ev, 0.0f);
    settings.view = View::Albedo;
    img = (*r)->render(down(), settings);
    ASSERT_TRUE(img) << img.error().message;
    EXPECT_EQ(img->exposure_ev, 3.0f);  // not a radiance view: the given exposure, untouched
}

}  // namespace
}  // namespace skelgi::vk::test
