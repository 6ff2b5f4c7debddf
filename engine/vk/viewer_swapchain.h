// The viewer's swapchain (FIFO, an 8-bit UNORM format, images blitted to and drawn on by the UI layer).
// Internal to engine/vk/viewer*.cpp and ui_*.cpp.
#pragma once
#include <vector>

#include <vulkan/vulkan.h>

#include "engine/vk/context.h"
#include "util/result.h"

namespace skelgi::vk {

struct Swapchain {
    VkSwapchainKHR handle = VK_NULL_HANDLE;
    VkFormat format = VK_FORMAT_UNDEFINED;
    VkExtent2D extent{0, 0};
    std::uint32_t min_image_count = 2;
    bool can_capture = false;  // images can be copied from (TRANSFER_SRC)
    std::vector<VkImage> images;
    std::vector<VkImageView> views;             // for the UI layer's render pass
    std::vector<VkSemaphore> ready_to_present;  // one per image: a present may still wait on the last one
};

// `old` (may be null) is retired by the new one; destroy it afterwards.
Result<Swapchain> create_swapchain(const Context& ctx, VkExtent2D wanted, VkSwapchainKHR old);
void destroy_swapchain(const Context& ctx, Swapchain& sc);

}  // namespace skelgi::vk
