// Pipelines, samplers, descriptor set layouts and the lighting pass's double-buffered descriptor sets.
#include <algorithm>
#include <cstddef>
#include <vector>

#include "engine/vk/check.h"
#include "engine/vk/renderer_impl.h"

namespace skelgi::vk {
namespace {

struct PipelineDesc {
    VkShaderModule vert = VK_NULL_HANDLE, frag = VK_NULL_HANDLE;
    enum class Vertices { None, PositionOnly, PositionNormal, PositionUv, Full } vertices = Vertices::None;
    std::vector<VkFormat> colors;
    VkFormat depth = VK_FORMAT_UNDEFINED;
    VkCullModeFlags cull = VK_CULL_MODE_NONE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkPrimitiveTopology topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    bool depth_write = true;  // with a depth format: test and write (false: test only)
    const VkSpecializationInfo* frag_constants = nullptr;
};

VkPipeline make_pipeline(const Context& ctx, const PipelineDesc& d) {
    const VkPipelineShaderStageCreateInfo stages[2] = {
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT, d.vert, "main", nullptr},
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT, d.frag, "main",
         d.frag_constants}};
    const VkVertexInputBindingDescription binding{0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX};
    const VkVertexInputAttributeDescription attributes[3] = {
        {0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, position)},
        {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(Vertex, normal)},
        {2, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(Vertex, uv)}};
    const VkVertexInputAttributeDescription position_uv[2] = {attributes[0], attributes[2]};
    VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    if (d.vertices != PipelineDesc::Vertices::None) {
        vi.vertexBindingDescriptionCount = 1;
        vi.pVertexBindingDescriptions = &binding;
        vi.vertexAttributeDescriptionCount = d.vertices == PipelineDesc::Vertices::Full             ? 3
                                             : d.vertices == PipelineDesc::Vertices::PositionNormal ? 2
                                             : d.vertices == PipelineDesc::Vertices::PositionUv     ? 2
                                                                                                    : 1;
        vi.pVertexAttributeDescriptions = attributes;
        if (d.vertices == PipelineDesc::Vertices::PositionUv) vi.pVertexAttributeDescriptions = position_uv;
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
    constexpr VkDescriptorType kStorage = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    // 0-3 G-buffer, 4 shadow maps, 5 casters, 6 skeleton header + node values, 7 voxel -> node map, 8 sun maps.
    lighting_layout =
        make_set_layout(*ctx, {kSampled, kSampled, kSampled, kSampled, kSampled, kStorage, kStorage, kStorage, kSampled});
    tonemap_layout = make_set_layout(*ctx, {kSampled});

    const std::uint32_t material_count = std::uint32_t(std::max<std::size_t>(materials.size(), 1));
    // Two lighting sets (6 images, 3 buffers each: DescriptorSlot), one tone-map set, one set per material.
    const VkDescriptorPoolSize sizes[] = {{kSampled, material_count + 2 * 6 + 1}, {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2 * 3}};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.maxSets = material_count + 3;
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
    for (DescriptorSlot& slot : slots) slot.set = allocate(lighting_layout);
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
    shadow_layout = make_pipeline_layout(*ctx, material_layout, sizeof(gpu::ShadowPush),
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
    // Kept for the lighting pipelines, made per view on first use.
    fullscreen_vert = *fv;
    lighting_frag = *lf;
    std::erase_if(modules, [&](VkShaderModule m) { return m == fullscreen_vert || m == lighting_frag; });
    using V = PipelineDesc::Vertices;
    gbuffer_pipeline = make_pipeline(*ctx, {*gv, *gf, V::Full, {kNormalFormat, kAlbedoFormat, kEmissionFormat},
                                            kDepthFormat, VK_CULL_MODE_NONE, gbuffer_layout});
    shadow_pipeline = make_pipeline(*ctx, {*sv, *sf, V::PositionUv, {}, kShadowFormat, VK_CULL_MODE_NONE, shadow_layout});
    tonemap_pipeline = make_pipeline(*ctx, {*fv, *tf, V::None, {kLdrFormat}, VK_FORMAT_UNDEFINED, VK_CULL_MODE_NONE,
                                            tonemap_pipeline_layout});
    line_layout = make_pipeline_layout(*ctx, VK_NULL_HANDLE, sizeof(gpu::LinePush), VK_SHADER_STAGE_VERTEX_BIT);
    // Lines over the tone-mapped image, depth-tested against the G-buffer's depth (read only).
    line_pipeline = make_pipeline(*ctx, {*kv, *kf, V::PositionNormal, {kLdrFormat}, kDepthFormat, VK_CULL_MODE_NONE, line_layout,
                                         VK_PRIMITIVE_TOPOLOGY_LINE_LIST, false});
    release();
    // No skeleton yet: an empty one (no lights, every voxel unmapped) gives exactly zero indirect light.
    publish_skeleton_terms();
    publish_skeleton_field();
    return Ok{};
}

VkPipeline Renderer::Impl::lighting_pipeline(View view) {
    const std::size_t i = std::size_t(view);
    if (lighting_pipelines[i] != VK_NULL_HANDLE) return lighting_pipelines[i];
    const std::uint32_t id = std::uint32_t(view);  // SKELGI_VIEW_* in gpu_types.h
    const VkSpecializationMapEntry entry{0, 0, sizeof(id)};
    const VkSpecializationInfo constants{1, &entry, sizeof(id), &id};
    PipelineDesc d{fullscreen_vert, lighting_frag, PipelineDesc::Vertices::None, {kHdrFormat}, VK_FORMAT_UNDEFINED,
                   VK_CULL_MODE_NONE, lighting_pipeline_layout};
    d.frag_constants = &constants;
    lighting_pipelines[i] = make_pipeline(*ctx, d);
    return lighting_pipelines[i];
}

VkDescriptorSet Renderer::Impl::lighting_set_for_frame() {
    DescriptorSlot* slot = &slots[last_slot];
    if (slot->data == data && slot->targets_version == targets_version) return slot->set;
    // The previous frame may still be in flight with its slot; the other one is free (at most one frame in
    // flight), and dropping its old FrameData releases what only the frame before used.
    last_slot = 1 - last_slot;
    slot = &slots[last_slot];
    const VkDescriptorImageInfo images[6] = {
        {nearest, normal.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        {nearest, albedo.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        {nearest, emission.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
        {nearest, depth.view, VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL},
        {shadow_compare, data->shadow_maps->image.view, VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL},
        {shadow_compare, data->sun_maps->image.view, VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL}};
    const VkDescriptorBufferInfo buffers[3] = {{data->caster_buffer->buffer, 0, VK_WHOLE_SIZE},
                                               {data->skeleton_nodes->buffer, 0, VK_WHOLE_SIZE},
                                               {data->skeleton_map->buffer, 0, VK_WHOLE_SIZE}};
    std::array<VkWriteDescriptorSet, 9> writes{};
    for (std::uint32_t b = 0; b < 9; ++b) {
        VkWriteDescriptorSet& w = writes[b];
        w = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        w.dstSet = slot->set;
        w.dstBinding = b;
        w.descriptorCount = 1;
        const bool image = b < 5 || b == 8;
        w.descriptorType = image ? VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        if (image) w.pImageInfo = &images[b < 5 ? b : 5];
        else w.pBufferInfo = &buffers[b - 5];
    }
    vkUpdateDescriptorSets(ctx->device, std::uint32_t(writes.size()), writes.data(), 0, nullptr);
    slot->data = data;
    slot->targets_version = targets_version;
    return slot->set;
}

}  // namespace skelgi::vk
