#include <cmath>

#include <gtest/gtest.h>

#include "engine/vk/renderer.h"
#include "util/legend.h"
#include "tests/engine/engine_test.h"

namespace skelgi::vk::test {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr std::uint32_t kSize = 64;

struct Hit {
    std::uint32_t x, y;
    glm::vec3 point;  // where the pixel centre's ray meets the floor y = 0
};

// The floor point seen through the centre of pixel (x, y), from the same matrices the renderer uses.
Hit floor_hit(const Scene& scene, const Camera& camera, std::uint32_t x, std::uint32_t y) {
    const CameraMatrices m = camera_matrices(camera, 1.0f, scene.bounds()).value();
    const glm::mat4 inv = glm::inverse(m.view_proj);
    const glm::vec2 ndc((float(x) + 0.5f) / kSize * 2.0f - 1.0f, (float(y) + 0.5f) / kSize * 2.0f - 1.0f);
    glm::vec4 a = inv * glm::vec4(ndc, 0.0f, 1.0f), b = inv * glm::vec4(ndc, 1.0f, 1.0f);
    const glm::vec3 p0 = glm::vec3(a) / a.w, p1 = glm::vec3(b) / b.w;
    const float t = p0.y / (p0.y - p1.y);
    return {x, y, p0 + t * (p1 - p0)};
}

// The pixel whose centre ray lands nearest to a floor point.
Hit pixel_near(const Scene& scene, const Camera& camera, glm::vec3 target) {
    Hit best{0, 0, glm::vec3(1e30f)};
    for (std::uint32_t y = 0; y < kSize; ++y)
        for (std::uint32_t x = 0; x < kSize; ++x) {
            const Hit h = floor_hit(scene, camera, x, y);
            if (glm::length(h.point - target) < glm::length(best.point - target)) best = h;
        }
    return best;
}

glm::vec3 hdr_at(const RenderedImage& img, std::uint32_t x, std::uint32_t y) {
    const std::size_t i = 3 * (std::size_t(y) * img.width + x);
    return {img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]};
}

// Straight down from (0, height, 0) at the origin, 90 degrees.
Camera looking_down(float height = 3.0f) {
    Camera c;
    c.name = "down";
    c.eye = {0.0f, height, 0.0f};
    c.target = {0.0f, 0.0f, 0.0f};
    c.up = {0.0f, 0.0f, -1.0f};
    c.fov_y_deg = 90.0f;
    return c;
}

Camera low_angle() {
    Camera c;
    c.name = "low";
    c.eye = {0.0f, 0.5f, 3.0f};
    c.target = {0.0f, 0.0f, 0.0f};
    c.fov_y_deg = 70.0f;
    return c;
}

RenderedImage render(Context& ctx, const Scene& scene, const Camera& camera, View view = View::Direct) {
    Result<std::unique_ptr<Renderer>> r = Renderer::create(ctx, scene);
    EXPECT_TRUE(r) << r.error().message;
    if (!r) return {};
    Result<RenderedImage> img = (*r)->render(camera, {kSize, kSize, view, 0.0f});
    EXPECT_TRUE(img) << img.error().message;
    return img ? std::move(img).value() : RenderedImage{};
}

class Renderer_ : public EngineTest {};

TEST_F(Renderer_, PointLightGivesExactIrradianceTimesAlbedoOverPi) {
    Scene s = floor_scene();
    const glm::vec3 light(0.5f, 2.0f, -0.3f), intensity(5.0f, 3.0f, 1.0f);
    s.lights.push_back(point_light(light, intensity));
    const Camera cam = looking_down();
    const RenderedImage img = render(*ctx, s, cam);
    ASSERT_EQ(img.rgb.size(), std::size_t(kSize) * kSize * 3);
    int checked = 0;
    for (std::uint32_t y = 2; y < kSize; y += 7)
        for (std::uint32_t x = 3; x < kSize; x += 7) {
            const Hit h = floor_hit(s, cam, x, y);
            const glm::vec3 to_light = light - h.point;
            const float d2 = glm::dot(to_light, to_light);
            const float cos_r = to_light.y / std::sqrt(d2);
            const glm::vec3 expected = 0.5f / kPi * intensity * cos_r / d2;
            const glm::vec3 got = hdr_at(img, x, y);
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], expected[c], 2e-3f * expected[c] + 1e-6f) << "pixel " << x << "," << y;
            ++checked;
        }
    EXPECT_GT(checked, 50);
}

