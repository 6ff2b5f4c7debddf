// The renderer's internals, shared by its source files (renderer.cpp: targets and the frame;
// renderer_lights.cpp: shadow casters and shadow maps; renderer_skeleton.cpp: the indirect-light data;
// renderer_pipelines.cpp: pipelines and descriptor sets). Not part of the engine's interface.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "engine/vk/renderer.h"

namespace skelgi::vk {

inline constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;
inline constexpr VkFormat kNormalFormat = VK_FORMAT_R16G16B16A16_SFLOAT;
// Half floats, not 8-bit: an 8-bit albedo alone would put up to 0.7 % error into the "exact" direct light.
inline constexpr VkFormat kAlbedoFormat = VK_FORMAT_R16G16B16A16_SFLOAT;
inline constexpr VkFormat kEmissionFormat = VK_FORMAT_R16G16B16A16_SFLOAT;
inline constexpr VkFormat kHdrFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
inline constexpr VkFormat kLdrFormat = VK_FORMAT_R8G8B8A8_UNORM;  // holds sRGB-encoded bytes, so blits copy them as is
inline constexpr VkFormat kShadowFormat = VK_FORMAT_D32_SFLOAT;
// Triangles whose vertices turn counter-clockwise as seen by the camera are front faces (glTF, OBJ). The
// projection's y flip and Vulkan's y-down framebuffer cancel, so Vulkan's counter-clockwise rule applies
// (tests/engine: EmittersAreOneSided).
inline constexpr VkFrontFace kFrontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;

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
    glm::vec4 alpha{0.0f};  // GBufferPush::alpha for this mesh (its texture's alpha only counts with uvs)
};

enum Pass : std::uint32_t { kShadowPass, kGBufferPass, kLightingPass, kTonemapPass, kReadbackPass, kExposurePass, kPassCount };
inline constexpr const char* kPassNames[kPassCount] = {"shadows", "gbuffer", "lighting", "tonemap", "readback", "exposure"};

float farthest_corner(const Aabb& b, glm::vec3 from);
inline bool finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// One cube map per shadow caster in one cube-map array, and a 2-D view per face to render into; or, for the
// suns, one orthographic map per sun in a 2-D array, a view per map.
struct ShadowMaps {
    Image image;
    std::vector<VkImageView> faces;
    std::uint32_t count = 0;  // cube maps, or sun maps
    ShadowMaps() = default;
    ShadowMaps(const ShadowMaps&) = delete;
    ShadowMaps& operator=(const ShadowMaps&) = delete;
    ~ShadowMaps();
};

// Everything a recorded frame reads besides the frame targets: immutable once published. A change
// (set_lights, set_skeleton) publishes a new FrameData that shares the parts it did not change; a frame
// keeps the FrameData it was recorded with alive through its descriptor slot (below), so nothing a frame in
// flight reads is ever written or destroyed.
struct FrameData {
    // The scene's vertices (binding 0 of the G-buffer and shadow passes): a new buffer when a mesh moves
    // (Renderer::set_mesh_vertices), so a frame in flight keeps drawing the one it was recorded with.
    std::shared_ptr<const Buffer> vertices;
    std::vector<gpu::ShadowCaster> casters;
    std::shared_ptr<const Buffer> caster_buffer;  // binding 5, host-visible, written once
    std::shared_ptr<const ShadowMaps> shadow_maps;  // binding 4 (re-rendered in place on the GPU's timeline)
    std::shared_ptr<const ShadowMaps> sun_maps;     // binding 8, the same way (one layer even without a sun)
    // Skeleton (bindings 6, 7): header + per-node indirect-light terms, and the lookup map per voxel.
    std::shared_ptr<const Buffer> skeleton_nodes, skeleton_map;
    std::shared_ptr<const Buffer> skeleton_lines;  // the skeleton view's line list (Vertex, colour in the normal slot)
    std::uint32_t skeleton_line_vertices = 0;
    std::shared_ptr<const Buffer> direction_lines;  // the direction view's arrows, the same layout
    std::uint32_t direction_line_vertices = 0;
};

// The skeleton as uploaded, on the CPU: what set_skeleton_lights needs to rebuild the node terms and, when
// the set of lit nodes changes, the lookup field, without the caller handing the map over again.
struct SkeletonState {
    VoxelGrid grid;                         // dims, origin, voxel size, solid bits
    glm::vec3 origin{0.0f};
    float voxel = 0.0f;
    std::vector<std::uint32_t> voxel_node;  // void_voxel_nodes (indirect_lookup.h)
    std::vector<glm::vec3> positions;       // per node
    std::vector<float> maxball;             // per node
    std::vector<gpu::NodeTerm> terms;       // per node, all lights
    std::vector<glm::vec3> direction;       // per node, where its light comes from (node_directions), for display
    std::uint32_t light_count = 0;
};

// A lighting descriptor set and the FrameData (and targets version) it was last written with. There are
// two: a frame is recorded with the one the previous frame used when nothing changed, otherwise with the
// other one, rewritten first. This is safe while callers keep at most one frame in flight (render() keeps
// none; a presenter waits for frame N-1 before recording frame N+1), the contract renderer.h states.
// The CPU half of set_skeleton (Renderer::prepare_skeleton): everything but the buffers.
struct PreparedSkeleton {
    SkeletonState state;
    std::vector<gpu::LookupCell> field;
    std::vector<Vertex> lines;  // the skeleton view
};

