#include "engine/vk/viewer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include "engine/vk/check.h"
#include "engine/vk/context.h"
#include "engine/vk/resources.h"
#include "engine/vk/ui_layer.h"
#include "engine/vk/viewer_swapchain.h"

namespace skelgi::vk {

FlyCamera FlyCamera::from(const Camera& c, const Aabb& bounds) {
    FlyCamera f;
    f.position = c.eye;
    const glm::vec3 to = c.target - c.eye;
    const glm::vec3 d = glm::length(to) > 0.0f ? glm::normalize(to) : glm::vec3(0, 0, -1);
    f.pitch = std::asin(std::clamp(d.y, -1.0f, 1.0f));
    f.yaw = std::atan2(d.x, -d.z);
    f.fov_y_deg = c.fov_y_deg;
    f.speed = bounds.empty() ? 1.0f : float(glm::length(bounds.max - bounds.min)) * 0.25f;
    return f;
}

glm::vec3 FlyCamera::forward() const {
    return {std::cos(pitch) * std::sin(yaw), std::sin(pitch), -std::cos(pitch) * std::cos(yaw)};
}

glm::vec3 FlyCamera::right() const { return {std::cos(yaw), 0.0f, std::sin(yaw)}; }

Camera FlyCamera::camera() const {
    Camera c;
    c.name = "fly";
    c.eye = position;
    c.target = position + forward();
    c.fov_y_deg = fov_y_deg;
    return c;
}

std::optional<glm::vec2> project_to_window(const CameraMatrices& m, glm::vec3 p, std::uint32_t width, std::uint32_t height) {
    const glm::vec4 clip = m.view_proj * glm::vec4(p, 1.0f);
    if (clip.w <= 0.0f) return std::nullopt;
    return glm::vec2((clip.x / clip.w * 0.5f + 0.5f) * float(width), (clip.y / clip.w * 0.5f + 0.5f) * float(height));
}

bool resize_window(GLFWwindow* window, int width, int height) {
    glfwSetWindowSize(window, width, height);
    for (int i = 0; i < 40; ++i) {  // let the X server apply it
        int w = 0, h = 0;
        glfwGetFramebufferSize(window, &w, &h);
        if (w == width && h == height) return true;
        glfwWaitEventsTimeout(0.025);
    }
    return false;
}
void minimise_window(GLFWwindow* window) { glfwIconifyWindow(window); }
void restore_window(GLFWwindow* window) { glfwRestoreWindow(window); }

namespace {

struct Callbacks {
    ViewerApp* app = nullptr;
    UiLayer* ui = nullptr;
    bool resized = false;
};

Callbacks& callbacks(GLFWwindow* w) { return *static_cast<Callbacks*>(glfwGetWindowUserPointer(w)); }

// The frame the app drew on the CPU (the reference view), copied into the swapchain image through a
// host-visible buffer, bytes swizzled to the swapchain's order.
void stage_image(const Context& ctx, Buffer& staging, const std::vector<std::uint8_t>& rgba, VkFormat format) {
    if (staging.size < rgba.size()) staging = create_buffer(ctx, rgba.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
    auto* dst = static_cast<std::uint8_t*>(staging.mapped);
    if (format == VK_FORMAT_B8G8R8A8_UNORM) {
        for (std::size_t i = 0; i + 3 < rgba.size(); i += 4) {
            dst[i] = rgba[i + 2];
            dst[i + 1] = rgba[i + 1];
            dst[i + 2] = rgba[i];
            dst[i + 3] = rgba[i + 3];
        }
    } else {
        std::memcpy(dst, rgba.data(), rgba.size());
    }
}

// A frame's presented image copied into a host-visible buffer, handed to the app after its fence.
struct Capture {
    Buffer buffer;
    bool pending = false;
    std::uint32_t width = 0, height = 0;
    VkFormat format = VK_FORMAT_UNDEFINED;
};

void record_capture(const Context& ctx, VkCommandBuffer cmd, Capture& cap, VkImage image, VkExtent2D extent, VkFormat format) {
    const VkDeviceSize bytes = VkDeviceSize(extent.width) * extent.height * 4;
    if (cap.buffer.size < bytes) cap.buffer = create_buffer(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
    VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    // After the UI pass (colour attachment writes) or the blit/copy (transfer writes), whichever came last.
    b.srcStageMask = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT;
    b.srcAccessMask = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT;
    b.dstStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
    b.dstAccessMask = VK_ACCESS_2_TRANSFER_READ_BIT;
    b.oldLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    pipeline_barrier(cmd, std::span(&b, 1));
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {extent.width, extent.height, 1};
    vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, cap.buffer.buffer, 1, &copy);
    b.srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
    b.srcAccessMask = VK_ACCESS_2_TRANSFER_READ_BIT;
    b.dstStageMask = VK_PIPELINE_STAGE_2_NONE;  // presentation waits on the semaphore
    b.dstAccessMask = VK_ACCESS_2_NONE;
    b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    b.newLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    const VkBufferMemoryBarrier2 hb = copy_to_host_barrier(cap.buffer.buffer, bytes);
    pipeline_barrier(cmd, std::span(&b, 1), std::span(&hb, 1));
    cap.pending = true;
    cap.width = extent.width;
    cap.height = extent.height;
    cap.format = format;
}

// Call only after the capturing frame's fence.
void deliver_capture(Capture& cap, ViewerApp& app) {
    if (!cap.pending) return;
    cap.pending = false;
    std::vector<std::uint8_t> rgba(std::size_t(cap.width) * cap.height * 4);
    const auto* src = static_cast<const std::uint8_t*>(cap.buffer.mapped);
    const bool bgra = cap.format == VK_FORMAT_B8G8R8A8_UNORM;
    for (std::size_t i = 0; i < rgba.size(); i += 4) {
        rgba[i] = src[i + (bgra ? 2 : 0)];
        rgba[i + 1] = src[i + 1];
        rgba[i + 2] = src[i + (bgra ? 0 : 2)];
        rgba[i + 3] = 255;
    }
    app.window_captured(cap.width, cap.height, std::move(rgba));
}

}  // namespace

Status run_viewer(ViewerApp& app, const ViewerOptions& options) {
    if (!glfwInit()) return make_error("window: cannot initialise GLFW (no display? use --headless)");
    struct GlfwTerminate {
        ~GlfwTerminate() { glfwTerminate(); }
    } terminate_glfw;
    if (!glfwVulkanSupported()) return make_error("window: GLFW finds no Vulkan loader");
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    GLFWwindow* window = glfwCreateWindow(int(options.width), int(options.height), options.title.c_str(), nullptr, nullptr);
    if (!window) return make_error("window: cannot open a window on this display");
    struct WindowDestroy {
        GLFWwindow* w;
        ~WindowDestroy() { glfwDestroyWindow(w); }
    } destroy_window{window};

    std::uint32_t ext_count = 0;
    const char** exts = glfwGetRequiredInstanceExtensions(&ext_count);
    ContextOptions co;
    co.validation = options.validation;
    for (std::uint32_t i = 0; i < ext_count; ++i) co.instance_extensions.emplace_back(exts[i]);
    co.make_surface = [window](VkInstance instance) -> Result<VkSurfaceKHR> {
        VkSurfaceKHR surface = VK_NULL_HANDLE;
        if (VkResult r = glfwCreateWindowSurface(instance, window, nullptr, &surface); r != VK_SUCCESS)
            return make_error(std::string("window: cannot create a Vulkan surface: ") + vk_result_name(r));
        return surface;
    };
    Result<std::unique_ptr<Context>> ctx_result = Context::create(co);
    if (!ctx_result) return ctx_result.error();
    Context& ctx = **ctx_result;

    // Our callbacks first: the UI layer chains them when it installs its own.
    Callbacks cb{&app, nullptr, false};
    glfwSetWindowUserPointer(window, &cb);
    glfwSetFramebufferSizeCallback(window, [](GLFWwindow* w, int, int) { callbacks(w).resized = true; });
    glfwSetKeyCallback(window, [](GLFWwindow* w, int key, int, int action, int mods) {
        Callbacks& c = callbacks(w);
        if (c.ui && c.ui->wants_keyboard()) return;
        c.app->key_event(key, action, mods);
    });

    VkCommandPool pool = VK_NULL_HANDLE;
    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pci.queueFamilyIndex = ctx.queue_family;
    VK_CHECK(vkCreateCommandPool(ctx.device, &pci, nullptr, &pool));
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = pool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VK_CHECK(vkAllocateCommandBuffers(ctx.device, &ai, &cmd));
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    fi.flags = VK_FENCE_CREATE_SIGNALED_BIT;
    VkFence frame_done = VK_NULL_HANDLE;
    VK_CHECK(vkCreateFence(ctx.device, &fi, nullptr, &frame_done));
    VkSemaphoreCreateInfo sem{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VkSemaphore acquired = VK_NULL_HANDLE;
    VK_CHECK(vkCreateSemaphore(ctx.device, &sem, nullptr, &acquired));
    Buffer staging;
    Capture capture;
    Swapchain swapchain;
    std::unique_ptr<UiLayer> ui;

    Status status = app.start(ctx);
    int fb_w = 0, fb_h = 0;
    glfwGetFramebufferSize(window, &fb_w, &fb_h);
    if (status) {
        Result<Swapchain> sc = create_swapchain(ctx, {std::uint32_t(fb_w), std::uint32_t(fb_h)}, VK_NULL_HANDLE);
        if (sc) swapchain = std::move(sc).value();
        else status = sc.error();
    }
    if (status && options.ui) {
        Result<std::unique_ptr<UiLayer>> u = UiLayer::create(ctx, window, swapchain);
        if (u) ui = std::move(u).value();
        else status = u.error();
        cb.ui = ui.get();
    }

    using Clock = std::chrono::steady_clock;
    Clock::time_point last = Clock::now();
    std::uint64_t tick = 0;
    int minimised_ticks = 0;
    bool submitted = false;  // a frame was submitted since the last frame_finished()
    while (status && !glfwWindowShouldClose(window) && !app.done()) {
        glfwPollEvents();
        const Clock::time_point now = Clock::now();
        FrameInput in;
        in.window = window;
        in.tick = tick;
        in.dt = std::min(std::chrono::duration<double>(now - last).count(), 0.1);
        last = now;
        glfwGetFramebufferSize(window, &fb_w, &fb_h);
        FrameSetup setup;
        if (fb_w == 0 || fb_h == 0) {  // minimised: the app's clock runs on, nothing is drawn
            in.minimised = true;
            status = app.frame(in, setup);
            ++tick;
            if (options.max_minimised_ticks > 0 && ++minimised_ticks >= options.max_minimised_ticks)
                status = make_error("window: still minimised after " + std::to_string(minimised_ticks) + " frames");
            glfwWaitEventsTimeout(0.02);
            continue;
        }
        minimised_ticks = 0;
        VK_CHECK(vkWaitForFences(ctx.device, 1, &frame_done, VK_TRUE, UINT64_MAX));
        if (submitted) app.frame_finished();
        submitted = false;
        deliver_capture(capture, app);
        if (cb.resized || swapchain.extent.width != std::uint32_t(fb_w) || swapchain.extent.height != std::uint32_t(fb_h)) {
            cb.resized = false;
            VK_CHECK(vkDeviceWaitIdle(ctx.device));
            Result<Swapchain> next = create_swapchain(ctx, {std::uint32_t(fb_w), std::uint32_t(fb_h)}, swapchain.handle);
            destroy_swapchain(ctx, swapchain);
            if (!next) {
                status = next.error();
                break;
            }
            swapchain = std::move(next).value();
            if (ui) ui->swapchain_changed(swapchain);
        }
        in.width = swapchain.extent.width;
        in.height = swapchain.extent.height;
        glfwGetCursorPos(window, &in.mouse_x, &in.mouse_y);
        const bool ui_mouse = ui && ui->wants_mouse();
        in.mouse_left = !ui_mouse && glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
        in.mouse_right = !ui_mouse && glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
        in.ui_wants_keyboard = ui && ui->wants_keyboard();
        status = app.frame(in, setup);
        if (!status) break;
        if (setup.idle > 0.0) {
            glfwWaitEventsTimeout(setup.idle);
            continue;
        }
        ++tick;
        const bool show_image = setup.image && setup.image->size() == std::size_t(in.width) * in.height * 4;
        if (!show_image && !setup.renderer) {
            status = make_error("viewer: the app gave nothing to draw");
            break;
        }

        std::uint32_t image = 0;
        const VkResult acquire = vkAcquireNextImageKHR(ctx.device, swapchain.handle, UINT64_MAX, acquired, VK_NULL_HANDLE, &image);
        if (acquire == VK_ERROR_OUT_OF_DATE_KHR) {
            cb.resized = true;
            continue;
        }
        if (acquire != VK_SUCCESS && acquire != VK_SUBOPTIMAL_KHR) vk_fail(acquire, "vkAcquireNextImageKHR", __FILE__, __LINE__);

        RenderSettings settings = setup.settings;
        settings.width = in.width;
        settings.height = in.height;
        if (!show_image) {
            if (Status s = setup.renderer->prepare(settings); !s) {
                status = s;
                break;  // the acquired image is never presented: the device wait below covers it
            }
        } else {
            stage_image(ctx, staging, *setup.image, swapchain.format);
        }
        VK_CHECK(vkResetCommandBuffer(cmd, 0));
        VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
        if (!show_image)
            if (Status s = setup.renderer->record(cmd, setup.camera, settings); !s) {
                VK_CHECK(vkEndCommandBuffer(cmd));
                status = s;
                break;
            }
        VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
        b.srcStageMask = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT;  // chained to the acquire semaphore's wait stage
        b.srcAccessMask = VK_ACCESS_2_NONE;
        b.dstStageMask = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT;
        b.dstAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
        b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
        b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
        b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        b.image = swapchain.images[image];
        b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        pipeline_barrier(cmd, std::span(&b, 1));
        if (show_image) {
            VkBufferImageCopy copy{};
            copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
            copy.imageExtent = {in.width, in.height, 1};
            vkCmdCopyBufferToImage(cmd, staging.buffer, swapchain.images[image], VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
        } else {
            VkImageBlit blit{};
            blit.srcSubresource = blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
            blit.srcOffsets[1] = blit.dstOffsets[1] = {std::int32_t(in.width), std::int32_t(in.height), 1};
            vkCmdBlitImage(cmd, setup.renderer->output().image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, swapchain.images[image],
                           VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_NEAREST);
        }
        if (ui && setup.ui) {
            ui->new_frame();
            app.ui(in);
            ui->record(cmd, swapchain, image);  // ends in PRESENT_SRC_KHR
        } else {
            b.srcStageMask = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT;
            b.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
            b.dstStageMask = VK_PIPELINE_STAGE_2_NONE;  // presentation waits on the semaphore, not on a stage
            b.dstAccessMask = VK_ACCESS_2_NONE;
            b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
            b.newLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
            pipeline_barrier(cmd, std::span(&b, 1));
        }
        if (setup.capture) {
            if (swapchain.can_capture) {
                record_capture(ctx, cmd, capture, swapchain.images[image], swapchain.extent, swapchain.format);
            } else {
                VK_CHECK(vkEndCommandBuffer(cmd));
                status = make_error("window: this surface's images cannot be read back (no TRANSFER_SRC usage)");
                break;
            }
        }
        VK_CHECK(vkEndCommandBuffer(cmd));

        VkSemaphoreSubmitInfo wait{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
        wait.semaphore = acquired;
        wait.stageMask = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT;
        VkSemaphoreSubmitInfo signal{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
        signal.semaphore = swapchain.ready_to_present[image];
        signal.stageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
        VkCommandBufferSubmitInfo cbi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
        cbi.commandBuffer = cmd;
        VkSubmitInfo2 si{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
        si.waitSemaphoreInfoCount = 1;
        si.pWaitSemaphoreInfos = &wait;
        si.commandBufferInfoCount = 1;
        si.pCommandBufferInfos = &cbi;
        si.signalSemaphoreInfoCount = 1;
        si.pSignalSemaphoreInfos = &signal;
        VK_CHECK(vkResetFences(ctx.device, 1, &frame_done));
        VK_CHECK(vkQueueSubmit2(ctx.queue, 1, &si, frame_done));
        submitted = true;

        VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
        pi.waitSemaphoreCount = 1;
        pi.pWaitSemaphores = &swapchain.ready_to_present[image];
        pi.swapchainCount = 1;
        pi.pSwapchains = &swapchain.handle;
        pi.pImageIndices = &image;
        const VkResult present = vkQueuePresentKHR(ctx.queue, &pi);
        if (present == VK_ERROR_OUT_OF_DATE_KHR || present == VK_SUBOPTIMAL_KHR) cb.resized = true;
        else if (present != VK_SUCCESS) vk_fail(present, "vkQueuePresentKHR", __FILE__, __LINE__);
    }

    // Nothing is destroyed while the GPU or the presentation engine may still use it.
    VK_CHECK(vkDeviceWaitIdle(ctx.device));
    if (submitted) app.frame_finished();
    if (status) deliver_capture(capture, app);
    cb.ui = nullptr;
    ui.reset();
    app.stop();
    staging.reset();
    capture.buffer.reset();
    destroy_swapchain(ctx, swapchain);
    vkDestroySemaphore(ctx.device, acquired, nullptr);
    vkDestroyFence(ctx.device, frame_done, nullptr);
    vkDestroyCommandPool(ctx.device, pool, nullptr);
    if (status && ctx.validation_counts().errors > 0)
        status = make_error(std::to_string(ctx.validation_counts().errors) + " Vulkan validation errors (see above)");
    return status;
}

}  // namespace skelgi::vk