TEST_F(Renderer_, OccluderCastsAShadowFromAPointLight) {
    Scene s = floor_scene();
    s.lights.push_back(point_light({0.0f, 2.0f, 0.0f}, glm::vec3(4.0f)));
    // A 0.5 x 0.5 blocker halfway up: its shadow covers [-0.5, 0.5]^2 on the floor.
    add_quad(s, {-0.25f, 1.0f, -0.25f}, {0, 0, 0.5f}, {0.5f, 0, 0}, add_material(s, glm::vec3(0.5f)));
    const Camera cam = low_angle();
    const RenderedImage img = render(*ctx, s, cam);
    ASSERT_FALSE(img.rgb.empty());
    const Hit shadowed = pixel_near(s, cam, {0.0f, 0.0f, 0.2f});
    EXPECT_LT(glm::length(shadowed.point - glm::vec3(0.0f, 0.0f, 0.2f)), 0.1f);
    EXPECT_NEAR(hdr_at(img, shadowed.x, shadowed.y).x, 0.0f, 1e-6f);
    const Hit lit = pixel_near(s, cam, {0.0f, 0.0f, 1.2f});
    const glm::vec3 to_light = glm::vec3(0.0f, 2.0f, 0.0f) - lit.point;
    const float d2 = glm::dot(to_light, to_light);
    EXPECT_NEAR(hdr_at(img, lit.x, lit.y).x, 0.5f / kPi * 4.0f * (to_light.y / std::sqrt(d2)) / d2, 1e-3f);
}

// A sun: E_s cos(theta) times albedo / pi on every lit floor pixel, the same whatever the distance, and
// a blocker's shadow displaced along the sun's direction (its orthographic shadow map).
TEST_F(Renderer_, SunGivesCosineIrradianceAndAParallelShadow) {
    Scene s = floor_scene();
    Light sun;
    sun.name = "sun";
    sun.type = LightType::Directional;
    sun.direction = glm::normalize(glm::vec3(1.0f, -2.0f, 0.0f));  // towards +x, 63 degrees up
    sun.intensity = glm::vec3(6.0f, 4.0f, 2.0f);
    s.lights.push_back(sun);
    // A 0.5 x 0.5 blocker at height 1 over the origin: its shadow is the same square moved by +0.5 in x
    // ([0.25, 0.75] x [-0.25, 0.25]).
    add_quad(s, {-0.25f, 1.0f, -0.25f}, {0, 0, 0.5f}, {0.5f, 0, 0}, add_material(s, glm::vec3(0.5f)));
    // From above (pixels about 0.1 m apart); the floor right under the blocker is hidden by it.
    const Camera cam = looking_down();
    const RenderedImage img = render(*ctx, s, cam);
    ASSERT_FALSE(img.rgb.empty());
    const float cos_r = -sun.direction.y;
    const Hit shadowed = pixel_near(s, cam, {0.55f, 0.0f, 0.0f});
    EXPECT_LT(glm::length(shadowed.point - glm::vec3(0.55f, 0.0f, 0.0f)), 0.07f);
    EXPECT_NEAR(hdr_at(img, shadowed.x, shadowed.y).x, 0.0f, 1e-6f);
    int checked = 0;
    // Beside the shadow on the side away from the sun, and far from it: lit alike.
    for (glm::vec3 p : {glm::vec3(1.0f, 0.0f, 0.0f), glm::vec3(-1.5f, 0.0f, 1.0f), glm::vec3(2.0f, 0.0f, -2.2f)}) {
        const Hit h = pixel_near(s, cam, p);
        const glm::vec3 got = hdr_at(img, h.x, h.y);
        const glm::vec3 expected = 0.5f / kPi * sun.intensity * cos_r;
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], expected[c], 2e-3f * expected[c]) << "pixel " << h.x << "," << h.y;
        ++checked;
    }
    EXPECT_EQ(checked, 3);
}

