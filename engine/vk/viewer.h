// The interactive viewer: a GLFW window presenting frames through a swapchain, with an optional Dear ImGui
// layer drawn over them. What is drawn is decided by a ViewerApp (the walkthrough in tools/skelgi drives a
// SkeletonJob, lights and views; tests use small apps): every frame the viewer waits for the previous
// frame's fence, asks the app for a renderer, camera and settings (or an RGBA8 image to show instead), then
// records, blits, draws the UI and presents. One frame in flight. Resizing and minimising are handled.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/scene/scene.h"
#include "engine/vk/renderer.h"
#include "util/result.h"

struct GLFWwindow;

namespace skelgi::vk {

class Context;

// Fly camera: yaw 0 looks down -z, pitch up is positive.
struct FlyCamera {
    glm::vec3 position{0.0f};
    float yaw = 0.0f, pitch = 0.0f;  // radians
    float fov_y_deg = 60.0f;
    float speed = 1.0f;  // scene units per second

    static FlyCamera from(const Camera& camera, const Aabb& bounds);
    glm::vec3 forward() const;
    glm::vec3 right() const;  // horizontal, unit
    Camera camera() const;
};

// Where a world point lands in a width x height window (pixels, row 0 at the top), or nothing when it is
// behind the camera.
std::optional<glm::vec2> project_to_window(const CameraMatrices& m, glm::vec3 p, std::uint32_t width, std::uint32_t height);

// What the app sees each frame.
struct FrameInput {
    GLFWwindow* window = nullptr;
    std::uint64_t tick = 0;        // frames asked for so far (minimised ones included): the replay's clock;
                                   // a tick the app left idle (FrameSetup::idle) is asked again with the same number
    std::uint32_t width = 0, height = 0;  // the swapchain extent this frame is drawn at (0 when minimised)
    bool minimised = false;        // nothing will be drawn this tick
    double dt = 0.0;               // seconds since the previous tick (clamped to 0.1)
    double mouse_x = 0.0, mouse_y = 0.0;  // cursor in window pixels
    bool mouse_left = false, mouse_right = false;  // buttons down (false while the UI holds the mouse)
    bool ui_wants_keyboard = false;
};

// What the app asks the viewer to draw.
struct FrameSetup {
    Renderer* renderer = nullptr;  // draws `camera` with `settings` (width/height are set by the viewer)
    Camera camera;
    RenderSettings settings;
    // When not empty: shown instead of the renderer's image (width x height x 4 bytes, sRGB-encoded, row 0
    // at the top, exactly the frame's extent).
    const std::vector<std::uint8_t>* image = nullptr;
    bool ui = true;  // draw the ImGui layer (and call ViewerApp::ui) this frame
    // Read back the presented image (panel included) once this frame is done: ViewerApp::window_captured.
    bool capture = false;
    // Frame pacing: > 0 when this tick has nothing new to show. The viewer then records and presents nothing
    // (the window keeps its last image), waits up to this many seconds for an event (key, mouse, resize) and
    // asks for the same tick again, so the CPU the frame would have taken goes to other threads.
    double idle = 0.0;
};

class ViewerApp {
public:
    virtual ~ViewerApp() = default;
    // Once, before the first frame, with the window's Vulkan context.
    virtual Status start(Context& ctx) = 0;
    // A key event (GLFW key, action and modifier codes) that the UI did not take.
    virtual void key_event(int key, int action, int mods) = 0;
    // Each tick, after the previous frame's GPU work finished (renderers may be replaced or re-rendered
    // offscreen here). An error ends the viewer with that error.
    virtual Status frame(const FrameInput& in, FrameSetup& out) = 0;
    // ImGui calls for this frame (between NewFrame and Render); only when the UI is on.
    virtual void ui(const FrameInput&) {}
    // The presented image of a frame that asked for `capture` (RGBA8, sRGB-encoded, row 0 at the top), after
    // its GPU work finished (before the next tick, or before stop() for the last frame).
    virtual void window_captured(std::uint32_t /*width*/, std::uint32_t /*height*/, std::vector<std::uint8_t> /*rgba*/) {}
    // The last frame the viewer submitted has finished its GPU work (its fence passed): called before the
    // next tick's frame(), and once after the loop. Latencies "until it is on screen" end here.
    virtual void frame_finished() {}
    // True when the viewer should close after this tick.
    virtual bool done() const { return false; }
    // Called once after the loop, before the context goes away: drop every Vulkan object the app holds.
    virtual void stop() {}
};

struct ViewerOptions {
    std::uint32_t width = 1280, height = 720;  // initial window size
    std::string title = "skelgi";
    bool ui = true;                             // the Dear ImGui layer (the app can hide it per frame)
    bool validation = false;                    // force the validation layer on (else debug/SKELGI_VALIDATION)
    // A scripted run must end even if the window never comes back from being minimised: after this many
    // consecutive minimised ticks the viewer stops with an error (0: wait forever).
    int max_minimised_ticks = 0;
};

// Runs until the window closes or app.done(); an error when there is no usable display or device, when the
// app fails, or when the validation layer counted errors.
Status run_viewer(ViewerApp& app, const ViewerOptions& options);

// Window helpers for scripted runs: ask for a size and pump events until the framebuffer has it (up to
// about a second; false if it never did), minimise and restore (without a window manager these may do
// nothing).
bool resize_window(GLFWwindow* window, int width, int height);
void minimise_window(GLFWwindow* window);
void restore_window(GLFWwindow* window);

}  // namespace skelgi::vk
