#include "vk/renderer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>

#include <glm/gtc/matrix_transform.hpp>

#include "vk/check.h"

namespace skelgi::vk {

static_assert(sizeof(gpu::ShadowCaster) == 64, "ShadowCaster must match its std430 layout");
static_assert(sizeof(gpu::GBufferPush) == 96 && sizeof(gpu::ShadowPush) == 80, "push constants must match GLSL");
static_assert(sizeof(gpu::SkeletonHeader) == 48 && sizeof(gpu::NodeLight) == 32, "skeleton layouts must match std430");
static_assert(sizeof(gpu::LightingPush) == 112 && sizeof(gpu::TonemapPush) == 16, "push constants must match GLSL");

namespace {

constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;
constexpr VkFormat kNormalFormat = VK_FORMAT_R16G16B16A16_SFLOAT;
// Half floats, not 8-bit: an 8-bit albedo alone would put up to 0.7 % error into the "exact" direct light.
constexpr VkFormat kAlbedoFormat = VK_FORMAT_R16G16B16A16_SFLOAT;
constexpr VkFormat kEmissionFormat = VK_FORMAT_R16G16B16A16_SFLOAT;
constexpr VkFormat kHdrFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
constexpr VkFormat kLdrFormat = VK_FORMAT_R8G8B8A8_UNORM;  // holds sRGB-encoded bytes, so blits copy them as is
constexpr VkFormat kShadowFormat = VK_FORMAT_D32_SFLOAT;
// Triangles whose vertices turn counter-clockwise as seen by the camera are front faces (glTF, OBJ). The
// projection's y flip and Vulkan's y-down framebuffer cancel, so Vulkan's counter-clockwise rule applies
// (tests/engine: EmittersAreOneSided).
constexpr VkFrontFace kFrontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;

struct Vertex {
    glm::vec3 position;
    glm::vec3 normal;
    glm::vec2 uv;
};
static_assert(sizeof(Vertex) == 32);

struct Draw {
    std::uint32_t first_index, index_count;
    std::int32_t vertex_offset;
    std::uint32_t material;
};

enum Pass : std::uint32_t { kShadowPass, kGBufferPass, kLightingPass, kTonemapPass, kReadbackPass, kPassCount };
constexpr const char* kPassNames[kPassCount] = {"shadows", "gbuffer", "lighting", "tonemap", "readback"};

float radical_inverse_2(std::uint32_t bits) {
    bits = (bits << 16u) | (bits >> 16u);
    bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
    bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
    bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
    bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
    return float(double(bits) * 2.3283064365386963e-10);
}

float farthest_corner(const Aabb& b, glm::vec3 from) {
    float far = 0.0f;
    for (int i = 0; i < 8; ++i) {
        const glm::vec3 corner((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y, (i & 4) ? b.max.z : b.min.z);
        far = std::max(far, glm::length(corner - from));
    }
    return far;
}

bool finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace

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
    }
    return "?";
}

Result<View> parse_view(std::string_view name) {
    for (View v : kAllViews)
        if (name == view_name(v)) return v;
    return make_error("--view " + std::string(name) + ": unknown view (expected final, direct, indirect, irradiance, nodes, "
                      "skeleton, albedo, normal or depth)");
}

bool view_uses_skeleton(View view) {
    return view == View::Final || view == View::Indirect || view == View::Irradiance || view == View::Nodes ||
           view == View::Skeleton;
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

Result<std::vector<gpu::ShadowCaster>> shadow_casters(const Scene& scene, const RendererOptions& options) {
    std::vector<gpu::ShadowCaster> casters;
    const Aabb bounds = scene.bounds();
    // A receiver is moved towards the light by about 1.5 shadow-map texels (a texel spans ~2/size radians at
    // the face centre) so that a lit surface does not shadow itself.
    const float offset_per_distance = 1.5f * 2.0f / float(std::max(options.shadow_map_size, 1u));
    auto add = [&](glm::vec3 position, glm::vec3 intensity, float type, glm::vec3 axis, float cos_outer, float cos_inner) {
        gpu::ShadowCaster c{};
        const float far = bounds.empty() ? 100.0f : farthest_corner(bounds, position) * 1.01f + 1e-3f;
        c.position_far = glm::vec4(position, far);
        c.intensity = glm::vec4(intensity, type);
        c.axis = glm::vec4(axis, cos_outer);
        c.params = glm::vec4(cos_inner, offset_per_distance, 0.0f, 0.0f);
        casters.push_back(c);
    };
    for (const Light& l : scene.lights) {
        if (!finite(l.intensity) || !finite(l.position) || !finite(l.direction) || !std::isfinite(l.inner_cone) ||
            !std::isfinite(l.outer_cone))
            return make_error("light " + l.name + ": position, intensity, direction and cones must be finite");
        if (l.intensity.x < 0.0f || l.intensity.y < 0.0f || l.intensity.z < 0.0f)
            return make_error("light " + l.name + ": negative intensity");
        if (l.type == LightType::Point) {
            add(l.position, l.intensity, SKELGI_CASTER_POINT, glm::vec3(0.0f), -1.0f, -1.0f);
        } else if (l.type == LightType::Spot) {
            if (!(glm::length(l.direction) > 0.0f)) return make_error("light " + l.name + ": spot direction is zero");
            add(l.position, l.intensity, SKELGI_CASTER_SPOT, glm::normalize(l.direction), std::cos(l.outer_cone),
                std::cos(std::min(l.inner_cone, l.outer_cone)));
        } else {
            if (l.mesh >= scene.meshes.size())
                return make_error("light " + l.name + ": area light mesh " + std::to_string(l.mesh) + " does not exist");
            const Mesh& mesh = scene.meshes[l.mesh];
            if (mesh.material >= scene.materials.size())
                return make_error("light " + l.name + ": mesh " + mesh.name + " has no material");
            const glm::vec3 radiance = scene.materials[mesh.material].emission;
            const std::size_t triangles = mesh.triangle_count();
            std::vector<double> cdf(triangles + 1, 0.0);
            for (std::size_t t = 0; t < triangles; ++t) {
                const glm::vec3 a = mesh.positions[mesh.indices[3 * t]], b = mesh.positions[mesh.indices[3 * t + 1]],
                                c = mesh.positions[mesh.indices[3 * t + 2]];
                cdf[t + 1] = cdf[t] + 0.5 * double(glm::length(glm::cross(b - a, c - a)));
            }
            const double area = cdf[triangles];
            if (!(area > 0.0) || !(radiance.x > 0.0f || radiance.y > 0.0f || radiance.z > 0.0f)) continue;
            const std::uint32_t budget = std::max(options.area_light_samples, 1u);
            const double diag = bounds.empty() ? 1.0 : glm::length(bounds.max - bounds.min);
            auto add_sample = [&](glm::vec3 p, glm::vec3 n, double sample_area) {
                // Lifted off the emitter so its own triangles do not shadow it.
                add(p + n * float(1e-4 * diag), radiance * float(sample_area), SKELGI_CASTER_AREA_SAMPLE, n, 0.0f, 0.0f);
            };
            if (triangles <= budget) {
                // Midpoint rule: each triangle split 4^k ways into congruent triangles (k from its share of
                // the budget), one sample at each centroid standing for its area. Second-order accurate.
                for (std::size_t t = 0; t < triangles; ++t) {
                    const double share = double(budget) * (cdf[t + 1] - cdf[t]) / area;
                    int levels = 0;
                    while (std::pow(4.0, levels + 1) <= share + 1e-9) ++levels;
                    std::vector<std::array<glm::vec3, 3>> parts = {
                        {mesh.positions[mesh.indices[3 * t]], mesh.positions[mesh.indices[3 * t + 1]],
                         mesh.positions[mesh.indices[3 * t + 2]]}};
                    const glm::vec3 n = glm::normalize(glm::cross(parts[0][1] - parts[0][0], parts[0][2] - parts[0][0]));
                    for (int level = 0; level < levels; ++level) {
                        std::vector<std::array<glm::vec3, 3>> next;
                        for (const auto& [a, b, c] : parts) {
                            const glm::vec3 ab = 0.5f * (a + b), bc = 0.5f * (b + c), ca = 0.5f * (c + a);
                            next.push_back({a, ab, ca});
                            next.push_back({ab, b, bc});
                            next.push_back({ca, bc, c});
                            next.push_back({ab, bc, ca});
                        }
                        parts = std::move(next);
                    }
                    for (const auto& [a, b, c] : parts)
                        add_sample((a + b + c) / 3.0f, n, (cdf[t + 1] - cdf[t]) / double(parts.size()));
                }
            } else {
                // More triangles than samples: equal-area strata through the triangles' area CDF, van der
                // Corput inside the chosen triangle.
                for (std::uint32_t k = 0; k < budget; ++k) {
                    const double u = (double(k) + 0.5) / double(budget) * area;
                    const std::size_t t = std::min<std::size_t>(
                        std::size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin()) - 1, triangles - 1);
                    const float u_in = float((u - cdf[t]) / std::max(cdf[t + 1] - cdf[t], 1e-30));
                    const float v = radical_inverse_2(k);
                    const glm::vec3 a = mesh.positions[mesh.indices[3 * t]], b = mesh.positions[mesh.indices[3 * t + 1]],
                                    c = mesh.positions[mesh.indices[3 * t + 2]];
                    const float su = std::sqrt(std::clamp(u_in, 0.0f, 1.0f));
                    add_sample((1.0f - su) * a + su * (1.0f - v) * b + su * v * c,
                               glm::normalize(glm::cross(b - a, c - a)), area / double(budget));
                }
            }
        }
    }
    return casters;
}

struct Renderer::Impl {
    Context* ctx = nullptr;
    RendererOptions options;
    Aabb bounds;