TEST_F(Renderer_, SpotLightIsZeroOutsideItsConeAndExactInside) {
    Scene s = floor_scene();
    Light spot = point_light({0.0f, 2.0f, 0.0f}, glm::vec3(6.0f));
    spot.type = LightType::Spot;
    spot.direction = {0.0f, -1.0f, 0.0f};
    spot.inner_cone = 0.3f;
    spot.outer_cone = 0.4f;  // radius on the floor: 2 tan(0.4) = 0.85
    s.lights.push_back(spot);
    const Camera cam = looking_down();
    const RenderedImage img = render(*ctx, s, cam);
    ASSERT_FALSE(img.rgb.empty());
    const Hit centre = pixel_near(s, cam, {0.0f, 0.0f, 0.0f});
    const glm::vec3 to_light = glm::vec3(0.0f, 2.0f, 0.0f) - centre.point;
    const float d2 = glm::dot(to_light, to_light);
    EXPECT_NEAR(hdr_at(img, centre.x, centre.y).x, 0.5f / kPi * 6.0f * (to_light.y / std::sqrt(d2)) / d2, 1e-3f);
    const Hit outside = pixel_near(s, cam, {1.5f, 0.0f, 0.0f});
    EXPECT_EQ(hdr_at(img, outside.x, outside.y).x, 0.0f);
}

// Irradiance at floor point p from a square emitter of side a centred at (0, h, 0), facing down, by a
// fine midpoint rule of E = L * integral of cos(theta_e) cos(theta_r) / d^2 over the emitter.
float square_emitter_irradiance(float radiance, float a, float h, glm::vec3 p) {
    const int n = 400;
    double e = 0.0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const double x = (double(i) + 0.5) / n * a - a / 2 - p.x, z = (double(j) + 0.5) / n * a - a / 2 - p.z;
            const double d2 = x * x + z * z + double(h) * h;
            e += (double(h) * h / d2) / d2 * (double(a) / n) * (double(a) / n);
        }
    return float(radiance * e);
}

TEST_F(Renderer_, AreaLightMatchesItsFormFactorAndShowsItsRadiance) {
    Scene s = floor_scene();
    const float radiance = 8.0f, a = 0.6f, h = 1.0f;
    // Facing down: e1 x e2 = -y.
    const std::uint32_t emitter =
        add_quad(s, {-a / 2, h, -a / 2}, {a, 0, 0}, {0, 0, a}, add_material(s, glm::vec3(0.0f), glm::vec3(radiance)));
    Light area;
    area.name = "panel";
    area.type = LightType::Area;
    area.mesh = emitter;
    s.lights.push_back(area);
    Camera cam = low_angle();
    cam.target = {0.0f, 0.3f, 0.0f};
    const RenderedImage img = render(*ctx, s, cam);
    ASSERT_FALSE(img.rgb.empty());
    const Hit centre = pixel_near(s, cam, {0.0f, 0.0f, 0.0f});
    ASSERT_LT(glm::length(centre.point), 0.1f);
    const float got = hdr_at(img, centre.x, centre.y).x * kPi / 0.5f;
    // 32 centroid samples on a 0.6 m square 1 m away: within 1 % (docs/rendering.md).
    EXPECT_NEAR(got, square_emitter_irradiance(radiance, a, h, centre.point), 0.01f * got);
    // Off-axis receivers (cos theta_e and cos theta_r both below 1) are as exact.
    for (float x : {0.6f, 1.2f}) {
        const Hit off = pixel_near(s, cam, {x, 0.0f, 0.0f});
        const float e = hdr_at(img, off.x, off.y).x * kPi / 0.5f;
        EXPECT_NEAR(e, square_emitter_irradiance(radiance, a, h, off.point), 0.01f * e) << "at x = " << off.point.x;
    }
    // The emitter's underside, seen from below, shows its radiance.
    bool saw_emitter = false;
    for (std::size_t i = 0; i < img.rgb.size(); i += 3)
        if (std::abs(img.rgb[i] - radiance) < 1e-3f) saw_emitter = true;
    EXPECT_TRUE(saw_emitter);
}

