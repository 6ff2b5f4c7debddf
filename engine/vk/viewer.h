// The interactive viewer: a GLFW window presenting the deferred renderer's frames through a swapchain.
// Fly camera: W/A/S/D move, Q/E down/up, Shift faster, hold a mouse button and drag to look; keys 1-5 pick
// the view (final, direct, albedo, normal, depth); Esc quits. Resizing and minimising are handled.
#pragma once
#include <cstdint>
#include <functional>

#include "scene/scene.h"
#include "skeleton/result.h"

struct GLFWwindow;

namespace skelgi::vk {

class Renderer;  // vk/renderer.h

struct ViewerOptions {
    std::uint32_t width = 1280, height = 720;  // initial window size
    int max_frames = 0;                        // quit after this many presented frames (0: until closed)
    // Called before each frame with the number of frames presented so far: scripted runs (tests, replays)
    // drive the window through it (resize, minimise, key state).
    std::function<void(GLFWwindow*, int frame)> before_frame;
    // Called once with the viewer's renderer before the first frame (e.g. to give it a skeleton).
    std::function<Status(Renderer&)> setup_renderer;
};

// Returns when the window is closed; an error when there is no usable display or device.
Status run_viewer(const Scene& scene, const ViewerOptions& options);

}  // namespace skelgi::vk
