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

}  // namespace
}  // namespace skelgi::vk::test