// Close to an emitter (here h = a / 4) each sample's 1/d^2 starts to show: the error grows, and stays bounded.
TEST_F(Renderer_, AreaLightNearFieldErrorIsBounded) {
    Scene s = floor_scene();
    const float radiance = 8.0f, a = 0.6f, h = 0.15f;
    const std::uint32_t emitter =
        add_quad(s, {-a / 2, h, -a / 2}, {a, 0, 0}, {0, 0, a}, add_material(s, glm::vec3(0.0f), glm::vec3(radiance)));
    Light area;
    area.name = "panel";
    area.type = LightType::Area;
    area.mesh = emitter;
    s.lights.push_back(area);
    Camera cam = low_angle();
    cam.eye = {0.0f, 0.12f, 1.5f};
    const RenderedImage img = render(*ctx, s, cam);
    ASSERT_FALSE(img.rgb.empty());
    double worst = 0.0;
    for (float x : {0.0f, 0.1f, 0.2f}) {
        const Hit p = pixel_near(s, cam, {x, 0.0f, 0.0f});
        const float e = hdr_at(img, p.x, p.y).x * kPi / 0.5f;
        const float ref = square_emitter_irradiance(radiance, a, h, p.point);
        worst = std::max(worst, std::abs(double(e) / ref - 1.0));
    }
    RecordProperty("worst_relative_error", std::to_string(worst));
    EXPECT_LT(worst, 0.05);  // measured 2.7 % with the default 32 samples (docs/rendering.md)
}

TEST_F(Renderer_, EmittersAreOneSided) {
    Scene s = floor_scene();
    const float a = 0.6f, h = 1.0f;
    // Facing up (e1 x e2 = +y): the floor below and a camera below see its back.
    const std::uint32_t emitter =
        add_quad(s, {-a / 2, h, -a / 2}, {0, 0, a}, {a, 0, 0}, add_material(s, glm::vec3(0.0f), glm::vec3(8.0f)));
    Light area;
    area.name = "panel";
    area.type = LightType::Area;
    area.mesh = emitter;
    s.lights.push_back(area);
    Camera cam = low_angle();
    cam.target = {0.0f, 0.3f, 0.0f};
    const RenderedImage img = render(*ctx, s, cam);
    ASSERT_FALSE(img.rgb.empty());
    for (std::size_t i = 0; i < img.rgb.size(); ++i) ASSERT_EQ(img.rgb[i], 0.0f) << "value " << i;
}

