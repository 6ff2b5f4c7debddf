#include "engine/vk/ui_layer.h"

#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>

#include "engine/vk/check.h"

namespace skelgi::vk {

namespace {
void check_imgui_vk(VkResult r) {
    if (r != VK_SUCCESS) vk_fail(r, "Dear ImGui Vulkan backend call", __FILE__, __LINE__);
}
}  // namespace

Result<std::unique_ptr<UiLayer>> UiLayer::create(const Context& ctx, GLFWwindow* window, const Swapchain& sc) {
    std::unique_ptr<UiLayer> ui(new UiLayer());
    ui->ctx_ = &ctx;
    ui->format_ = sc.format;
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;  // never write imgui.ini into the working directory
    io.LogFilename = nullptr;
    ImGui::StyleColorsDark();
    if (!ImGui_ImplGlfw_InitForVulkan(window, true)) return make_error("window: Dear ImGui's GLFW backend failed to start");
    ui->glfw_ = true;

    // Load the frame the renderer blitted, draw over it, hand it to the presentation engine.
    VkAttachmentDescription att{};
    att.format = sc.format;
    att.samples = VK_SAMPLE_COUNT_1_BIT;
    att.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
    att.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    att.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    att.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    att.initialLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    att.finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkSubpassDescription sub{};
    sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
    sub.colorAttachmentCount = 1;
    sub.pColorAttachments = &ref;
    VkSubpassDependency deps[2]{};
    deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;  // the blit or copy that wrote the frame
    deps[0].dstSubpass = 0;
    deps[0].srcStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
    deps[0].srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    deps[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    deps[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    deps[1].srcSubpass = 0;  // presentation waits on the semaphore signalled after this
    deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
    deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
    deps[1].dstStageMask = VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT;
    deps[1].dstAccessMask = 0;
    VkRenderPassCreateInfo rpi{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
    rpi.attachmentCount = 1;
    rpi.pAttachments = &att;
    rpi.subpassCount = 1;
    rpi.pSubpasses = &sub;
    rpi.dependencyCount = 2;
    rpi.pDependencies = deps;
    VK_CHECK(vkCreateRenderPass(ctx.device, &rpi, nullptr, &ui->render_pass_));

    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1};  // the font texture
    VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    dpi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
    dpi.maxSets = 1;
    dpi.poolSizeCount = 1;
    dpi.pPoolSizes = &size;
    VK_CHECK(vkCreateDescriptorPool(ctx.device, &dpi, nullptr, &ui->pool_));

    ImGui_ImplVulkan_InitInfo info{};
    info.Instance = ctx.instance;
    info.PhysicalDevice = ctx.physical;
    info.Device = ctx.device;
    info.QueueFamily = ctx.queue_family;
    info.Queue = ctx.queue;
    info.DescriptorPool = ui->pool_;
    info.MinImageCount = sc.min_image_count;
    info.ImageCount = std::uint32_t(sc.images.size());
    info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    info.CheckVkResultFn = check_imgui_vk;
    if (!ImGui_ImplVulkan_Init(&info, ui->render_pass_)) return make_error("window: Dear ImGui's Vulkan backend failed to start");
    ui->vulkan_ = true;

    // Font texture: recorded by the backend into a one-time command buffer, waited for here.
    bool fonts = false;
    ctx.submit_and_wait([&](VkCommandBuffer cmd) { fonts = ImGui_ImplVulkan_CreateFontsTexture(cmd); });
    ImGui_ImplVulkan_DestroyFontUploadObjects();
    if (!fonts) return make_error("window: Dear ImGui could not build its font texture");
    ui->swapchain_changed(sc);
    return ui;
}

UiLayer::~UiLayer() {
    if (ctx_) vkDeviceWaitIdle(ctx_->device);
    destroy_framebuffers();
    if (vulkan_) ImGui_ImplVulkan_Shutdown();
    if (glfw_) ImGui_ImplGlfw_Shutdown();
    if (ImGui::GetCurrentContext()) ImGui::DestroyContext();
    if (ctx_ && pool_) vkDestroyDescriptorPool(ctx_->device, pool_, nullptr);
    if (ctx_ && render_pass_) vkDestroyRenderPass(ctx_->device, render_pass_, nullptr);
}

void UiLayer::destroy_framebuffers() {
    for (VkFramebuffer f : framebuffers_) vkDestroyFramebuffer(ctx_->device, f, nullptr);
    framebuffers_.clear();
}

void UiLayer::swapchain_changed(const Swapchain& sc) {
    destroy_framebuffers();
    if (sc.format != format_) vk_fail(VK_ERROR_FORMAT_NOT_SUPPORTED, "swapchain format changed under the UI", __FILE__, __LINE__);
    ImGui_ImplVulkan_SetMinImageCount(sc.min_image_count);
    for (VkImageView view : sc.views) {
        VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
        fi.renderPass = render_pass_;
        fi.attachmentCount = 1;
        fi.pAttachments = &view;
        fi.width = sc.extent.width;
        fi.height = sc.extent.height;
        fi.layers = 1;
        VkFramebuffer f = VK_NULL_HANDLE;
        VK_CHECK(vkCreateFramebuffer(ctx_->device, &fi, nullptr, &f));
        framebuffers_.push_back(f);
    }
}

void UiLayer::new_frame() {
    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
}

void UiLayer::record(VkCommandBuffer cmd, const Swapchain& sc, std::uint32_t index) {
    ImGui::Render();
    VkRenderPassBeginInfo rb{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rb.renderPass = render_pass_;
    rb.framebuffer = framebuffers_[index];
    rb.renderArea.extent = sc.extent;
    vkCmdBeginRenderPass(cmd, &rb, VK_SUBPASS_CONTENTS_INLINE);
    ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
    vkCmdEndRenderPass(cmd);
}

bool UiLayer::wants_keyboard() const { return ImGui::GetIO().WantCaptureKeyboard; }
bool UiLayer::wants_mouse() const { return ImGui::GetIO().WantCaptureMouse; }

}  // namespace skelgi::vk
