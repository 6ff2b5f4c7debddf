// GPU buffers and images, each with its own VkDeviceMemory (scenes here are small; no sub-allocator needed).
// Move-only owners: they free their objects on destruction, so the owner must outlive the GPU work that
// uses them (the renderer waits for its frame fence before replacing or dropping any of them).
#pragma once
#include <cstdint>
#include <span>
#include <utility>

#include <vulkan/vulkan.h>

#include "engine/vk/context.h"

namespace skelgi::vk {

struct Buffer {
    VkDevice device = VK_NULL_HANDLE;
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkDeviceSize size = 0;
    void* mapped = nullptr;  // host-visible buffers stay mapped

    Buffer() = default;
    Buffer(Buffer&& o) noexcept { *this = std::move(o); }
    Buffer& operator=(Buffer&& o) noexcept;
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;
    ~Buffer() { reset(); }
    void reset();
};

struct Image {
    VkDevice device = VK_NULL_HANDLE;
    VkImage image = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VkImageView view = VK_NULL_HANDLE;  // the whole image (all layers; a cube array when cube-compatible)
    VkFormat format = VK_FORMAT_UNDEFINED;
    VkExtent2D extent{0, 0};
    std::uint32_t layers = 1;

    Image() = default;
    Image(Image&& o) noexcept { *this = std::move(o); }
    Image& operator=(Image&& o) noexcept;
    Image(const Image&) = delete;
    Image& operator=(const Image&) = delete;
    ~Image() { reset(); }
    void reset();
};

// host_visible: mapped, coherent memory (staging, readback); otherwise device-local.
Buffer create_buffer(const Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible);
// A device-local buffer filled with bytes through a staging copy (waits for the copy to finish).
Buffer create_buffer_with_data(const Context& ctx, std::span<const std::byte> bytes, VkBufferUsageFlags usage);

struct ImageDesc {
    VkFormat format = VK_FORMAT_R8G8B8A8_UNORM;
    VkExtent2D extent{1, 1};
    std::uint32_t layers = 1;
    VkImageUsageFlags usage = 0;
    bool cube = false;  // layers is a multiple of 6; view is a cube array
    bool array = false;  // the view is a 2-D array even with one layer
};
Image create_image(const Context& ctx, const ImageDesc& desc);
// A view of one layer as a 2-D image (a cube face to render into).
VkImageView create_layer_view(const Context& ctx, const Image& image, std::uint32_t layer);

VkImageAspectFlags aspect_of(VkFormat format);

// One synchronization2 image barrier over all mips and layers.
VkImageMemoryBarrier2 image_barrier(const Image& image, VkPipelineStageFlags2 src_stage, VkAccessFlags2 src_access,
                                    VkImageLayout old_layout, VkPipelineStageFlags2 dst_stage,
                                    VkAccessFlags2 dst_access, VkImageLayout new_layout);
void pipeline_barrier(VkCommandBuffer cmd, std::span<const VkImageMemoryBarrier2> images,
                      std::span<const VkBufferMemoryBarrier2> buffers = {});
// The first `size` bytes of a buffer that a copy command wrote, made visible to host reads (after the fence).
VkBufferMemoryBarrier2 copy_to_host_barrier(VkBuffer buffer, VkDeviceSize size);

}  // namespace skelgi::vk
