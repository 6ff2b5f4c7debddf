// The Vulkan context: instance, validation messenger, physical device, logical device and one queue.
// Chooses a discrete GPU over an integrated one over a CPU driver (lavapipe); SKELGI_DEVICE=<index or name
// substring> overrides. Validation (with synchronization validation) is on in debug builds, when
// SKELGI_VALIDATION=1, or when asked for (every test asks).
#pragma once
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "util/result.h"

namespace skelgi::vk {

struct ContextOptions {
    bool validation = false;  // forced on by debug builds and SKELGI_VALIDATION=1
    // For a window: the instance extensions the window system needs, and a function that makes the surface
    // once the instance exists (the device must be able to present to it).
    std::vector<std::string> instance_extensions;
    std::function<Result<VkSurfaceKHR>(VkInstance)> make_surface;
};

// What the validation layer said. Counted from the messenger callback (which may run on any thread).
struct ValidationCounts {
    std::uint32_t errors = 0;
    std::uint32_t warnings = 0;
};

class Context {
public:
    static Result<std::unique_ptr<Context>> create(const ContextOptions& options = {});
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    VkInstance instance = VK_NULL_HANDLE;
    VkPhysicalDevice physical = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    VkQueue queue = VK_NULL_HANDLE;
    std::uint32_t queue_family = 0;
    VkSurfaceKHR surface = VK_NULL_HANDLE;  // only when options.make_surface was given
    VkPhysicalDeviceProperties properties{};
    VkPhysicalDeviceMemoryProperties memory{};
    VkDriverId driver_id{};
    std::string driver_name;
    bool validation = false;
    bool timestamps = false;          // the queue supports timestamp queries
    double timestamp_period_ns = 1.0;  // nanoseconds per timestamp tick

    ValidationCounts validation_counts() const { return {errors_.load(), warnings_.load()}; }
    // The most recent validation messages (errors and warnings), for test failure output.
    std::vector<std::string> validation_messages() const;

    // Where the SPIR-V files live: <directory of the running executable>/shaders.
    static std::filesystem::path shader_folder();
    // Loads <shader_folder>/<name>.spv, e.g. "gbuffer.vert".
    Result<VkShaderModule> load_shader(const std::string& name) const;

    // Records commands with fn into a one-time command buffer, submits it and waits for it to finish.
    void submit_and_wait(const std::function<void(VkCommandBuffer)>& fn) const;

    std::uint32_t memory_type(std::uint32_t type_bits, VkMemoryPropertyFlags wanted) const;

private:
    Context() = default;
    static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                     VkDebugUtilsMessageTypeFlagsEXT types,
                                                     const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                     void* user);
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    VkCommandPool one_time_pool_ = VK_NULL_HANDLE;
    std::atomic<std::uint32_t> errors_{0};
    std::atomic<std::uint32_t> warnings_{0};
    mutable std::mutex messages_mutex_;
    std::vector<std::string> messages_;
};

}  // namespace skelgi::vk
