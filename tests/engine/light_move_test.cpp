// Renderer::set_lights: moving, adding and removing lights between frames gives the image a renderer
// created with those lights gives; bad input is an error that keeps the old lights; a frame in flight keeps
// what it reads (validation, synchronization validation on, would report a buffer destroyed in use).
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "engine/vk/renderer.h"
#include "tests/engine/engine_test.h"
#include "tests/engine/image_compare.h"

namespace skelgi::vk::test {
namespace {

constexpr std::uint32_t kW = 96, kH = 72;

Scene cornell() {
    Result<Scene> s = load_scene("builtin:cornell");
    EXPECT_TRUE(s) << s.error().message;
    return s ? std::move(s).value() : Scene{};
}

RenderedImage frame(Renderer& r, const Scene& scene, View view = View::Direct) {
    Result<RenderedImage> img = r.render(scene.cameras.front(), {kW, kH, view, 0.0f});
    EXPECT_TRUE(img) << img.error().message;
    return img ? std::move(img).value() : RenderedImage{};
}

// The image of a renderer created with `lights` in place of the scene's.
RenderedImage fresh(Context& ctx, Scene scene, std::vector<Light> lights) {
    scene.lights = std::move(lights);
    Result<std::unique_ptr<Renderer>> r = Renderer::create(ctx, scene);
    EXPECT_TRUE(r) << r.error().message;
    return r ? frame(**r, scene) : RenderedImage{};
}

Comparison compare(const RenderedImage& a, const RenderedImage& b) {
    return compare_images(kW, kH, a.rgba8, b.rgba8, Tolerance{});
}

class LightMove : public EngineTest {};

TEST_F(LightMove, MovedLightRendersLikeARendererCreatedWithIt) {
    const Scene scene = cornell();
    ASSERT_FALSE(scene.lights.empty());
    const Aabb b = scene.bounds();
    std::vector<Light> at_b = scene.lights;
    // Well inside the box: a quarter of its size towards a wall, and lower.
    at_b[0].position += glm::vec3(0.25f * (b.max.x - b.min.x), -0.3f * (b.max.y - b.min.y), 0.0f);

    Result<std::unique_ptr<Renderer>> r = Renderer::create(*ctx, scene);
    ASSERT_TRUE(r) << r.error().message;
    const RenderedImage at_a = frame(**r, scene);
    ASSERT_TRUE((*r)->set_lights(at_b));
    const RenderedImage moved = frame(**r, scene);
    const RenderedImage expected = fresh(*ctx, scene, at_b);

    const Comparison same = compare(expected, moved);
    EXPECT_TRUE(same.passes(Tolerance{})) << same.summary(Tolerance{});
    // The direct light really moved: a large part of the image changed.
    const Comparison differ = compare(at_a, moved);
    EXPECT_GT(differ.failing_fraction, 0.2) << differ.summary(Tolerance{});
}

// An area light is its emissive mesh: set_mesh_vertices moves the mesh (what the G-buffer and the shadow
// maps draw) and set_lights resamples its casters; the image is then the one of a renderer created with the
// moved mesh, with the frame in between (recorded with the old vertex buffer) unaffected.
TEST_F(LightMove, MovedEmitterRendersLikeARendererCreatedWithIt) {
    Scene scene = cornell();
    const std::uint32_t emitter = add_quad(scene, {-0.2f, 1.5f, -0.2f}, {0.4f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.4f},
                                           add_material(scene, glm::vec3(0.0f), glm::vec3(20.0f)));
    Light area;
    area.name = "panel";
    area.type = LightType::Area;
    area.mesh = emitter;
    scene.lights = {area};

    Scene moved = scene;  // lower, towards the left wall, and tilted 30 degrees about z (facing down and right)
    const glm::vec3 centre(0.0f, 1.5f, 0.0f);
    const float c = std::cos(0.5235988f), s = std::sin(0.5235988f);
    for (glm::vec3& p : moved.meshes[emitter].positions) {
        const glm::vec3 d = p - centre;
        p = centre + glm::vec3(-0.35f, -0.4f, 0.0f) + glm::vec3(c * d.x - s * d.y, s * d.x + c * d.y, d.z);
    }
    for (glm::vec3& n : moved.meshes[emitter].normals) n = glm::vec3(c * n.x - s * n.y, s * n.x + c * n.y, n.z);

    Result<std::unique_ptr<Renderer>> r = Renderer::create(*ctx, scene);
    ASSERT_TRUE(r) << r.error().message;
    const RenderedImage before = frame(**r, scene);
    ASSERT_TRUE((*r)->set_mesh_vertices(emitter, moved.meshes[emitter].positions, moved.meshes[emitter].normals));
    ASSERT_TRUE((*r)->set_lights(moved.lights));
    const RenderedImage after = frame(**r, moved);
    const RenderedImage expected = fresh(*ctx, moved, moved.lights);
    const Comparison same = compare(expected, after);
    EXPECT_TRUE(same.passes(Tolerance{})) << same.summary(Tolerance{});
    const Comparison differ = compare(before, after);
    EXPECT_GT(differ.failing_fraction, 0.2) << differ.summary(Tolerance{});

    // Bad input: the wrong vertex count, a NaN, a missing mesh; the mesh stays where it was.
    const std::vector<glm::vec3> three(3, glm::vec3(0.0f)), nan(moved.meshes[emitter].positions.size(),
                                                                  glm::vec3(std::numeric_limits<float>::quiet_NaN()));
    EXPECT_FALSE((*r)->set_mesh_vertices(emitter, three, three));
    EXPECT_FALSE((*r)->set_mesh_vertices(emitter, nan, moved.meshes[emitter].normals));
    const Status missing = (*r)->set_mesh_vertices(999, three, three);
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().message.find("mesh 999 does not exist"), std::string::npos) << missing.error().message;
    const Comparison kept = compare(expected, frame(**r, moved));
    EXPECT_TRUE(kept.passes(Tolerance{})) << kept.summary(Tolerance{});
}

TEST_F(LightMove, AddingAndRemovingLightsChangesTheCasterCount) {
    Scene scene = floor_scene();
    Camera cam;
    cam.name = "down";
    cam.eye = {0.0f, 4.0f, 0.1f};
    cam.target = {0.0f, 0.0f, 0.0f};
    cam.fov_y_deg = 80.0f;
    scene.cameras.push_back(cam);
    // An emitter quad facing down above the floor, for an area light.
    const std::uint32_t emitter = add_quad(scene, {-0.3f, 2.0f, -0.3f}, {0.6f, 0, 0}, {0, 0, 0.6f},
                                           add_material(scene, glm::vec3(0.0f), glm::vec3(4.0f)));
    const Light one = point_light({1.0f, 2.0f, 0.0f}, glm::vec3(3.0f));
    scene.lights = {one};
    Result<std::unique_ptr<Renderer>> r = Renderer::create(*ctx, scene);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ((*r)->caster_count(), 1u);
    const RenderedImage single = frame(**r, scene);

    Light area;
    area.name = "area";
    area.type = LightType::Area;
    area.mesh = emitter;
    const std::vector<Light> three = {one, point_light({-1.5f, 1.0f, 1.0f}, glm::vec3(1.0f, 2.0f, 0.5f)), area};
    ASSERT_TRUE((*r)->set_lights(three));
    EXPECT_EQ((*r)->caster_count(), 2u + RendererOptions{}.area_light_samples);
    const RenderedImage many = frame(**r, scene);
    const Comparison added = compare(fresh(*ctx, scene, three), many);
    EXPECT_TRUE(added.passes(Tolerance{})) << added.summary(Tolerance{});
    EXPECT_GT(compare(single, many).failing_fraction, 0.2);

    ASSERT_TRUE((*r)->set_lights(std::vector<Light>{one}));
    EXPECT_EQ((*r)->caster_count(), 1u);
    const Comparison back = compare(single, frame(**r, scene));
    EXPECT_TRUE(back.passes(Tolerance{})) << back.summary(Tolerance{});

    ASSERT_TRUE((*r)->set_lights({}));
    EXPECT_EQ((*r)->caster_count(), 0u);
    const RenderedImage dark = frame(**r, scene);
    for (float v : dark.rgb) ASSERT_EQ(v, 0.0f);  // the emitter faces down, away from the camera
}

TEST_F(LightMove, BadLightsAreErrorsAndKeepTheOldLights) {
    const Scene scene = cornell();
    Result<std::unique_ptr<Renderer>> r = Renderer::create(*ctx, scene);
    ASSERT_TRUE(r) << r.error().message;
    const RenderedImage before = frame(**r, scene);
    const std::uint32_t casters = (*r)->caster_count();

    std::vector<Light> nan = scene.lights;
    nan[0].position.y = std::numeric_limits<float>::quiet_NaN();
    Status s = (*r)->set_lights(nan);
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find("must be finite"), std::string::npos) << s.error().message;

