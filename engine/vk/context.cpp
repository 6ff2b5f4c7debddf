#include "engine/vk/context.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "engine/vk/check.h"

namespace skelgi::vk {

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";
constexpr std::size_t kKeptMessages = 32;

bool env_is(const char* name, const char* value) {
    const char* v = std::getenv(name);
    return v && std::strcmp(v, value) == 0;
}

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

bool has_layer(const char* name) {
    std::uint32_t count = 0;
    vkEnumerateInstanceLayerProperties(&count, nullptr);
    std::vector<VkLayerProperties> layers(count);
    vkEnumerateInstanceLayerProperties(&count, layers.data());
    for (const VkLayerProperties& l : layers)
        if (std::strcmp(l.layerName, name) == 0) return true;
    return false;
}

int device_type_rank(VkPhysicalDeviceType type) {
    switch (type) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 4;
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 3;
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
        case VK_PHYSICAL_DEVICE_TYPE_CPU: return 1;
        default: return 0;
    }
}

struct Candidate {
    VkPhysicalDevice device;
    VkPhysicalDeviceProperties properties;
    std::uint32_t queue_family;
    std::string unusable;  // why it cannot be used, empty when it can
};

Candidate examine(VkPhysicalDevice device, VkSurfaceKHR surface) {
    Candidate c{device, {}, 0, {}};
    vkGetPhysicalDeviceProperties(device, &c.properties);
    if (c.properties.apiVersion < VK_API_VERSION_1_3) {
        c.unusable = "supports only Vulkan " + std::to_string(VK_API_VERSION_MAJOR(c.properties.apiVersion)) + "." +
                     std::to_string(VK_API_VERSION_MINOR(c.properties.apiVersion)) + ", needs 1.3";
        return c;
    }
    VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f13, {}};
    vkGetPhysicalDeviceFeatures2(device, &f2);
    if (!f13.dynamicRendering) c.unusable = "no dynamicRendering";
    else if (!f13.synchronization2) c.unusable = "no synchronization2";
    else if (!f13.maintenance4) c.unusable = "no maintenance4";
    else if (!f2.features.imageCubeArray) c.unusable = "no imageCubeArray";
    if (!c.unusable.empty()) return c;

    std::uint32_t count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(device, &count, nullptr);
    std::vector<VkQueueFamilyProperties> families(count);
    vkGetPhysicalDeviceQueueFamilyProperties(device, &count, families.data());
    for (std::uint32_t i = 0; i < count; ++i) {
        if (!(families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) || !(families[i].queueFlags & VK_QUEUE_COMPUTE_BIT))
            continue;
        if (surface != VK_NULL_HANDLE) {
            VkBool32 present = VK_FALSE;
            vkGetPhysicalDeviceSurfaceSupportKHR(device, i, surface, &present);
            if (!present) continue;
        }
        c.queue_family = i;
        return c;
    }
    c.unusable = surface ? "no graphics queue that can present to the window" : "no graphics+compute queue";
    return c;
}

}  // namespace

