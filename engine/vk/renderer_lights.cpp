// Shadow casters (points with a cube shadow map each: point and spot lights, samples of area lights; suns
// with an orthographic map each), their shadow maps, and replacing the lights between frames
// (docs/rendering.md, "Direct light").
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include <glm/gtc/matrix_transform.hpp>

#include "engine/vk/check.h"
#include "engine/vk/renderer_impl.h"

namespace skelgi::vk {
namespace {

float radical_inverse_2(std::uint32_t bits) {
    bits = (bits << 16u) | (bits >> 16u);
    bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
    bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
    bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
    bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
    return float(double(bits) * 2.3283064365386963e-10);
}

}  // namespace

Result<std::vector<gpu::ShadowCaster>> shadow_casters(const Scene& scene, std::span<const Light> lights,
                                                      const RendererOptions& options) {
    std::vector<gpu::ShadowCaster> casters;
    const Aabb bounds = scene.bounds();
    std::uint32_t suns = 0;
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
    for (const Light& l : lights) {
        if (!finite(l.intensity) || !finite(l.position) || !finite(l.direction) || !std::isfinite(l.inner_cone) ||
            !std::isfinite(l.outer_cone))
            return make_error("light " + l.name + ": position, intensity, direction and cones must be finite");
        if (l.intensity.x < 0.0f || l.intensity.y < 0.0f || l.intensity.z < 0.0f)
            return make_error("light " + l.name + ": negative intensity");
        if (l.type == LightType::Directional) {
            if (!(glm::length(l.direction) > 0.0f)) return make_error("light " + l.name + ": sun direction is zero");
            gpu::ShadowCaster c{};
            const glm::vec3 centre = bounds.empty() ? glm::vec3(0.0f) : glm::vec3(0.5 * (bounds.min + bounds.max));
            const float radius = bounds.empty() ? 1.0f : float(0.5 * glm::length(bounds.max - bounds.min)) * 1.01f + 1e-3f;
            c.position_far = glm::vec4(centre, radius);
            c.intensity = glm::vec4(l.intensity, SKELGI_CASTER_SUN);
            c.axis = glm::vec4(glm::normalize(l.direction), 0.0f);
            // 1.5 texels of the map, which spans 2 R / SKELGI_SUN_MAP_FILL.
            const float texel = 2.0f * radius / float(SKELGI_SUN_MAP_FILL) / float(std::max(options.sun_map_size, 1u));
            c.params = glm::vec4(0.0f, 1.5f * texel, float(suns++), 0.0f);
            casters.push_back(c);
        } else if (l.type == LightType::Point) {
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

void Renderer::Impl::record_shadows(VkCommandBuffer cb) {
    constexpr VkPipelineStageFlags2 kDepthStages =
        VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
    // The previous contents were only read by earlier lighting passes: wait for those, then discard.
    const std::vector<gpu::ShadowCaster>& casters = data->casters;
    const ShadowMaps& maps = *data->shadow_maps;
    const ShadowMaps& sun_maps = *data->sun_maps;
    auto to_attachment = [&](const Image& image) {
        return image_barrier(image, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED,
                             kDepthStages,
                             VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                             VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL);
    };
    const VkImageMemoryBarrier2 to_attachments[2] = {to_attachment(maps.image), to_attachment(sun_maps.image)};
    pipeline_barrier(cb, std::span(to_attachments, 2));
    // Cube faces in Vulkan's (and OpenGL's) face order, with the up vectors that make a face's row 0 the
    // direction the cube-map lookup rules expect (Vulkan spec, "Cube Map Face Selection").
    static const glm::vec3 kDirs[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    static const glm::vec3 kUps[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
    const VkExtent2D face{options.shadow_map_size, options.shadow_map_size};
    vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, shadow_pipeline);
    const VkDeviceSize offset = 0;
    vkCmdBindVertexBuffers(cb, 0, 1, &data->vertices->buffer, &offset);
    vkCmdBindIndexBuffer(cb, indices.buffer, 0, VK_INDEX_TYPE_UINT32);
    auto draw_all = [&](gpu::ShadowPush& push) {
        for (const Draw& d : draws) {
            // The material's set only for its texture's alpha (cut-out surfaces cast no shadow where cut).
            push.alpha = d.alpha;
            vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, shadow_layout, 0, 1, &material_sets[d.material],
                                    0, nullptr);
            vkCmdPushConstants(cb, shadow_layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                               sizeof(push), &push);
            vkCmdDrawIndexed(cb, d.index_count, 1, d.first_index, d.vertex_offset, 0);
        }
    };
    for (std::size_t c = 0; c < casters.size(); ++c) {
        if (casters[c].intensity.w == SKELGI_CASTER_SUN) {
            // Orthographic along the sun: clip = ((p - centre) . right / w, (p - centre) . up / w,
            // ((p - centre) . axis + R) / 2R), w = R / SKELGI_SUN_MAP_FILL, as the lighting pass reads it.
            const glm::vec3 centre(casters[c].position_far), axis(casters[c].axis);
            const float radius = casters[c].position_far.w, half_width = radius / float(SKELGI_SUN_MAP_FILL);
            const glm::vec3 right = gpu::sun_map_right(axis), up = glm::cross(right, axis);
            glm::mat4 m(0.0f);
            for (int j = 0; j < 3; ++j) {
                m[j][0] = right[j] / half_width;
                m[j][1] = up[j] / half_width;
                m[j][2] = axis[j] / (2.0f * radius);
            }
            m[3] = glm::vec4(-glm::dot(right, centre) / half_width, -glm::dot(up, centre) / half_width,
                             (radius - glm::dot(axis, centre)) / (2.0f * radius), 1.0f);
            const VkExtent2D map{options.sun_map_size, options.sun_map_size};
            const VkRenderingAttachmentInfo depth_att =
                attachment(sun_maps.faces[std::size_t(casters[c].params.z)], VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                           {.depthStencil = {1.0f, 0}});
            const VkRenderingInfo ri = rendering_info(map, {}, &depth_att);
            vkCmdBeginRendering(cb, &ri);
            set_viewport(cb, map);
            gpu::ShadowPush push{m, glm::vec4(centre, 0.0f), {}};
            draw_all(push);
            vkCmdEndRendering(cb);
            continue;
        }
        const glm::vec3 pos(casters[c].position_far);
        const float far = casters[c].position_far.w;
        const glm::mat4 proj = glm::perspectiveRH_ZO(glm::radians(90.0f), 1.0f, far * 1e-5f, far);
        for (int f = 0; f < 6; ++f) {
            const VkRenderingAttachmentInfo depth_att = attachment(
                maps.faces[6 * c + std::size_t(f)], VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, {.depthStencil = {1.0f, 0}});
            const VkRenderingInfo ri = rendering_info(face, {}, &depth_att);
            vkCmdBeginRendering(cb, &ri);
            set_viewport(cb, face);
            gpu::ShadowPush push{proj * glm::lookAtRH(pos, pos + kDirs[f], kUps[f]), casters[c].position_far, {}};
            draw_all(push);
            vkCmdEndRendering(cb);
        }
    }
    auto to_read = [&](const Image& image) {
        return image_barrier(image, VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT, VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                             VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                             VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL);
    };
    const VkImageMemoryBarrier2 to_reads[2] = {to_read(maps.image), to_read(sun_maps.image)};
    pipeline_barrier(cb, std::span(to_reads, 2));
}

Result<std::vector<gpu::ShadowCaster>> shadow_casters(const Scene& scene, const RendererOptions& options) {
    return shadow_casters(scene, scene.lights, options);
}

ShadowMaps::~ShadowMaps() {
    for (VkImageView v : faces) vkDestroyImageView(image.device, v, nullptr);
}

Status Renderer::Impl::publish_casters(std::vector<gpu::ShadowCaster> list) {
    const std::uint32_t cube_count = std::max<std::uint32_t>(std::uint32_t(list.size()), 1u);
    if (6u * cube_count > ctx->properties.limits.maxImageArrayLayers)
        return make_error(std::to_string(list.size()) +
                          " shadow casters exceed the device's image layers; lower the area light samples");
    auto next = data ? std::make_shared<FrameData>(*data) : std::make_shared<FrameData>();
    // A new buffer each time, never a write into one a frame in flight may read (it is 64 bytes a caster).
    auto buffer = std::make_shared<Buffer>(
        create_buffer(*ctx, sizeof(gpu::ShadowCaster) * cube_count, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true));
    if (!list.empty()) std::memcpy(buffer->mapped, list.data(), sizeof(gpu::ShadowCaster) * list.size());
    next->caster_buffer = std::move(buffer);
    // Same count: the same cube maps, re-rendered by the next frame after the GPU's earlier reads of them
    // (record_shadows' barrier). A new count: new maps; the old ones live as long as a frame uses them.
    if (!next->shadow_maps || next->shadow_maps->count != cube_count) {
        auto maps = std::make_shared<ShadowMaps>();
        maps->count = cube_count;
        maps->image = create_image(*ctx, {kShadowFormat, {options.shadow_map_size, options.shadow_map_size},
                                          6u * cube_count,
                                          VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT, true});
        for (std::uint32_t layer = 0; layer < 6u * cube_count; ++layer)
            maps->faces.push_back(create_layer_view(*ctx, maps->image, layer));
        next->shadow_maps = std::move(maps);
    }
    std::uint32_t suns = 0;
    for (const gpu::ShadowCaster& c : list) suns += c.intensity.w == SKELGI_CASTER_SUN ? 1u : 0u;
    if (!next->sun_maps || next->sun_maps->count != suns) {
        // Without a sun the binding still needs an image: one texel, never drawn into or read.
        auto maps = std::make_shared<ShadowMaps>();
        maps->count = suns;
        const std::uint32_t sun_layers = std::max(suns, 1u), side = suns > 0 ? options.sun_map_size : 1u;
        maps->image = create_image(*ctx, {kShadowFormat, {side, side}, sun_layers,
                                          VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT, false, true});
        for (std::uint32_t layer = 0; layer < sun_layers; ++layer) maps->faces.push_back(create_layer_view(*ctx, maps->image, layer));
        next->sun_maps = std::move(maps);
    }
    next->casters = std::move(list);
    data = std::move(next);
    shadows_dirty = true;
    return Ok{};
}

Status Renderer::set_lights(std::span<const Light> lights) {
    Result<std::vector<gpu::ShadowCaster>> list = shadow_casters(impl_->geometry, lights, impl_->options);
    if (!list) return list.error();
    return impl_->publish_casters(std::move(list).value());
}

Status Renderer::set_mesh_vertices(std::uint32_t mesh, std::span<const glm::vec3> positions,
                                   std::span<const glm::vec3> normals) {
    Impl& m = *impl_;
    if (mesh >= m.geometry.meshes.size())
        return make_error("mesh " + std::to_string(mesh) + " does not exist (the scene has " +
                          std::to_string(m.geometry.meshes.size()) + ")");
    Mesh& target = m.geometry.meshes[mesh];
    if (positions.size() != target.positions.size() || normals.size() != target.positions.size())
        return make_error("mesh " + target.name + ": " + std::to_string(positions.size()) + " positions and " +
                          std::to_string(normals.size()) + " normals for its " + std::to_string(target.positions.size()) +
                          " vertices");
    for (std::size_t v = 0; v < positions.size(); ++v)
        if (!finite(positions[v]) || !finite(normals[v]))
            return make_error("mesh " + target.name + ": vertex " + std::to_string(v) + " is not finite");
    target.positions.assign(positions.begin(), positions.end());
    target.normals.assign(normals.begin(), normals.end());
    if (!target.indices.empty()) {  // drawn: a new buffer from the meshes as they now are
        auto next = std::make_shared<FrameData>(*m.data);
        next->vertices = vertex_buffer(*m.ctx, m.geometry.meshes);
        m.data = std::move(next);
    }
    m.bounds = m.geometry.bounds();
    m.shadows_dirty = true;
    return Ok{};
}

std::uint32_t Renderer::caster_count() const { return std::uint32_t(impl_->data->casters.size()); }

}  // namespace skelgi::vk