    Buffer vertices, indices, caster_buffer;
    // Skeleton data (bindings 6, 7): header + per-light node values, and one node id per voxel.
    Buffer skeleton_nodes, skeleton_map;
    Buffer skeleton_lines;  // the skeleton view's line list (Vertex, colour in the normal slot)
    std::uint32_t skeleton_line_vertices = 0;
    std::vector<Draw> draws;
    std::vector<gpu::GBufferPush> materials;  // view_proj filled per frame
    std::vector<std::size_t> material_texture;  // index into textures (the white one when untextured)
    std::vector<Image> textures;              // per scene texture, plus a white one at the end
    std::vector<gpu::ShadowCaster> casters;

    Image shadow_maps;
    std::vector<VkImageView> shadow_face_views;
    bool shadows_dirty = true;

    // Frame targets, remade when the size changes.
    VkExtent2D extent{0, 0};
    Image depth, normal, albedo, emission, hdr, ldr;
    Buffer ldr_readback, hdr_readback;

    VkSampler nearest = VK_NULL_HANDLE, linear_repeat = VK_NULL_HANDLE, shadow_compare = VK_NULL_HANDLE;
    VkDescriptorSetLayout material_layout = VK_NULL_HANDLE, lighting_layout = VK_NULL_HANDLE,
                          tonemap_layout = VK_NULL_HANDLE;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    std::vector<VkDescriptorSet> material_sets;
    VkDescriptorSet lighting_set = VK_NULL_HANDLE, tonemap_set = VK_NULL_HANDLE;
    VkPipelineLayout gbuffer_layout = VK_NULL_HANDLE, shadow_layout = VK_NULL_HANDLE,
                     lighting_pipeline_layout = VK_NULL_HANDLE, tonemap_pipeline_layout = VK_NULL_HANDLE;
    VkPipeline gbuffer_pipeline = VK_NULL_HANDLE, shadow_pipeline = VK_NULL_HANDLE, lighting_pipeline = VK_NULL_HANDLE,
               tonemap_pipeline = VK_NULL_HANDLE, line_pipeline = VK_NULL_HANDLE;
    VkPipelineLayout line_layout = VK_NULL_HANDLE;

