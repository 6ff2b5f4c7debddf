// The renderer's frame: targets, the G-buffer, lighting and tone-map passes, readback; creation. Shadow
// casters are in renderer_lights.cpp, the skeleton's data in renderer_skeleton.cpp, pipelines and
// descriptor sets in renderer_pipelines.cpp.
#include "engine/vk/renderer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>

#include <glm/gtc/matrix_transform.hpp>

#include "engine/vk/check.h"
#include "engine/vk/renderer_impl.h"
#include "util/config.h"
#include "util/legend.h"

namespace skelgi::vk {

static_assert(sizeof(gpu::ShadowCaster) == 64, "ShadowCaster must match its std430 layout");
static_assert(sizeof(gpu::GBufferPush) == 112 && sizeof(gpu::ShadowPush) == 96, "push constants must match GLSL");
static_assert(sizeof(gpu::SkeletonHeader) == 48 && sizeof(gpu::NodeTerm) == 96 && sizeof(gpu::LookupCell) == 8,
              "skeleton layouts must match std430");
static_assert(sizeof(gpu::LightingPush) == 112 && sizeof(gpu::TonemapPush) == 16, "push constants must match GLSL");

float farthest_corner(const Aabb& b, glm::vec3 from) {
    float far = 0.0f;
    for (int i = 0; i < 8; ++i) {
        const glm::vec3 corner((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y, (i & 4) ? b.max.z : b.min.z);
        far = std::max(far, glm::length(corner - from));
    }
    return far;
}

void set_viewport(VkCommandBuffer cb, VkExtent2D e) {
    const VkViewport viewport{0.0f, 0.0f, float(e.width), float(e.height), 0.0f, 1.0f};
    const VkRect2D scissor{{0, 0}, e};
    vkCmdSetViewport(cb, 0, 1, &viewport);
    vkCmdSetScissor(cb, 0, 1, &scissor);
}

VkRenderingAttachmentInfo attachment(VkImageView view, VkImageLayout layout, VkClearValue clear) {
    VkRenderingAttachmentInfo a{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    a.imageView = view;
    a.imageLayout = layout;
    a.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    a.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    a.clearValue = clear;
    return a;
}

VkRenderingInfo rendering_info(VkExtent2D e, std::span<const VkRenderingAttachmentInfo> colors,
                               const VkRenderingAttachmentInfo* depth) {
    VkRenderingInfo ri{VK_STRUCTURE_TYPE_RENDERING_INFO};
    ri.renderArea = {{0, 0}, e};
    ri.layerCount = 1;
    ri.colorAttachmentCount = std::uint32_t(colors.size());
    ri.pColorAttachments = colors.data();
    ri.pDepthAttachment = depth;
    return ri;
}

const char* view_name(View view) {
    switch (view) {
        case View::Final: return "final";
        case View::Direct: return "direct";
        case View::Albedo: return "albedo";
        case View::Normal: return "normal";
        case View::Depth: return "depth";
        case View::Indirect: return "indirect";
        case View::Irradiance: return "irradiance";
        case View::Nodes: return "nodes";
        case View::Skeleton: return "skeleton";
        case View::Direction: return "direction";
    }
    return "?";
}

Result<View> parse_view(std::string_view name) {
    for (View v : kAllViews)
        if (name == view_name(v)) return v;
    return make_error("--view " + std::string(name) + ": unknown view (expected final, direct, indirect, irradiance, nodes, "
                      "skeleton, direction, albedo, normal or depth)");
}

bool view_uses_skeleton(View view) {
    return view == View::Final || view == View::Indirect || view == View::Irradiance || view == View::Nodes ||
           view == View::Skeleton || view == View::Direction;
}

Result<CameraMatrices> camera_matrices(const Camera& camera, float aspect, const Aabb& bounds) {
    if (!finite(camera.eye) || !finite(camera.target) || !finite(camera.up))
        return make_error("camera " + camera.name + ": eye, target and up must be finite");
    if (glm::length(camera.target - camera.eye) < 1e-6f) return make_error("camera " + camera.name + ": eye equals target");
    const glm::vec3 forward = glm::normalize(camera.target - camera.eye);
    if (glm::length(glm::cross(forward, camera.up)) < 1e-6f)
        return make_error("camera " + camera.name + ": up is parallel to the viewing direction");
    if (!(camera.fov_y_deg > 0.5f && camera.fov_y_deg < 179.5f))
        return make_error("camera " + camera.name + ": field of view must be between 0.5 and 179.5 degrees");
    if (!(aspect > 0.0f) || !std::isfinite(aspect)) return make_error("camera " + camera.name + ": bad aspect ratio");
    CameraMatrices m;
    m.eye = camera.eye;
    m.far = bounds.empty() ? 100.0f : std::max(farthest_corner(bounds, camera.eye) * 1.01f, 1e-3f);
    // A near plane at 1/2000 of the far one keeps D32 depth precise and clips nothing a camera sees in a room.
    m.near = m.far * 5e-4f;
    m.view = glm::lookAtRH(camera.eye, camera.target, camera.up);
    m.proj = glm::perspectiveRH_ZO(glm::radians(camera.fov_y_deg), aspect, m.near, m.far);
    m.proj[1][1] *= -1.0f;
    m.view_proj = m.proj * m.view;
    return m;
}


Renderer::Impl::~Impl() {
    if (!ctx) return;
    VkDevice d = ctx->device;
    // Every frame is waited for before render() returns, but a presenter may still have one in flight.
    vkDeviceWaitIdle(d);
    // Descriptor sets and the frame data before the pool and the device objects they name.
    for (DescriptorSlot& slot : slots) slot.data.reset();
    data.reset();
    for (VkPipeline p : {gbuffer_pipeline, shadow_pipeline, tonemap_pipeline, line_pipeline}) vkDestroyPipeline(d, p, nullptr);
    for (VkPipeline p : lighting_pipelines) vkDestroyPipeline(d, p, nullptr);
    for (VkShaderModule m : {fullscreen_vert, lighting_frag}) vkDestroyShaderModule(d, m, nullptr);
    for (VkPipelineLayout l : {gbuffer_layout, shadow_layout, lighting_pipeline_layout, tonemap_pipeline_layout, line_layout})
        vkDestroyPipelineLayout(d, l, nullptr);
    vkDestroyDescriptorPool(d, pool, nullptr);
    for (VkDescriptorSetLayout l : {material_layout, lighting_layout, tonemap_layout}) vkDestroyDescriptorSetLayout(d, l, nullptr);
    for (VkSampler s : {nearest, linear_repeat, shadow_compare}) vkDestroySampler(d, s, nullptr);
    vkDestroyQueryPool(d, queries, nullptr);
    vkDestroyFence(d, fence, nullptr);
    vkDestroyCommandPool(d, command_pool, nullptr);
}

namespace {

// The vertex buffer's contents: every drawn mesh's vertices (those with triangles), in mesh order, as
// upload_scene's draws address them.
std::vector<Vertex> interleaved_vertices(std::span<const Mesh> meshes) {
    std::vector<Vertex> out;
    for (const Mesh& mesh : meshes) {
        if (mesh.indices.empty()) continue;
        for (std::size_t v = 0; v < mesh.positions.size(); ++v)
            out.push_back({mesh.positions[v], mesh.normals[v], mesh.uvs.empty() ? glm::vec2(0.0f) : mesh.uvs[v]});
    }
    return out;
}

}  // namespace

std::shared_ptr<const Buffer> vertex_buffer(const Context& ctx, std::span<const Mesh> meshes) {
    const std::vector<Vertex> vertices = interleaved_vertices(meshes);
    return std::make_shared<const Buffer>(
        create_buffer_with_data(ctx, std::as_bytes(std::span(vertices)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT));
}

Status Renderer::Impl::upload_scene(const Scene& scene) {
    std::vector<std::uint32_t> index_data;
    std::int32_t vertex_count = 0;
    for (const Mesh& mesh : scene.meshes) {
        if (mesh.material >= scene.materials.size())
            return make_error("mesh " + mesh.name + ": material " + std::to_string(mesh.material) + " does not exist");
        if (mesh.normals.size() != mesh.positions.size() || (!mesh.uvs.empty() && mesh.uvs.size() != mesh.positions.size()))
            return make_error("mesh " + mesh.name + ": normals/uvs do not match the positions");
        for (std::uint32_t i : mesh.indices)
            if (i >= mesh.positions.size()) return make_error("mesh " + mesh.name + ": index out of range");
        if (mesh.indices.empty()) continue;
        const Material& mat = scene.materials[mesh.material];
        const bool texture_alpha = mat.albedo_texture >= 0 && std::size_t(mat.albedo_texture) < scene.textures.size() &&
                                   !mesh.uvs.empty();
        draws.push_back({std::uint32_t(index_data.size()), std::uint32_t(mesh.indices.size()),
                         vertex_count, mesh.material,
                         glm::vec4(mat.cutoff(), mat.alpha, texture_alpha ? 1.0f : 0.0f, 0.0f)});
        vertex_count += std::int32_t(mesh.positions.size());
        index_data.insert(index_data.end(), mesh.indices.begin(), mesh.indices.end());
    }
    auto next = data ? std::make_shared<FrameData>(*data) : std::make_shared<FrameData>();
    next->vertices = vertex_buffer(*ctx, scene.meshes);
    data = std::move(next);
    indices = create_buffer_with_data(*ctx, std::as_bytes(std::span(index_data)), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);

    // Textures, then a white 1x1 that untextured materials bind (the shader ignores it for them).
    std::vector<const Texture*> sources;
    for (const Texture& t : scene.textures) {
        if (t.width <= 0 || t.height <= 0 || t.rgba8.size() != std::size_t(t.width) * std::size_t(t.height) * 4)
            return make_error("texture " + t.name + ": pixel data does not match its size");
        if (std::uint32_t(std::max(t.width, t.height)) > ctx->properties.limits.maxImageDimension2D)
            return make_error("texture " + t.name + ": larger than the device's maximum image size");
        sources.push_back(&t);
    }
    static const Texture white{"white", 1, 1, {255, 255, 255, 255}};
    sources.push_back(&white);
    for (const Texture* t : sources) {
        Image img = create_image(*ctx, {VK_FORMAT_R8G8B8A8_SRGB, {std::uint32_t(t->width), std::uint32_t(t->height)}, 1,
                                        VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT, false});
        Buffer staging = create_buffer(*ctx, t->rgba8.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
        std::memcpy(staging.mapped, t->rgba8.data(), t->rgba8.size());
        ctx->submit_and_wait([&](VkCommandBuffer cb) {
            const VkImageMemoryBarrier2 to_dst = image_barrier(img, VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE,
                                                               VK_IMAGE_LAYOUT_UNDEFINED, VK_PIPELINE_STAGE_2_COPY_BIT,
                                                               VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                                               VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
            pipeline_barrier(cb, std::span(&to_dst, 1));
            VkBufferImageCopy region{};
            region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
            region.imageExtent = {img.extent.width, img.extent.height, 1};
            vkCmdCopyBufferToImage(cb, staging.buffer, img.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
            const VkImageMemoryBarrier2 to_read = image_barrier(
                img, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
                VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
            pipeline_barrier(cb, std::span(&to_read, 1));
        });
        textures.push_back(std::move(img));
    }
    for (const Material& m : scene.materials) {
        if (!finite(m.albedo) || !finite(m.emission) || m.emission.x < 0.0f || m.emission.y < 0.0f || m.emission.z < 0.0f)
            return make_error("material " + m.name + ": albedo and emission must be finite, emission not negative");
        gpu::GBufferPush push{};
        const bool textured = m.albedo_texture >= 0 && std::size_t(m.albedo_texture) < scene.textures.size();
        if (m.albedo_texture >= 0 && !textured)
            return make_error("material " + m.name + ": texture " + std::to_string(m.albedo_texture) + " does not exist");
        push.albedo = glm::vec4(m.albedo, textured ? 1.0f : 0.0f);
        push.emission = glm::vec4(m.emission, 0.0f);
        materials.push_back(push);
        material_texture.push_back(textured ? std::size_t(m.albedo_texture) : textures.size() - 1);
    }

    // Area lights name meshes of this scene: keep its geometry for set_lights (without textures or lights).
    geometry.source = scene.source;
    geometry.meshes = scene.meshes;
    geometry.materials = scene.materials;
    Result<std::vector<gpu::ShadowCaster>> list = shadow_casters(geometry, scene.lights, options);
    if (!list) return make_error(scene.source + ": " + list.error().message);
    if (Status s = publish_casters(std::move(list).value()); !s) return make_error(scene.source + ": " + s.error().message);
    return Ok{};
}

void Renderer::Impl::make_targets(VkExtent2D size) {
    extent = size;
    constexpr VkImageUsageFlags kAttachment = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
    depth = create_image(*ctx, {kDepthFormat, size, 1, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT, false});
    normal = create_image(*ctx, {kNormalFormat, size, 1, kAttachment, false});
    albedo = create_image(*ctx, {kAlbedoFormat, size, 1, kAttachment, false});
    emission = create_image(*ctx, {kEmissionFormat, size, 1, kAttachment, false});
    hdr = create_image(*ctx, {kHdrFormat, size, 1, kAttachment | VK_IMAGE_USAGE_TRANSFER_SRC_BIT, false});
    ldr = create_image(*ctx, {kLdrFormat, size, 1, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT, false});
    const VkDeviceSize pixels = VkDeviceSize(size.width) * size.height;
    ldr_readback = create_buffer(*ctx, pixels * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
    hdr_readback = create_buffer(*ctx, pixels * 16, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);

    // Both lighting slots name the old targets now: the next frame rewrites one (lighting_set_for_frame).
    ++targets_version;
    const VkDescriptorImageInfo hdr_info{nearest, hdr.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = tonemap_set;
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    w.pImageInfo = &hdr_info;
    vkUpdateDescriptorSets(ctx->device, 1, &w, 0, nullptr);
}

void Renderer::Impl::stamp(VkCommandBuffer cb, Pass pass, bool end) {
    if (!ctx->timestamps) return;
    vkCmdWriteTimestamp2(cb, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, queries, 2 * pass + (end ? 1 : 0));
    if (end) pass_recorded[pass] = true;
}


Result<std::unique_ptr<Renderer>> Renderer::create(Context& ctx, const Scene& scene, const RendererOptions& options) {
    if (options.shadow_map_size < 16 || options.shadow_map_size > 4096)
        return make_error("shadow map size " + std::to_string(options.shadow_map_size) + ": expected 16..4096");
    if (options.area_light_samples < 1 || options.area_light_samples > 256)
        return make_error("area light samples " + std::to_string(options.area_light_samples) + ": expected 1..256");
    std::unique_ptr<Renderer> r(new Renderer());
    r->impl_ = std::make_unique<Impl>();
    Impl& m = *r->impl_;
    m.ctx = &ctx;
    m.options = options;
    m.bounds = scene.bounds();
    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pci.queueFamilyIndex = ctx.queue_family;
    VK_CHECK(vkCreateCommandPool(ctx.device, &pci, nullptr, &m.command_pool));
    VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    ai.commandPool = m.command_pool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    VK_CHECK(vkAllocateCommandBuffers(ctx.device, &ai, &m.cmd));
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VK_CHECK(vkCreateFence(ctx.device, &fi, nullptr, &m.fence));
    if (ctx.timestamps) {
        VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
        qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
        qi.queryCount = 2 * kPassCount;
        VK_CHECK(vkCreateQueryPool(ctx.device, &qi, nullptr, &m.queries));
    }
    if (Status s = m.upload_scene(scene); !s) return s.error();
    if (Status s = m.create_pipelines(); !s) return s.error();
    return r;
}

Renderer::~Renderer() = default;

const Image& Renderer::output() const { return impl_->ldr; }

Status Renderer::prepare(const RenderSettings& settings) {
    const std::uint32_t max_side = impl_->ctx->properties.limits.maxImageDimension2D;
    if (settings.width < 1 || settings.height < 1 || settings.width > max_side || settings.height > max_side)
        return make_error("image size " + std::to_string(settings.width) + "x" + std::to_string(settings.height) +
                          ": each side must be 1.." + std::to_string(max_side));
    // Per pixel: depth 4 + normal, albedo, emission 8 each + HDR 16 + 8-bit 4, and the two readback copies 20.
    constexpr std::uint64_t kBytesPerPixel = 4 + 3 * 8 + 16 + 4 + 20;
    const std::uint64_t target_bytes = std::uint64_t(settings.width) * settings.height * kBytesPerPixel;
    if (target_bytes > config::kRenderTargetBudget)
        return make_error("image size " + std::to_string(settings.width) + "x" + std::to_string(settings.height) +
                          ": its render targets would need " + std::to_string(target_bytes >> 20) +
                          " MiB, over the " + std::to_string(config::kRenderTargetBudget >> 20) + " MiB limit");
    if (!std::isfinite(settings.exposure_ev) || std::abs(settings.exposure_ev) > 64.0f)
        return make_error("exposure " + std::to_string(settings.exposure_ev) + ": expected -64..64 EV");
    if (!std::isfinite(settings.irradiance_log10_min) || !std::isfinite(settings.irradiance_log10_max) ||
        !(settings.irradiance_log10_min < settings.irradiance_log10_max))
        return make_error("irradiance view range: expected finite log10 min < max");
    if (impl_->extent.width != settings.width || impl_->extent.height != settings.height)
        impl_->make_targets({settings.width, settings.height});
    return Ok{};
}

Status Renderer::record(VkCommandBuffer cb, const Camera& camera, const RenderSettings& settings) {
    Impl& m = *impl_;
    if (m.extent.width != settings.width || m.extent.height != settings.height)
        return make_error("renderer: prepare() was not called for this image size");
    Result<CameraMatrices> cam = camera_matrices(camera, float(settings.width) / float(settings.height), m.bounds);
    if (!cam) return cam.error();

    const VkDescriptorSet lighting_set = m.lighting_set_for_frame();
    m.pass_recorded.fill(false);
    if (m.ctx->timestamps) vkCmdResetQueryPool(cb, m.queries, 0, 2 * kPassCount);
    if (m.shadows_dirty) {
        m.stamp(cb, kShadowPass, false);
        // Without casters nothing is drawn, but the lighting set still names the maps in their read-only layout.
        m.record_shadows(cb);
        m.stamp(cb, kShadowPass, true);
        m.shadows_dirty = false;
    }

    constexpr VkPipelineStageFlags2 kDepthStages =
        VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
    constexpr VkPipelineStageFlags2 kColorOut = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
    constexpr VkPipelineStageFlags2 kFragment = VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
    constexpr VkPipelineStageFlags2 kTransfer = VK_PIPELINE_STAGE_2_COPY_BIT | VK_PIPELINE_STAGE_2_BLIT_BIT;
    constexpr VkAccessFlags2 kColorWrite = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
    constexpr VkAccessFlags2 kSampled = VK_ACCESS_2_SHADER_SAMPLED_READ_BIT;
    constexpr VkImageLayout kColorAtt = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    constexpr VkImageLayout kReadOnly = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;

    // G-buffer. Last frame's lighting pass read these; each frame overwrites them completely.
    m.stamp(cb, kGBufferPass, false);
    {
        const VkImageMemoryBarrier2 b[4] = {
            image_barrier(m.normal, kFragment, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED, kColorOut, kColorWrite, kColorAtt),
            image_barrier(m.albedo, kFragment, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED, kColorOut, kColorWrite, kColorAtt),
            image_barrier(m.emission, kFragment, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED, kColorOut, kColorWrite, kColorAtt),
            // Depth: also read by last frame's skeleton-line depth tests.
            image_barrier(m.depth, kFragment | kDepthStages, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED, kDepthStages,
                          VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                          VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL)};
        pipeline_barrier(cb, b);
        const VkClearValue zero{.color = {{0.0f, 0.0f, 0.0f, 0.0f}}};
        const VkRenderingAttachmentInfo colors[3] = {attachment(m.normal.view, kColorAtt, zero),
                                                     attachment(m.albedo.view, kColorAtt, zero),
                                                     attachment(m.emission.view, kColorAtt, zero)};
        const VkRenderingAttachmentInfo depth_att =
            attachment(m.depth.view, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, {.depthStencil = {1.0f, 0}});
        const VkRenderingInfo ri = rendering_info(m.extent, colors, &depth_att);
        vkCmdBeginRendering(cb, &ri);
        set_viewport(cb, m.extent);
        vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, m.gbuffer_pipeline);
        const VkDeviceSize offset = 0;
        vkCmdBindVertexBuffers(cb, 0, 1, &m.data->vertices->buffer, &offset);
        vkCmdBindIndexBuffer(cb, m.indices.buffer, 0, VK_INDEX_TYPE_UINT32);
        for (const Draw& d : m.draws) {
            gpu::GBufferPush push = m.materials[d.material];
            push.view_proj = cam->view_proj;
            push.alpha = d.alpha;
            vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, m.gbuffer_layout, 0, 1, &m.material_sets[d.material], 0, nullptr);
            vkCmdPushConstants(cb, m.gbuffer_layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(push), &push);
            vkCmdDrawIndexed(cb, d.index_count, 1, d.first_index, d.vertex_offset, 0);
        }
        vkCmdEndRendering(cb);
    }
    m.stamp(cb, kGBufferPass, true);

    // Lighting: G-buffer -> HDR. The HDR target was last read by the tone map and the readback copy.
    m.stamp(cb, kLightingPass, false);
    {
        const VkImageMemoryBarrier2 b[5] = {
            image_barrier(m.normal, kColorOut, kColorWrite, kColorAtt, kFragment, kSampled, kReadOnly),
            image_barrier(m.albedo, kColorOut, kColorWrite, kColorAtt, kFragment, kSampled, kReadOnly),
            image_barrier(m.emission, kColorOut, kColorWrite, kColorAtt, kFragment, kSampled, kReadOnly),
            image_barrier(m.depth, VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT, VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                          VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, kFragment, kSampled, VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL),
            image_barrier(m.hdr, kFragment | kTransfer, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED, kColorOut, kColorWrite, kColorAtt)};
        pipeline_barrier(cb, b);
        const VkRenderingAttachmentInfo color = attachment(m.hdr.view, kColorAtt, {.color = {{0.0f, 0.0f, 0.0f, 1.0f}}});
        const VkRenderingInfo ri = rendering_info(m.extent, std::span(&color, 1), nullptr);
        vkCmdBeginRendering(cb, &ri);
        set_viewport(cb, m.extent);
        vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, m.lighting_pipeline(settings.view));
        vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, m.lighting_pipeline_layout, 0, 1, &lighting_set, 0, nullptr);
        gpu::LightingPush push{};
        push.inverse_view_proj = glm::inverse(cam->view_proj);
        push.eye = glm::vec4(cam->eye, m.bounds.empty() ? 1.0f : farthest_corner(m.bounds, cam->eye));
        push.info = glm::uvec4(std::uint32_t(settings.view), std::uint32_t(m.data->casters.size()),
                               (settings.smooth_indirect ? SKELGI_LIGHTING_SMOOTH : 0u) |
                                   (settings.irradiance_output ? SKELGI_LIGHTING_IRRADIANCE : 0u),
                               0u);
        // The legend strip (util/legend.h: 1/16 of the image height, at least 8 px) at the bottom of the irradiance view.
        push.params = glm::vec4(settings.irradiance_log10_min, settings.irradiance_log10_max,
                                float(legend_strip_rows(m.extent.height)), 0.0f);
        vkCmdPushConstants(cb, m.lighting_pipeline_layout, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(push), &push);
        vkCmdDraw(cb, 3, 1, 0, 0);
        vkCmdEndRendering(cb);
    }
    m.stamp(cb, kLightingPass, true);

    // Tone map: HDR -> 8-bit. The 8-bit target was last read by a readback copy or a presenter's blit.
    m.stamp(cb, kTonemapPass, false);
    {
        const VkImageMemoryBarrier2 b[2] = {
            image_barrier(m.hdr, kColorOut, kColorWrite, kColorAtt, kFragment, kSampled, kReadOnly),
            image_barrier(m.ldr, kTransfer, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED, kColorOut, kColorWrite, kColorAtt)};
        pipeline_barrier(cb, b);
        const VkRenderingAttachmentInfo color = attachment(m.ldr.view, kColorAtt, {.color = {{0.0f, 0.0f, 0.0f, 1.0f}}});
        const VkRenderingInfo ri = rendering_info(m.extent, std::span(&color, 1), nullptr);
        vkCmdBeginRendering(cb, &ri);
        set_viewport(cb, m.extent);
        vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, m.tonemap_pipeline);
        vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, m.tonemap_pipeline_layout, 0, 1, &m.tonemap_set, 0, nullptr);
        float mode = SKELGI_TONEMAP_RADIANCE;
        if (settings.view == View::Albedo || settings.view == View::Irradiance || settings.view == View::Nodes)
            mode = SKELGI_TONEMAP_COLOUR;
        if (settings.view == View::Normal || settings.view == View::Depth) mode = SKELGI_TONEMAP_RAW;
        const gpu::TonemapPush push{glm::vec4(std::exp2(settings.exposure_ev), mode, 0.0f, 0.0f)};
        vkCmdPushConstants(cb, m.tonemap_pipeline_layout, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(push), &push);
        vkCmdDraw(cb, 3, 1, 0, 0);
        vkCmdEndRendering(cb);
    }
    const bool arrows = settings.view == View::Direction;
    const std::uint32_t line_vertices = arrows ? m.data->direction_line_vertices
                                        : settings.view == View::Skeleton ? m.data->skeleton_line_vertices
                                                                          : 0u;
    if (line_vertices > 0) {
        // Lines over the tone-mapped image, inside the tone-map timestamps. The 8-bit target was just
        // written as an attachment (loaded now); depth was last sampled by the lighting pass and is only
        // read here, in the layout it already has.
        const VkImageMemoryBarrier2 b[2] = {
            image_barrier(m.ldr, kColorOut, kColorWrite, kColorAtt, kColorOut,
                          kColorWrite | VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT, kColorAtt),
            image_barrier(m.depth, kFragment, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL, kDepthStages,
                          VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT, VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL)};
        pipeline_barrier(cb, b);
        VkRenderingAttachmentInfo color = attachment(m.ldr.view, kColorAtt, {});
        color.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
        VkRenderingAttachmentInfo depth_att = attachment(m.depth.view, VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL, {});
        depth_att.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
        depth_att.storeOp = VK_ATTACHMENT_STORE_OP_NONE;
        const VkRenderingInfo ri = rendering_info(m.extent, std::span(&color, 1), &depth_att);
        vkCmdBeginRendering(cb, &ri);
        set_viewport(cb, m.extent);
        vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, m.line_pipeline);
        const VkDeviceSize offset = 0;
        vkCmdBindVertexBuffers(cb, 0, 1, arrows ? &m.data->direction_lines->buffer : &m.data->skeleton_lines->buffer, &offset);
        const gpu::LinePush push{cam->view_proj};
        vkCmdPushConstants(cb, m.line_layout, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(push), &push);
        vkCmdDraw(cb, line_vertices, 1, 0, 0);
        vkCmdEndRendering(cb);
    }
    m.stamp(cb, kTonemapPass, true);

    const VkImageMemoryBarrier2 b[2] = {
        image_barrier(m.ldr, kColorOut, kColorWrite, kColorAtt, kTransfer, VK_ACCESS_2_TRANSFER_READ_BIT,
                      VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL),
        image_barrier(m.hdr, kFragment, VK_ACCESS_2_NONE, kReadOnly, VK_PIPELINE_STAGE_2_COPY_BIT,
                      VK_ACCESS_2_TRANSFER_READ_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL)};
    pipeline_barrier(cb, b);
    m.exposure_recorded = settings.measure_exposure && view_is_radiance(settings.view);
    if (m.exposure_recorded) {
        // The HDR target (radiance before the exposure) into a host buffer; read after the frame's fence.
        const VkDeviceSize bytes = VkDeviceSize(m.extent.width) * m.extent.height * 16;
        m.exposure_slot = 1 - m.exposure_slot;
        Buffer& target = m.exposure_readback[m.exposure_slot];
        if (target.size < bytes) target = create_buffer(*m.ctx, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
        m.stamp(cb, kExposurePass, false);
        VkBufferImageCopy region{};
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageExtent = {m.extent.width, m.extent.height, 1};
        vkCmdCopyImageToBuffer(cb, m.hdr.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target.buffer, 1, &region);
        const VkBufferMemoryBarrier2 to_host = copy_to_host_barrier(target.buffer, bytes);
        pipeline_barrier(cb, {}, std::span(&to_host, 1));
        m.stamp(cb, kExposurePass, true);
        m.exposure_pixels = std::size_t(m.extent.width) * m.extent.height;
    }
    return Ok{};
}

std::vector<PassTiming> Renderer::read_timings() const {
    const Impl& m = *impl_;
    std::vector<PassTiming> out;
    if (!m.ctx->timestamps) return out;
    std::array<std::uint64_t, 2 * kPassCount> ticks{};
    for (std::uint32_t p = 0; p < kPassCount; ++p) {
        if (!m.pass_recorded[p]) continue;
        VK_CHECK(vkGetQueryPoolResults(m.ctx->device, m.queries, 2 * p, 2, 2 * sizeof(std::uint64_t), &ticks[2 * p],
                                       sizeof(std::uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
        out.push_back({kPassNames[p], double(ticks[2 * p + 1] - ticks[2 * p]) * m.ctx->timestamp_period_ns * 1e-6});
    }
    return out;
}

bool view_is_radiance(View view) {
    return view == View::Final || view == View::Direct || view == View::Indirect || view == View::Skeleton ||
           view == View::Direction;
}

float auto_exposure_ev(const RenderedImage& img) { return auto_exposure_ev(img.rgb, 3); }

std::optional<ExposureMeasure> Renderer::measured_exposure() {
    Impl& m = *impl_;
    if (!m.exposure_recorded) return std::nullopt;
    m.exposure_recorded = false;
    using Clock = std::chrono::steady_clock;
    const Clock::time_point t0 = Clock::now();
    const auto* hdr = static_cast<const float*>(m.exposure_readback[m.exposure_slot].mapped);
    ExposureMeasure out;
    out.ev = auto_exposure_ev(std::span(hdr, m.exposure_pixels * 4), 4);
    out.host_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    return out;
}

float auto_exposure_ev(std::span<const float> rgb, std::size_t stride) {
    double sum = 0.0;
    std::size_t count = 0;
    for (std::size_t i = 0; i + 2 < rgb.size(); i += stride) {
        const double y = 0.2126 * rgb[i] + 0.7152 * rgb[i + 1] + 0.0722 * rgb[i + 2];
        if (!(y > 0.0) || !std::isfinite(y)) continue;
        sum += std::log(y);
        ++count;
    }
    if (count == 0) return 0.0f;
    return float(std::clamp(std::log2(0.18 / std::exp(sum / double(count))), -24.0, 24.0));
}

Result<RenderedImage> Renderer::render(const Camera& camera, const RenderSettings& requested) {
    Impl& m = *impl_;
    RenderSettings settings = requested;
    settings.measure_exposure = false;  // the image comes back whole: auto_exposure_ev(RenderedImage)
    if (settings.auto_exposure && view_is_radiance(settings.view)) {
        settings.auto_exposure = false;
        settings.exposure_ev = 0.0f;
        Result<RenderedImage> probe = render(camera, settings);
        if (!probe) return probe.error();
        settings.exposure_ev = auto_exposure_ev(*probe);
    }
    if (settings.irradiance_auto_range && settings.view == View::Irradiance) {
        RenderSettings probe_settings = settings;
        probe_settings.view = View::Final;
        probe_settings.irradiance_output = true;  // rgb: the irradiance the irradiance view colours
        probe_settings.irradiance_auto_range = false;
        Result<RenderedImage> probe = render(camera, probe_settings);
        if (!probe) return probe.error();
        const Log10Range r = percentile_range(probe->rgb, 3);
        settings.irradiance_log10_min = r.min;
        settings.irradiance_log10_max = r.max;
    }
    if (Status s = prepare(settings); !s) return s.error();
    using Clock = std::chrono::steady_clock;
    const Clock::time_point start = Clock::now();
    VK_CHECK(vkResetCommandBuffer(m.cmd, 0));
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(m.cmd, &bi));
    if (Status s = record(m.cmd, camera, settings); !s) {
        VK_CHECK(vkEndCommandBuffer(m.cmd));
        return s.error();
    }
    m.stamp(m.cmd, kReadbackPass, false);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {m.extent.width, m.extent.height, 1};
    vkCmdCopyImageToBuffer(m.cmd, m.ldr.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, m.ldr_readback.buffer, 1, &region);
    vkCmdCopyImageToBuffer(m.cmd, m.hdr.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, m.hdr_readback.buffer, 1, &region);
    VkBufferMemoryBarrier2 to_host[2];
    for (int i = 0; i < 2; ++i) {
        to_host[i] = {VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER_2};
        to_host[i].srcStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
        to_host[i].srcAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
        to_host[i].dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
        to_host[i].dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
        to_host[i].srcQueueFamilyIndex = to_host[i].dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        to_host[i].buffer = i == 0 ? m.ldr_readback.buffer : m.hdr_readback.buffer;
        to_host[i].size = VK_WHOLE_SIZE;
    }
    pipeline_barrier(m.cmd, {}, to_host);
    m.stamp(m.cmd, kReadbackPass, true);
    VK_CHECK(vkEndCommandBuffer(m.cmd));

    VkCommandBufferSubmitInfo cbi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
    cbi.commandBuffer = m.cmd;
    VkSubmitInfo2 si{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
    si.commandBufferInfoCount = 1;
    si.pCommandBufferInfos = &cbi;
    VK_CHECK(vkResetFences(m.ctx->device, 1, &m.fence));
    VK_CHECK(vkQueueSubmit2(m.ctx->queue, 1, &si, m.fence));
    VK_CHECK(vkWaitForFences(m.ctx->device, 1, &m.fence, VK_TRUE, UINT64_MAX));
    const Clock::time_point done = Clock::now();

    RenderedImage out;
    out.width = m.extent.width;
    out.height = m.extent.height;
    const std::size_t pixels = std::size_t(out.width) * out.height;
    out.rgba8.resize(pixels * 4);
    std::memcpy(out.rgba8.data(), m.ldr_readback.mapped, pixels * 4);
    out.rgb.resize(pixels * 3);
    const float* hdr = static_cast<const float*>(m.hdr_readback.mapped);
    for (std::size_t i = 0; i < pixels; ++i)
        for (int c = 0; c < 3; ++c) out.rgb[3 * i + std::size_t(c)] = hdr[4 * i + std::size_t(c)];
    out.passes = read_timings();
    out.frame_ms = std::chrono::duration<double, std::milli>(done - start).count();
    out.readback_ms = std::chrono::duration<double, std::milli>(Clock::now() - done).count();
    out.exposure_ev = settings.exposure_ev;
    if (settings.view == View::Irradiance) {
        out.irradiance_log10_min = settings.irradiance_log10_min;
        out.irradiance_log10_max = settings.irradiance_log10_max;
        draw_legend_labels(out.rgba8, out.width, out.height, {settings.irradiance_log10_min, settings.irradiance_log10_max});
    }
    return out;
}

}  // namespace skelgi::vk
