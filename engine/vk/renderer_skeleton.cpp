// The skeleton's indirect light on the GPU: the lookup field and the per-node light terms (docs/rendering.md,
// "Indirect light"; engine/pipeline/indirect_lookup.h), and the skeleton and direction views' lines. Each upload
// makes new buffers and publishes them for the next recorded frame; the frame in flight keeps its own
// (renderer_impl.h, FrameData). Only what changed is rebuilt: set_skeleton_lights keeps the field unless the
// set of lit nodes changed.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "engine/pipeline/indirect_lookup.h"
#include "engine/vk/check.h"
#include "engine/vk/renderer_impl.h"

namespace skelgi::vk {
namespace {

// A host-visible buffer holding bytes (written once, before any submit that reads it).
std::shared_ptr<const Buffer> host_buffer(const Context& ctx, std::span<const std::byte> bytes, VkBufferUsageFlags usage) {
    auto b = std::make_shared<Buffer>(create_buffer(ctx, std::max<VkDeviceSize>(bytes.size(), 16), usage, true));
    std::memset(b->mapped, 0, std::size_t(b->size));
    if (!bytes.empty()) std::memcpy(b->mapped, bytes.data(), bytes.size());
    return b;
}

// False colour of the irradiance view (shaders/lighting.frag false_colour) for t in [0, 1].
glm::vec3 false_colour(float t) {
    t = std::clamp(t, 0.0f, 1.0f) * 4.0f;
    return glm::clamp(glm::vec3(t - 2.0f, t < 2.0f ? t : 4.0f - t, 2.0f - t), 0.0f, 1.0f);
}

}  // namespace

void Renderer::Impl::publish_skeleton_terms() {
    gpu::SkeletonHeader header{};
    header.origin_voxel = glm::vec4(skeleton.origin, skeleton.voxel);
    header.dims = glm::uvec4(glm::uvec3(skeleton.grid.dims), std::uint32_t(skeleton.terms.size()));
    header.counts = glm::uvec4(skeleton.light_count, 0u, 0u, 0u);
    std::vector<std::byte> bytes(sizeof(header) + sizeof(gpu::NodeTerm) * skeleton.terms.size());
    std::memcpy(bytes.data(), &header, sizeof(header));
    if (!skeleton.terms.empty())
        std::memcpy(bytes.data() + sizeof(header), skeleton.terms.data(), sizeof(gpu::NodeTerm) * skeleton.terms.size());
    auto next = std::make_shared<FrameData>(*data);
    next->skeleton_nodes = host_buffer(*ctx, bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    // Direction view: per lit node an arrow towards where its light comes from (node_directions), as long
    // as its maximal ball, coloured by log10 of the node's indirect irradiance on a surface facing that way on
    // the irradiance view's default scale (-2..2).
    std::vector<Vertex> arrows;
    for (std::size_t k = 0; k < skeleton.terms.size() && k < skeleton.positions.size() && k < skeleton.direction.size(); ++k) {
        const gpu::NodeTerm& t = skeleton.terms[k];
        if (!(glm::length(skeleton.direction[k]) > 0.0f)) continue;
        const glm::vec3 d = skeleton.direction[k];
        const glm::vec3 e = node_term_value(t, d);
        const float mean = (e.x + e.y + e.z) / 3.0f;
        if (!(mean > 0.0f)) continue;
        const glm::vec3 colour = false_colour((std::log10(mean) + 2.0f) / 4.0f);
        const glm::vec3 from = skeleton.positions[k], to = from + d * skeleton.maxball[k];
        // Head: two strokes back from the tip at 25 degrees, a quarter of the length.
        glm::vec3 side = glm::cross(d, std::abs(d.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0));
        side = glm::normalize(side);
        const float head = 0.25f * skeleton.maxball[k];
        for (const glm::vec3& p : {from, to, to, to - head * (0.906f * d + 0.423f * side), to,
                                   to - head * (0.906f * d - 0.423f * side)})
            arrows.push_back({p, colour, glm::vec2(0.0f)});
    }
    next->direction_line_vertices = std::uint32_t(arrows.size());
    next->direction_lines = arrows.empty() ? nullptr
                                           : host_buffer(*ctx, std::as_bytes(std::span(arrows)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    data = std::move(next);
}

void Renderer::Impl::publish_skeleton_field() {
    publish_skeleton_field(lookup_field(skeleton.grid, skeleton.voxel_node));
}

void Renderer::Impl::publish_skeleton_field(std::span<const gpu::LookupCell> field) {
    auto next = std::make_shared<FrameData>(*data);
    next->skeleton_map = host_buffer(*ctx, std::as_bytes(field), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    data = std::move(next);
}

Status Renderer::Impl::set_terms(std::span<const NodeIrradiance* const> lights) {
    const std::uint32_t node_count = std::uint32_t(skeleton.positions.size());
    for (const NodeIrradiance* l : lights)
        if (!l || l->irradiance.size() != node_count || l->direction.size() != node_count)
            return make_error("skeleton: a light's node values do not match the graph's node count");
    skeleton.terms = node_terms(node_count, lights);
    skeleton.direction = node_directions(node_count, lights);
    skeleton.light_count = std::uint32_t(lights.size());
    publish_skeleton_terms();  // the lookup field does not depend on the lights
    return Ok{};
}

Result<std::shared_ptr<const PreparedSkeleton>> Renderer::prepare_skeleton(const VoxelGrid& grid, const VoxelNodeMap& map,
                                                                          const SkeletonGraph& graph,
                                                                          std::span<const NodeIrradiance* const> lights) {
    const std::uint32_t node_count = graph.node_count();
    if (grid.dims != map.dims || grid.voxel_count() == 0 || !(grid.voxel_size > 0.0))
        return make_error("skeleton: the voxel->node map does not match the grid");
    // 8 bytes a voxel (128 MiB at 256^3): refuse more.
    if (grid.voxel_count() > (std::size_t(1) << 24)) return make_error("skeleton: grid over 2^24 voxels is too large to upload");
    for (const NodeIrradiance* l : lights)
        if (!l || l->irradiance.size() != node_count || l->direction.size() != node_count)
            return make_error("skeleton: a light's node values do not match the graph's node count");
    for (const SkeletonGraph::Edge& e : graph.edges)
        if (e.a >= node_count || e.b >= node_count) return make_error("skeleton: an edge names a missing node");
    auto out = std::make_shared<PreparedSkeleton>();
    SkeletonState& s = out->state;
    s.grid = grid;
    s.origin = glm::vec3(grid.origin);
    s.voxel = float(grid.voxel_size);
    s.voxel_node = void_voxel_nodes(grid, map, graph);
    s.positions.resize(node_count);
    s.maxball.resize(node_count);
    for (std::uint32_t n = 0; n < node_count; ++n) {
        s.positions[n] = glm::vec3(graph.position[n]);
        s.maxball[n] = float(n < graph.maxball.size() ? graph.maxball[n] : grid.voxel_size);
    }
    s.terms = node_terms(node_count, lights);
    s.direction = node_directions(node_count, lights);
    s.light_count = std::uint32_t(lights.size());
    out->field = lookup_field(grid, s.voxel_node);

    // Skeleton view: every edge (yellow), and per node a cross of three axis segments (red) whose half
    // length is a quarter of its maximal ball, so node size reads as maxball without hiding the scene.
    const glm::vec3 edge_colour(1.0f, 0.85f, 0.1f), node_colour(1.0f, 0.15f, 0.1f);
    for (const SkeletonGraph::Edge& e : graph.edges) {
        out->lines.push_back({glm::vec3(graph.position[e.a]), edge_colour, glm::vec2(0.0f)});
        out->lines.push_back({glm::vec3(graph.position[e.b]), edge_colour, glm::vec2(0.0f)});
    }
    for (std::uint32_t n = 0; n < node_count; ++n) {
        const glm::vec3 c = s.positions[n];
        const float r = 0.25f * s.maxball[n];
        for (int axis = 0; axis < 3; ++axis) {
            glm::vec3 d(0.0f);
            d[axis] = r;
            out->lines.push_back({c - d, node_colour, glm::vec2(0.0f)});
            out->lines.push_back({c + d, node_colour, glm::vec2(0.0f)});
        }
    }
    return std::shared_ptr<const PreparedSkeleton>(std::move(out));
}

Status Renderer::set_skeleton(const PreparedSkeleton& prepared) {
    Impl& m = *impl_;
    m.skeleton = prepared.state;
    m.publish_skeleton_terms();
    m.publish_skeleton_field(prepared.field);
    auto next = std::make_shared<FrameData>(*m.data);
    next->skeleton_line_vertices = std::uint32_t(prepared.lines.size());
    next->skeleton_lines = prepared.lines.empty()
                               ? nullptr
                               : host_buffer(*m.ctx, std::as_bytes(std::span(prepared.lines)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    m.data = std::move(next);
    m.has_skeleton = true;
    return Ok{};
}

Status Renderer::set_skeleton(const VoxelGrid& grid, const VoxelNodeMap& map, const SkeletonGraph& graph,
                              std::span<const NodeIrradiance* const> lights) {
    Result<std::shared_ptr<const PreparedSkeleton>> prepared = prepare_skeleton(grid, map, graph, lights);
    if (!prepared) return prepared.error();
    return set_skeleton(**prepared);
}

Status Renderer::set_skeleton_lights(std::span<const NodeIrradiance* const> lights) {
    if (!impl_->has_skeleton) return make_error("skeleton: set_skeleton_lights before set_skeleton");
    return impl_->set_terms(lights);
}

void Renderer::clear_skeleton() {
    Impl& m = *impl_;
    m.skeleton = {};
    m.has_skeleton = false;
    m.publish_skeleton_terms();
    m.publish_skeleton_field();
    auto next = std::make_shared<FrameData>(*m.data);
    next->skeleton_lines = nullptr;
    next->skeleton_line_vertices = 0;
    m.data = std::move(next);
}

}  // namespace skelgi::vk