struct DescriptorSlot {
    VkDescriptorSet set = VK_NULL_HANDLE;
    std::shared_ptr<const FrameData> data;
    std::uint64_t targets_version = 0;
};

struct Renderer::Impl {
    Context* ctx = nullptr;
    RendererOptions options;
    Aabb bounds;
    Scene geometry;  // the scene's meshes and materials (no textures, no lights): area lights name its meshes

    Buffer indices;
    std::vector<Draw> draws;
    std::vector<gpu::GBufferPush> materials;  // view_proj filled per frame
    std::vector<std::size_t> material_texture;  // index into textures (the white one when untextured)
    std::vector<Image> textures;              // per scene texture, plus a white one at the end

    std::shared_ptr<const FrameData> data;  // what the next recorded frame reads
    SkeletonState skeleton;
    bool has_skeleton = false;
    bool shadows_dirty = true;              // the next recorded frame renders the shadow maps first

    // Frame targets, remade when the size changes (the GPU must be idle then).
    VkExtent2D extent{0, 0};
    std::uint64_t targets_version = 0;
    Image depth, normal, albedo, emission, hdr, ldr;
    Buffer ldr_readback, hdr_readback;
    // RenderSettings::measure_exposure: the lighting pass output of the frames that asked, made only when a
    // frame asks (a window's frames; render() never does). Two, used in turn: under the one-frame-in-flight
    // contract the one a new frame (re)allocates belongs to a frame that has finished.
    std::array<Buffer, 2> exposure_readback;
    std::size_t exposure_slot = 0;  // the buffer of the last frame that asked
    bool exposure_recorded = false;
    std::size_t exposure_pixels = 0;

    VkSampler nearest = VK_NULL_HANDLE, linear_repeat = VK_NULL_HANDLE, shadow_compare = VK_NULL_HANDLE;
    VkDescriptorSetLayout material_layout = VK_NULL_HANDLE, lighting_layout = VK_NULL_HANDLE,
                          tonemap_layout = VK_NULL_HANDLE;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    std::vector<VkDescriptorSet> material_sets;
    std::array<DescriptorSlot, 2> slots;
    std::size_t last_slot = 0;  // the slot the last recorded frame used
    VkDescriptorSet tonemap_set = VK_NULL_HANDLE;
    VkPipelineLayout gbuffer_layout = VK_NULL_HANDLE, shadow_layout = VK_NULL_HANDLE,
                     lighting_pipeline_layout = VK_NULL_HANDLE, tonemap_pipeline_layout = VK_NULL_HANDLE;
    VkPipeline gbuffer_pipeline = VK_NULL_HANDLE, shadow_pipeline = VK_NULL_HANDLE, tonemap_pipeline = VK_NULL_HANDLE,
               line_pipeline = VK_NULL_HANDLE;
    // The lighting pass, one pipeline per view (the view is a specialization constant of lighting.frag, so
    // each pipeline holds only its view's code: on lavapipe the one shader for every view made the direct
    // view about 3x and the final view about 1.5x slower), made on the view's first frame from the two
    // modules kept for it.
    std::array<VkPipeline, std::size(kAllViews)> lighting_pipelines{};
    VkShaderModule fullscreen_vert = VK_NULL_HANDLE, lighting_frag = VK_NULL_HANDLE;
    VkPipelineLayout line_layout = VK_NULL_HANDLE;

    VkCommandPool command_pool = VK_NULL_HANDLE;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VkFence fence = VK_NULL_HANDLE;
    VkQueryPool queries = VK_NULL_HANDLE;
    std::array<bool, kPassCount> pass_recorded{};

    ~Impl();
    Status upload_scene(const Scene& scene);
    Status create_pipelines();
    VkPipeline lighting_pipeline(View view);
    void make_targets(VkExtent2D size);
    // Publishes casters: a new caster buffer, the shadow maps reused when the caster count is unchanged.
    Status publish_casters(std::vector<gpu::ShadowCaster> casters);
    void record_shadows(VkCommandBuffer cb);
    void stamp(VkCommandBuffer cb, Pass pass, bool end);
    // From `skeleton`: the header, node terms and direction arrows; the lookup field.
    void publish_skeleton_terms();
    void publish_skeleton_field();  // computes the field from `skeleton`
    void publish_skeleton_field(std::span<const gpu::LookupCell> field);
    Status set_terms(std::span<const NodeIrradiance* const> lights);
    // The lighting set for the frame being recorded (rewrites the slot the previous frame did not use when
    // the data or the targets changed since it was written).
    VkDescriptorSet lighting_set_for_frame();
};

// A device-local vertex buffer of the meshes' vertices as upload_scene's draws address them (the meshes with
// triangles, in order).
std::shared_ptr<const Buffer> vertex_buffer(const Context& ctx, std::span<const Mesh> meshes);

void set_viewport(VkCommandBuffer cb, VkExtent2D e);
VkRenderingAttachmentInfo attachment(VkImageView view, VkImageLayout layout, VkClearValue clear);
VkRenderingInfo rendering_info(VkExtent2D e, std::span<const VkRenderingAttachmentInfo> colors,
                               const VkRenderingAttachmentInfo* depth);

}  // namespace skelgi::vk