    Light missing;
    missing.name = "ghost";
    missing.type = LightType::Area;
    missing.mesh = 1000;
    s = (*r)->set_lights(std::vector<Light>{scene.lights[0], missing});
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find("ghost"), std::string::npos) << s.error().message;
    EXPECT_NE(s.error().message.find("does not exist"), std::string::npos) << s.error().message;

    std::vector<Light> negative = scene.lights;
    negative[0].intensity.x = -1.0f;
    EXPECT_FALSE((*r)->set_lights(negative));

    EXPECT_EQ((*r)->caster_count(), casters);
    const RenderedImage after = frame(**r, scene);
    EXPECT_EQ(before.rgba8, after.rgba8);  // bit for bit: nothing changed
}

// A presenter's loop: frame 1 is submitted and not waited for, the lights change (the caster count too, so
// new shadow maps), frame 2 is recorded and submitted while frame 1 may still run. Nothing frame 1 reads may
// be written or destroyed meanwhile: the validation layer would report it, failing the test in TearDown.
TEST_F(LightMove, SetLightsWhileAFrameIsInFlight) {
    const Scene scene = cornell();
    Result<std::unique_ptr<Renderer>> r = Renderer::create(*ctx, scene);
    ASSERT_TRUE(r) << r.error().message;
    Renderer& renderer = **r;
    const RenderSettings settings{kW, kH, View::Direct, 0.0f};
    ASSERT_TRUE(renderer.prepare(settings));

    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.queueFamilyIndex = ctx->queue_family;
    VkCommandPool pool = VK_NULL_HANDLE;
    ASSERT_EQ(vkCreateCommandPool(ctx->device, &pci, nullptr, &pool), VK_SUCCESS);
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = pool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 2;
    VkCommandBuffer cmds[2];
    ASSERT_EQ(vkAllocateCommandBuffers(ctx->device, &ai, cmds), VK_SUCCESS);
    VkFence fences[2];
    for (VkFence& f : fences) {
        VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        ASSERT_EQ(vkCreateFence(ctx->device, &fi, nullptr, &f), VK_SUCCESS);
    }
    auto submit = [&](int i) {
        VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        ASSERT_EQ(vkBeginCommandBuffer(cmds[i], &bi), VK_SUCCESS);
        ASSERT_TRUE(renderer.record(cmds[i], scene.cameras.front(), settings));
        ASSERT_EQ(vkEndCommandBuffer(cmds[i]), VK_SUCCESS);
        VkCommandBufferSubmitInfo cbi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
        cbi.commandBuffer = cmds[i];
        VkSubmitInfo2 si{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
        si.commandBufferInfoCount = 1;
        si.pCommandBufferInfos = &cbi;
        ASSERT_EQ(vkQueueSubmit2(ctx->queue, 1, &si, fences[i]), VK_SUCCESS);
    };
    submit(0);
    std::vector<Light> two = scene.lights;
    two.push_back(scene.lights[0]);
    two[1].position.x -= 0.3f;
    ASSERT_TRUE(renderer.set_lights(two));
    std::vector<glm::vec3> raised = scene.meshes[0].positions;  // and a mesh moves while frame 1 reads it
    for (glm::vec3& p : raised) p.y += 0.05f;
    ASSERT_TRUE(renderer.set_mesh_vertices(0, raised, scene.meshes[0].normals));
    submit(1);
    ASSERT_TRUE(renderer.set_lights(scene.lights));  // frame 2 in flight now; back to one caster
    ASSERT_TRUE(renderer.set_mesh_vertices(0, scene.meshes[0].positions, scene.meshes[0].normals));
    ASSERT_EQ(vkWaitForFences(ctx->device, 2, fences, VK_TRUE, UINT64_MAX), VK_SUCCESS);
    for (VkFence f : fences) vkDestroyFence(ctx->device, f, nullptr);
    vkDestroyCommandPool(ctx->device, pool, nullptr);
    // And the renderer still gives the original image afterwards.
    const Comparison c = compare(fresh(*ctx, scene, scene.lights), frame(renderer, scene));
    EXPECT_TRUE(c.passes(Tolerance{})) << c.summary(Tolerance{});
}

}  // namespace
}  // namespace skelgi::vk::test