TEST_F(Renderer_, DataViewsShowAlbedoNormalAndDepth) {
    Scene s = floor_scene();
    s.lights.push_back(point_light({0.0f, 2.0f, 0.0f}, glm::vec3(4.0f)));
    const Camera cam = low_angle();
    const RenderedImage albedo = render(*ctx, s, cam, View::Albedo);
    const RenderedImage normal = render(*ctx, s, cam, View::Normal);
    const RenderedImage depth = render(*ctx, s, cam, View::Depth);
    ASSERT_FALSE(albedo.rgb.empty() || normal.rgb.empty() || depth.rgb.empty());
    const Hit near = pixel_near(s, cam, {0.0f, 0.0f, 2.0f});
    const Hit far = pixel_near(s, cam, {0.0f, 0.0f, -2.0f});
    EXPECT_NEAR(hdr_at(albedo, near.x, near.y).x, 0.5f, 1e-3f);  // half-float storage
    const glm::vec3 n = hdr_at(normal, near.x, near.y);
    EXPECT_NEAR(n.x, 0.5f, 1e-3f);
    EXPECT_NEAR(n.y, 1.0f, 1e-3f);
    EXPECT_NEAR(n.z, 0.5f, 1e-3f);
    EXPECT_LT(hdr_at(depth, near.x, near.y).x, hdr_at(depth, far.x, far.y).x);
    // Above the horizon nothing is drawn: black in every view.
    EXPECT_EQ(hdr_at(normal, kSize / 2, 0).x, 0.0f);
    // The 8-bit normal view stores n * 0.5 + 0.5 as is: up is (128, 255, 128).
    const std::size_t i = 4 * (std::size_t(near.y) * kSize + near.x);
    EXPECT_NEAR(normal.rgba8[i + 1], 255, 1);
    EXPECT_NEAR(normal.rgba8[i], 128, 1);
}

TEST_F(Renderer_, ReportsGpuTimePerPass) {
    Scene s = floor_scene();
    s.lights.push_back(point_light({0.0f, 2.0f, 0.0f}, glm::vec3(4.0f)));
    const RenderedImage img = render(*ctx, s, looking_down());
    ASSERT_TRUE(ctx->timestamps);
    std::vector<std::string> names;
    for (const PassTiming& p : img.passes) {
        names.push_back(p.pass);
        EXPECT_GE(p.gpu_ms, 0.0);
        EXPECT_LT(p.gpu_ms, 10000.0);
    }
    EXPECT_EQ(names, (std::vector<std::string>{"shadows", "gbuffer", "lighting", "tonemap", "readback"}));
}

TEST_F(Renderer_, ShadowsAreRenderedOnceAndFramesRepeatExactly) {
    Scene s = floor_scene();
    s.lights.push_back(point_light({0.0f, 2.0f, 0.0f}, glm::vec3(4.0f)));
    Result<std::unique_ptr<Renderer>> r = Renderer::create(*ctx, s);
    ASSERT_TRUE(r) << r.error().message;
    Result<RenderedImage> first = (*r)->render(low_angle(), {kSize, kSize, View::Final, 0.0f});
    Result<RenderedImage> second = (*r)->render(low_angle(), {kSize, kSize, View::Final, 0.0f});
    ASSERT_TRUE(first && second);
    EXPECT_EQ(first->rgba8, second->rgba8);
    EXPECT_EQ(first->passes.front().pass, "shadows");
    EXPECT_EQ(second->passes.front().pass, "gbuffer");
    // A size change remakes the targets.
    Result<RenderedImage> bigger = (*r)->render(low_angle(), {kSize * 2, kSize, View::Final, 0.0f});
    ASSERT_TRUE(bigger);
    EXPECT_EQ(bigger->rgba8.size(), std::size_t(kSize) * 2 * kSize * 4);
}

TEST_F(Renderer_, ScenesWithoutLightsOrGeometryRender) {
    Scene dark = floor_scene();
    add_quad(dark, {-0.5f, 0.5f, -0.5f}, {0, 0, 1}, {1, 0, 0}, add_material(dark, glm::vec3(0.0f), glm::vec3(2.0f)));
    const RenderedImage img = render(*ctx, dark, looking_down());
    ASSERT_FALSE(img.rgb.empty());
    // No light: the floor is black, the emitter (facing up, towards the camera) shows its radiance.
    EXPECT_EQ(hdr_at(img, 1, 1).x, 0.0f);
    EXPECT_EQ(hdr_at(img, kSize / 2, kSize / 2).x, 2.0f);
    Scene empty;
    empty.source = "test:empty";
    const RenderedImage nothing = render(*ctx, empty, looking_down());
    ASSERT_EQ(nothing.rgb.size(), std::size_t(kSize) * kSize * 3);
    for (float v : nothing.rgb) ASSERT_EQ(v, 0.0f);
}