Result<std::unique_ptr<Context>> Context::create(const ContextOptions& options) {
    std::unique_ptr<Context> ctx(new Context());
#ifndef NDEBUG
    ctx->validation = true;
#else
    ctx->validation = options.validation || env_is("SKELGI_VALIDATION", "1");
#endif
    if (options.validation || env_is("SKELGI_VALIDATION", "1")) ctx->validation = true;

    std::uint32_t loader_version = 0;
    if (vkEnumerateInstanceVersion(&loader_version) != VK_SUCCESS || loader_version < VK_API_VERSION_1_3)
        return make_error("vulkan: the Vulkan loader is older than 1.3 (install libvulkan1 from Debian 12)");
    if (ctx->validation && !has_layer(kValidationLayer))
        return make_error(std::string("vulkan: validation requested but ") + kValidationLayer +
                          " is not installed (Debian package vulkan-validationlayers)");

    std::vector<const char*> extensions;
    for (const std::string& e : options.instance_extensions) extensions.push_back(e.c_str());
    if (ctx->validation) extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    std::vector<const char*> layers;
    if (ctx->validation) layers.push_back(kValidationLayer);

    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "skelgi";
    app.pEngineName = "skelgi";
    app.apiVersion = VK_API_VERSION_1_3;

    // Synchronization validation is off by default in the layer; hazards are bugs we want to see.
    const VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
    VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    features.enabledValidationFeatureCount = 1;
    features.pEnabledValidationFeatures = enables;

    VkDebugUtilsMessengerCreateInfoEXT messenger_info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messenger_info.messageSeverity =
        VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messenger_info.pfnUserCallback = &Context::on_message;
    messenger_info.pUserData = ctx.get();
    // Chained into instance creation too, so messages from vkCreateInstance/vkDestroyInstance are counted.
    features.pNext = &messenger_info;

    VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ici.pNext = ctx->validation ? &features : nullptr;
    ici.pApplicationInfo = &app;
    ici.enabledExtensionCount = std::uint32_t(extensions.size());
    ici.ppEnabledExtensionNames = extensions.data();
    ici.enabledLayerCount = std::uint32_t(layers.size());
    ici.ppEnabledLayerNames = layers.data();
    if (VkResult r = vkCreateInstance(&ici, nullptr, &ctx->instance); r != VK_SUCCESS)
        return make_error(std::string("vulkan: cannot create an instance: ") + vk_result_name(r));

    if (ctx->validation) {
        auto create_messenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(ctx->instance, "vkCreateDebugUtilsMessengerEXT"));
        if (!create_messenger) return make_error("vulkan: VK_EXT_debug_utils is missing");
        VK_CHECK(create_messenger(ctx->instance, &messenger_info, nullptr, &ctx->messenger_));
    }

    if (options.make_surface) {
        Result<VkSurfaceKHR> surface = options.make_surface(ctx->instance);
        if (!surface) return surface.error();
        ctx->surface = *surface;
    }

    std::uint32_t count = 0;
    vkEnumeratePhysicalDevices(ctx->instance, &count, nullptr);
    std::vector<VkPhysicalDevice> devices(count);
    vkEnumeratePhysicalDevices(ctx->instance, &count, devices.data());
    if (count == 0) return make_error("vulkan: no Vulkan device (install mesa-vulkan-drivers for lavapipe)");

    std::vector<Candidate> candidates;
    for (VkPhysicalDevice d : devices) candidates.push_back(examine(d, ctx->surface));

    const Candidate* chosen = nullptr;
    if (const char* wanted = std::getenv("SKELGI_DEVICE"); wanted && *wanted) {
        const std::string w = wanted;
        const bool is_index = std::all_of(w.begin(), w.end(), [](unsigned char c) { return std::isdigit(c); });
        for (std::size_t i = 0; i < candidates.size(); ++i) {
            const bool match = is_index ? std::to_string(i) == w
                                        : lower(candidates[i].properties.deviceName).find(lower(w)) != std::string::npos;
            if (match) {
                chosen = &candidates[i];
                break;
            }
        }
        if (!chosen) {
            std::string names;
            for (std::size_t i = 0; i < candidates.size(); ++i)
                names += (i ? ", " : "") + std::to_string(i) + ": " + candidates[i].properties.deviceName;
            return make_error("SKELGI_DEVICE=" + w + ": no such device (have " + names + ")");
        }
        if (!chosen->unusable.empty())
            return make_error("SKELGI_DEVICE=" + w + ": " + chosen->properties.deviceName + " " + chosen->unusable);
    } else {
        for (const Candidate& c : candidates)
            if (c.unusable.empty() &&
                (!chosen || device_type_rank(c.properties.deviceType) > device_type_rank(chosen->properties.deviceType)))
                chosen = &c;
        if (!chosen) {
            std::string why;
            for (const Candidate& c : candidates) why += std::string(why.empty() ? "" : "; ") + c.properties.deviceName + ": " + c.unusable;
            return make_error("vulkan: no usable device (" + why + ")");
        }
    }
    ctx->physical = chosen->device;
    ctx->properties = chosen->properties;
    ctx->queue_family = chosen->queue_family;
    vkGetPhysicalDeviceMemoryProperties(ctx->physical, &ctx->memory);

    VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver, {}};
    vkGetPhysicalDeviceProperties2(ctx->physical, &props2);
    ctx->driver_id = driver.driverID;
    ctx->driver_name = driver.driverName;

    std::uint32_t family_count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(ctx->physical, &family_count, nullptr);
    std::vector<VkQueueFamilyProperties> families(family_count);
    vkGetPhysicalDeviceQueueFamilyProperties(ctx->physical, &family_count, families.data());
    ctx->timestamps = families[ctx->queue_family].timestampValidBits > 0;
    ctx->timestamp_period_ns = double(ctx->properties.limits.timestampPeriod);

    // Features: the renderer's needs, plus what the GPU voxelizer uses when the device has it.
    VkPhysicalDeviceFeatures supported{};
    vkGetPhysicalDeviceFeatures(ctx->physical, &supported);
    VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    f13.dynamicRendering = VK_TRUE;
    f13.synchronization2 = VK_TRUE;
    f13.maintenance4 = VK_TRUE;
    VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f13, {}};
    f2.features.imageCubeArray = VK_TRUE;
    f2.features.geometryShader = supported.geometryShader;
    f2.features.fragmentStoresAndAtomics = supported.fragmentStoresAndAtomics;
    f2.features.vertexPipelineStoresAndAtomics = supported.vertexPipelineStoresAndAtomics;
    f2.features.shaderInt64 = supported.shaderInt64;
    f2.features.shaderFloat64 = supported.shaderFloat64;  // the GPU voxelizer's exact double arithmetic

    const float priority = 1.0f;
    VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qci.queueFamilyIndex = ctx->queue_family;
    qci.queueCount = 1;
    qci.pQueuePriorities = &priority;
    std::vector<const char*> device_extensions;
    if (ctx->surface) device_extensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
    VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    dci.pNext = &f2;
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &qci;
    dci.enabledExtensionCount = std::uint32_t(device_extensions.size());
    dci.ppEnabledExtensionNames = device_extensions.data();
    if (VkResult r = vkCreateDevice(ctx->physical, &dci, nullptr, &ctx->device); r != VK_SUCCESS)
        return make_error(std::string("vulkan: cannot create a device on ") + ctx->properties.deviceName + ": " +
                          vk_result_name(r));
    vkGetDeviceQueue(ctx->device, ctx->queue_family, 0, &ctx->queue);

    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    pci.queueFamilyIndex = ctx->queue_family;
    VK_CHECK(vkCreateCommandPool(ctx->device, &pci, nullptr, &ctx->one_time_pool_));
    return ctx;
}

