// The viewer's Dear ImGui layer: Debian's libimgui (1.86) with its GLFW input backend and its Vulkan draw
// backend, drawn over the presented image in one render pass (load the blitted frame, draw, leave the image
// ready to present). Internal to engine/vk/viewer.cpp.
#pragma once
#include <memory>
#include <vector>

#include <vulkan/vulkan.h>

#include "engine/vk/context.h"
#include "engine/vk/viewer_swapchain.h"
#include "util/result.h"

struct GLFWwindow;

namespace skelgi::vk {

class UiLayer {
public:
    // Installs ImGui's GLFW callbacks (chaining the ones already set) and uploads the font texture.
    static Result<std::unique_ptr<UiLayer>> create(const Context& ctx, GLFWwindow* window, const Swapchain& sc);
    ~UiLayer();
    UiLayer(const UiLayer&) = delete;
    UiLayer& operator=(const UiLayer&) = delete;

    void swapchain_changed(const Swapchain& sc);  // GPU idle: remakes the framebuffers
    void new_frame();                             // then ImGui calls, then record()
    // Ends the ImGui frame and draws it into swapchain image `index`, which must be in TRANSFER_DST_OPTIMAL
    // after transfer writes; leaves it in PRESENT_SRC_KHR.
    void record(VkCommandBuffer cmd, const Swapchain& sc, std::uint32_t index);
    bool wants_keyboard() const;
    bool wants_mouse() const;

private:
    UiLayer() = default;
    void destroy_framebuffers();
    const Context* ctx_ = nullptr;
    VkRenderPass render_pass_ = VK_NULL_HANDLE;
    VkDescriptorPool pool_ = VK_NULL_HANDLE;
    std::vector<VkFramebuffer> framebuffers_;
    VkFormat format_ = VK_FORMAT_UNDEFINED;
    bool glfw_ = false, vulkan_ = false;
};

}  // namespace skelgi::vk
