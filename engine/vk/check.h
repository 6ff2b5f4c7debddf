// Checks on Vulkan results. A failed call the program cannot recover from (a bug, device loss, running out
// of memory) aborts with file:line, the call and the result's name; expected non-success codes are handled by
// the caller with vk_result_name() for the message.
#pragma once
#include <vulkan/vulkan.h>

namespace skelgi::vk {

const char* vk_result_name(VkResult result);

// Prints "<file>:<line>: <call> failed: <VK_ERROR_...> (<what it means>)" to stderr and aborts.
[[noreturn]] void vk_fail(VkResult result, const char* call, const char* file, int line);

inline void vk_check(VkResult result, const char* call, const char* file, int line) {
    if (result != VK_SUCCESS) vk_fail(result, call, file, line);
}

}  // namespace skelgi::vk

#define VK_CHECK(call) ::skelgi::vk::vk_check((call), #call, __FILE__, __LINE__)
// For calls where some non-success codes are expected (VK_SUBOPTIMAL_KHR, VK_TIMEOUT): returns the result
// unless it is an error.
#define VK_CHECK_ALLOW(call, allowed)                                                     \
    [&]() {                                                                               \
        const VkResult skelgi_vk_r = (call);                                              \
        if (skelgi_vk_r != VK_SUCCESS && skelgi_vk_r != (allowed))                        \
            ::skelgi::vk::vk_fail(skelgi_vk_r, #call, __FILE__, __LINE__);                \
        return skelgi_vk_r;                                                               \
    }()
