#include "vk/viewer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include "vk/check.h"
#include "vk/context.h"
#include "vk/renderer.h"

namespace skelgi::vk {

namespace {

struct Swapchain {
    VkSwapchainKHR handle = VK_NULL_HANDLE;
    VkFormat format = VK_FORMAT_UNDEFINED;
    VkExtent2D extent{0, 0};
    std::vector<VkImage> images;
    std::vector<VkSemaphore> ready_to_present;  // one per image: a present may still wait on the last one
};

void destroy_swapchain(const Context& ctx, Swapchain& sc) {
    for (VkSemaphore s : sc.ready_to_present) vkDestroySemaphore(ctx.device, s, nullptr);
    sc.ready_to_present.clear();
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
    // so that the blit copies them unchanged.
    const VkSurfaceFormatKHR* chosen = nullptr;
    for (const VkSurfaceFormatKHR& f : formats)
        if ((f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) &&
            f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR)
            chosen = &f;
    if (!chosen) return make_error("window: the surface offers no 8-bit UNORM format");
    if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT))
        return make_error("window: swapchain images cannot be blitted to");
    Swapchain sc;
    sc.format = chosen->format;
    sc.extent = caps.currentExtent.width != 0xFFFFFFFFu
                    ? caps.currentExtent
                    : VkExtent2D{std::clamp(wanted.width, caps.minImageExtent.width, caps.maxImageExtent.width),
                                 std::clamp(wanted.height, caps.minImageExtent.height, caps.maxImageExtent.height)};
    VkSwapchainCreateInfoKHR si{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    si.surface = ctx.surface;
    si.minImageCount = caps.maxImageCount ? std::min(caps.minImageCount + 1, caps.maxImageCount) : caps.minImageCount + 1;
    si.imageFormat = chosen->format;
    si.imageColorSpace = chosen->colorSpace;
    si.imageExtent = sc.extent;
    si.imageArrayLayers = 1;
    si.imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT;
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
    }
    return sc;
}

struct FlyCamera {
    glm::vec3 position{0.0f};
    float yaw = 0.0f, pitch = 0.0f;  // radians; yaw 0 looks down -z
    float fov_y_deg = 60.0f;
    float speed = 1.0f;  // scene units per second

    glm::vec3 forward() const {
        return {std::cos(pitch) * std::sin(yaw), std::sin(pitch), -std::cos(pitch) * std::cos(yaw)};
    }
    Camera camera() const {
        Camera c;
        c.name = "fly";
        c.eye = position;
        c.target = position + forward();
        c.fov_y_deg = fov_y_deg;
        return c;
    }
};

FlyCamera fly_from(const Camera& c, const Aabb& bounds) {
    FlyCamera f;
    f.position = c.eye;
    const glm::vec3 d = glm::normalize(c.target - c.eye);
    f.pitch = std::asin(std::clamp(d.y, -1.0f, 1.0f));
    f.yaw = std::atan2(d.x, -d.z);
    f.fov_y_deg = c.fov_y_deg;
    f.speed = bounds.empty() ? 1.0f : float(glm::length(bounds.max - bounds.min)) * 0.25f;
    return f;
}

struct Input {
    bool resized = false;
    double last_x = 0.0, last_y = 0.0;
    bool dragging = false;
};

}  // namespace