    VkCommandPool command_pool = VK_NULL_HANDLE;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VkFence fence = VK_NULL_HANDLE;
    VkQueryPool queries = VK_NULL_HANDLE;
    std::array<bool, kPassCount> pass_recorded{};

    ~Impl();
    Status upload_scene(const Scene& scene);
    Status create_pipelines();
    void make_targets(VkExtent2D size);
    void record_shadows(VkCommandBuffer cb);
    void stamp(VkCommandBuffer cb, Pass pass, bool end);
    void upload_skeleton(const gpu::SkeletonHeader& header, std::span<const gpu::NodeLight> nodes,
                         std::span<const std::uint32_t> map);
};

Renderer::Impl::~Impl() {
    if (!ctx) return;
    VkDevice d = ctx->device;
    // Every frame is waited for before render() returns, but a presenter may still have one in flight.
    vkDeviceWaitIdle(d);
    for (VkImageView v : shadow_face_views) vkDestroyImageView(d, v, nullptr);
    for (VkPipeline p : {gbuffer_pipeline, shadow_pipeline, lighting_pipeline, tonemap_pipeline, line_pipeline})
        vkDestroyPipeline(d, p, nullptr);
    for (VkPipelineLayout l : {gbuffer_layout, shadow_layout, lighting_pipeline_layout, tonemap_pipeline_layout, line_layout})
        vkDestroyPipelineLayout(d, l, nullptr);
    vkDestroyDescriptorPool(d, pool, nullptr);
    for (VkDescriptorSetLayout l : {material_layout, lighting_layout, tonemap_layout}) vkDestroyDescriptorSetLayout(d, l, nullptr);
    for (VkSampler s : {nearest, linear_repeat, shadow_compare}) vkDestroySampler(d, s, nullptr);
    vkDestroyQueryPool(d, queries, nullptr);
    vkDestroyFence(d, fence, nullptr);
    vkDestroyCommandPool(d, command_pool, nullptr);
}

Status Renderer::Impl::upload_scene(const Scene& scene) {
    std::vector<Vertex> vertex_data;
    std::vector<std::uint32_t> index_data;
    for (const Mesh& mesh : scene.meshes) {
        if (mesh.material >= scene.materials.size())
            return make_error("mesh " + mesh.name + ": material " + std::to_string(mesh.material) + " does not exist");
        if (mesh.normals.size() != mesh.positions.size() || (!mesh.uvs.empty() && mesh.uvs.size() != mesh.positions.size()))
            return make_error("mesh " + mesh.name + ": normals/uvs do not match the positions");
        for (std::uint32_t i : mesh.indices)
            if (i >= mesh.positions.size()) return make_error("mesh " + mesh.name + ": index out of range");
        if (mesh.indices.empty()) continue;
        draws.push_back({std::uint32_t(index_data.size()), std::uint32_t(mesh.indices.size()),
                         std::int32_t(vertex_data.size()), mesh.material});
        for (std::size_t v = 0; v < mesh.positions.size(); ++v)
            vertex_data.push_back({mesh.positions[v], mesh.normals[v], mesh.uvs.empty() ? glm::vec2(0.0f) : mesh.uvs[v]});
        index_data.insert(index_data.end(), mesh.indices.begin(), mesh.indices.end());
    }
    vertices = create_buffer_with_data(*ctx, std::as_bytes(std::span(vertex_data)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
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

    Result<std::vector<gpu::ShadowCaster>> list = shadow_casters(scene, options);
    if (!list) return list.error();
    casters = std::move(list).value();
    const std::uint32_t cube_count = std::max<std::uint32_t>(std::uint32_t(casters.size()), 1u);
    if (6u * cube_count > ctx->properties.limits.maxImageArrayLayers)
        return make_error(scene.source + ": " + std::to_string(casters.size()) +
                          " shadow casters exceed the device's image layers; lower the area light samples");
    caster_buffer = create_buffer(*ctx, sizeof(gpu::ShadowCaster) * cube_count, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
    if (!casters.empty()) std::memcpy(caster_buffer.mapped, casters.data(), sizeof(gpu::ShadowCaster) * casters.size());
    shadow_maps = create_image(*ctx, {kShadowFormat, {options.shadow_map_size, options.shadow_map_size}, 6u * cube_count,
                                      VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT, true});
    for (std::uint32_t layer = 0; layer < 6u * cube_count; ++layer)
        shadow_face_views.push_back(create_layer_view(*ctx, shadow_maps, layer));
    return Ok{};
}

namespace {

struct PipelineDesc {
    VkShaderModule vert = VK_NULL_HANDLE, frag = VK_NULL_HANDLE;
    enum class Vertices { None, PositionOnly, PositionNormal, Full } vertices = Vertices::None;
    std::vector<VkFormat> colors;
    VkFormat depth = VK_FORMAT_UNDEFINED;
    VkCullModeFlags cull = VK_CULL_MODE_NONE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkPrimitiveTopology topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    bool depth_write = true;  // with a depth format: test and write (false: test only)
};

VkPipeline make_pipeline(const Context& ctx, const PipelineDesc& d) {
    const VkPipelineShaderStageCreateInfo stages[2] = {
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT, d.vert, "main", nullptr},
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT, d.frag, "main", nullptr}};
    const VkVertexInputBindingDescription binding{0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX};
    const VkVertexInputAttributeDescription attributes[3] = {
        {0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, position)},
        {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, normal)},
        {2, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(Vertex, uv)}};
    VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    if (d.vertices != PipelineDesc::Vertices::None) {
        vi.vertexBindingDescriptionCount = 1;
        vi.pVertexBindingDescriptions = &binding;
        vi.vertexAttributeDescriptionCount = d.vertices == PipelineDesc::Vertices::Full             ? 3
                                             : d.vertices == PipelineDesc::Vertices::PositionNormal ? 2
                                                                                                    : 1;
        vi.pVertexAttributeDescriptions = attributes;
    }
    VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    ia.topology = d.topology;
    VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    vp.viewportCount = 1;
    vp.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    rs.polygonMode = VK_POLYGON_MODE_FILL;
    rs.cullMode = d.cull;
    rs.frontFace = kFrontFace;
    rs.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    ds.depthTestEnable = d.depth != VK_FORMAT_UNDEFINED;
    ds.depthWriteEnable = d.depth != VK_FORMAT_UNDEFINED && d.depth_write;
    ds.depthCompareOp = VK_COMPARE_OP_LESS;
    std::vector<VkPipelineColorBlendAttachmentState> blends(d.colors.size());
    for (auto& b : blends) b.colorWriteMask = 0xF;
    VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    cb.attachmentCount = std::uint32_t(blends.size());
    cb.pAttachments = blends.data();
    const VkDynamicState dynamic[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dy{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dy.dynamicStateCount = 2;
    dy.pDynamicStates = dynamic;
    VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    rendering.colorAttachmentCount = std::uint32_t(d.colors.size());
    rendering.pColorAttachmentFormats = d.colors.data();
    rendering.depthAttachmentFormat = d.depth;
    VkGraphicsPipelineCreateInfo pi{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    pi.pNext = &rendering;
    pi.stageCount = 2;
    pi.pStages = stages;
    pi.pVertexInputState = &vi;
    pi.pInputAssemblyState = &ia;
    pi.pViewportState = &vp;
    pi.pRasterizationState = &rs;
    pi.pMultisampleState = &ms;
    pi.pDepthStencilState = &ds;
    pi.pColorBlendState = &cb;
    pi.pDynamicState = &dy;
    pi.layout = d.layout;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VK_CHECK(vkCreateGraphicsPipelines(ctx.device, VK_NULL_HANDLE, 1, &pi, nullptr, &pipeline));
    return pipeline;
}

VkDescriptorSetLayout make_set_layout(const Context& ctx, std::initializer_list<VkDescriptorType> types) {
    std::vector<VkDescriptorSetLayoutBinding> bindings;
    for (VkDescriptorType t : types)
        bindings.push_back({std::uint32_t(bindings.size()), t, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr});
    VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    li.bindingCount = std::uint32_t(bindings.size());
    li.pBindings = bindings.data();
    VkDescriptorSetLayout layout = VK_NULL_HANDLE;
    VK_CHECK(vkCreateDescriptorSetLayout(ctx.device, &li, nullptr, &layout));
    return layout;
}

VkPipelineLayout make_pipeline_layout(const Context& ctx, VkDescriptorSetLayout set, std::uint32_t push_size,
                                      VkShaderStageFlags push_stages) {
    const VkPushConstantRange range{push_stages, 0, push_size};
    VkPipelineLayoutCreateInfo li{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    li.setLayoutCount = set ? 1 : 0;
    li.pSetLayouts = &set;
    li.pushConstantRangeCount = 1;
    li.pPushConstantRanges = &range;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VK_CHECK(vkCreatePipelineLayout(ctx.device, &li, nullptr, &layout));
    return layout;
}

VkSampler make_sampler(const Context& ctx, VkFilter filter, VkSamplerAddressMode address, bool compare) {
    VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    si.magFilter = filter;
    si.minFilter = filter;
    si.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    si.addressModeU = si.addressModeV = si.addressModeW = address;
    si.compareEnable = compare;
    // Lit when the receiver is no farther from the caster than the nearest occluder.
    si.compareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
    si.maxLod = 0.0f;
    si.borderColor = VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE;
    VkSampler sampler = VK_NULL_HANDLE;
    VK_CHECK(vkCreateSampler(ctx.device, &si, nullptr, &sampler));
    return sampler;
}

}  // namespace

Status Renderer::Impl::create_pipelines() {
    nearest = make_sampler(*ctx, VK_FILTER_NEAREST, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, false);
    linear_repeat = make_sampler(*ctx, VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_REPEAT, false);
    // Linear filtering of a compare sampler gives 2x2 percentage-closer filtering for free.
    shadow_compare = make_sampler(*ctx, VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, true);

    constexpr VkDescriptorType kSampled = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    material_layout = make_set_layout(*ctx, {kSampled});
    // Issue 7 extends this set with the skeleton's buffers (node irradiance, directions, voxel->node map).
    constexpr VkDescriptorType kStorage = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    // 0-3 G-buffer, 4 shadow maps, 5 casters, 6 skeleton header + node values, 7 voxel -> node map.
    lighting_layout = make_set_layout(*ctx, {kSampled, kSampled, kSampled, kSampled, kSampled, kStorage, kStorage, kStorage});
    tonemap_layout = make_set_layout(*ctx, {kSampled});

    const std::uint32_t material_count = std::uint32_t(std::max<std::size_t>(materials.size(), 1));
    const VkDescriptorPoolSize sizes[] = {{kSampled, material_count + 6}, {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 3}};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.maxSets = material_count + 2;
    pi.poolSizeCount = 2;
    pi.pPoolSizes = sizes;
    VK_CHECK(vkCreateDescriptorPool(ctx->device, &pi, nullptr, &pool));
    auto allocate = [&](VkDescriptorSetLayout layout) {
        VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
        ai.descriptorPool = pool;
        ai.descriptorSetCount = 1;
        ai.pSetLayouts = &layout;
        VkDescriptorSet set = VK_NULL_HANDLE;
        VK_CHECK(vkAllocateDescriptorSets(ctx->device, &ai, &set));
        return set;
    };
    for (std::size_t i = 0; i < materials.size(); ++i) material_sets.push_back(allocate(material_layout));
    lighting_set = allocate(lighting_layout);
    tonemap_set = allocate(tonemap_layout);
    // Material textures never change: write their sets once.
    for (std::size_t i = 0; i < materials.size(); ++i) {
        const Image& tex = textures[material_texture[i]];
        VkDescriptorImageInfo info{linear_repeat, tex.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
        VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        w.dstSet = material_sets[i];
        w.descriptorCount = 1;
        w.descriptorType = kSampled;
        w.pImageInfo = &info;
        vkUpdateDescriptorSets(ctx->device, 1, &w, 0, nullptr);
    }

    gbuffer_layout = make_pipeline_layout(*ctx, material_layout, sizeof(gpu::GBufferPush),
                                          VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT);
    shadow_layout = make_pipeline_layout(*ctx, VK_NULL_HANDLE, sizeof(gpu::ShadowPush),
                                         VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT);
    lighting_pipeline_layout = make_pipeline_layout(*ctx, lighting_layout, sizeof(gpu::LightingPush), VK_SHADER_STAGE_FRAGMENT_BIT);
    tonemap_pipeline_layout = make_pipeline_layout(*ctx, tonemap_layout, sizeof(gpu::TonemapPush), VK_SHADER_STAGE_FRAGMENT_BIT);

    std::vector<VkShaderModule> modules;
    auto load = [&](const char* name) -> Result<VkShaderModule> {
        Result<VkShaderModule> m = ctx->load_shader(name);
        if (m) modules.push_back(*m);
        return m;
    };
    auto release = [&] {
        for (VkShaderModule m : modules) vkDestroyShaderModule(ctx->device, m, nullptr);
    };
    Result<VkShaderModule> gv = load("gbuffer.vert"), gf = load("gbuffer.frag"), sv = load("shadow.vert"),
                           sf = load("shadow.frag"), fv = load("fullscreen.vert"), lf = load("lighting.frag"),
                           tf = load("tonemap.frag"), kv = load("skeleton_lines.vert"), kf = load("skeleton_lines.frag");
    for (const Result<VkShaderModule>* r : {&gv, &gf, &sv, &sf, &fv, &lf, &tf, &kv, &kf})
        if (!*r) {
            release();
            return r->error();
        }
    using V = PipelineDesc::Vertices;
    gbuffer_pipeline = make_pipeline(*ctx, {*gv, *gf, V::Full, {kNormalFormat, kAlbedoFormat, kEmissionFormat},
                                            kDepthFormat, VK_CULL_MODE_NONE, gbuffer_layout});
    shadow_pipeline = make_pipeline(*ctx, {*sv, *sf, V::PositionOnly, {}, kShadowFormat, VK_CULL_MODE_NONE, shadow_layout});
    lighting_pipeline = make_pipeline(*ctx, {*fv, *lf, V::None, {kHdrFormat}, VK_FORMAT_UNDEFINED, VK_CULL_MODE_NONE,
                                             lighting_pipeline_layout});
    tonemap_pipeline = make_pipeline(*ctx, {*fv, *tf, V::None, {kLdrFormat}, VK_FORMAT_UNDEFINED, VK_CULL_MODE_NONE,
                                            tonemap_pipeline_layout});
    line_layout = make_pipeline_layout(*ctx, VK_NULL_HANDLE, sizeof(gpu::LinePush), VK_SHADER_STAGE_VERTEX_BIT);
    // Lines over the tone-mapped image, depth-tested against the G-buffer's depth (read only).
    line_pipeline = make_pipeline(*ctx, {*kv, *kf, V::PositionNormal, {kLdrFormat}, kDepthFormat, VK_CULL_MODE_NONE, line_layout,
                                         VK_PRIMITIVE_TOPOLOGY_LINE_LIST, false});
    release();
    // No skeleton yet: an empty one (no lights, every voxel unmapped) gives exactly zero indirect light.
    upload_skeleton(gpu::SkeletonHeader{}, {}, {});
    return Ok{};
}

void Renderer::Impl::upload_skeleton(const gpu::SkeletonHeader& header, std::span<const gpu::NodeLight> nodes,
                                     std::span<const std::uint32_t> map) {
    // The frame in flight (a presenter's) may still read the old buffers and the descriptor set.
    VK_CHECK(vkDeviceWaitIdle(ctx->device));
    // Host-visible and written before the submit that reads them: the submission makes the writes visible.
    const VkDeviceSize node_bytes = sizeof(gpu::SkeletonHeader) + sizeof(gpu::NodeLight) * std::max<std::size_t>(nodes.size(), 1);
    skeleton_nodes = create_buffer(*ctx, node_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
    std::memset(skeleton_nodes.mapped, 0, std::size_t(node_bytes));
    std::memcpy(skeleton_nodes.mapped, &header, sizeof(header));
    if (!nodes.empty())
        std::memcpy(static_cast<std::byte*>(skeleton_nodes.mapped) + sizeof(header), nodes.data(), nodes.size_bytes());
    const VkDeviceSize map_bytes = sizeof(std::uint32_t) * std::max<std::size_t>(map.size(), 1);
    skeleton_map = create_buffer(*ctx, map_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
    std::memset(skeleton_map.mapped, 0xFF, std::size_t(map_bytes));
    if (!map.empty()) std::memcpy(skeleton_map.mapped, map.data(), map.size_bytes());
    const VkDescriptorBufferInfo infos[2] = {{skeleton_nodes.buffer, 0, VK_WHOLE_SIZE}, {skeleton_map.buffer, 0, VK_WHOLE_SIZE}};
    VkWriteDescriptorSet writes[2];
    for (std::uint32_t i = 0; i < 2; ++i) {
        writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        writes[i].dstSet = lighting_set;
        writes[i].dstBinding = 6 + i;
        writes[i].descriptorCount = 1;
        writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        writes[i].pBufferInfo = &infos[i];
    }
    vkUpdateDescriptorSets(ctx->device, 2, writes, 0, nullptr);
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

    const VkDescriptorImageInfo images[5] = {
        {nearest, normal.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        {nearest, albedo.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        {nearest, emission.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        {nearest, depth.view, VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL},
        {shadow_compare, shadow_maps.view, VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL}};
    const VkDescriptorBufferInfo caster_info{caster_buffer.buffer, 0, VK_WHOLE_SIZE};
    const VkDescriptorImageInfo hdr_info{nearest, hdr.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    std::vector<VkWriteDescriptorSet> writes;
    for (std::uint32_t b = 0; b < 6; ++b) {
        VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        w.dstSet = lighting_set;
        w.dstBinding = b;
        w.descriptorCount = 1;
        w.descriptorType = b < 5 ? VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        if (b < 5) w.pImageInfo = &images[b];
        else w.pBufferInfo = &caster_info;
        writes.push_back(w);
    }
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = tonemap_set;
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    w.pImageInfo = &hdr_info;
    writes.push_back(w);
    vkUpdateDescriptorSets(ctx->device, std::uint32_t(writes.size()), writes.data(), 0, nullptr);
}

void Renderer::Impl::stamp(VkCommandBuffer cb, Pass pass, bool end) {
    if (!ctx->timestamps) return;
    vkCmdWriteTimestamp2(cb, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, queries, 2 * pass + (end ? 1 : 0));
    if (end) pass_recorded[pass] = true;
}

namespace {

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

}  // namespace

void Renderer::Impl::record_shadows(VkCommandBuffer cb) {
    constexpr VkPipelineStageFlags2 kDepthStages =
        VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
    // The previous contents were only read by earlier lighting passes: wait for those, then discard.
    const VkImageMemoryBarrier2 to_attachment = image_barrier(
        shadow_maps, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED, kDepthStages,
        VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
        VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL);
    pipeline_barrier(cb, std::span(&to_attachment, 1));
    // Cube faces in Vulkan's (and OpenGL's) face order, with the up vectors that make a face's row 0 the
    // direction the cube-map lookup rules expect (Vulkan spec, "Cube Map Face Selection").
    static const glm::vec3 kDirs[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    static const glm::vec3 kUps[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
    const VkExtent2D face{options.shadow_map_size, options.shadow_map_size};
    vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, shadow_pipeline);
    const VkDeviceSize offset = 0;
    vkCmdBindVertexBuffers(cb, 0, 1, &vertices.buffer, &offset);
    vkCmdBindIndexBuffer(cb, indices.buffer, 0, VK_INDEX_TYPE_UINT32);
    for (std::size_t c = 0; c < casters.size(); ++c) {
        const glm::vec3 pos(casters[c].position_far);
        const float far = casters[c].position_far.w;
        const glm::mat4 proj = glm::perspectiveRH_ZO(glm::radians(90.0f), 1.0f, far * 1e-5f, far);
        for (int f = 0; f < 6; ++f) {
            const VkRenderingAttachmentInfo depth_att = attachment(
                shadow_face_views[6 * c + std::size_t(f)], VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, {.depthStencil = {1.0f, 0}});
            const VkRenderingInfo ri = rendering_info(face, {}, &depth_att);
            vkCmdBeginRendering(cb, &ri);
            set_viewport(cb, face);
            gpu::ShadowPush push{proj * glm::lookAtRH(pos, pos + kDirs[f], kUps[f]), casters[c].position_far};
            vkCmdPushConstants(cb, shadow_layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                               sizeof(push), &push);
            for (const Draw& d : draws) vkCmdDrawIndexed(cb, d.index_count, 1, d.first_index, d.vertex_offset, 0);
            vkCmdEndRendering(cb);
        }
    }
    const VkImageMemoryBarrier2 to_read = image_barrier(
        shadow_maps, VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT, VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
        VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
        VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL);
    pipeline_barrier(cb, std::span(&to_read, 1));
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

std::uint32_t Renderer::caster_count() const { return std::uint32_t(impl_->casters.size()); }

Status Renderer::set_skeleton(const VoxelGrid& grid, const VoxelNodeMap& map, const SkeletonGraph& graph,
                              std::span<const NodeIrradiance* const> lights) {
    const std::uint32_t node_count = graph.node_count();
    if (grid.dims != map.dims || grid.voxel_count() == 0 || !(grid.voxel_size > 0.0))
        return make_error("skeleton: the voxel->node map does not match the grid");
    const std::size_t voxels = grid.voxel_count();
    // Plain uint per voxel: 4 bytes/voxel (64 MiB at 256^3) is simple for the shader; refuse far more.
    if (voxels > (std::size_t(1) << 26)) return make_error("skeleton: grid over 2^26 voxels is too large to upload");
    for (const NodeIrradiance* l : lights)
        if (!l || l->irradiance.size() != node_count || l->direction.size() != node_count)
            return make_error("skeleton: a light's node values do not match the graph's node count");
    std::vector<std::uint32_t> expanded(voxels, SKELGI_NO_NODE);
    for (std::size_t i = 0; i < voxels; ++i) {
        if (grid.solid(i)) continue;  // the lookup skips walls
        const std::uint32_t n = map.node_of(i);
        expanded[i] = n < node_count ? n : SKELGI_NO_NODE;
    }
    std::vector<gpu::NodeLight> nodes;
    nodes.reserve(std::size_t(node_count) * lights.size());
    for (const NodeIrradiance* l : lights)
        for (std::uint32_t n = 0; n < node_count; ++n)
            nodes.push_back({glm::vec4(l->irradiance[n], 0.0f), glm::vec4(l->direction[n], 0.0f)});
    gpu::SkeletonHeader header{};
    header.origin_voxel = glm::vec4(glm::vec3(grid.origin), float(grid.voxel_size));
    header.dims = glm::uvec4(glm::uvec3(grid.dims), node_count);
    header.counts = glm::uvec4(std::uint32_t(lights.size()), 0u, 0u, 0u);
    impl_->upload_skeleton(header, nodes, expanded);

    // Skeleton view: every edge (yellow), and per node a cross of three axis segments (red) whose half
    // length is a quarter of its maximal ball, so node size reads as maxball without hiding the scene.
    std::vector<Vertex> lines;
    const glm::vec3 edge_colour(1.0f, 0.85f, 0.1f), node_colour(1.0f, 0.15f, 0.1f);
    for (const SkeletonGraph::Edge& e : graph.edges) {
        if (e.a >= node_count || e.b >= node_count) return make_error("skeleton: an edge names a missing node");
        lines.push_back({glm::vec3(graph.position[e.a]), edge_colour, glm::vec2(0.0f)});
        lines.push_back({glm::vec3(graph.position[e.b]), edge_colour, glm::vec2(0.0f)});
    }
    for (std::uint32_t n = 0; n < node_count; ++n) {
        const glm::vec3 c(graph.position[n]);
        const float r = 0.25f * float(n < graph.maxball.size() ? graph.maxball[n] : grid.voxel_size);
        for (int axis = 0; axis < 3; ++axis) {
            glm::vec3 d(0.0f);
            d[axis] = r;
            lines.push_back({c - d, node_colour, glm::vec2(0.0f)});
            lines.push_back({c + d, node_colour, glm::vec2(0.0f)});
        }
    }
    impl_->skeleton_line_vertices = std::uint32_t(lines.size());
    impl_->skeleton_lines = lines.empty() ? Buffer{}
                                          : create_buffer_with_data(*impl_->ctx, std::as_bytes(std::span(lines)),
                                                                    VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    return Ok{};
}

void Renderer::clear_skeleton() {
    impl_->upload_skeleton(gpu::SkeletonHeader{}, {}, {});
    impl_->skeleton_lines = Buffer{};
    impl_->skeleton_line_vertices = 0;
}
const Image& Renderer::output() const { return impl_->ldr; }

Status Renderer::prepare(const RenderSettings& settings) {
    const std::uint32_t max_side = impl_->ctx->properties.limits.maxImageDimension2D;
    if (settings.width < 1 || settings.height < 1 || settings.width > max_side || settings.height > max_side)
        return make_error("image size " + std::to_string(settings.width) + "x" + std::to_string(settings.height) +
                          ": each side must be 1.." + std::to_string(max_side));
    // Per pixel: depth 4 + normal, albedo, emission 8 each + HDR 16 + 8-bit 4, and the two readback copies 20.
    constexpr std::uint64_t kBytesPerPixel = 4 + 3 * 8 + 16 + 4 + 20;
    constexpr std::uint64_t kTargetBudget = 2ull << 30;
    const std::uint64_t target_bytes = std::uint64_t(settings.width) * settings.height * kBytesPerPixel;
    if (target_bytes > kTargetBudget)
        return make_error("image size " + std::to_string(settings.width) + "x" + std::to_string(settings.height) +
                          ": its render targets would need " + std::to_string(target_bytes >> 20) +
                          " MiB, over the " + std::to_string(kTargetBudget >> 20) + " MiB limit");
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

    m.pass_recorded.fill(false);
    if (m.ctx->timestamps) vkCmdResetQueryPool(cb, m.queries, 0, 2 * kPassCount);
    if (m.shadows_dirty) {
        m.stamp(cb, kShadowPass, false);
        if (m.casters.empty()) {
            // Nothing to render, but the lighting set still names the image in its read-only layout.
            const VkImageMemoryBarrier2 b = image_barrier(m.shadow_maps, VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE,
                                                          VK_IMAGE_LAYOUT_UNDEFINED, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                                                          VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
                                                          VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL);
            pipeline_barrier(cb, std::span(&b, 1));
        } else {
            m.record_shadows(cb);
        }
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
        vkCmdBindVertexBuffers(cb, 0, 1, &m.vertices.buffer, &offset);
        vkCmdBindIndexBuffer(cb, m.indices.buffer, 0, VK_INDEX_TYPE_UINT32);
        for (const Draw& d : m.draws) {
            gpu::GBufferPush push = m.materials[d.material];
            push.view_proj = cam->view_proj;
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
        vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, m.lighting_pipeline);
        vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, m.lighting_pipeline_layout, 0, 1, &m.lighting_set, 0, nullptr);
        gpu::LightingPush push{};
        push.inverse_view_proj = glm::inverse(cam->view_proj);
        push.eye = glm::vec4(cam->eye, m.bounds.empty() ? 1.0f : farthest_corner(m.bounds, cam->eye));
        push.info = glm::uvec4(std::uint32_t(settings.view), std::uint32_t(m.casters.size()),
                               settings.smooth_indirect ? SKELGI_LIGHTING_SMOOTH : 0u, 0u);
        // The legend strip is 1/16 of the image height (at least 8 px) at the bottom of the irradiance view.
        push.params = glm::vec4(settings.irradiance_log10_min, settings.irradiance_log10_max,
                                float(std::max(8u, m.extent.height / 16u)), 0.0f);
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
    if (settings.view == View::Skeleton && m.skeleton_line_vertices > 0) {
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
        vkCmdBindVertexBuffers(cb, 0, 1, &m.skeleton_lines.buffer, &offset);
        const gpu::LinePush push{cam->view_proj};
        vkCmdPushConstants(cb, m.line_layout, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(push), &push);
        vkCmdDraw(cb, m.skeleton_line_vertices, 1, 0, 0);
        vkCmdEndRendering(cb);
    }
    m.stamp(cb, kTonemapPass, true);

    const VkImageMemoryBarrier2 b[2] = {
        image_barrier(m.ldr, kColorOut, kColorWrite, kColorAtt, kTransfer, VK_ACCESS_2_TRANSFER_READ_BIT,
                      VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL),
        image_barrier(m.hdr, kFragment, VK_ACCESS_2_NONE, kReadOnly, VK_PIPELINE_STAGE_2_COPY_BIT,
                      VK_ACCESS_2_TRANSFER_READ_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL)};
    pipeline_barrier(cb, b);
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

Result<RenderedImage> Renderer::render(const Camera& camera, const RenderSettings& settings) {
    Impl& m = *impl_;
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
    return out;
}

}  // namespace skelgi::vk
