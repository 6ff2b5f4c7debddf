// The skeleton's indirect light on the GPU: the lookup map and the per-node light terms (docs/rendering.md,
// "Indirect light"), and the skeleton view's lines. Each upload makes new buffers and publishes them for the
// next recorded frame; the frame in flight keeps its own (renderer_impl.h, FrameData).
#include <algorithm>
#include <cstring>

#include "vk/check.h"
#include "vk/renderer_impl.h"

namespace skelgi::vk {

void Renderer::Impl::publish_skeleton(const gpu::SkeletonHeader& header, std::span<const gpu::NodeLight> nodes,
                                      std::span<const std::uint32_t> map) {
    // Host-visible and written before the submit that reads them: the submission makes the writes visible.
    const VkDeviceSize node_bytes = sizeof(gpu::SkeletonHeader) + sizeof(gpu::NodeLight) * std::max<std::size_t>(nodes.size(), 1);
    auto node_buffer = std::make_shared<Buffer>(create_buffer(*ctx, node_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true));
    std::memset(node_buffer->mapped, 0, std::size_t(node_bytes));
    std::memcpy(node_buffer->mapped, &header, sizeof(header));
    if (!nodes.empty())
        std::memcpy(static_cast<std::byte*>(node_buffer->mapped) + sizeof(header), nodes.data(), nodes.size_bytes());
    const VkDeviceSize map_bytes = sizeof(std::uint32_t) * std::max<std::size_t>(map.size(), 1);
    auto map_buffer = std::make_shared<Buffer>(create_buffer(*ctx, map_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true));
    std::memset(map_buffer->mapped, 0xFF, std::size_t(map_bytes));
    if (!map.empty()) std::memcpy(map_buffer->mapped, map.data(), map.size_bytes());
    auto next = std::make_shared<FrameData>(*data);
    next->skeleton_nodes = std::move(node_buffer);
    next->skeleton_map = std::move(map_buffer);
    data = std::move(next);
}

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
    impl_->publish_skeleton(header, nodes, expanded);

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
    auto next = std::make_shared<FrameData>(*impl_->data);
    next->skeleton_line_vertices = std::uint32_t(lines.size());
    next->skeleton_lines = lines.empty() ? nullptr
                                         : std::make_shared<Buffer>(create_buffer_with_data(
                                               *impl_->ctx, std::as_bytes(std::span(lines)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT));
    impl_->data = std::move(next);
    return Ok{};
}

void Renderer::clear_skeleton() {
    impl_->publish_skeleton(gpu::SkeletonHeader{}, {}, {});
    auto next = std::make_shared<FrameData>(*impl_->data);
    next->skeleton_lines = nullptr;
    next->skeleton_line_vertices = 0;
    impl_->data = std::move(next);
}

}  // namespace skelgi::vk