Status run_viewer(const Scene& scene, const ViewerOptions& options) {
    if (!glfwInit()) return make_error("window: cannot initialise GLFW (no display? use --headless)");
    struct GlfwTerminate {
        ~GlfwTerminate() { glfwTerminate(); }
    } terminate_glfw;
    if (!glfwVulkanSupported()) return make_error("window: GLFW finds no Vulkan loader");
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    GLFWwindow* window = glfwCreateWindow(int(options.width), int(options.height), ("skelgi: " + scene.source).c_str(),
                                          nullptr, nullptr);
    if (!window) return make_error("window: cannot open a window on this display");
    struct WindowDestroy {
        GLFWwindow* w;
        ~WindowDestroy() { glfwDestroyWindow(w); }
    } destroy_window{window};

    std::uint32_t ext_count = 0;
    const char** exts = glfwGetRequiredInstanceExtensions(&ext_count);
    ContextOptions co;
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
    Result<std::unique_ptr<Renderer>> renderer_result = Renderer::create(ctx, scene);
    if (!renderer_result) return make_error(scene.source + ": " + renderer_result.error().message);
    Renderer& renderer = **renderer_result;
    if (options.setup_renderer)
        if (Status s = options.setup_renderer(renderer); !s) return s.error();

    Input input;
    glfwSetWindowUserPointer(window, &input);
    glfwSetFramebufferSizeCallback(window, [](GLFWwindow* w, int, int) {
        static_cast<Input*>(glfwGetWindowUserPointer(w))->resized = true;
    });
    glfwSetKeyCallback(window, [](GLFWwindow* w, int key, int, int action, int) {
        if (key == GLFW_KEY_ESCAPE && action == GLFW_PRESS) glfwSetWindowShouldClose(w, GLFW_TRUE);
    });

    Camera start;
    if (!scene.cameras.empty()) start = scene.cameras.front();
    FlyCamera fly = fly_from(start, scene.bounds());
    View view = View::Final;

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

    int fb_w = 0, fb_h = 0;
    glfwGetFramebufferSize(window, &fb_w, &fb_h);
    Result<Swapchain> sc_result = create_swapchain(ctx, {std::uint32_t(fb_w), std::uint32_t(fb_h)}, VK_NULL_HANDLE);
    Status status = Ok{};
    Swapchain swapchain;
    if (sc_result) swapchain = std::move(sc_result).value();
    else status = sc_result.error();

    using Clock = std::chrono::steady_clock;
    Clock::time_point last = Clock::now(), title_time = last;
    int frames = 0, title_frames = 0, minimised_waits = 0;
    bool frame_pending = false;
    // A scripted run (max_frames) must end even if its window stays minimised.
    const int max_minimised_waits = options.max_frames > 0 ? 50 : -1;
    while (status && !glfwWindowShouldClose(window) && (options.max_frames == 0 || frames < options.max_frames) &&
           minimised_waits != max_minimised_waits) {
        if (options.before_frame) options.before_frame(window, frames);
        glfwPollEvents();
        glfwGetFramebufferSize(window, &fb_w, &fb_h);
        if (fb_w == 0 || fb_h == 0) {  // minimised: nothing to draw until it comes back
            glfwWaitEventsTimeout(0.1);
            ++minimised_waits;
            continue;
        }
        VK_CHECK(vkWaitForFences(ctx.device, 1, &frame_done, VK_TRUE, UINT64_MAX));
        if (frame_pending) {
            // The previous frame's GPU times, shown in the title twice a second.
            ++title_frames;
            const double since = std::chrono::duration<double>(Clock::now() - title_time).count();
            if (since > 0.5) {
                std::string passes;
                char number[32];
                for (const PassTiming& p : renderer.read_timings()) {
                    std::snprintf(number, sizeof(number), " %.1f", p.gpu_ms);
                    passes += " " + p.pass + number;
                }
                std::snprintf(number, sizeof(number), "%.1f", double(title_frames) / since);
                const std::string title = "skelgi: " + scene.source + " [" + view_name(view) + "] " + number +
                                          " fps | GPU ms" + passes;
                glfwSetWindowTitle(window, title.c_str());
                title_time = Clock::now();
                title_frames = 0;
            }
            frame_pending = false;
        }
        if (input.resized || swapchain.extent.width != std::uint32_t(fb_w) || swapchain.extent.height != std::uint32_t(fb_h)) {
            input.resized = false;
            VK_CHECK(vkDeviceWaitIdle(ctx.device));
            Result<Swapchain> next = create_swapchain(ctx, {std::uint32_t(fb_w), std::uint32_t(fb_h)}, swapchain.handle);
            destroy_swapchain(ctx, swapchain);
            if (!next) {
                status = next.error();
                break;
            }
            swapchain = std::move(next).value();
        }

        // Fly camera.
        const Clock::time_point now = Clock::now();
        const float dt = std::min(std::chrono::duration<float>(now - last).count(), 0.1f);
        last = now;
        // Keys 1-9 pick kAllViews in order (final, direct, albedo, normal, depth, indirect, irradiance,
        // nodes, skeleton).
        for (int k = 0; k < int(std::size(kAllViews)) && k < 9; ++k)
            if (glfwGetKey(window, GLFW_KEY_1 + k) == GLFW_PRESS) view = kAllViews[k];
        double mx = 0.0, my = 0.0;
        glfwGetCursorPos(window, &mx, &my);
        const bool drag = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS ||
                          glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
        if (drag && input.dragging) {
            fly.yaw += float(mx - input.last_x) * 0.005f;
            fly.pitch = std::clamp(fly.pitch - float(my - input.last_y) * 0.005f, -1.5f, 1.5f);
        }
        input.dragging = drag;
        input.last_x = mx;
        input.last_y = my;
        const glm::vec3 forward = fly.forward();
        const glm::vec3 right = glm::normalize(glm::cross(forward, glm::vec3(0, 1, 0)));
        glm::vec3 move(0.0f);
        if (glfwGetKey(window, GLFW_KEY_W) == GLFW_PRESS) move += forward;
        if (glfwGetKey(window, GLFW_KEY_S) == GLFW_PRESS) move -= forward;
        if (glfwGetKey(window, GLFW_KEY_D) == GLFW_PRESS) move += right;
        if (glfwGetKey(window, GLFW_KEY_A) == GLFW_PRESS) move -= right;
        if (glfwGetKey(window, GLFW_KEY_E) == GLFW_PRESS) move.y += 1.0f;
        if (glfwGetKey(window, GLFW_KEY_Q) == GLFW_PRESS) move.y -= 1.0f;
        const float boost = glfwGetKey(window, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS ? 4.0f : 1.0f;
        if (glm::length(move) > 0.0f) fly.position += glm::normalize(move) * fly.speed * boost * dt;

        std::uint32_t image = 0;
        const VkResult acquire = vkAcquireNextImageKHR(ctx.device, swapchain.handle, UINT64_MAX, acquired, VK_NULL_HANDLE, &image);
        if (acquire == VK_ERROR_OUT_OF_DATE_KHR) {
            input.resized = true;
            continue;
        }
        if (acquire != VK_SUCCESS && acquire != VK_SUBOPTIMAL_KHR) vk_fail(acquire, "vkAcquireNextImageKHR", __FILE__, __LINE__);

        const RenderSettings settings{swapchain.extent.width, swapchain.extent.height, view, 0.0f};
        if (Status s = renderer.prepare(settings); !s) {
            status = s;
            break;
        }
        VK_CHECK(vkResetCommandBuffer(cmd, 0));
        VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
        if (Status s = renderer.record(cmd, fly.camera(), settings); !s) {
            VK_CHECK(vkEndCommandBuffer(cmd));
            status = s;
            break;
        }
        VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
        b.srcStageMask = VK_PIPELINE_STAGE_2_BLIT_BIT;  // chained to the acquire semaphore's wait stage
        b.srcAccessMask = VK_ACCESS_2_NONE;
        b.dstStageMask = VK_PIPELINE_STAGE_2_BLIT_BIT;
        b.dstAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
        b.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
        b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
        b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        b.image = swapchain.images[image];
        b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        pipeline_barrier(cmd, std::span(&b, 1));
        VkImageBlit blit{};
        blit.srcSubresource = blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        blit.srcOffsets[1] = blit.dstOffsets[1] = {std::int32_t(swapchain.extent.width), std::int32_t(swapchain.extent.height), 1};
        vkCmdBlitImage(cmd, renderer.output().image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, swapchain.images[image],
                       VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_NEAREST);
        b.srcStageMask = VK_PIPELINE_STAGE_2_BLIT_BIT;
        b.srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
        b.dstStageMask = VK_PIPELINE_STAGE_2_NONE;  // presentation waits on the semaphore, not on a stage
        b.dstAccessMask = VK_ACCESS_2_NONE;
        b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
        b.newLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
        pipeline_barrier(cmd, std::span(&b, 1));
        VK_CHECK(vkEndCommandBuffer(cmd));

        VkSemaphoreSubmitInfo wait{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
        wait.semaphore = acquired;
        wait.stageMask = VK_PIPELINE_STAGE_2_BLIT_BIT;
        VkSemaphoreSubmitInfo signal{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
        signal.semaphore = swapchain.ready_to_present[image];
        signal.stageMask = VK_PIPELINE_STAGE_2_BLIT_BIT;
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
        frame_pending = true;

        VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
        pi.waitSemaphoreCount = 1;
        pi.pWaitSemaphores = &swapchain.ready_to_present[image];
        pi.swapchainCount = 1;
        pi.pSwapchains = &swapchain.handle;
        pi.pImageIndices = &image;
        const VkResult present = vkQueuePresentKHR(ctx.queue, &pi);
        if (present == VK_ERROR_OUT_OF_DATE_KHR || present == VK_SUBOPTIMAL_KHR) input.resized = true;
        else if (present != VK_SUCCESS) vk_fail(present, "vkQueuePresentKHR", __FILE__, __LINE__);
        ++frames;
    }

    // Nothing is destroyed while the GPU or the presentation engine may still use it.
    VK_CHECK(vkDeviceWaitIdle(ctx.device));
    destroy_swapchain(ctx, swapchain);
    vkDestroySemaphore(ctx.device, acquired, nullptr);
    vkDestroyFence(ctx.device, frame_done, nullptr);
    vkDestroyCommandPool(ctx.device, pool, nullptr);
    if (status && ctx.validation_counts().errors > 0)
        status = make_error(std::to_string(ctx.validation_counts().errors) + " Vulkan validation errors (see above)");
    return status;
}

}  // namespace skelgi::vk
