#include "engine/vk/check.h"

#include <cstdio>
#include <cstdlib>

namespace skelgi::vk {

const char* vk_result_name(VkResult result) {
    switch (result) {
#define SKELGI_RESULT(name) \
    case name:              \
        return #name;
        SKELGI_RESULT(VK_SUCCESS)
        SKELGI_RESULT(VK_NOT_READY)
        SKELGI_RESULT(VK_TIMEOUT)
        SKELGI_RESULT(VK_EVENT_SET)
        SKELGI_RESULT(VK_EVENT_RESET)
        SKELGI_RESULT(VK_INCOMPLETE)
        SKELGI_RESULT(VK_ERROR_OUT_OF_HOST_MEMORY)
        SKELGI_RESULT(VK_ERROR_OUT_OF_DEVICE_MEMORY)
        SKELGI_RESULT(VK_ERROR_INITIALIZATION_FAILED)
        SKELGI_RESULT(VK_ERROR_DEVICE_LOST)
        SKELGI_RESULT(VK_ERROR_MEMORY_MAP_FAILED)
        SKELGI_RESULT(VK_ERROR_LAYER_NOT_PRESENT)
        SKELGI_RESULT(VK_ERROR_EXTENSION_NOT_PRESENT)
        SKELGI_RESULT(VK_ERROR_FEATURE_NOT_PRESENT)
        SKELGI_RESULT(VK_ERROR_INCOMPATIBLE_DRIVER)
        SKELGI_RESULT(VK_ERROR_TOO_MANY_OBJECTS)
        SKELGI_RESULT(VK_ERROR_FORMAT_NOT_SUPPORTED)
        SKELGI_RESULT(VK_ERROR_FRAGMENTED_POOL)
        SKELGI_RESULT(VK_ERROR_UNKNOWN)
        SKELGI_RESULT(VK_ERROR_OUT_OF_POOL_MEMORY)
        SKELGI_RESULT(VK_ERROR_INVALID_EXTERNAL_HANDLE)
        SKELGI_RESULT(VK_ERROR_FRAGMENTATION)
        SKELGI_RESULT(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
        SKELGI_RESULT(VK_PIPELINE_COMPILE_REQUIRED)
        SKELGI_RESULT(VK_ERROR_SURFACE_LOST_KHR)
        SKELGI_RESULT(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR)
        SKELGI_RESULT(VK_SUBOPTIMAL_KHR)
        SKELGI_RESULT(VK_ERROR_OUT_OF_DATE_KHR)
        SKELGI_RESULT(VK_ERROR_INCOMPATIBLE_DISPLAY_KHR)
        SKELGI_RESULT(VK_ERROR_VALIDATION_FAILED_EXT)
#undef SKELGI_RESULT
        default:
            return "VK_RESULT_UNKNOWN";
    }
}

static const char* meaning(VkResult result) {
    switch (result) {
        case VK_ERROR_DEVICE_LOST:
            return "the GPU was lost (driver reset, hang or crash); nothing rendered after this point is valid";
        case VK_ERROR_OUT_OF_DEVICE_MEMORY:
            return "out of GPU memory: try a smaller image, shadow map or scene";
        case VK_ERROR_OUT_OF_HOST_MEMORY:
            return "out of host memory";
        case VK_ERROR_INITIALIZATION_FAILED:
            return "the Vulkan driver could not initialise";
        case VK_ERROR_INCOMPATIBLE_DRIVER:
            return "no Vulkan 1.3 driver (install mesa-vulkan-drivers for lavapipe)";
        default:
            return "unexpected Vulkan error";
    }
}

void vk_fail(VkResult result, const char* call, const char* file, int line) {
    // Running out of memory and losing the device are conditions of the machine, not bugs: a clear message
    // and exit code 1. Anything else is a programming error and aborts (a core dump to look at).
    const bool environmental = result == VK_ERROR_OUT_OF_HOST_MEMORY || result == VK_ERROR_OUT_OF_DEVICE_MEMORY ||
                               result == VK_ERROR_DEVICE_LOST;
    std::fprintf(stderr, "skelgi: %s: %s:%d: %s failed: %s (%s)\n", environmental ? "error" : "fatal", file, line,
                 call, vk_result_name(result), meaning(result));
    std::fflush(stderr);
    if (environmental) std::_Exit(1);
    std::abort();
}

}  // namespace skelgi::vk
