#include "engine/vk/viewer_swapchain.h"

#include <algorithm>

#include "engine/vk/check.h"

namespace skelgi::vk {

void destroy_swapchain(const Context& ctx, Swapchain& sc) {
    for (VkSemaphore s : sc.ready_to_present) vkDestroySemaphore(ctx.device, s, nullptr);
    for (VkImageView v : sc.views) vkDestroyImageView(ctx.device, v, nullptr);
    sc.ready_to_present.clear();
    sc.views.clear();
    sc.images.clear();
    if (sc.handle) vkDestroySwapchainKHR(ctx.device, sc.handle, nullptr);
    sc.handle = VK_NULL_HANDLE;
}

Result<Swapchain> create_swapchain(const Context& ctx, VkExtent2D wanted, VkSwapchainKHR old) {
    VkSurfaceCapabilitiesKHR caps;
    VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(ctx.physical, ctx.surface, &caps));
    std::uint32_t count = 0;
    VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physical, ctx.surface, &count, nullptr));
    std::vector<VkSurfaceFormatKHR> formats(count);
    VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physical, ctx.surface, &count, formats.data()));
    // The renderer's 8-bit output already holds sRGB-encoded values: present them through a UNORM format
    // so that the blit copies them unchanged (the UI's colours are sRGB-encoded too).
    const VkSurfaceFormatKHR* chosen = nullptr;
    for (const VkSurfaceFormatKHR& f : formats)
        if ((f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) &&
            f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR && !chosen)
            chosen = &f;
    if (!chosen) return make_error("window: the surface offers no 8-bit UNORM format");
    const VkImageUsageFlags usage = VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
    if ((caps.supportedUsageFlags & usage) != usage)
        return make_error("window: swapchain images cannot be blitted to and drawn on");
    Swapchain sc;
    // Reading the presented image back (window captures) is optional.
    sc.can_capture = caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    sc.format = chosen->format;
    sc.extent = caps.currentExtent.width != 0xFFFFFFFFu
                    ? caps.currentExtent
                    : VkExtent2D{std::clamp(wanted.width, caps.minImageExtent.width, caps.maxImageExtent.width),
                                 std::clamp(wanted.height, caps.minImageExtent.height, caps.maxImageExtent.height)};
    if (sc.extent.width == 0 || sc.extent.height == 0) return make_error("window: the surface has a zero size");
    VkSwapchainCreateInfoKHR si{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    si.surface = ctx.surface;
    sc.min_image_count = caps.maxImageCount ? std::min(caps.minImageCount + 1, caps.maxImageCount) : caps.minImageCount + 1;
    sc.min_image_count = std::max(sc.min_image_count, 2u);
    if (caps.maxImageCount) sc.min_image_count = std::min(sc.min_image_count, caps.maxImageCount);
    si.minImageCount = sc.min_image_count;
    si.imageFormat = chosen->format;
    si.imageColorSpace = chosen->colorSpace;
    si.imageExtent = sc.extent;
    si.imageArrayLayers = 1;
    si.imageUsage = sc.can_capture ? usage | VkImageUsageFlags(VK_IMAGE_USAGE_TRANSFER_SRC_BIT) : usage;
    si.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    si.preTransform = caps.currentTransform;
    si.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    si.presentMode = VK_PRESENT_MODE_FIFO_KHR;  // always supported; paces frames to the display
    si.clipped = VK_TRUE;
    si.oldSwapchain = old;
    VK_CHECK(vkCreateSwapchainKHR(ctx.device, &si, nullptr, &sc.handle));
    VK_CHECK(vkGetSwapchainImagesKHR(ctx.device, sc.handle, &count, nullptr));
    sc.images.resize(count);
    VK_CHECK(vkGetSwapchainImagesKHR(ctx.device, sc.handle, &count, sc.images.data()));
    for (std::uint32_t i = 0; i < count; ++i) {
        VkSemaphoreCreateInfo sem{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        VkSemaphore s = VK_NULL_HANDLE;
        VK_CHECK(vkCreateSemaphore(ctx.device, &sem, nullptr, &s));
        sc.ready_to_present.push_back(s);
        VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        vi.image = sc.images[i];
        vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
        vi.format = sc.format;
        vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        VkImageView v = VK_NULL_HANDLE;
        VK_CHECK(vkCreateImageView(ctx.device, &vi, nullptr, &v));
        sc.views.push_back(v);
    }
    return sc;
}

}  // namespace skelgi::vk
