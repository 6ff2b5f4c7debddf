// The deferred renderer: cube shadow maps per light, a G-buffer pass, a lighting pass computing exact direct
// irradiance into an HDR target, and a tone-map pass to 8-bit sRGB. Offscreen: no window or surface needed.
//
// Passes, in order (docs/rendering.md says why each is as it is):
//   shadows   one cube map of distances per shadow caster (point, spot, and each sample of an area light);
//             only re-rendered when the lights or the geometry change
//   gbuffer   depth D32, normal RGBA16F, albedo RGBA16F (texture included), emission RGBA16F
//   lighting  full-screen: the view's values into an RGBA32F target (final/direct: radiance W/(sr m^2))
//   tonemap   exposure, filmic curve and sRGB encoding into RGBA8
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "engine/scene/scene.h"
#include "engine/vk/context.h"
#include "engine/vk/resources.h"
#include "shaders/gpu_types.h"
#include "skeleton/graph.h"
#include "skeleton/grid.h"
#include "skeleton/heuristics.h"
#include "util/result.h"

namespace skelgi::vk {

// What a frame shows (docs/rendering.md). final = direct + the skeleton's indirect light (0 without a skeleton).
// direction = final with an arrow per lit node towards where its light comes from.
enum class View { Final, Direct, Albedo, Normal, Depth, Indirect, Irradiance, Nodes, Skeleton, Direction };
inline constexpr View kAllViews[] = {View::Final,    View::Direct,     View::Albedo, View::Normal,   View::Depth,
                                     View::Indirect, View::Irradiance, View::Nodes,  View::Skeleton, View::Direction};
// Views that read the skeleton (a caller builds one for them).
bool view_uses_skeleton(View view);
const char* view_name(View view);
Result<View> parse_view(std::string_view name);

struct RendererOptions {
    std::uint32_t shadow_map_size = 256;    // texels per cube face side
    // Texels per side of a sun's orthographic shadow map, which spans the whole scene (its receiver offset,
    // 1.5 texels, is what a wall must be thicker than not to let the sun through).
    std::uint32_t sun_map_size = 2048;
    // Shadow casters per area light, at most: each triangle gets the largest 4^k <= its share (by area),
    // samples at the centroids of its 4^k sub-triangles; meshes with more triangles than this use stratified points.
    std::uint32_t area_light_samples = 32;
};

struct RenderSettings {
    std::uint32_t width = 256;
    std::uint32_t height = 256;
    View view = View::Final;
    float exposure_ev = 0.0f;  // radiance is multiplied by 2^EV before the tone curve
    // render() only, radiance views: exposure_ev is replaced by auto_exposure_ev of this frame at 0 EV
    // (the frame is drawn twice); RenderedImage::exposure_ev says what was used.
    // Indirect light blends the nodes of the 8 voxels around the lookup point (off: the one node that
    // skeleton's node_for_surface_point picks, for comparisons with `skelgi estimate`).
    bool smooth_indirect = true;
    float irradiance_log10_min = -2.0f, irradiance_log10_max = 2.0f;  // irradiance view range, W/m^2
    // render() only, irradiance view: the range is replaced by percentile_range (util/legend.h) of this
    // frame's irradiance (the frame is drawn twice); RenderedImage::irradiance_range says what was used.
    // render() draws the legend's numbers and unit into the strip (draw_legend_labels) either way.
    bool irradiance_auto_range = false;
    // final, direct, indirect: RenderedImage::rgb holds the irradiance on the surface (W/m^2: direct +
    // indirect, direct, indirect) instead of the radiance it reflects, and SKELGI_NOT_SURFACE (-1) in all
    // three channels where a pixel shows background or an emitter (`skelgi compare --pixels`).
    bool irradiance_output = false;
    bool auto_exposure = false;
    // record() only, radiance views: also copy this frame's lighting pass output into a host-visible
    // buffer, so that measured_exposure_ev() can compute its auto exposure once the frame has finished
    // (a window adapting its exposure; GPU time under the pass name "exposure").
    bool measure_exposure = false;
};

struct PassTiming {
    std::string pass;
    double gpu_ms = 0.0;  // from timestamp queries
};

struct RenderedImage {
    std::uint32_t width = 0, height = 0;
    std::vector<std::uint8_t> rgba8;  // tone-mapped sRGB (normal/depth views: the values as is), row 0 at the top
    std::vector<float> rgb;           // the lighting pass output before tone mapping, 3 floats per pixel
    std::vector<PassTiming> passes;
    double frame_ms = 0.0;     // host wall time from recording to the frame's fence
    double readback_ms = 0.0;  // host time copying the pixels out of the mapped readback buffers
    float exposure_ev = 0.0f;  // the exposure the tone map used
    float irradiance_log10_min = 0.0f, irradiance_log10_max = 0.0f;  // irradiance view: the range used
};

// Views whose lighting-pass output is radiance (final, direct, indirect, skeleton, direction).
bool view_is_radiance(View view);
// The exposure that maps the log-average luminance of a radiance image (rgb before tone mapping, over the
// pixels with Y > 0: the background and unlit surfaces are left out) to middle grey 0.18:
// EV = log2(0.18 / exp(mean ln Y)), Y = Rec. 709 luminance. The key-value rule of Reinhard et al.,
// "Photographic Tone Reproduction for Digital Images" (SIGGRAPH 2002). Clamped to -24..24; 0 when no pixel
// has light.
float auto_exposure_ev(const RenderedImage& radiance);
// The same rule over `pixels` values spaced `stride` floats apart (R, G, B first in each).
float auto_exposure_ev(std::span<const float> values, std::size_t stride);

struct ExposureMeasure {
    float ev = 0.0f;       // auto_exposure_ev of the frame's radiance
    double host_ms = 0.0;  // CPU time of that computation
};

struct CameraMatrices {
    glm::mat4 view{1.0f};
    glm::mat4 proj{1.0f};  // Vulkan clip space: depth 0..1, y down (row 0 of the image is the top)
    glm::mat4 view_proj{1.0f};
    glm::vec3 eye{0.0f};
    float near = 0.01f, far = 100.0f;
};
// Near and far planes are chosen from the scene bounds so that nothing inside them is clipped.
Result<CameraMatrices> camera_matrices(const Camera& camera, float aspect, const Aabb& scene_bounds);

// One shadow caster per point or spot light and options.area_light_samples per area light, in the lighting
// pass's layout (far distances and shadow bias filled in). Fails on a light naming a missing mesh.
Result<std::vector<gpu::ShadowCaster>> shadow_casters(const Scene& scene, const RendererOptions& options);
// The same for `lights` in place of the scene's own (area lights name meshes of `scene`).
Result<std::vector<gpu::ShadowCaster>> shadow_casters(const Scene& scene, std::span<const Light> lights,
                                                      const RendererOptions& options);

struct PreparedSkeleton;  // opaque: what Renderer::prepare_skeleton computed

class Renderer {
public:
    static Result<std::unique_ptr<Renderer>> create(Context& ctx, const Scene& scene, const RendererOptions& options = {});
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    // Renders one frame offscreen, waits for it and reads it back.
    Result<RenderedImage> render(const Camera& camera, const RenderSettings& settings);