TEST_F(Renderer_, BadSettingsAndCamerasAreClearErrors) {
    Scene s = floor_scene();
    Result<std::unique_ptr<Renderer>> r = Renderer::create(*ctx, s);
    ASSERT_TRUE(r) << r.error().message;
    Result<RenderedImage> zero = (*r)->render(low_angle(), {0, 64, View::Final, 0.0f});
    ASSERT_FALSE(zero);
    EXPECT_NE(zero.error().message.find("image size 0x64"), std::string::npos) << zero.error().message;
    Camera same = low_angle();
    same.target = same.eye;
    Result<RenderedImage> degenerate = (*r)->render(same, {64, 64, View::Final, 0.0f});
    ASSERT_FALSE(degenerate);
    EXPECT_NE(degenerate.error().message.find("eye equals target"), std::string::npos);
    Result<RenderedImage> huge = (*r)->render(low_angle(), {16384, 16384, View::Final, 0.0f});
    ASSERT_FALSE(huge);
    EXPECT_NE(huge.error().message.find("MiB, over the 2048 MiB limit"), std::string::npos) << huge.error().message;
    Result<RenderedImage> nan_exposure = (*r)->render(low_angle(), {64, 64, View::Final, std::nanf("")});
    EXPECT_FALSE(nan_exposure);
    Scene broken = floor_scene();
    Light area;
    area.type = LightType::Area;
    area.name = "ghost";
    area.mesh = 7;
    broken.lights.push_back(area);
    Result<std::unique_ptr<Renderer>> bad = Renderer::create(*ctx, broken);
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().message.find("light ghost: area light mesh 7 does not exist"), std::string::npos);
    Scene nan_light = floor_scene();
    nan_light.lights.push_back(point_light({0.0f, std::nanf(""), 0.0f}, glm::vec3(1.0f)));
    nan_light.lights.back().name = "bad";
    Result<std::unique_ptr<Renderer>> nan_r = Renderer::create(*ctx, nan_light);
    ASSERT_FALSE(nan_r);
    EXPECT_NE(nan_r.error().message.find("light bad: position, intensity"), std::string::npos) << nan_r.error().message;
    EXPECT_EQ(parse_view("final").value(), View::Final);
    EXPECT_FALSE(parse_view("sideways"));
}

// builtin:cutout's grille (alpha MASK) is cut out in the G-buffer pass and in the shadow maps, by the
// texel rule of engine/scene/alpha.h; the BLEND panel (alpha 0.3) is cut out whole. The grille made opaque
// shows the difference, so neither half of the test passes without the alpha test.
TEST_F(Renderer_, CutoutSurfacesAreCutInGBufferAndShadows) {
    Result<Scene> cut = load_scene("builtin:cutout");
    ASSERT_TRUE(cut) << cut.error().message;
    Scene opaque = *cut;
    for (Material& m : opaque.materials) m.alpha_mode = AlphaMode::Opaque;
    const Camera& up = cut->cameras[0];  // under the grille, looking up through it at the ceiling
    struct Counts {
        int grille = 0, panel = 0;
    };
    const auto count = [](const RenderedImage& img) {
        Counts c;
        for (std::uint32_t y = 0; y < img.height; ++y)
            for (std::uint32_t x = 0; x < img.width; ++x) {
                const glm::vec3 a = hdr_at(img, x, y);
                c.grille += a.b > a.r + 0.3f;                           // (0.2, 0.3, 0.8)
                c.panel += a.r > 0.6f && a.g > 0.6f && a.b < 0.3f;      // (0.8, 0.8, 0.1)
            }
        return c;
    };
    const Counts with_holes = count(render(*ctx, *cut, up, View::Albedo));
    const Counts solid = count(render(*ctx, opaque, up, View::Albedo));
    EXPECT_GT(solid.grille, 200);
    EXPECT_GT(solid.panel, 50);
    EXPECT_EQ(with_holes.panel, 0);
    // The bars cover 7/16 of the grille; seen in perspective the share is near that.
    const double share = double(with_holes.grille) / double(solid.grille);
    EXPECT_GT(share, 0.25);
    EXPECT_LT(share, 0.65);

    // Shadows: under the grille, looking down at the floor. The lamp at (0, 1.8, 0) shines through the hole
    // around (-0.15, 1.2, -0.15) onto (-0.45, 0, -0.45); the bars crossing at (0.05, 1.2, 0.05) shade (0.15, 0, 0.15).
    const Camera down = looking_down(1.0f);
    const Hit lit = pixel_near(*cut, down, {-0.45f, 0.0f, -0.45f});
    const Hit shaded = pixel_near(*cut, down, {0.15f, 0.0f, 0.15f});
    ASSERT_LT(glm::length(lit.point - glm::vec3(-0.45f, 0.0f, -0.45f)), 0.03f);
    const RenderedImage direct = render(*ctx, *cut, down);
    const RenderedImage direct_opaque = render(*ctx, opaque, down);
    const glm::vec3 lamp(0.0f, 1.8f, 0.0f);
    const glm::vec3 to = lamp - lit.point;
    const float expect = 0.73f / kPi * 10.0f * (to.y / glm::length(to)) / glm::dot(to, to);
    EXPECT_NEAR(hdr_at(direct, lit.x, lit.y).r, expect, 0.05f * expect);
    EXPECT_LT(hdr_at(direct, shaded.x, shaded.y).r, 0.02f * expect);
    EXPECT_LT(hdr_at(direct_opaque, lit.x, lit.y).r, 0.02f * expect);
}

