// The windowed viewer under a private Xvfb: it opens, presents frames through the swapchain (with the
// Dear ImGui layer on), shows an app's own image, survives resizes and minimising, and closes with
// validation (synchronization included) clean.
#include <cstdlib>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <imgui.h>
#include <GLFW/glfw3.h>

#include "engine/scene/scene.h"
#include "engine/vk/viewer.h"
#include "tests/viewer/xvfb.h"

namespace skelgi::vk::test {
namespace {

// Draws the scene's first camera with the final view; `before` runs at the start of every tick.
struct BasicApp : ViewerApp {
    explicit BasicApp(Scene s, int frame_count) : scene(std::move(s)), max_frames(frame_count) {}
    Status start(Context& ctx) override {
        Result<std::unique_ptr<Renderer>> r = Renderer::create(ctx, scene);
        if (!r) return r.error();
        renderer = std::move(r).value();
        return Ok{};
    }
    void key_event(int, int, int) override {}
    Status frame(const FrameInput& in, FrameSetup& out) override {
        if (before) before(in);
        if (in.minimised) {
            ++minimised_ticks;
            return Ok{};
        }
        out.renderer = renderer.get();
        out.camera = scene.cameras.front();
        if (!image.empty() && image.size() == std::size_t(in.width) * in.height * 4) out.image = &image;
        sizes.emplace_back(in.width, in.height);
        ++frames;
        return Ok{};
    }
    void ui(const FrameInput&) override {
        ImGui::Begin("test");
        ImGui::Text("frame %d", frames);
        ImGui::End();
        ++ui_frames;
    }
    bool done() const override { return frames >= max_frames; }
    void stop() override { renderer.reset(); }

    Scene scene;
    int max_frames;
    std::unique_ptr<Renderer> renderer;
    std::function<void(const FrameInput&)> before;
    std::vector<std::uint8_t> image;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> sizes;
    int frames = 0, ui_frames = 0, minimised_ticks = 0;
};

class Viewer : public ::testing::Test {
protected:
    void SetUp() override {
        if (!xvfb.installed()) GTEST_SKIP() << xvfb.why_not();
        ASSERT_FALSE(xvfb.display().empty()) << xvfb.why_not();
        setenv("DISPLAY", xvfb.display().c_str(), 1);
        unsetenv("WAYLAND_DISPLAY");
    }
    skelgi::test::Xvfb xvfb;
};

ViewerOptions small(std::uint32_t w, std::uint32_t h) {
    ViewerOptions o;
    o.width = w;
    o.height = h;
    o.validation = true;
    o.max_minimised_ticks = 200;
    return o;
}

TEST_F(Viewer, PresentsFramesWithTheUiLayer) {
    Result<Scene> scene = load_scene("builtin:cornell");
    ASSERT_TRUE(scene) << scene.error().message;
    BasicApp app(*scene, 8);
    const Status s = run_viewer(app, small(200, 150));
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_EQ(app.frames, 8);
    EXPECT_EQ(app.ui_frames, 8);
    EXPECT_EQ(app.sizes.front(), std::make_pair(200u, 150u));
}

// The app's own RGBA8 image (the reference view's path) goes through the staging copy, not the renderer.
TEST_F(Viewer, ShowsTheAppsImage) {
    Result<Scene> scene = load_scene("builtin:cornell");
    ASSERT_TRUE(scene) << scene.error().message;
    BasicApp app(*scene, 4);
    app.image.assign(std::size_t(120) * 90 * 4, 200);
    ViewerOptions o = small(120, 90);
    o.ui = false;
    const Status s = run_viewer(app, o);
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_EQ(app.frames, 4);
    EXPECT_EQ(app.ui_frames, 0);
}

// Resizing recreates the swapchain and the render targets; minimised ticks draw nothing but still tick.
TEST_F(Viewer, SurvivesResizeAndMinimise) {
    Result<Scene> scene = load_scene("builtin:two-rooms");
    ASSERT_TRUE(scene) << scene.error().message;
    BasicApp app(*scene, 14);
    app.before = [&](const FrameInput& in) {
        if (in.tick == 3) {
            EXPECT_TRUE(resize_window(in.window, 240, 100));
        }
        if (in.tick == 6) minimise_window(in.window);
        if (in.tick == 7) restore_window(in.window);
        if (in.tick == 10) {
            EXPECT_TRUE(resize_window(in.window, 96, 200));
        }
    };
    const Status s = run_viewer(app, small(160, 120));
    ASSERT_TRUE(s) << s.error().message;
    bool saw_wide = false, saw_tall = false;
    for (const auto& [w, h] : app.sizes) {
        saw_wide = saw_wide || (w == 240 && h == 100);
        saw_tall = saw_tall || (w == 96 && h == 200);
    }
    EXPECT_TRUE(saw_wide && saw_tall) << "the frames were not drawn at the sizes asked for";
}

// An app that fails ends the viewer with its error, not a crash, and everything is torn down cleanly.
TEST_F(Viewer, AnAppErrorEndsTheViewerWithThatError) {
    Result<Scene> scene = load_scene("builtin:cornell");
    ASSERT_TRUE(scene) << scene.error().message;
    struct Failing : BasicApp {
        using BasicApp::BasicApp;
        Status frame(const FrameInput& in, FrameSetup& out) override {
            if (in.tick == 2) return make_error("app: deliberate failure");
            return BasicApp::frame(in, out);
        }
    } app(*scene, 100);
    const Status s = run_viewer(app, small(64, 48));
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().message, "app: deliberate failure");
}

}  // namespace
}  // namespace skelgi::vk::test
