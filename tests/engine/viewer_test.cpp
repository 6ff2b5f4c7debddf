// The windowed viewer under a private Xvfb: it opens, presents frames through the swapchain and closes
// with validation (synchronization included) clean.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "scene/scene.h"
#include <GLFW/glfw3.h>

#include "vk/viewer.h"

namespace skelgi::vk::test {
namespace {

namespace fs = std::filesystem;

// Starts Xvfb on the first free display number; stops it when destroyed.
class Xvfb {
public:
    Xvfb() {
        const char* candidates[] = {"/usr/bin/Xvfb", "/usr/local/bin/Xvfb"};
        std::string exe;
        for (const char* c : candidates)
            if (fs::exists(c)) exe = c;
        if (exe.empty()) return;
        for (int n = 140; n < 200 && pid_ <= 0; ++n) {
            if (fs::exists("/tmp/.X" + std::to_string(n) + "-lock") || fs::exists("/tmp/.X11-unix/X" + std::to_string(n))) continue;
            const std::string display = ":" + std::to_string(n);
            const pid_t pid = fork();
            if (pid == 0) {
                execl(exe.c_str(), exe.c_str(), display.c_str(), "-screen", "0", "640x480x24", "-nolisten", "tcp",
                      static_cast<char*>(nullptr));
                _exit(127);
            }
            for (int i = 0; i < 100; ++i) {  // up to 5 s for the server socket
                if (fs::exists("/tmp/.X11-unix/X" + std::to_string(n))) {
                    pid_ = pid;
                    display_ = display;
                    break;
                }
                int status = 0;
                if (waitpid(pid, &status, WNOHANG) == pid) break;  // it exited (display taken): try the next
                std::this_thread::sleep_for(std::chrono::milliseconds(50));
            }
            if (pid_ <= 0 && pid > 0) {
                kill(pid, SIGTERM);
                waitpid(pid, nullptr, 0);
            }
        }
    }
    ~Xvfb() {
        if (pid_ > 0) {
            kill(pid_, SIGTERM);
            waitpid(pid_, nullptr, 0);
        }
    }
    const std::string& display() const { return display_; }

private:
    pid_t pid_ = -1;
    std::string display_;
};

TEST(Viewer, PresentsFramesInAWindowUnderXvfb) {
    Xvfb xvfb;
    if (xvfb.display().empty()) GTEST_SKIP() << "Xvfb is not installed or would not start (package xvfb)";
    setenv("DISPLAY", xvfb.display().c_str(), 1);
    unsetenv("WAYLAND_DISPLAY");
    setenv("SKELGI_VALIDATION", "1", 1);  // run_viewer makes its own context; this turns validation on there
    Result<Scene> scene = load_scene("builtin:cornell");
    ASSERT_TRUE(scene) << scene.error().message;
    ViewerOptions options;
    options.width = 200;
    options.height = 150;
    options.max_frames = 12;
    const Status s = run_viewer(*scene, options);
    EXPECT_TRUE(s) << s.error().message;
    unsetenv("SKELGI_VALIDATION");
}

// Resizing recreates the swapchain and the render targets; zero-sized (minimised) frames are skipped.
TEST(Viewer, SurvivesResizeAndMinimise) {
    Xvfb xvfb;
    if (xvfb.display().empty()) GTEST_SKIP() << "Xvfb is not installed or would not start (package xvfb)";
    setenv("DISPLAY", xvfb.display().c_str(), 1);
    unsetenv("WAYLAND_DISPLAY");
    setenv("SKELGI_VALIDATION", "1", 1);
    Result<Scene> scene = load_scene("builtin:two-rooms");
    ASSERT_TRUE(scene) << scene.error().message;
    ViewerOptions options;
    options.width = 160;
    options.height = 120;
    options.max_frames = 16;
    std::vector<std::pair<int, int>> sizes;
    options.before_frame = [&](GLFWwindow* w, int frame) {
        if (frame == 4) glfwSetWindowSize(w, 240, 100);
        if (frame == 8) glfwIconifyWindow(w);  // without a window manager this may do nothing
        if (frame == 9) glfwRestoreWindow(w);
        if (frame == 12) glfwSetWindowSize(w, 96, 200);
        int fw = 0, fh = 0;
        glfwGetFramebufferSize(w, &fw, &fh);
        if (sizes.empty() || sizes.back() != std::make_pair(fw, fh)) sizes.emplace_back(fw, fh);
        if (frame == 4 || frame == 12) {
            // Let the X server apply the new size before the frame.
            for (int i = 0; i < 20; ++i) {
                glfwWaitEventsTimeout(0.05);
                glfwGetFramebufferSize(w, &fw, &fh);
                if (fw != sizes.back().first || fh != sizes.back().second) break;
            }
        }
    };
    const Status s = run_viewer(*scene, options);
    EXPECT_TRUE(s) << s.error().message;
    unsetenv("SKELGI_VALIDATION");
    bool saw_wide = false, saw_tall = false;
    for (const auto& [w, h] : sizes) {
        saw_wide = saw_wide || (w == 240 && h == 100);
        saw_tall = saw_tall || (w == 96 && h == 200);
    }
    EXPECT_TRUE(saw_wide && saw_tall) << "the window did not take the sizes asked for";
}

}  // namespace
}  // namespace skelgi::vk::test