    // For a presenter that submits on its own: make the targets (GPU must not be using them), then record a
    // frame. After record(), output() holds the 8-bit image in TRANSFER_SRC_OPTIMAL, made available to
    // copy/blit commands that follow in the same queue. Contract: at most one frame in flight, i.e. when
    // record() or a set_* call runs, every frame recorded before the last one has finished on the GPU
    // (render() keeps none in flight; the viewer waits for frame N before recording frame N+1). Under it,
    // set_lights and set_skeleton never wait for the GPU: the last recorded frame keeps the buffers and the
    // descriptor set it was recorded with, the next one gets the new ones (two lighting descriptor sets).
    Status prepare(const RenderSettings& settings);
    Status record(VkCommandBuffer cmd, const Camera& camera, const RenderSettings& settings);
    const Image& output() const;
    // GPU times of the last recorded frame; call only after that frame's work has finished.
    std::vector<PassTiming> read_timings() const;
    // auto_exposure_ev of the last recorded frame, when it asked for RenderSettings::measure_exposure and
    // showed a radiance view; call only after that frame's work has finished. Each frame is measured once:
    // a second call returns nothing until another frame asks.
    std::optional<ExposureMeasure> measured_exposure();

    std::uint32_t caster_count() const;

    // Replaces the lights (any count; an area light names a mesh of the scene given to create()). The shadow
    // casters are rebuilt and the shadow maps re-rendered at the start of the next recorded frame; a frame
    // in flight keeps its own caster buffer (and its shadow maps, when the caster count changes). Invalid
    // input (non-finite position, intensity, direction or cone; negative intensity; a zero spot axis; an
    // area light naming a missing mesh; more casters than the device's image layers allow) is an Error
    // naming the light, and the previous lights stay.
    Status set_lights(std::span<const Light> lights);
    // Moves mesh `mesh` of the scene given to create(): new positions and normals, one per vertex it has
    // (same count, finite; its triangles and uvs stay). A new vertex buffer for the next recorded frame; the
    // frame in flight keeps the old one. The G-buffer and the shadow maps (re-rendered) see the new mesh;
    // an area light on it keeps its old shadow casters until the next set_lights, which samples the new
    // mesh. Invalid input is an Error naming the mesh, and the mesh stays where it was.
    Status set_mesh_vertices(std::uint32_t mesh, std::span<const glm::vec3> positions, std::span<const glm::vec3> normals);

    // The skeleton's indirect light: the voxel->node map (turned into the lookup field of
    // engine/pipeline/indirect_lookup.h) and per light its node irradiance and direction (the heuristic's values, used as
    // the indirect share like `skelgi estimate --terms direct+indirect`, summed into A + B n per node), and
    // the graph's edges and nodes for the skeleton view. New buffers for the next recorded frame; the frame in flight keeps its own.
    Status set_skeleton(const VoxelGrid& grid, const VoxelNodeMap& map, const SkeletonGraph& graph,
                        std::span<const NodeIrradiance* const> lights);
    // set_skeleton in two halves, so that a swap never stalls the render thread: prepare_skeleton is the
    // CPU work (the lookup field: tens of ms at 64^3), pure and callable on any thread while frames keep
    // drawing the old skeleton; set_skeleton(prepared) on the render thread only fills new buffers.
    static Result<std::shared_ptr<const PreparedSkeleton>> prepare_skeleton(const VoxelGrid& grid, const VoxelNodeMap& map,
                                                                           const SkeletonGraph& graph,
                                                                           std::span<const NodeIrradiance* const> lights);
    Status set_skeleton(const PreparedSkeleton& prepared);
    // Only the per-light node values changed (same grid, map and graph as the last set_skeleton: a light
    // moved, was added or removed): new node terms only (the lookup field does not depend on the lights).
    Status set_skeleton_lights(std::span<const NodeIrradiance* const> lights);
    void clear_skeleton();  // back to no indirect light

private:
    Renderer() = default;
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace skelgi::vk