Context::~Context() {
    if (device) {
        // Nothing may be destroyed while the GPU still uses it.
        vkDeviceWaitIdle(device);
        vkDestroyCommandPool(device, one_time_pool_, nullptr);
        vkDestroyDevice(device, nullptr);
    }
    if (surface) vkDestroySurfaceKHR(instance, surface, nullptr);
    if (messenger_) {
        auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
        destroy(instance, messenger_, nullptr);
    }
    if (instance) vkDestroyInstance(instance, nullptr);
}

VkBool32 Context::on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT,
                             const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
    auto* ctx = static_cast<Context*>(user);
    const bool error = severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    (error ? ctx->errors_ : ctx->warnings_).fetch_add(1);
    std::string text = std::string(error ? "validation error: " : "validation warning: ") +
                       (data->pMessage ? data->pMessage : "(no message)");
    std::fprintf(stderr, "skelgi: %s\n", text.c_str());
    std::lock_guard<std::mutex> lock(ctx->messages_mutex_);
    if (ctx->messages_.size() == kKeptMessages) ctx->messages_.erase(ctx->messages_.begin());
    ctx->messages_.push_back(std::move(text));
    return VK_FALSE;
}

std::vector<std::string> Context::validation_messages() const {
    std::lock_guard<std::mutex> lock(messages_mutex_);
    return messages_;
}

std::filesystem::path Context::shader_folder() {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    return (ec ? std::filesystem::path(".") : exe.parent_path()) / "shaders";
}

Result<VkShaderModule> Context::load_shader(const std::string& name) const {
    const std::filesystem::path path = shader_folder() / (name + ".spv");
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) return make_error(path.string() + ": cannot open shader (is the build complete?)");
    const std::streamsize size = in.tellg();
    if (size <= 0 || size % 4 != 0) return make_error(path.string() + ": not a SPIR-V file (size " + std::to_string(size) + ")");
    std::vector<std::uint32_t> code(std::size_t(size) / 4);
    in.seekg(0);
    in.read(reinterpret_cast<char*>(code.data()), size);
    if (!in || code[0] != 0x07230203u) return make_error(path.string() + ": not a SPIR-V file (bad magic)");
    VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = std::size_t(size);
    info.pCode = code.data();
    VkShaderModule module = VK_NULL_HANDLE;
    VK_CHECK(vkCreateShaderModule(device, &info, nullptr, &module));
    return module;
}

void Context::submit_and_wait(const std::function<void(VkCommandBuffer)>& fn) const {
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = one_time_pool_;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VK_CHECK(vkAllocateCommandBuffers(device, &ai, &cmd));
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(cmd, &bi));
    fn(cmd);
    VK_CHECK(vkEndCommandBuffer(cmd));
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VkFence fence = VK_NULL_HANDLE;
    VK_CHECK(vkCreateFence(device, &fi, nullptr, &fence));
    VkCommandBufferSubmitInfo cbi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
    cbi.commandBuffer = cmd;
    VkSubmitInfo2 si{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
    si.commandBufferInfoCount = 1;
    si.pCommandBufferInfos = &cbi;
    VK_CHECK(vkQueueSubmit2(queue, 1, &si, fence));
    VK_CHECK(vkWaitForFences(device, 1, &fence, VK_TRUE, UINT64_MAX));
    vkDestroyFence(device, fence, nullptr);
    vkFreeCommandBuffers(device, one_time_pool_, 1, &cmd);
}

std::uint32_t Context::memory_type(std::uint32_t type_bits, VkMemoryPropertyFlags wanted) const {
    for (std::uint32_t i = 0; i < memory.memoryTypeCount; ++i)
        if ((type_bits & (1u << i)) && (memory.memoryTypes[i].propertyFlags & wanted) == wanted) return i;
    std::fprintf(stderr, "skelgi: fatal: no Vulkan memory type with flags 0x%x for type bits 0x%x\n", wanted, type_bits);
    std::abort();
}

}  // namespace skelgi::vk