// The irradiance view's default range in render(): the 2nd-98th percentiles of the frame's own irradiance
// (the final view's irradiance output), and the legend's numbers drawn into its strip.
TEST_F(Renderer_, IrradianceViewRangeFromPercentilesWithLabels) {
    Result<Scene> s = load_scene("builtin:cornell");
    ASSERT_TRUE(s) << s.error().message;
    Result<std::unique_ptr<Renderer>> r = Renderer::create(*ctx, *s);
    ASSERT_TRUE(r) << r.error().message;
    RenderSettings e{256, 256, View::Final, 0.0f};
    e.irradiance_output = true;
    Result<RenderedImage> irradiance = (*r)->render(s->cameras[0], e);
    ASSERT_TRUE(irradiance) << irradiance.error().message;
    const Log10Range want = percentile_range(irradiance->rgb, 3);
    RenderSettings v{256, 256, View::Irradiance, 0.0f};
    v.irradiance_auto_range = true;
    Result<RenderedImage> autoscaled = (*r)->render(s->cameras[0], v);
    ASSERT_TRUE(autoscaled) << autoscaled.error().message;
    EXPECT_EQ(autoscaled->irradiance_log10_min, want.min);
    EXPECT_EQ(autoscaled->irradiance_log10_max, want.max);
    EXPECT_GT(want.min, -2.0f);  // the cornell box is brighter than the fixed range's bottom
    v.irradiance_auto_range = false;  // the fixed -2..2
    Result<RenderedImage> fixed = (*r)->render(s->cameras[0], v);
    ASSERT_TRUE(fixed);
    EXPECT_EQ(fixed->irradiance_log10_min, -2.0f);
    EXPECT_NE(fixed->rgba8, autoscaled->rgba8);
    // The strip (rows 240-255) holds the labels: far more black pixels than the ticks' 2 columns a decade.
    int black = 0;
    for (std::uint32_t y = 240; y < 256; ++y)
        for (std::uint32_t x = 0; x < 256; ++x) {
            const std::size_t i = (std::size_t(y) * 256 + x) * 4;
            black += fixed->rgba8[i] == 0 && fixed->rgba8[i + 1] == 0 && fixed->rgba8[i + 2] == 0;
        }
    EXPECT_GT(black, 16 * 8 + 100);
}

}  // namespace
}  // namespace skelgi::vk::test
